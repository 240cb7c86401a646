"""Engine plan lines → plan actions, stitching window plans, and comparing scores.

The compiler's ``to_plan_actions`` knows its bookkeeping actions; when it is given our lines
it gets them as ``RawAction`` records. ``lines_to_actions`` is the reading used when no compiled
problem is at hand (tests, hand-made toys): times rounded up to whole seconds, which keeps every
"ends before starts" relation of a plan whose durations are whole seconds (ceil is monotone and
ceil(s) + d = ceil(s + d)), then shifted by the problem's offset.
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


def lines_to_actions(lines: list[str], offset_s: int = 0) -> list[Action]:
    """Plan actions of an engine plan: bookkeeping ``sc-`` actions dropped, times rounded up
    to whole seconds and shifted by ``offset_s``."""
    return [Action(offset_s + ceil_seconds(r.start), r.name, r.args, ceil_seconds(r.duration))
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
