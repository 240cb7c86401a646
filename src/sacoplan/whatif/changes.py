"""The changes a what-if may make, as frozen records, and how they are read.

One syntax for every way in: the command line (``--move e09=201/03:10``, ``--cancel e05``,
``--insert 'Maneuver (debris-avoidance)@201/05:00+30m'``, ``--stuck sarj-port=120@201/00:00``,
``--preferences P.toml``) and a TOML table (a sweep's ``[[variant]]``: ``move =
["e09=201/03:10"]``, ``cancel = "e05"``, ``insert = [...]``, ``stuck = [...]``,
``preferences = "P.toml"``). Records hold only plain values, so they pickle (a sweep ships
them to workers) and compare equal when they say the same thing. What a record means for a
given instance (does the event exist, is the time inside the horizon) is checked when it is
applied (``whatif.apply``), since it depends on the instance.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import Union

from sacoplan.errors import InputError
from sacoplan.model.joints import JOINTS
from sacoplan.model.vocabulary import (
    ATTITUDES,
    AXES,
    FRAMES,
    EventName,
    parse_event_name,
    parse_thruster,
)
from sacoplan.rules.preferences import Preferences, read_preferences
from sacoplan.timefmt import format_minutes, parse_mission_time

_EVENT_ID = re.compile(r"^e(\d{1,3})$")


@dataclass(frozen=True)
class MoveEvent:
    """The event starts at ``start`` (absolute minutes); a fixed event keeps its length."""

    event: str  # e01, e02, ...
    start: int

    def text(self) -> str:
        """The change as ``sacoplan whatif`` arguments, so outputs say what was changed."""
        return f"--move {self.event}={format_minutes(self.start)}"


@dataclass(frozen=True)
class CancelEvent:
    """The event becomes an Attitude Hold with the same attitude and times."""

    event: str

    def text(self) -> str:
        """The change as ``sacoplan whatif`` arguments, so outputs say what was changed."""
        return f"--cancel {self.event}"


@dataclass(frozen=True)
class StuckJoint:
    """``joint`` failed at ``angle`` at ``at`` (absolute minutes; None: the horizon start)."""

    joint: str
    angle: int
    at: int | None = None

    def text(self) -> str:
        """The change as ``sacoplan whatif`` arguments, so outputs say what was changed."""
        when = f"@{format_minutes(self.at)}" if self.at is not None else ""
        return f"--stuck {self.joint}={self.angle}{when}"


@dataclass(frozen=True)
class PreferencesChange:
    """Score with these preferences (read when the change is read, so it is self-contained)."""

    source: str
    preferences: Preferences

    def text(self) -> str:
        """The change as ``sacoplan whatif`` arguments, so outputs say what was changed."""
        return f"--preferences {self.source}"


@dataclass(frozen=True)
class InsertEvent:
    """A new event of ``kind`` from ``start`` for ``minutes`` (absolute minutes), placed into
    the Attitude Hold it lands in (``whatif.apply``). Each of the configuration fields is
    None where the event takes it from that hold; ``thrusters`` names only the axes given."""

    kind: EventName
    start: int
    minutes: int
    ypr: tuple[float, float, float] | None = None  # yaw, pitch, roll, as the timeline's YPR
    attitude: str | None = None
    frame: str | None = None
    beta: int | None = None
    thrusters: tuple[tuple[str, str], ...] = ()  # (axis, value), axes in R, P, Y order
    contingency: bool | None = None

    @property
    def stop(self) -> int:
        """Where the inserted event ends (absolute minutes)."""
        return self.start + self.minutes

    def spec(self) -> str:
        """``KIND@DDD/HH:MM+DURATION[,key=value...]``, the form ``parse_insert`` reads."""
        return (f"{self.kind}@{format_minutes(self.start)}+{format_duration(self.minutes)}"
                + "".join(f",{k}={v}" for k, v in self.keys()))

    def keys(self) -> list[tuple[str, str]]:
        """The key=value pairs given, in a fixed order."""
        out = []
        if self.ypr is not None:
            out.append(("ypr", "/".join(f"{a:.1f}" for a in self.ypr)))
        if self.attitude is not None or self.frame is not None:
            out.append(("attitude", "/".join(x for x in (self.attitude, self.frame) if x)))
        if self.beta is not None:
            out.append(("beta", str(self.beta)))
        if self.thrusters:
            out.append(("thrusters", "/".join(f"{a}:{v}" for a, v in self.thrusters)))
        if self.contingency is not None:
            out.append(("contingency", "Y" if self.contingency else "N"))
        return out

    def text(self) -> str:
        """The change as ``sacoplan whatif`` arguments (quoted for a shell: the kind has
        spaces and parentheses)."""
        return f"--insert {shlex.quote(self.spec())}"


Change = Union[MoveEvent, CancelEvent, StuckJoint, InsertEvent, PreferencesChange]  # noqa: UP007


def _event_id(text: str, where: str) -> str:
    m = _EVENT_ID.match(text.strip().lower())
    if not m or int(m.group(1)) == 0:
        raise InputError(f"{text.strip()!r} is not an event id (expected e01, e02, ...)",
                         where=where)
    return f"e{int(m.group(1)):02d}"


def _time(text: str, where: str) -> int:
    try:
        return parse_mission_time(text)
    except ValueError as exc:
        raise InputError(str(exc), where=where) from None


def parse_move(text: str, where: str = "--move") -> MoveEvent:
    """``eNN=DDD/HH:MM``."""
    event, sep, when = text.partition("=")
    if not sep:
        raise InputError(f"{text!r}: expected eNN=DDD/HH:MM", where=where)
    return MoveEvent(_event_id(event, where), _time(when, where))


def parse_cancel(text: str, where: str = "--cancel") -> CancelEvent:
    """``eNN``."""
    return CancelEvent(_event_id(text, where))


def parse_stuck(text: str, where: str = "--stuck") -> StuckJoint:
    """``JOINT=ANGLE[@DDD/HH:MM]``."""
    joint, sep, rest = text.partition("=")
    joint = joint.strip().lower()
    if not sep:
        raise InputError(f"{text!r}: expected JOINT=ANGLE[@DDD/HH:MM]", where=where)
    if joint not in JOINTS:
        raise InputError(f"unknown joint {joint!r} (expected one of {', '.join(JOINTS)})",
                         where=where)
    angle_text, at_sign, when = rest.partition("@")
    try:
        angle = int(angle_text.strip())
    except ValueError:
        raise InputError(f"angle {angle_text.strip()!r} is not an integer 0-359",
                         where=where) from None
    if not 0 <= angle <= 359:
        raise InputError(f"angle {angle} outside 0-359", where=where)
    return StuckJoint(joint, angle, _time(when, where) if at_sign else None)


_DURATION = re.compile(r"^(?:(\d+)h)?(?:(\d+)m(?:in)?)?$")
_CLOCK = re.compile(r"^(\d{1,3}):(\d{2})$")


def format_duration(minutes: int) -> str:
    """``90`` -> ``1h30m``, ``30`` -> ``30m``, ``120`` -> ``2h``: what ``parse_duration`` reads."""
    h, m = divmod(minutes, 60)
    return (f"{h}h" if h else "") + (f"{m}m" if m or not h else "")


def parse_duration(text: str, where: str) -> int:
    """Minutes from ``30m``, ``1h``, ``1h30m``, ``1:30`` or a bare number of minutes."""
    t = text.strip().lower().replace(" ", "")
    minutes: int | None = None
    if t.isdigit():
        minutes = int(t)
    elif (m := _CLOCK.match(t)) and int(m.group(2)) < 60:
        minutes = int(m.group(1)) * 60 + int(m.group(2))
    elif t and (m := _DURATION.match(t)) and (m.group(1) or m.group(2)):
        minutes = int(m.group(1) or 0) * 60 + int(m.group(2) or 0)
    if minutes is None:
        raise InputError(f"duration {text.strip()!r} is not one of 30m, 1h, 1h30m, 1:30 or a "
                         "number of minutes", where=where)
    if minutes < 1:
        raise InputError("an inserted event lasts at least 1 minute", where=where)
    return minutes


def parse_event_kind(text: str, where: str) -> EventName:
    """An event kind of spec §2.2.1 with its parameters: ``Maneuver (debris-avoidance)``,
    ``Docking (Soyuz, SM)``, ``Reboost``."""
    try:
        return parse_event_name(text, require_params=True)
    except ValueError as exc:
        raise InputError(str(exc), where=where) from None


def _angles(text: str, where: str) -> tuple[float, float, float]:
    parts = text.replace("/", " ").split()
    try:
        angles = tuple(float(p) for p in parts)
    except ValueError:
        angles = ()
    if len(angles) != 3 or not all(0 <= a < 360 for a in angles):
        raise InputError(f"ypr={text!r}: expected three angles 0-359.9, YAW/PITCH/ROLL",
                         where=where)
    return angles


def _attitude(text: str, where: str) -> tuple[str, str | None]:
    name, _, frame = (x.strip().upper() for x in text.partition("/"))
    if name not in ATTITUDES or (frame and frame not in FRAMES):
        raise InputError(f"attitude={text!r}: expected one of {', '.join(ATTITUDES)}, "
                         f"optionally /{'|'.join(FRAMES)}", where=where)
    return name, frame or None


def _beta(text: str, where: str) -> int:
    try:
        beta = int(text)
    except ValueError:
        beta = None
    if beta is None or not -60 <= beta <= 60:
        raise InputError(f"beta={text!r}: expected an integer -60 to 60", where=where)
    return beta


def _thrusters(text: str, where: str) -> tuple[tuple[str, str], ...]:
    given: dict[str, str] = {}
    for part in text.split("/"):
        axis, sep, value = part.partition(":")
        axis = axis.strip().upper()
        if not sep or axis not in AXES or axis in given:
            raise InputError(f"thrusters={text!r}: expected AXIS:VALUE/... with the axes "
                             "R, P, Y each at most once (R:ISS-SM/P:Docked Progress DC1)",
                             where=where)
        try:
            given[axis] = parse_thruster(value)
        except ValueError as exc:
            raise InputError(str(exc), where=where) from None
    return tuple((a, given[a]) for a in AXES if a in given)


def _contingency(text: str, where: str) -> bool:
    value = {"y": True, "yes": True, "n": False, "no": False}.get(text.strip().lower())
    if value is None:
        raise InputError(f"contingency={text!r}: expected Y or N", where=where)
    return value


INSERT_KEYS = ("ypr", "attitude", "beta", "thrusters", "contingency")


def parse_insert(text: str, where: str = "--insert") -> InsertEvent:
    """``KIND@DDD/HH:MM+DURATION[,key=value...]``, keys ``ypr=Y/P/R``,
    ``attitude=XVV[/LVLH]``, ``beta=-20``, ``thrusters=R:ISS-SM/P:.../Y:...``,
    ``contingency=Y|N``."""
    where = f"{where} {text}"
    kind_text, at_sign, rest = text.partition("@")
    if not at_sign:
        raise InputError("expected KIND@DDD/HH:MM+DURATION[,key=value...]", where=where)
    kind = parse_event_kind(kind_text, where)
    head, *pairs = rest.split(",")
    when, plus, duration = head.partition("+")
    if not plus:
        raise InputError("expected KIND@DDD/HH:MM+DURATION: the duration is missing",
                         where=where)
    fields: dict = {}
    for pair in pairs:
        key, eq, value = (x.strip() for x in pair.partition("="))
        key = key.lower()
        if not eq or key not in INSERT_KEYS:
            raise InputError(f"{pair.strip()!r}: expected key=value with a key of "
                             f"{', '.join(INSERT_KEYS)}", where=where)
        if key in fields or (key == "attitude" and "frame" in fields):
            raise InputError(f"{key} given twice", where=where)
        if key == "ypr":
            fields["ypr"] = _angles(value, where)
        elif key == "attitude":
            fields["attitude"], fields["frame"] = _attitude(value, where)
        elif key == "beta":
            fields["beta"] = _beta(value, where)
        elif key == "thrusters":
            fields["thrusters"] = _thrusters(value, where)
        else:
            fields["contingency"] = _contingency(value, where)
    return InsertEvent(kind, _time(when, where), parse_duration(duration, where), **fields)


def read_preferences_change(path: str | Path) -> PreferencesChange:
    """A preference file read as a change (checked now, so a bad file fails before any
    re-planning)."""
    return PreferencesChange(str(path), read_preferences(path))


_KEYS = ("name", "move", "cancel", "insert", "stuck", "preferences")


def changes_from_table(table: dict, *, source: str = "variants", where: str = "[[variant]]",
                       base: Path | None = None) -> list[Change]:
    """The changes of one TOML table (a sweep's ``[[variant]]``); each of ``move``, ``cancel``,
    ``stuck`` a string or a list of strings in the command-line syntax, ``preferences`` a
    file name (relative to ``base``, the variants file's folder). ``name`` is ignored here."""
    unknown = sorted(set(table) - set(_KEYS))
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(unknown)} (expected {', '.join(_KEYS)})",
                         file=source, where=where)
    out: list[Change] = []
    for key, parse in (("move", parse_move), ("cancel", parse_cancel),
                       ("insert", parse_insert), ("stuck", parse_stuck)):
        values = table.get(key, [])
        values = [values] if isinstance(values, str) else values
        if not isinstance(values, list) or not all(isinstance(v, str) for v in values):
            raise InputError(f"{key} must be a string or a list of strings", file=source,
                             where=where)
        for v in values:
            try:
                out.append(parse(v, where=f"{where} {key}"))
            except InputError as exc:
                raise InputError(str(exc), file=source) from None
    if "preferences" in table:
        value = table["preferences"]
        if not isinstance(value, str):
            raise InputError("preferences must be a file name", file=source, where=where)
        path = Path(value) if base is None else base / value
        out.append(read_preferences_change(path))
    return out
