"""Chained windows: each window compiled from the state the engine's own plan of the previous
windows leaves (``chain.chained_start``), solved in order, with retries for randomised engines,
an engine's ``second`` engine, backtracking and the built-in plan as ``--fallback``."""

from __future__ import annotations

from dataclasses import replace

from sacoplan.instance import Instance
from sacoplan.pddl import build_model, compile_window
from sacoplan.plan.actions import Action
from sacoplan.planners.attempt import solve_in_window
from sacoplan.planners.chain import OpenTracks, chained_start, close_open_tracks
from sacoplan.planners.convert import open_after
from sacoplan.planners.engines.factory import ENGINES, available_engines
from sacoplan.planners.engines.status import EngineStatus
from sacoplan.planners.progress import Progress
from sacoplan.planners.solution import ExternalPlanningError, WindowOutcome, where
from sacoplan.rules.preferences import Preferences

# engines whose search is randomised: a window plan that misses the window's end is tried again
# with another seed (LPG ignores timed-initial-literal deadlines now and then)
RETRIES = {"lpg": 5}
# and a window such an engine cannot plan from the state its previous window left sends the
# chain back to re-plan that window, at most this many times per run
MAX_BACKTRACKS = 6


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


def _solve_window(engine: str, problem, lo: int, hi: int, timeout: float,
                  progress: Progress, options: dict | None, seed_round: int) -> WindowOutcome:
    """One window: the engine (a randomised one with up to ``RETRIES`` seeds, the
    ``seed_round``-th range of them), then its ``second`` engine if it has no plan."""
    tries = RETRIES.get(engine, 1)
    for attempt in range(tries):
        opts = dict(options or {})
        if tries > 1:
            opts.setdefault("seed", 1 + attempt + tries * seed_round)
        out = solve_in_window(engine, problem, lo, hi, timeout, progress, opts or None,
                              retry=attempt + 1 < tries)
        if out.solved or out.result is None or out.result.status != EngineStatus.SOLVED:
            break
    second = ENGINES[engine].second
    if not out.solved and second is not None and second in available_engines():
        progress(f"{where(problem)}: {engine} has no plan; trying {second}")
        alt = solve_in_window(second, problem, lo, hi, timeout, progress)
        if alt.solved:
            return replace(alt, engine=second)
        out = replace(out, error=f"{out.error}; then {alt.error}")
    return out


def _why_no_fallback(fallback: bool, start: dict, ref: dict | None) -> str:
    if fallback and ref is None:
        return "\n  --fallback: there is no built-in plan to take the window from"
    if fallback:
        diff = [j for j in start if start[j] != ref[j]]  # type: ignore[index]
        return ("\n  --fallback: the built-in plan's actions do not apply, the engine's "
                "earlier windows leave " + ", ".join(diff) + " in another state than the "
                "built-in plan")
    return ""


def plan_windows(inst: Instance, engine: str, prefs: Preferences, *, timeout: float,
                 fallback: bool, builtin_actions: list[Action] | None, k: int,
                 progress: Progress, options: dict | None, first: int = 1
                 ) -> tuple[list[WindowOutcome], list[Action], list[int]]:
    """Windows in order, each compiled (``compile_window``) from the state the engine's plan
    of the previous windows leaves (``chain.chained_start``). Returns the outcomes, the
    autotracks still open after the last window (as actions to the horizon end) and the
    windows taken from the built-in plan. A window without a plan stops the chain (the next
    window has no start state) unless ``fallback`` can take the built-in plan's actions,
    which it can only where the chained state is the built-in plan's; a randomised engine
    (``RETRIES``) first goes back to plan the previous window again with other seeds.
    ``first`` > 1 (a benchmark's way to look at one late window): the windows before it are
    the built-in plan's (``builtin_actions``, counted as ``fallback`` windows), the engine's
    chain starts from the state they leave."""
    if first > 1 and builtin_actions is None:
        raise ExternalPlanningError(f"planning from window {first} needs the built-in plan "
                                    "for the windows before it")
    plans = [builtin_actions] if builtin_actions is not None else None
    model = build_model(inst, prefs, k, plans=plans)
    C = len(inst.configurations)
    total = C - 1
    if total < 1:
        raise ExternalPlanningError(f"{inst.name} has one configuration: no window to plan; "
                                    "plan the whole horizon instead (without --windows)")
    progress(f"{engine}: {total} window(s), solved in order, each from the engine's own "
             "state")
    def builtin_window(problem, lo: int, hi: int) -> tuple[list[Action], OpenTracks]:
        """The built-in plan's actions of a window (before ``first``, or ``fallback``)."""
        return fallback_window(builtin_actions or [], lo, hi,
                               dict(getattr(problem, "carried", {}) or {}))

    done: list[Action] = []  # materialised actions of the windows so far
    open_tracks: OpenTracks = {}
    by_window: dict[int, WindowOutcome] = {}
    fallbacks: list[int] = []
    before: dict[int, tuple[list[Action], OpenTracks]] = {}  # chain state entering window
    rounds: dict[int, int] = {}  # how often a window was re-planned (another seed range)
    backtracks = 0
    ci = 1
    while ci < C:
        before[ci] = (list(done), dict(open_tracks))
        start = chained_start(inst, model, done, open_tracks, ci - 1)
        problem = compile_window(inst, ci, start, prefs, k, model=model)
        lo, hi = int(problem.offset_s), inst.configurations[ci].start_s
        if ci < first:
            acts, open_tracks = builtin_window(problem, lo, hi)
            by_window[ci] = WindowOutcome(problem.name, problem.window, problem.configuration,
                                          lo, None, actions=tuple(acts), fallback=True,
                                          problem=problem)
            done += acts
            fallbacks.append(ci)
            ci += 1
            continue
        out = _solve_window(engine, problem, lo, hi, timeout, progress, options,
                            rounds.get(ci, 0))
        by_window[ci] = out
        outcomes = [by_window[i] for i in sorted(by_window)]
        if out.solved:
            assert out.result is not None
            done += out.actions
            open_tracks = open_after(problem, out.result.plan_lines)
            ci += 1
            continue
        if RETRIES.get(engine, 1) > 1 and ci > 1 and backtracks < MAX_BACKTRACKS:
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
            acts, open_tracks = builtin_window(problem, lo, hi)
            out = by_window[ci] = replace(out, actions=tuple(acts), fallback=True, error="")
            outcomes = [by_window[i] for i in sorted(by_window)]
            done += acts
            fallbacks.append(ci)
            progress(f"{where(problem)}: using the built-in plan's actions (--fallback)")
            ci += 1
            continue
        later = (f"; window(s) {ci + 1}..{C - 1} not tried (each starts from the state the "
                 "previous one leaves)" if ci < C - 1 else "")
        raise ExternalPlanningError(f"{engine} found no plan for {where(problem)}{later}; "
                                    f"nothing written:\n  {out.error}"
                                    f"{_why_no_fallback(fallback, start, ref)}", outcomes,
                                    total=total)
    return outcomes, close_open_tracks(inst, open_tracks), fallbacks
