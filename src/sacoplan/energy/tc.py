"""Telecommand syntax of the paper, read and written as is.

Basic TCs (``TC_PF_PTG(160,1,-1)``, ``TC_CU_ON(165)``, ``TC_CU_ACQ(170,2,10)``,
``TC_CU_DL(680,2,0)``, ``TC_CU_RM(730,2)``, ``TC_CU_OFF(180)``) are what the executive layer
runs; synthetic TCs (``TC_CU_ACQ+(180,3,20,5.2,10,10)``, ``TC_CU_DL+(900,3,0,0.0,10,10)``) are
what the ground sends to the onboard planner. The first argument is always the execution time.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from sacoplan.errors import InputError

N_IDS = 50
MANDATORY = -1.0

# basic TC name -> number of arguments after the time
BASIC_ARITY = {
    "TC_PF_PTG": 2,
    "TC_CU_ON": 0,
    "TC_CU_OFF": 0,
    "TC_CU_ACQ": 2,
    "TC_CU_DL": 2,
    "TC_CU_RM": 1,
}

# Order of basic TCs sharing one time tag: the payload is secured before the platform turns, a
# maneuver starts before the payload is switched on (Figure 9b lists OFF(960) then PTG(960)).
_TIE_ORDER = {"TC_CU_OFF": 0, "TC_CU_RM": 1, "TC_PF_PTG": 2, "TC_CU_ON": 3, "TC_CU_ACQ": 4,
              "TC_CU_DL": 4}

_LINE = re.compile(r"^\s*(TC_[A-Z_]+\+?)\s*\(([^()]*)\)\s*$")


def format_number(x: float) -> str:
    """Shortest text that reads back to the same value: ``-1``, ``5.2``, ``0`` (as the paper's
    onboard trace prints thresholds)."""
    if float(x).is_integer():
        return str(int(x))
    return format(x, ".12g")


@dataclass(frozen=True)
class BasicTC:
    """One time-tagged telecommand of the autonomy-free system."""

    name: str
    time: int
    args: tuple[int, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({','.join(str(v) for v in (self.time, *self.args))})"

    @property
    def sort_key(self) -> tuple[int, int]:
        """The order TCs of one instant are sent in (time, then a fixed tie order)."""
        return (self.time, _TIE_ORDER.get(self.name, 9))


def ptg(time: int, mode: int, station: int = -1) -> BasicTC:
    """A pointing TC; the station only for a downlink pointing."""
    return BasicTC("TC_PF_PTG", time, (mode, station if mode == 2 else -1))


@dataclass(frozen=True)
class SyntheticTC:
    """An acquisition or download of the ground plan, with its activation threshold.

    ``threshold`` is ``-1`` for a mandatory activity. ``duration`` is the acquisition duration
    (the download duration is a system parameter, it is not carried by the TC).
    """

    kind: str  # "ACQ" or "DL"
    time: int
    acq_id: int
    threshold: float
    max_du_from_standby: int
    max_du_to_standby: int
    duration: int = 0  # ACQ only
    station: int = -1  # DL only

    @property
    def mandatory(self) -> bool:
        """A negative threshold marks a mandatory activity: sent whatever the energy."""
        return self.threshold < 0

    def __str__(self) -> str:
        if self.kind == "ACQ":
            mid = (self.acq_id, self.duration)
            name = "TC_CU_ACQ+"
        else:
            mid = (self.acq_id, self.station)
            name = "TC_CU_DL+"
        parts = [str(self.time), *(str(v) for v in mid), format_number(self.threshold),
                 str(self.max_du_from_standby), str(self.max_du_to_standby)]
        return f"{name}({','.join(parts)})"


def _ints(values: list[str], file: str | None, where: str, line: str) -> list[int]:
    out = []
    for v in values:
        try:
            out.append(int(v))
        except ValueError:
            raise InputError(f"expected an integer, got {v!r} in {line.strip()!r}", file=file,
                             where=where) from None
    return out


def parse_tc_line(line: str, *, file: str | None = None, where: str = "") -> BasicTC | SyntheticTC:
    """Parse one TC in the paper's syntax; anything else is an ``InputError`` naming the line."""
    m = _LINE.match(line)
    if not m:
        raise InputError(f"not a TC: {line.strip()!r} (expected NAME(time,...))", file=file,
                         where=where)
    name, body = m.group(1), m.group(2)
    values = [v.strip() for v in body.split(",")] if body.strip() else []
    if name in ("TC_CU_ACQ+", "TC_CU_DL+"):
        if len(values) != 6:
            third_name = "duration" if name == "TC_CU_ACQ+" else "station"
            raise InputError(f"{name} takes 6 arguments (time,id,{third_name},energyThreshold,"
                             f"maxDuFromStandby,maxDuToStandby), got {len(values)}",
                             file=file, where=where)
        t, acq_id, third = _ints(values[:3], file, where, line)
        from_sb, to_sb = _ints(values[4:], file, where, line)
        try:
            thr = float(values[3])
        except ValueError:
            raise InputError(f"energy threshold {values[3]!r} is not a number", file=file,
                             where=where) from None
        if not math.isfinite(thr):
            raise InputError(f"energy threshold {values[3]!r} is not finite", file=file,
                             where=where)
        if not 0 <= acq_id < N_IDS:
            raise InputError(f"unknown acquisition id {acq_id} (file identifiers are "
                             f"0..{N_IDS - 1})", file=file, where=where)
        if from_sb < 0 or to_sb < 0:
            raise InputError("maxDuFromStandby and maxDuToStandby must be >= 0", file=file,
                             where=where)
        if name == "TC_CU_ACQ+":
            if third <= 0:
                raise InputError(f"acquisition duration must be > 0, got {third}", file=file,
                                 where=where)
            return SyntheticTC("ACQ", t, acq_id, thr, from_sb, to_sb, duration=third)
        if third < 0:
            raise InputError(f"station id must be >= 0, got {third}", file=file, where=where)
        return SyntheticTC("DL", t, acq_id, thr, from_sb, to_sb, station=third)
    if name not in BASIC_ARITY:
        known = ", ".join([*BASIC_ARITY, "TC_CU_ACQ+", "TC_CU_DL+"])
        raise InputError(f"unknown TC {name!r} (known: {known})", file=file, where=where)
    if len(values) != 1 + BASIC_ARITY[name]:
        raise InputError(f"{name} takes {1 + BASIC_ARITY[name]} arguments, got {len(values)}",
                         file=file, where=where)
    nums = _ints(values, file, where, line)
    if name in ("TC_CU_ACQ", "TC_CU_DL", "TC_CU_RM") and not 0 <= nums[1] < N_IDS:
        raise InputError(f"unknown acquisition id {nums[1]} (file identifiers are "
                         f"0..{N_IDS - 1})", file=file, where=where)
    return BasicTC(name, nums[0], tuple(nums[1:]))


def parse_tc_text(text: str, *, file: str | None = None) -> list[BasicTC | SyntheticTC]:
    """Read a TC file: one TC a line, ``#`` starts a comment, blank lines ignored, any order."""
    out: list[BasicTC | SyntheticTC] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if line:
            out.append(parse_tc_line(line, file=file, where=f"line {n}"))
    return out


def read_synthetic_plan(path: str | Path) -> list[SyntheticTC]:
    """A synthetic plan holds only ``TC_CU_ACQ+`` / ``TC_CU_DL+`` lines; returned in time order."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=str(path)) from None
    tcs = parse_tc_text(text, file=str(path))
    out: list[SyntheticTC] = []
    for tc in tcs:
        if not isinstance(tc, SyntheticTC):
            raise InputError(f"a synthetic plan holds TC_CU_ACQ+/TC_CU_DL+ only, found {tc}",
                             file=str(path))
        out.append(tc)
    return sorted(out, key=lambda s: (s.time, 0 if s.kind == "ACQ" else 1))


def format_basic_plan(tcs: list[BasicTC]) -> str:
    """A basic plan's text, in sending order."""
    return "".join(f"{tc}\n" for tc in sorted(tcs, key=lambda t: t.sort_key))


def format_synthetic_plan(tcs: list[SyntheticTC], header: str = "") -> str:
    """A synthetic plan's text, in time order, with an optional comment header."""
    lines = [f"# {h}" for h in header.splitlines()] if header else []
    lines += [str(tc) for tc in sorted(tcs, key=lambda s: s.time)]
    return "\n".join(lines) + "\n"
