"""The changes a what-if may make, as frozen records, and how they are read.

One syntax for every way in: the command line (``--move e09=201/03:10``, ``--cancel e05``,
``--stuck sarj-port=120@201/00:00``, ``--preferences P.toml``) and a TOML table (a sweep's
``[[variant]]``: ``move = ["e09=201/03:10"]``, ``cancel = "e05"``, ``stuck = [...]``,
``preferences = "P.toml"``). Records hold only plain values, so they pickle (a sweep ships
them to workers) and compare equal when they say the same thing. What a record means for a
given instance (does the event exist, is the time inside the horizon) is checked when it is
applied (``whatif.apply``), since it depends on the instance.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Union

from sacoplan.errors import InputError
from sacoplan.model.joints import JOINTS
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


Change = Union[MoveEvent, CancelEvent, StuckJoint, PreferencesChange]  # noqa: UP007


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


def read_preferences_change(path: str | Path) -> PreferencesChange:
    """A preference file read as a change (checked now, so a bad file fails before any
    re-planning)."""
    return PreferencesChange(str(path), read_preferences(path))


_KEYS = ("name", "move", "cancel", "stuck", "preferences")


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
    for key, parse in (("move", parse_move), ("cancel", parse_cancel), ("stuck", parse_stuck)):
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
