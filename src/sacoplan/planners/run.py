"""External planners end to end: compile → run engine(s) → convert → stitch → validate.

``plan_external`` is what ``sacoplan solve --planner NAME`` and the benchmark call. Every plan
an engine returns is converted to the plan-file vocabulary (RULINGS §8) and validated with
``validate_plan``: LPG's metric plans can miss TIL deadlines and Kairos reports some of its own
plans invalid, so an engine's word that a plan is good is not taken. A failure (timeout, crash,
"unsolvable", invalid plan) raises ``PlanningError`` naming the window and the engine.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from sacoplan.errors import PlanningError
from sacoplan.model.instance import Instance
from sacoplan.plan.actions import Action
from sacoplan.planners.engines import (
    ENGINES,
    PORTFOLIO_ORDER,
    SOLVED,
    EngineResult,
    available_engines,
    run_engine,
)
from sacoplan.planners.plans import lines_to_actions
from sacoplan.rules.preferences import DEFAULT, Preferences

Progress = Callable[[str], None]
DEFAULT_TIMEOUT_S = 60.0


def stderr_progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def quiet(message: str) -> None:
    pass


class ExternalPlanningError(PlanningError):
    """No valid plan from an engine; carries what each window gave (the benchmark counts the
    windows solved)."""

    def __init__(self, message: str, outcomes: list | None = None, stage: str = "engine"):
        super().__init__(message)
        self.outcomes = outcomes or []
        self.stage = stage  # engine (a window unsolved) | validation (stitched plan invalid)


@dataclass
class WindowOutcome:
    """What one engine made of one compiled problem (a window, or the whole horizon)."""

    name: str
    window: int | None
    configuration: int | None
    offset_s: int
    result: EngineResult | None  # None: not run (the plan came from the fallback)
    actions: list[Action] = field(default_factory=list)  # converted, on the horizon's clock
    fallback: bool = False
    error: str = ""  # why this window has no plan

    @property
    def solved(self) -> bool:
        return not self.error


@dataclass
class ExternalSolution:
    engine: str
    mode: str  # horizon | windows
    actions: list[Action]
    report: object  # ValidationReport
    seconds: float
    windows: list[WindowOutcome]
    fallbacks: list[int] = field(default_factory=list)  # windows planned by the fallback

    @property
    def score(self) -> tuple[int, ...]:
        return tuple(self.report.score)  # type: ignore[attr-defined]

    @property
    def windows_solved(self) -> int:
        return sum(1 for w in self.windows if w.solved and not w.fallback)

    def label(self) -> str:
        text = f"{self.engine} ({self.mode})"
        if self.fallbacks:
            text += f", built-in plan for window(s) {', '.join(map(str, self.fallbacks))}"
        return text


def _where(problem) -> str:
    if getattr(problem, "window", None) is None:
        return "the horizon problem"
    cfg = getattr(problem, "configuration", None)
    return f"window {problem.window}" + (f" (into configuration {cfg})" if cfg is not None
                                         else "")


def convert(problem, lines: list[str]) -> list[Action]:
    """Engine lines → plan actions on the horizon's clock, through the compiler's
    ``to_plan_actions`` when there is one (it knows its bookkeeping actions)."""
    try:
        from sacoplan.pddl.compile import to_plan_actions
    except ImportError:
        to_plan_actions = None
    if to_plan_actions is not None and hasattr(problem, "domain_text"):
        from sacoplan.planners.plans import read_lines

        return list(to_plan_actions(problem, [(float(r.start), r.name, r.args,
                                               float(r.duration)) for r in read_lines(lines)]))
    return lines_to_actions(lines, int(getattr(problem, "offset_s", 0)))


def solve_problem(engine: str, problem, timeout: float, progress: Progress = quiet,
                  options: dict | None = None) -> WindowOutcome:
    """One engine on one compiled problem; the outcome says why when there is no plan."""
    where = _where(problem)
    progress(f"{where}: running {engine} (timeout {timeout:g} s)")
    res = run_engine(engine, problem.domain_text, problem.problem_text, timeout,
                     options=options)
    out = WindowOutcome(problem.name, problem.window, problem.configuration,
                        int(problem.offset_s), res)
    if res.status != SOLVED:
        out.error = f"{engine} on {where}: {res.status}" + (f" ({res.message})"
                                                            if res.message else "")
    else:
        try:
            out.actions = convert(problem, res.plan_lines)
        except (ValueError, KeyError) as exc:
            out.error = f"{engine} on {where}: unreadable plan ({exc})"
    progress(f"{where}: {engine} " + (f"solved in {res.seconds:.1f} s, "
                                      f"{len(out.actions)} actions" if out.solved
                                      else f"failed: {out.error}"))
    return out


def _window_range(problems: list, i: int, horizon_s: int) -> tuple[int, int]:
    start = int(problems[i].offset_s)
    end = int(problems[i + 1].offset_s) if i + 1 < len(problems) else horizon_s
    return start, end


def fallback_actions(builtin_actions: list[Action], start: int, end: int) -> list[Action]:
    """The built-in plan's joint actions that start in [start, end): what it does in a
    window."""
    return [a for a in builtin_actions
            if a.name != "segment" and start <= a.start < end]


def stitch(inst: Instance, outcomes: list[WindowOutcome]) -> list[Action]:
    """The horizon plan from window plans (already on the horizon's clock): their actions,
    plus the nominal segments when the windows carry none."""
    from sacoplan.solve.segments import nominal_event_starts, segment_actions

    actions = [a for w in outcomes for a in w.actions]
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


def close_tail(inst: Instance, actions: list[Action], problems: list,
               builtin_actions: list[Action] | None) -> list[Action]:
    """Windows end at the last configuration's start. A joint still autotracking there (its
    autotrack was started, or carried in, and never stopped by ``sc-untrack``) tracks on: its
    ``autotrack`` action is the built-in plan's one from the same start and angle, which runs
    to where the built-in plan ends it; the built-in plan's actions after the last window are
    its tail (the windows' start states are the built-in plan's)."""
    if not problems or builtin_actions is None:
        return actions
    last = problems[-1]
    tail_from = int(last.offset_s) + int(getattr(last, "end_s", 0) or 0)
    have = {(a.joint, a.start) for a in actions if a.name == "autotrack"}
    # autotracks begun in some window (sc-track/carried) and not closed by any sc-untrack
    open_tracks = {}
    for p in problems:
        for j, (t0, frm) in (getattr(p, "carried", None) or {}).items():
            if (j, t0) not in have:
                open_tracks[(j, t0)] = frm
    extra = [a for a in builtin_actions
             if a.name == "autotrack" and (a.joint, a.start) in open_tracks]
    extra += [a for a in builtin_actions if a.name != "segment" and a.start >= tail_from
              and (a.joint, a.start) not in have and a not in extra]
    return sorted(actions + extra, key=lambda a: (a.start, a.name != "segment", a.args))


def plan_external(inst: Instance, engine: str, prefs: Preferences = DEFAULT, *,
                  windows: bool = False, timeout: float = DEFAULT_TIMEOUT_S,
                  fallback: bool = False, builtin_actions: list[Action] | None = None,
                  k: int = 4, jobs: int = 1, progress: Progress = quiet,
                  options: dict | None = None) -> ExternalSolution:
    """Plan ``inst`` with one engine (``ENGINES``), the whole horizon as one problem or
    window by window; raises PlanningError with the window and the reason when there is no
    valid plan. ``fallback`` takes the built-in plan's actions (``builtin_actions``) for a
    window the engine cannot solve. ``jobs`` > 1 solves windows in parallel: they are
    independent (each starts from the built-in plan's state at its start)."""
    from sacoplan.pddl.compile import compile_horizon, compile_windows
    from sacoplan.validate import validate_plan

    if engine not in ENGINES:
        raise PlanningError(f"unknown planner {engine!r}")
    t0 = time.perf_counter()
    mode = "windows" if windows else "horizon"
    plans = [builtin_actions] if builtin_actions is not None else None
    problems = (compile_windows(inst, prefs, k=k, plans=plans) if windows
                else [compile_horizon(inst, prefs, k=k, plans=plans)])
    progress(f"{engine}: {len(problems)} problem(s) ({mode})")
    if jobs > 1 and len(problems) > 1:
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            outcomes = list(pool.map(
                lambda p: solve_problem(engine, p, timeout, progress, options), problems))
    else:
        outcomes = [solve_problem(engine, p, timeout, progress, options) for p in problems]
    horizon_s = (inst.horizon_end - inst.horizon_start) * 60
    failed = [w for w in outcomes if not w.solved]
    fallbacks: list[int] = []
    if failed and fallback and windows and builtin_actions is not None:
        for i, w in enumerate(outcomes):
            if not w.solved:
                lo, hi = _window_range(problems, i, horizon_s)
                w.actions = fallback_actions(builtin_actions, lo, hi)
                w.fallback = True
                w.error = ""
                fallbacks.append(w.window if w.window is not None else i)
                progress(f"{_where(problems[i])}: using the built-in plan's actions "
                         "(--fallback)")
        failed = []
    if failed:
        lines = "\n".join(f"  {w.error}" for w in failed)
        total = len(outcomes)
        raise ExternalPlanningError(f"{engine} found no plan for {len(failed)} of {total} "
                                    f"problem(s); nothing written:\n{lines}", outcomes)
    actions = stitch(inst, outcomes)
    if windows:
        actions = close_tail(inst, actions, problems, builtin_actions)
    report = validate_plan(inst, actions, prefs)
    seconds = time.perf_counter() - t0
    if report.violations:
        shown = "\n".join(f"  {v}" for v in report.violations[:10])
        more = (f"\n  ... and {len(report.violations) - 10} more"
                if len(report.violations) > 10 else "")
        raise ExternalPlanningError(f"the plan from {engine} ({mode}) breaks "
                                    f"{len(report.violations)} rule(s); nothing written:\n"
                                    f"{shown}{more}", outcomes, stage="validation")
    return ExternalSolution(engine, mode, actions, report, seconds, outcomes, fallbacks)


def portfolio_engines(requested: list[str] | None = None) -> list[str]:
    """The engines a portfolio runs: those requested, else every installed one, best first."""
    have = available_engines()
    names = requested or [n for n in PORTFOLIO_ORDER if n in have]
    return [n for n in names if n in have]


def plan_portfolio(inst: Instance, prefs: Preferences = DEFAULT, *,
                   engines: list[str] | None = None, jobs: int = 2,
                   progress: Progress = quiet, **kwargs) -> ExternalSolution:
    """Run several engines in parallel (``jobs`` at a time, each in its own processes); the
    best valid plan by score wins. PlanningError lists each engine's failure when none has
    one."""
    names = portfolio_engines(engines)
    if not names:
        raise PlanningError("portfolio: no planning engine is installed")
    progress(f"portfolio: {', '.join(names)} ({jobs} at a time)")

    def one(name: str) -> ExternalSolution | str:
        try:
            sol = plan_external(inst, name, prefs, progress=progress, **kwargs)
        except PlanningError as exc:
            return f"{name}: {str(exc).splitlines()[0]}"
        progress(f"portfolio: {name} has a valid plan, score {list(sol.score)}")
        return sol

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        results = list(pool.map(one, names))
    good = [r for r in results if isinstance(r, ExternalSolution)]
    if not good:
        raise PlanningError("portfolio: no engine found a valid plan; nothing written:\n"
                            + "\n".join(f"  {r}" for r in results))
    best = min(good, key=lambda s: (s.score, s.seconds))
    best.engine = f"portfolio:{best.engine}"
    return best
