"""External planners end to end: compile → run engine(s) → convert → stitch → validate.

``plan_external`` is what ``sacoplan solve --planner NAME`` and the benchmark call. Every plan
an engine returns is converted to the plan-file vocabulary (RULINGS §8) and validated with
``validate_plan``: LPG's metric plans can miss TIL deadlines and Kairos reports some of its own
plans invalid, so an engine's word that a plan is good is not taken. A failure (timeout, crash,
"unsolvable", invalid plan) raises ``PlanningError`` naming the window and the engine.
"""

from __future__ import annotations

import time

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.pddl import compile_horizon
from sacoplan.plan.actions import Action
from sacoplan.planners.attempt import solve_problem
from sacoplan.planners.engines.factory import ENGINES
from sacoplan.planners.progress import Progress, quiet
from sacoplan.planners.solution import ExternalPlanningError, ExternalSolution, WindowOutcome
from sacoplan.planners.windows import plan_windows
from sacoplan.rules.preferences import DEFAULT, Preferences

DEFAULT_TIMEOUT_S = 60.0


def stitch(inst: Instance, outcomes: list[WindowOutcome],
           extra: list[Action] = ()) -> list[Action]:  # type: ignore[assignment]
    """The horizon plan from window plans (already on the horizon's clock) and ``extra``
    actions (the autotracks still open after the last window): their actions, plus the
    nominal segments when the windows carry none."""
    from sacoplan.solve.segments import nominal_event_starts, segment_actions

    actions = [a for w in outcomes for a in w.actions] + list(extra)
    if not any(a.name == "segment" for a in actions):
        actions.extend(segment_actions(inst, nominal_event_starts(inst)))
    seen: set[tuple] = set()
    unique = []
    for a in actions:  # an action two windows both report (a shared segment) counts once
        key = (a.start, a.name, a.args, a.duration)
        if key not in seen:
            seen.add(key)
            unique.append(a)
    unique.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return unique


def plan_external(inst: Instance, engine: str, prefs: Preferences = DEFAULT, *,
                  windows: bool = False, timeout: float = DEFAULT_TIMEOUT_S,
                  fallback: bool = False, builtin_actions: list[Action] | None = None,
                  k: int | None = None, progress: Progress = quiet,
                  options: dict | None = None, first_window: int = 1) -> ExternalSolution:
    """Plan ``inst`` with one engine (``ENGINES``), the whole horizon as one problem or
    window by window (``plan_windows``: in order, chained on the engine's own states); raises
    PlanningError with the window and the reason when there is no valid plan. ``fallback``
    takes the built-in plan's actions (``builtin_actions``) for a window the engine cannot
    solve. ``k``: optimizer candidates per configuration and side (default: the engine's
    ``EngineSpec.candidates_for`` the mode); ``first_window``: windows before it are the
    built-in plan's (``plan_windows``' ``first``)."""
    from sacoplan.validate import validate_plan

    if engine not in ENGINES:
        raise PlanningError(f"unknown planner {engine!r}")
    if k is None:
        k = ENGINES[engine].candidates_for(horizon=not windows)
    t0 = time.perf_counter()
    mode = "windows" if windows else "horizon"
    fallbacks: list[int] = []
    extra: list[Action] = []
    if windows:
        outcomes, extra, fallbacks = plan_windows(
            inst, engine, prefs, timeout=timeout, fallback=fallback,
            builtin_actions=builtin_actions, k=k, progress=progress, options=options,
            first=first_window)
    else:
        plans = [builtin_actions] if builtin_actions is not None else None
        problem = compile_horizon(inst, prefs, k, plans=plans)
        progress(f"{engine}: the whole horizon as one problem")
        outcomes = [solve_problem(engine, problem, timeout, progress, options)]
        if not outcomes[0].solved:
            raise ExternalPlanningError(f"{engine} found no plan for the horizon problem; "
                                        f"nothing written:\n  {outcomes[0].error}", outcomes,
                                        total=1)
    actions = stitch(inst, outcomes, extra)
    report = validate_plan(inst, actions, prefs)
    seconds = time.perf_counter() - t0
    if report.violations:
        shown = "\n".join(f"  {v}" for v in report.violations[:10])
        more = (f"\n  ... and {len(report.violations) - 10} more"
                if len(report.violations) > 10 else "")
        raise ExternalPlanningError(f"the plan from {engine} ({mode}) breaks "
                                    f"{len(report.violations)} rule(s); nothing written:\n"
                                    f"{shown}{more}", outcomes, stage="validation",
                                    total=len(outcomes))
    return ExternalSolution(engine, mode, actions, report, seconds, outcomes, fallbacks)
