"""Engine plan lines → plan actions, stitching window plans, and comparing scores.

The compiler's ``to_plan_actions`` knows its bookkeeping actions; when it is given our lines
it gets them as ``(start, name, args, duration)`` tuples with times already snapped to whole
seconds (``snap_seconds``: an engine's epsilon separations rounded to the nearest second, real
fractions rounded up). ``lines_to_actions`` is the reading used when no compiled problem is at
hand (tests, hand-made toys): the same snapping, then the problem's offset.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction

from sacoplan.plan.actions import Action

_LINE = re.compile(r"^\s*(\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*:\s*\(\s*([^()]*?)\s*\)\s*"
                   r"(?:\[\s*(\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*\])?\s*$")
BOOKKEEPING_PREFIX = "sc-"


@dataclass(frozen=True)
class RawAction:
    """One engine plan line as the engine gave it: exact times, any action name."""

    start: Fraction
    name: str
    args: tuple[str, ...]
    duration: Fraction

    def text(self) -> str:
        body = " ".join((self.name, *self.args))
        return f"{float(self.start):g}: ({body}) [{float(self.duration):g}]"


def read_lines(lines: list[str]) -> list[RawAction]:
    """Parse ``START: (NAME ARGS) [DUR]`` lines; ValueError names a line that is not one."""
    out = []
    for raw in lines:
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        m = _LINE.match(line)
        if not m:
            raise ValueError(f"not a plan line: {raw.strip()!r}")
        words = m.group(2).lower().split()
        if not words:
            raise ValueError(f"empty action: {raw.strip()!r}")
        out.append(RawAction(Fraction(m.group(1)), words[0], tuple(words[1:]),
                             Fraction(m.group(3) or 0)))
    return out


def ceil_seconds(x: Fraction) -> int:
    return math.ceil(x)


SNAP_S = Fraction(1, 100)


def snap_seconds(x: Fraction | float) -> int:
    """An engine time in whole seconds: the nearest integer when the engine is less than
    ``SNAP_S`` away from it, else rounded up.

    Why: the compiled problems have integer durations and TILs, so an engine's fractions are
    only its epsilon separations (LPG starts at 0.0002, 10.0005, ...). Rounding those up
    moves an action a whole second late; for ``sc-untrack`` at 0.0005 that makes the rebuilt
    autotrack one second longer than the carried one and its TO angle wrong
    (AUTOTRACK-ANGLE). A real fraction (a plan that needs 12.5 s) is still rounded up: a plan
    never runs faster than its physics."""
    f = Fraction(x)
    near = round(f)
    if abs(f - near) < SNAP_S:
        return int(near)
    return math.ceil(f)


def lines_to_actions(lines: list[str], offset_s: int = 0) -> list[Action]:
    """Plan actions of an engine plan: bookkeeping ``sc-`` actions dropped, times snapped to
    whole seconds (``snap_seconds``) and shifted by ``offset_s``."""
    return [Action(offset_s + snap_seconds(r.start), r.name, r.args, snap_seconds(r.duration))
            for r in read_lines(lines) if not r.name.startswith(BOOKKEEPING_PREFIX)]


def score_ratio(score: tuple[int, ...], reference: tuple[int, ...],
                tiers: list[str]) -> tuple[str, float | None] | None:
    """Where ``score`` is worse than ``reference`` (lexicographic, lower is better): the first
    tier where they differ and the ratio of the two values there (None when the reference is
    0). None when ``score`` is not worse."""
    if tuple(score) <= tuple(reference):
        return None
    for name, a, b in zip(tiers, score, reference, strict=True):
        if a != b:
            return name, (a / b if b else None)
    return None


def compare_text(score: tuple[int, ...], reference: tuple[int, ...], tiers: list[str]) -> str:
    """'equal to', 'better than' or 'worse than (tier a/b = r)' the built-in plan."""
    if tuple(score) == tuple(reference):
        return "equal to the built-in plan's score"
    if tuple(score) < tuple(reference):
        for name, a, b in zip(tiers, score, reference, strict=True):
            if a != b:
                return f"better than the built-in plan ({name} {a} vs {b})"
    worse = score_ratio(score, reference, tiers)
    assert worse is not None
    name, ratio = worse
    i = tiers.index(name)
    r = f" = {ratio:.2f}x" if ratio is not None else ""
    return f"worse than the built-in plan ({name} {score[i]} vs {reference[i]}{r})"
