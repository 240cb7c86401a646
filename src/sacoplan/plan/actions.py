"""Plan actions as records, and the plan-file text form ``START: (ACTION ARG ...) [DURATION]``."""

from __future__ import annotations

import re
from dataclasses import dataclass

from sacoplan.errors import InputError, excerpt
from sacoplan.model.joints import (
    BOOKKEEPING_PREFIX,
    JOINT_ACTIONS,
    JOINTS,
    MOVE_ACTIONS,
    is_sarj,
)

ACTIONS = JOINT_ACTIONS + ("segment",)


@dataclass(frozen=True)
class Action:
    """One line of a plan file: what planners, the solver and the validator exchange."""

    start: int  # seconds from the horizon start
    name: str
    args: tuple[str, ...]
    duration: int  # seconds
    line: int = 0  # line in the plan file, 0 when built in memory

    @property
    def end(self) -> int:
        """Second at which the action is over."""
        return self.start + self.duration

    @property
    def joint(self) -> str | None:
        """The joint a joint action moves; None for ``segment``."""
        return self.args[0] if self.name in JOINT_ACTIONS else None

    @property
    def from_angle(self) -> int:
        """The angle a joint action starts from."""
        return angle_value(self.args[1])

    @property
    def to_angle(self) -> int:
        """The angle a joint action leaves the joint at (for a lock change, the angle it holds)."""
        if self.name in MOVE_ACTIONS:
            return angle_value(self.args[2])
        return angle_value(self.args[1])

    def text(self) -> str:
        """The action as a plan-file line (RULINGS §8)."""
        return f"{self.start}: ({self.name} {' '.join(self.args)}) [{self.duration}]"


def angle_name(a: int) -> str:
    """The plan-file name of an angle: ``a000`` ... ``a359``."""
    return f"a{a % 360:03d}"


def angle_value(name: str) -> int:
    """The angle an ``aNNN`` name stands for."""
    return int(name[1:])


_LINE = re.compile(
    r"^\s*(\d+(?:\.\d+)?)\s*:\s*\(\s*([^()]*?)\s*\)\s*(?:\[\s*(\d+(?:\.\d+)?)\s*\])?\s*$"
)
_ANGLE = re.compile(r"^a\d{3}$")
MAX_LINE = 1000  # characters; a plan line is about 60
MAX_SECONDS = 10**8  # about three years: far beyond any horizon


def parse_plan(text: str, source: str = "plan") -> list[Action]:
    """Read a plan file. Planners write floats and upper case; both are accepted, and
    fractional times are rounded up (a plan may not run faster than its physical durations)."""
    actions = []
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        m = _LINE.match(line) if len(line) <= MAX_LINE else None
        if not m:
            raise InputError(f"cannot read {excerpt(raw.strip())} (expected 'START: (ACTION "
                             "ARG ...) [DURATION]')", file=source, where=f"line {no}")
        words = m.group(2).lower().split()
        if not words:
            raise InputError("empty action", file=source, where=f"line {no}")
        name, args = words[0], tuple(words[1:])
        start = _seconds(m.group(1), source, no)
        duration = _seconds(m.group(3), source, no) if m.group(3) is not None else 0
        _check_args(name, args, source, no)
        actions.append(Action(start=start, name=name, args=args, duration=duration, line=no))
    return actions


def _seconds(text: str, source: str, no: int) -> int:
    """Whole seconds, rounded up; the digits are checked before any float exists."""
    whole, _, frac = text.partition(".")
    value = int(whole.lstrip("0") or "0") if len(whole.lstrip("0")) <= 9 else MAX_SECONDS + 1
    if value > MAX_SECONDS:
        raise InputError(f"time {excerpt(text)} s is out of range (at most {MAX_SECONDS})",
                         file=source, where=f"line {no}")
    return value + (1 if frac.strip("0") else 0)


def _check_args(name: str, args: tuple[str, ...], source: str, no: int) -> None:
    where = f"line {no}"
    if name.startswith(BOOKKEEPING_PREFIX):
        raise InputError(f"({excerpt(name)} ...) is a bookkeeping action of the compiled PDDL "
                         "model, not a plan-file action: a plan of a compiled problem is read "
                         "with --compiled DIR (the folder `sacoplan compile` wrote)",
                         file=source, where=where)
    if name not in ACTIONS:
        raise InputError(f"unknown action {excerpt(name)} (expected one of {', '.join(ACTIONS)})",
                         file=source, where=where)
    if name == "segment":
        if len(args) != 1 or not re.fullmatch(r"e\d{2,}", args[0]):
            raise InputError("segment takes one event id (e01, e02, ...)", file=source,
                             where=where)
        return
    want = 3 if name in MOVE_ACTIONS else 2
    if len(args) != want:
        raise InputError(f"{name} takes {want} arguments, got {len(args)}", file=source,
                         where=where)
    joint = args[0]
    if joint not in JOINTS:
        raise InputError(f"unknown joint {excerpt(joint)}", file=source, where=where)
    for a in args[1:]:
        if not _ANGLE.match(a) or int(a[1:]) >= 360:
            raise InputError(f"bad angle {excerpt(a)} (expected a000 ... a359)", file=source,
                             where=where)
    if name in ("lock", "unlock") and not is_sarj(joint):
        raise InputError(f"{name} applies to a SARJ; a BGA uses latch/unlatch", file=source,
                         where=where)
    if name in ("latch", "unlatch") and is_sarj(joint):
        raise InputError(f"{name} applies to a BGA; a SARJ uses lock/unlock", file=source,
                         where=where)


def format_plan(actions: list[Action], header: list[str] | None = None) -> str:
    """A plan file's text, in time order with each instant's segments first, so that the same plan
    always reads the same."""
    lines = [f"; {h}" for h in header or []]
    lines += [a.text() for a in sorted(actions, key=lambda a: (a.start, a.name != "segment",
                                                              a.args))]
    return "\n".join(lines) + "\n"
