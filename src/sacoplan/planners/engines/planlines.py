"""The one reader of temporal plan lines ``START: (ACTION ARGS) [DURATION]``, whatever the
engine that printed them, and the rule for which plan of an output counts.

One pattern reads every form the engines print:

- OPTIC / POPF: ``0.000: (move d2 l1 l0)  [30.000]``;
- LPG ``.SOL`` files: ``0.0002:   (GO P0 P1) [10.0000])`` — upper case, a stray ``)`` after
  the duration (the reason up-lpg 0.1.3 cannot read them);
- LPG standard output: `` 120.0003: (LOCK SARJ-PORT A010) [D:1200.00; C:1.00]``;
- our own boundary lines (``PlanLine.text``), which the worker writes and the parent reads.

A trailing ``; comment`` is allowed; names are lower-cased (PDDL names are case-insensitive).

**Which plan counts** (``last_complete_plan``): a *block* is a run of consecutive plan lines.
OPTIC prints one block per improving plan, each after a ``; Plan found with metric M`` header
(and ``; States evaluated ...`` / ``; Time T`` chatter), and follows each block with a blank
line or the next ``;`` header; POPF ends with a ``;;;; Solution Found`` block. A block is
*complete* when a line that is not a plan line follows it (the blank line, a ``;`` header, any
chatter), or when it reaches the end of an output whose planner exited by itself. When the
planner was stopped (``ended=False``: killed at the timeout), a block that runs to the end of
the output may have been cut between two actions, and a last line without its newline may have
been cut inside an action (``45.010: (navigate rover0`` — or ``12.0: (a b)`` before its
``[5.0]``), so neither counts. The last complete block is the plan: OPTIC's later plans are
better ones.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction

_NUMBER = r"\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"
_PLAN_LINE = re.compile(
    rf"^\s*(?P<start>{_NUMBER})\s*:\s*\(\s*(?P<body>[^()]*?)\s*\)\s*"
    rf"(?:\[\s*(?:D\s*:\s*)?(?P<duration>{_NUMBER})[^\]]*\])?"  # [10.0] or LPG's [D:10; C:3]
    r"\s*\)*\s*(?:;.*)?$",  # LPG's stray ")", a comment
    re.IGNORECASE,
)


def number(x: Fraction | float | int) -> str:
    """A time or duration as a plan-file number: an integer when it is one, else the
    shortest decimal that reads back as the same float."""
    f = Fraction(x)
    if f.denominator == 1:
        return str(f.numerator)
    return repr(float(f))


@dataclass(frozen=True)
class PlanLine:
    """One plan line as the engine gave it: exact times, any action name."""

    start: Fraction
    name: str
    args: tuple[str, ...]
    duration: Fraction = Fraction(0)

    def text(self) -> str:
        """The line as a plan file writes it."""
        body = " ".join((self.name, *self.args))
        return f"{number(self.start)}: ({body}) [{number(self.duration)}]"


def parse_plan_line(line: str) -> PlanLine | None:
    """The plan line ``line`` holds, or None when it holds none."""
    m = _PLAN_LINE.match(line)
    if m is None:
        return None
    words = m.group("body").lower().split()
    if not words:
        return None
    return PlanLine(Fraction(m.group("start")), words[0], tuple(words[1:]),
                    Fraction(m.group("duration") or 0))


def read_plan_lines(lines: list[str] | tuple[str, ...]) -> list[PlanLine]:
    """Every line a plan line (blank lines and ``;`` comment lines skipped): the reading of a
    plan that is only plan lines, such as the worker's. ValueError names the first line that
    is not one."""
    out = []
    for raw in lines:
        line = raw.strip()
        if not line or line.startswith(";"):
            continue
        parsed = parse_plan_line(line)
        if parsed is None:
            raise ValueError(f"not a plan line: {line!r}")
        out.append(parsed)
    return out


def complete_plans(output: str, *, ended: bool = True) -> list[list[PlanLine]]:
    """The complete blocks of plan lines in a planner's ``output``, in order (the rule in the
    module docstring); ``ended``: the planner exited by itself, its output is whole."""
    lines = output.splitlines()
    if not ended and lines and not output.endswith(("\n", "\r")):
        lines.pop()  # cut inside a line by the kill
    blocks: list[list[PlanLine]] = []
    current: list[PlanLine] = []
    for raw in lines:
        parsed = parse_plan_line(raw)
        if parsed is not None:
            current.append(parsed)
        elif current:
            blocks.append(current)
            current = []
    if current and ended:
        blocks.append(current)
    return blocks


def last_complete_plan(output: str, *, ended: bool = True) -> list[PlanLine]:
    """The last complete plan of ``output`` (an anytime planner's best), empty when there is
    none."""
    blocks = complete_plans(output, ended=ended)
    return blocks[-1] if blocks else []
