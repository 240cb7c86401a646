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
from sacoplan.planners.chain import (
    OpenTracks,
    chained_start,
    close_open_tracks,
)
from sacoplan.planners.engines import (
    ENGINES,
    PORTFOLIO_ORDER,
    SOLVED,
    EngineResult,
    available_engines,
    run_engine,
)
from sacoplan.planners.plans import lines_to_actions, read_lines, snap_seconds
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

    def __init__(self, message: str, outcomes: list | None = None, stage: str = "engine",
                 total: int | None = None):
        super().__init__(message)
        self.outcomes = outcomes or []
        self.stage = stage  # engine (a window unsolved) | validation (stitched plan invalid)
        # problems there were to solve: chained windows stop at the first failure, so
        # ``outcomes`` may be shorter
        self.total = total if total is not None else len(self.outcomes)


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
    engine: str = ""  # the engine whose plan this is, when not the one asked for (second)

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

    @property
    def seconded(self) -> dict[str, list[int]]:
        """Windows solved by an engine's ``second`` engine, per engine."""
        out: dict[str, list[int]] = {}
        for w in self.windows:
            if w.engine and w.window is not None:
                out.setdefault(w.engine, []).append(w.window)
        return out

    def label(self) -> str:
        text = f"{self.engine} ({self.mode})"
        for eng, ws in self.seconded.items():
            text += f", {eng} for window(s) {', '.join(map(str, ws))}"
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
    ``to_plan_actions`` when there is one (it knows its bookkeeping actions). Times are
    snapped to whole seconds first (``snap_seconds``): the compiler rounds up, which turns an
    engine's epsilon (LPG: 0.0005) into a whole second."""
    try:
        from sacoplan.pddl import to_plan_actions
    except ImportError:
        to_plan_actions = None
    if to_plan_actions is not None and hasattr(problem, "domain_text"):
        return list(to_plan_actions(problem, [(untrack_start(r.name, snap_seconds(r.start)),
                                               r.name, r.args, snap_seconds(r.duration))
                                              for r in read_lines(lines)]))
    return lines_to_actions(lines, int(getattr(problem, "offset_s", 0)))


def untrack_start(name: str, start: int) -> int:
    """``sc-untrack`` belongs at the window start: it needs ``carry``, which a TIL deletes at
    1 s, and its duration is the carried autotrack's stop time from the window start. Aries
    starts it at the TIL's own instant (1 s) — medium-2 window 1: the rebuilt autotrack ended
    1 s after the window — and LPG ignores TIL deletions, so it may start it later still. It
    is always read as 0: the stop is at the window start + its duration, as the model means;
    whatever the engine put after the stop starts no earlier than that, so nothing overlaps."""
    return 0 if name == "sc-untrack" else start


def open_after(problem, lines: list[str]) -> OpenTracks:
    """The autotracks running at the end of a window plan: those carried in and not stopped
    by ``sc-untrack``, and those the plan starts with ``sc-track`` (absolute start, FROM)."""
    from sacoplan.plan.actions import angle_value

    tracks: OpenTracks = dict(getattr(problem, "carried", None) or {})
    offset = int(getattr(problem, "offset_s", 0))
    for r in sorted(read_lines(lines), key=lambda r: r.start):
        if r.name == "sc-untrack" and r.args:
            tracks.pop(r.args[0], None)
        elif r.name == "sc-track" and len(r.args) == 2:
            start = snap_seconds(r.start)
            if hasattr(problem, "domain_text"):
                from sacoplan.pddl import track_start

                abs_start = track_start(problem, start)
            else:
                abs_start = offset + start
            tracks[r.args[0]] = (abs_start, angle_value(r.args[1]))
    return tracks


def solve_problem(engine: str, problem, timeout: float, progress: Progress = quiet,
                  options: dict | None = None) -> WindowOutcome:
    """One engine on one compiled problem; the outcome says why when there is no plan."""
    where = _where(problem)
    progress(f"{where}: running {engine} (timeout {timeout:g} s)")
    res = run_engine(engine, problem.domain_text, problem.problem_text, timeout,
                     options=options, end_s=int(getattr(problem, "end_s", 0) or 0))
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


# engines whose search is randomised: a window plan that misses the window's end is tried again
# with another seed (LPG ignores timed-initial-literal deadlines now and then)
RETRIES = {"lpg": 5}
# and a window such an engine cannot plan from the state its previous window left sends the
# chain back to re-plan that window, at most this many times per run
MAX_BACKTRACKS = 6


def outside_window(actions: list[Action], lo: int, hi: int) -> str:
    """Why a window plan does not fit its window [lo, hi] (empty when it does). The window's
    TILs close at ``hi`` (the configuration start), but an engine may ignore them (LPG does);
    an action running past ``hi`` would leave the next window a state the plan only reaches
    later, so such a plan is no plan of the window."""
    for a in sorted(actions, key=lambda a: -a.end):
        if a.name == "segment" or a.name == "autotrack" and a.start < lo:
            continue  # a carried autotrack starts before lo; it ends inside (sc-untrack)
        if a.end > hi or a.start < lo:
            return (f"({a.name} {' '.join(a.args)}) at {a.start}-{a.end} s runs past the "
                    f"window's end at {hi} s (the configuration start; its deadline TILs "
                    "were ignored)")
    for a in actions:
        if a.name == "autotrack" and a.end > hi:
            return (f"(autotrack {' '.join(a.args)}) ends at {a.end} s, past the window's end "
                    f"at {hi} s")
    return ""


def solve_in_window(engine: str, problem, lo: int, hi: int, timeout: float,
                    progress: Progress = quiet, options: dict | None = None,
                    retry: bool = False) -> WindowOutcome:
    """``solve_problem`` on a window [lo, hi], its plan rejected (an error) when an action
    runs past the window (``outside_window``); ``retry`` says another seed follows."""
    out = solve_problem(engine, problem, timeout, progress, options)
    if out.solved:
        late = outside_window(out.actions, lo, hi)
        if late:
            out.error = f"{engine} on {_where(problem)}: {late}"
            progress(f"{_where(problem)}: {engine}'s plan rejected: {late}"
                     + ("; trying another seed" if retry else ""))
    return out


def fallback_window(builtin_actions: list[Action], lo: int, hi: int, carried: OpenTracks
                    ) -> tuple[list[Action], OpenTracks]:
    """The built-in plan's part of window [lo, hi), for a window whose start state is the
    built-in plan's: its joint actions starting in the window, the carried autotracks it ends
    in the window; its autotracks that run on past ``hi`` stay open (a later window or the
    horizon end closes them, as for an engine's ``sc-track``)."""
    acts: list[Action] = []
    still: OpenTracks = {}
    for j, (t0, frm) in carried.items():
        mine = [a for a in builtin_actions if a.name == "autotrack" and a.joint == j
                and a.start == t0]
        if mine and mine[0].end <= hi:
            acts.append(mine[0])
        else:
            still[j] = (t0, frm)
    for a in builtin_actions:
        if a.name == "segment" or not (lo <= a.start < hi):
            continue
        if a.name == "autotrack" and a.end > hi:
            still[a.joint] = (a.start, a.from_angle)  # type: ignore[index]
        else:
            acts.append(a)
    return acts, still


def plan_windows(inst: Instance, engine: str, prefs: Preferences, *, timeout: float,
                 fallback: bool, builtin_actions: list[Action] | None, k: int,
                 progress: Progress, options: dict | None
                 ) -> tuple[list[WindowOutcome], list[Action], list[int]]:
    """Windows in order, each compiled (``compile_window``) from the state the engine's plan
    of the previous windows leaves (``chain.chained_start``). Returns the outcomes, the
    autotracks still open after the last window (as actions to the horizon end) and the
    windows taken from the built-in plan. A window without a plan stops the chain (the next
    window has no start state) unless ``fallback`` can take the built-in plan's actions,
    which it can only where the chained state is the built-in plan's."""
    from sacoplan.pddl import build_model, compile_window

    plans = [builtin_actions] if builtin_actions is not None else None
    model = build_model(inst, prefs, k, plans=plans)
    C = len(inst.configurations)
    total = C - 1
    if total < 1:
        raise ExternalPlanningError(f"{inst.name} has one configuration: no window to plan; "
                                    "plan the whole horizon instead (without --windows)")
    progress(f"{engine}: {total} window(s), solved in order, each from the engine's own "
             "state")
    done: list[Action] = []  # materialised actions of the windows so far
    open_tracks: OpenTracks = {}
    by_window: dict[int, WindowOutcome] = {}
    fallbacks: list[int] = []
    before: dict[int, tuple[list[Action], OpenTracks]] = {}  # chain state entering window
    rounds: dict[int, int] = {}  # how often a window was re-planned (another seed range)
    backtracks = 0
    tries = RETRIES.get(engine, 1)
    ci = 1
    while ci < C:
        before[ci] = (list(done), dict(open_tracks))
        start = chained_start(inst, model, done, open_tracks, ci - 1)
        problem = compile_window(inst, ci, start, prefs, k, model=model)
        lo = int(problem.offset_s)
        hi = inst.configurations[ci].start_s
        for attempt in range(tries):
            opts = dict(options or {})
            if tries > 1:
                opts.setdefault("seed", 1 + attempt + tries * rounds.get(ci, 0))
            out = solve_in_window(engine, problem, lo, hi, timeout, progress, opts or None,
                                  retry=attempt + 1 < tries)
            if out.solved or out.result is None or out.result.status != SOLVED:
                break
        second = ENGINES[engine].second
        if not out.solved and second is not None and second in available_engines():
            progress(f"{_where(problem)}: {engine} has no plan; trying {second}")
            alt = solve_in_window(second, problem, lo, hi, timeout, progress)
            if alt.solved:
                alt.engine = second
                out = alt
            else:
                out.error += f"; then {alt.error}"
        by_window[ci] = out
        outcomes = [by_window[i] for i in sorted(by_window)]
        if out.solved:
            assert out.result is not None
            done += out.actions
            open_tracks = open_after(problem, out.result.plan_lines)
            ci += 1
            continue
        if tries > 1 and ci > 1 and backtracks < MAX_BACKTRACKS:
            # a randomised engine's earlier choice may be a dead end (medium-1 window 4
            # from LPG's state): plan the previous window again with other seeds
            backtracks += 1
            ci -= 1
            rounds[ci] = rounds.get(ci, 0) + 1
            done, open_tracks = before[ci]
            for i in [i for i in by_window if i > ci]:
                del by_window[i]
            progress(f"window {ci + 1}: {engine} has no plan from the state window {ci} "
                     f"left; planning window {ci} again with other seeds "
                     f"(backtrack {backtracks} of {MAX_BACKTRACKS})")
            continue
        ref = (chained_start(inst, model, builtin_actions, {}, ci - 1)
               if builtin_actions is not None else None)
        if fallback and ref is not None and ref == start:
            acts, open_tracks = fallback_window(builtin_actions or [], lo, hi,
                                                dict(getattr(problem, "carried", {}) or {}))
            out.actions, out.fallback, out.error = acts, True, ""
            done += acts
            fallbacks.append(ci)
            progress(f"{_where(problem)}: using the built-in plan's actions (--fallback)")
            ci += 1
            continue
        why = ""
        if fallback and ref is None:
            why = "\n  --fallback: there is no built-in plan to take the window from"
        elif fallback:
            diff = [j for j in start if start[j] != ref[j]]  # type: ignore[index]
            why = ("\n  --fallback: the built-in plan's actions do not apply, the engine's "
                   "earlier windows leave " + ", ".join(diff) + " in another state than the "
                   "built-in plan")
        later = (f"; window(s) {ci + 1}..{C - 1} not tried (each starts from the state the "
                 "previous one leaves)" if ci < C - 1 else "")
        raise ExternalPlanningError(f"{engine} found no plan for {_where(problem)}{later}; "
                                    f"nothing written:\n  {out.error}{why}", outcomes,
                                    total=total)
    return outcomes, close_open_tracks(inst, open_tracks), fallbacks


def plan_external(inst: Instance, engine: str, prefs: Preferences = DEFAULT, *,
                  windows: bool = False, timeout: float = DEFAULT_TIMEOUT_S,
                  fallback: bool = False, builtin_actions: list[Action] | None = None,
                  k: int = 4, jobs: int = 1, progress: Progress = quiet,
                  options: dict | None = None) -> ExternalSolution:
    """Plan ``inst`` with one engine (``ENGINES``), the whole horizon as one problem or
    window by window (``plan_windows``: in order, chained on the engine's own states); raises
    PlanningError with the window and the reason when there is no valid plan. ``fallback``
    takes the built-in plan's actions (``builtin_actions``) for a window the engine cannot
    solve. ``jobs`` is kept for callers; chained windows cannot run in parallel."""
    from sacoplan.validate import validate_plan

    if engine not in ENGINES:
        raise PlanningError(f"unknown planner {engine!r}")
    t0 = time.perf_counter()
    mode = "windows" if windows else "horizon"
    fallbacks: list[int] = []
    extra: list[Action] = []
    if windows:
        outcomes, extra, fallbacks = plan_windows(
            inst, engine, prefs, timeout=timeout, fallback=fallback,
            builtin_actions=builtin_actions, k=k, progress=progress, options=options)
    else:
        from sacoplan.pddl import compile_horizon

        plans = [builtin_actions] if builtin_actions is not None else None
        problem = compile_horizon(inst, prefs, k=k, plans=plans)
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
