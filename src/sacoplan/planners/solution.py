"""The records of an external planning run: what an engine made of each compiled problem
(``WindowOutcome``), the validated result (``ExternalSolution``), and the error that carries
the outcomes when there is no valid plan (``ExternalPlanningError``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sacoplan.errors import PlanningError
from sacoplan.plan.actions import Action
from sacoplan.planners.engines.result import EngineResult


class ExternalPlanningError(PlanningError):
    """No valid plan from an engine; carries what each window gave (the benchmark counts the
    windows solved)."""

    def __init__(self, message: str, outcomes: list | None = None, stage: str = "engine",
                 total: int | None = None):
        super().__init__(message)
        self.outcomes = outcomes or []
        self.stage = stage  # engine (a window unsolved) | validation (stitched plan invalid)
        # problems there were to solve: chained windows stop at the first failure, so
        # ``outcomes`` may be shorter
        self.total = total if total is not None else len(self.outcomes)


@dataclass(frozen=True)
class WindowOutcome:
    """What one engine made of one compiled problem (a window, or the whole horizon). A
    window the engine leaves unsolved may take the built-in plan's actions (``fallback``) or
    its second engine's plan: each is a new outcome (``dataclasses.replace``)."""

    name: str
    window: int | None
    configuration: int | None
    offset_s: int
    result: EngineResult | None  # None: not run (the plan came from the fallback)
    actions: tuple[Action, ...] = ()  # converted, on the horizon's clock
    fallback: bool = False
    error: str = ""  # why this window has no plan
    engine: str = ""  # the engine whose plan this is, when not the one asked for (second)
    problem: object | None = None  # the compiled problem the engine was given

    @property
    def solved(self) -> bool:
        """Did this window get a plan?"""
        return not self.error


@dataclass(frozen=True)
class ExternalSolution:
    """An external planner's result: the stitched plan, its windows and the validator's report."""

    engine: str
    mode: str  # horizon | windows
    actions: list[Action]
    report: object  # ValidationReport
    seconds: float
    windows: list[WindowOutcome]
    fallbacks: list[int] = field(default_factory=list)  # windows planned by the fallback

    @property
    def score(self) -> tuple[int, ...]:
        """The plan's score, as the validator computed it."""
        return tuple(self.report.score)  # type: ignore[attr-defined]

    @property
    def windows_solved(self) -> int:
        """How many windows the engine itself solved (fallbacks not counted)."""
        return sum(1 for w in self.windows if w.solved and not w.fallback)

    @property
    def seconded(self) -> dict[str, list[int]]:
        """Windows solved by an engine's ``second`` engine, per engine."""
        out: dict[str, list[int]] = {}
        for w in self.windows:
            if w.engine and w.window is not None:
                out.setdefault(w.engine, []).append(w.window)
        return out

    def label(self) -> str:
        """Which engine(s) made the plan, for summaries."""
        text = f"{self.engine} ({self.mode})"
        for eng, ws in self.seconded.items():
            text += f", {eng} for window(s) {', '.join(map(str, ws))}"
        if self.fallbacks:
            text += f", built-in plan for window(s) {', '.join(map(str, self.fallbacks))}"
        return text


def where(problem: object) -> str:
    """The compiled problem as messages name it: 'window 3 (into configuration 3)' or 'the
    horizon problem'."""
    if getattr(problem, "window", None) is None:
        return "the horizon problem"
    cfg = getattr(problem, "configuration", None)
    return f"window {problem.window}" + (  # type: ignore[attr-defined]
        f" (into configuration {cfg})" if cfg is not None else "")
