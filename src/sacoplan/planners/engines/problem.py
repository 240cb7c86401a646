"""What ``run_engine`` needs of a problem: the compiler's ``CompiledProblem`` has it, and
``PddlText`` holds it for a problem that is only PDDL text (toys, benchmarks)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


class EngineProblem(Protocol):
    """The PDDL text (for LPG and command-line planners, and what ``to_up_problem`` reads)
    and the plan time the problem ends at (which sizes Aries' planning horizon)."""

    @property
    def domain_text(self) -> str:
        """The PDDL domain the engine is given."""
        ...

    @property
    def problem_text(self) -> str:
        """The PDDL problem the engine is given."""
        ...

    @property
    def end_s(self) -> int:
        """Plan time at which the problem ends (a window's end)."""
        ...


@dataclass(frozen=True)
class PddlText:
    """A problem given as PDDL text only."""

    domain_text: str
    problem_text: str
    end_s: int = 0


def is_window(problem: object) -> bool:
    """A compiled window problem (``CompiledProblem.is_window``)."""
    return getattr(problem, "is_window", False) is True


def is_horizon(problem: object) -> bool:
    """A compiled whole-horizon problem. A problem that is only text (``PddlText``) is
    neither a window nor a horizon: engines read it as written."""
    return getattr(problem, "is_window", True) is False
