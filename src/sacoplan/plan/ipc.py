"""A planner's output as a user hands it over: IPC plan lines ``START: (ACTION ARGS) [DUR]``
among the planner's own chatter, possibly several plans (an anytime planner's improving
ones), possibly damaged. Untrusted input: every refusal is an ``InputError`` naming the line.

What counts as a plan line, and which plan counts, is the rule of the engine reader
(``planners/engines/planlines.py``, which uses the same pattern): a *plan* is a run of
consecutive plan lines; any other line (a blank line, a ``;`` comment, chatter) ends it. A
line that starts like a plan line (a number, a colon, an opening parenthesis) but does not
read as one — cut off, a ``nan`` or negative time, a missing bracket — is refused rather than
skipped as chatter: a truncated plan must not pass for a shorter one. The file is read line by
line, so a planner's hundreds of megabytes of chatter cost time, not memory.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from sacoplan.errors import InputError, excerpt

__all__ = ["IpcStep", "IpcOutput", "read_ipc_file", "read_ipc_text", "MAX_PLAN_STEPS"]

_NUMBER = r"\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?"
# what a plan line starts with: anything number-like, so that nan/inf/-1 are caught
_LOOKS_LIKE = re.compile(r"^\s*(?P<t>[-+]?(?:[\d.][\w.+-]*|nan|inf\w*))\s*:\s*\(",
                         re.IGNORECASE)
_STEP = re.compile(
    rf"^\s*(?P<start>{_NUMBER})\s*:\s*\(\s*(?P<body>[^()]*?)\s*\)\s*"
    rf"(?:\[\s*(?:D\s*:\s*)?(?P<duration>[^\];]*?)\s*(?:;[^\]]*)?\])?"  # [10.0] or [D:10; C:3]
    r"\s*\)*\s*(?:;.*)?$",  # LPG's stray ")", a comment
    re.IGNORECASE,
)
_DURATION = re.compile(rf"^(?:{_NUMBER})$")
MAX_LINE = 4000  # characters of a plan line (ours are ~60, grounded names ~200)
MAX_SECONDS = 10**8  # about three years: far beyond any horizon (as plan files)
MAX_PLAN_STEPS = 2_000_000  # over every plan of one output: far past any horizon's plan


@dataclass(frozen=True)
class IpcStep:
    """One plan line: its line number, exact times as written, the action and its objects
    (lower case: PDDL names are case-insensitive). ``duration`` is None when the line has no
    ``[DURATION]``."""

    line: int
    start: Fraction
    name: str
    args: tuple[str, ...]
    duration: Fraction | None


@dataclass(frozen=True)
class IpcOutput:
    """The plans of one output, in order; ``lines`` is the output's line count."""

    source: str
    plans: tuple[tuple[IpcStep, ...], ...]
    lines: int

    def pick(self, index: int | None = None) -> tuple[IpcStep, ...]:
        """Plan ``index`` (1-based; None: the last, an anytime planner's best)."""
        if not self.plans:
            raise InputError(f"no plan lines ('START: (ACTION ARGS) [DURATION]') in "
                             f"{self.lines} lines", file=self.source)
        if index is None:
            return self.plans[-1]
        if not 1 <= index <= len(self.plans):
            raise InputError(f"--plan-index {index}: the output holds {len(self.plans)} "
                             f"plan(s), so 1..{len(self.plans)}", file=self.source)
        return self.plans[index - 1]


def _number(text: str, what: str, source: str, no: int) -> Fraction:
    if not _DURATION.match(text):
        raise InputError(f"{what} {excerpt(text)} is not a number of seconds", file=source,
                         where=f"line {no}")
    if len(text) > 40:  # no float is made of it: 400 nines overflow one
        raise InputError(f"{what} of {len(text)} characters is out of range", file=source,
                         where=f"line {no}")
    value = Fraction(text)
    if value > MAX_SECONDS:
        raise InputError(f"{what} {excerpt(text)} s is out of range (at most {MAX_SECONDS})",
                         file=source, where=f"line {no}")
    return value


def _step(raw: str, no: int, source: str) -> IpcStep | None:
    """The step line ``raw`` holds; None for chatter; InputError for a damaged step."""
    head = raw[:MAX_LINE + 1]
    looks = _LOOKS_LIKE.match(head)
    if looks is None:
        return None
    if len(raw) > MAX_LINE:
        raise InputError(f"plan line of {len(raw)} characters (at most {MAX_LINE})",
                         file=source, where=f"line {no}")
    m = _STEP.match(raw)
    if m is None:
        time_text = looks.group("t")
        if not re.fullmatch(_NUMBER, time_text):
            raise InputError(f"start time {excerpt(time_text)} is not a number of seconds",
                             file=source, where=f"line {no}")
        raise InputError(f"cannot read {excerpt(raw.strip())} (a plan line cut off or "
                         "damaged? expected 'START: (ACTION ARGS) [DURATION]')",
                         file=source, where=f"line {no}")
    words = m.group("body").lower().split()
    if not words:
        raise InputError("empty action '()'", file=source, where=f"line {no}")
    dur = m.group("duration")
    return IpcStep(no, _number(m.group("start"), "start time", source, no), words[0],
                   tuple(words[1:]),
                   None if dur is None else _number(dur.strip(), "duration", source, no))


def _plans(lines: Iterable[str], source: str) -> IpcOutput:
    plans: list[tuple[IpcStep, ...]] = []
    current: list[IpcStep] = []
    total = 0
    no = 0
    for no, raw in enumerate(lines, start=1):
        step = _step(raw.rstrip("\r\n"), no, source)
        if step is None:
            if current:
                plans.append(tuple(current))
                current = []
            continue
        total += 1
        if total > MAX_PLAN_STEPS:
            raise InputError(f"more than {MAX_PLAN_STEPS} plan lines", file=source,
                             where=f"line {no}")
        current.append(step)
    if current:
        plans.append(tuple(current))
    return IpcOutput(source, tuple(plans), no)


def read_ipc_text(text: str, source: str = "plan") -> IpcOutput:
    """The plans in a planner's output ``text``."""
    return _plans(text.splitlines(), source)


def _file_lines(path: Path) -> Iterator[str]:
    with open(path, "rb") as f:
        for raw in f:
            yield raw.decode("utf-8", errors="replace")


def read_ipc_file(path: str | Path) -> IpcOutput:
    """The plans in a planner's output file, read line by line."""
    p = Path(path)
    try:
        return _plans(_file_lines(p), str(path))
    except FileNotFoundError:
        raise InputError("plan file not found", file=str(path)) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a plan file", file=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read plan file ({exc.strerror or exc})",
                         file=str(path)) from None
