"""The built-in solver end to end: candidates → horizon DP per side → segments → validation.

The plan is validated by the same validator users run before anyone sees it; an invalid plan is
a bug in the solver and is reported as violations, never written.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from sacoplan.collector import collector_paused
from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.vocabulary import SIDES
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import HorizonBounds, TierBound, horizon_bounds
from sacoplan.solve.candidates import CandidateSource, make_candidate_fn
from sacoplan.solve.guides import side_guides
from sacoplan.solve.horizon import SideSolution, solve_side, start_options
from sacoplan.solve.segments import segment_actions
from sacoplan.solve.split import can_fork, reap
from sacoplan.solve.split import solve_sides as split_sides
from sacoplan.solve.tighten import pair_candidates, tighten

if TYPE_CHECKING:  # imported where it is used: validate loads with the first plan
    from sacoplan.validate import ValidationReport


@dataclass(frozen=True)
class Solution:
    """The built-in solver's result: the plan, each side's part and the validator's report."""

    actions: list[Action]
    sides: list[SideSolution]
    report: ValidationReport
    seconds: float
    greedy: bool
    horizon: HorizonBounds | None = None  # the instance's bounds (any plan's score: evaluate)
    bounds: list[TierBound] = field(default_factory=list)  # this plan's tiers against them

    @property
    def score(self) -> tuple[int, ...]:
        """The plan's score, as the validator computed it."""
        return self.report.score


def _solve_sides(inst: Instance, configs, prefs: Preferences, cand_fn, greedy: bool,
                 max_states: int = 10, keep_directions: bool | None = None
                 ) -> list[SideSolution]:
    """Both sides share the event times: the port side chooses the flexible boundaries, the
    starboard side plans with them; should it find no plan there, both sides fall back to the
    nominal times."""
    options = start_options(inst, configs)
    port = solve_side(inst, "port", configs, prefs, cand_fn, starts=options, greedy=greedy,
                      max_states=max_states, keep_directions=keep_directions)
    try:
        stbd = solve_side(inst, "stbd", configs, prefs, cand_fn,
                          starts=[[t] for t in port.starts], greedy=greedy,
                          max_states=max_states, keep_directions=keep_directions)
    except PlanningError:
        if all(len(o) == 1 for o in options):
            raise
        port = solve_side(inst, "port", configs, prefs, cand_fn, greedy=greedy,
                          max_states=max_states, keep_directions=keep_directions)
        stbd = solve_side(inst, "stbd", configs, prefs, cand_fn, greedy=greedy,
                          max_states=max_states, keep_directions=keep_directions)
    return [port, stbd]


def event_starts(inst: Instance, configs, starts: list[int]) -> list[int]:
    """Each event's start: the chosen start of its first configuration."""
    first: dict[int, int] = {}
    for cfg, t in zip(configs, starts, strict=True):
        first.setdefault(cfg.event.number, t)
    return [first[e.number] for e in inst.timeline.events]


def solve(inst: Instance, prefs: Preferences, *, greedy: bool = False, k: int = 6,
          guides: bool = True, max_states: int = 10, keep_directions: bool | None = None,
          workers: int | None = None, couple: bool | None = None,
          deadline: float | None = None) -> Solution:
    """``guides``: also offer the states of the bounds' per-joint paths as candidates (the
    greedy baseline never does); ``k``, ``max_states``: how wide the search is (candidates
    per configuration and side, states carried over from the previous stage);
    ``keep_directions``: see ``horizon.solve_side``; ``workers``: 1 plans both sides here,
    one after the other; 2: the starboard side in a second process where this one may fork
    (``solve.split``; the plan is the same either way); default: 2 from ``SPLIT_MIN_CONFIGS``
    configurations on, 1 below (the fork costs about 10 ms, more than it saves there);
    ``couple``: where the plan misses a bound, tighten the bounds by the no-turn coupling
    (``solve.tighten``) and plan once more with the coupled optima and guides on the
    tightened projections among the candidates, keeping the better valid plan and the
    tightened bounds; True: every no-turn pair; default (None): below
    ``COUPLE_MAX_CONFIGS`` configurations, the pairs where the first plan does not already
    hold optimal states on that side (the coupling costs about 0.05 s a pair and side);
    ``deadline`` (``time.perf_counter()``): the coupled pass couples no pair after it and
    plans again only if the first plan's time still fits before it (``--exact``'s rounds)."""
    # the search makes millions of short-lived objects and no reference cycles: the cyclic
    # collector's passes over the instance's heap were 8 % of a hard-1 solve (docs/scale.md)
    with collector_paused():
        try:
            return _solve(inst, prefs, greedy=greedy, k=k, guides=guides,
                          max_states=max_states, keep_directions=keep_directions,
                          two_processes=_splits(inst, workers),
                          couple=couple if couple is not None
                          else len(inst.configurations) < COUPLE_MAX_CONFIGS,
                          couple_all=bool(couple), deadline=deadline)
        finally:
            reap()


# from this many configurations on, the default solve splits the sides (bench/solve.py: the
# split broke even around 20 configurations, medium-1 and medium-2; hard-1 has 189)
SPLIT_MIN_CONFIGS = 32
# below this many configurations the default solve tightens its bounds by the no-turn coupling
# and plans again where its first plan misses one (medium-1: mode 147 -> 144, turn distance
# 369 -> 0, every tier then proven; docs/optimizer.md, "The default plan")
COUPLE_MAX_CONFIGS = 32


def _splits(inst: Instance, workers: int | None) -> bool:
    if workers == 1:
        return False
    if workers is None and len(inst.configurations) < SPLIT_MIN_CONFIGS:
        return False
    return can_fork()


def _solve(inst: Instance, prefs: Preferences, *, greedy: bool, k: int, guides: bool,
           max_states: int, keep_directions: bool | None, two_processes: bool,
           couple: bool = False, couple_all: bool = False,
           deadline: float | None = None) -> Solution:
    from sacoplan.validate import validate_plan

    t0 = time.perf_counter()
    configs = inst.configurations
    cand_fn = make_candidate_fn(inst, prefs, k)
    both = None
    if two_processes:
        both = split_sides(inst, configs, prefs, cand_fn, guides=guides, greedy=greedy,
                           options=start_options(inst, configs), max_states=max_states,
                           keep_directions=keep_directions)
    hb: HorizonBounds | None
    if both is not None:
        hb, sides = both
    else:
        hb, sides = _serial(inst, configs, prefs, cand_fn, guides, greedy, max_states,
                            keep_directions)
    actions = _actions(inst, configs, sides)
    report = validate_plan(inst, actions, prefs)
    seconds = time.perf_counter() - t0
    if report.violations:
        lines = "\n".join(f"  {v}" for v in report.violations[:20])
        raise PlanningError(f"the built-in solver's plan breaks {len(report.violations)} "
                            f"rule(s); nothing written:\n{lines}")
    sol = Solution(actions=actions, sides=sides, report=report, seconds=seconds, greedy=greedy,
                   horizon=hb, bounds=hb.evaluate(report.score) if hb else [])
    if couple and not greedy and hb is not None and not all(b.optimal for b in sol.bounds):
        sol = _coupled(inst, prefs, cand_fn, sol, max_states, keep_directions,
                       every_pair=couple_all, deadline=deadline)
        sol = replace(sol, seconds=time.perf_counter() - t0)
    return sol


def _coupled(inst: Instance, prefs: Preferences, cand_fn: CandidateSource, sol: Solution,
             max_states: int, keep_directions: bool | None, every_pair: bool = False,
             deadline: float | None = None) -> Solution:
    """``sol`` with the bounds tightened by the no-turn coupling, or a better plan found with
    the coupled optima and the guides on the tightened projections among the candidates
    (validated; a plan that breaks a rule is a bug, and ``sol`` is kept). ``every_pair``:
    couple every no-turn pair, also those where ``sol`` holds optimal states on both sides
    (slower; their coupled projections and optima are candidates too: hard-1's turn
    distance 269 -> 0)."""
    from sacoplan.validate import validate_plan

    assert sol.horizon is not None
    configs = inst.configurations
    def held(i: int, side: str) -> bool:  # the plan holds optimal states in i and i + 1
        states = sol.sides[list(SIDES).index(side)].states
        return all(prefs.score(dict(states[c].levels))
                   == cand_fn.optimum(configs[c], side).score for c in (i, i + 1))

    def skip(i: int, side: str) -> bool:
        late = deadline is not None and time.perf_counter() > deadline
        return late or (not every_pair and held(i, side))

    tight = tighten(sol.horizon, configs, cand_fn.optimum, skip=skip)
    hb = tight.bounds
    best = replace(sol, horizon=hb, bounds=hb.evaluate(sol.score))
    if all(b.optimal for b in best.bounds) or not tight.pairs:
        return best
    if deadline is not None and time.perf_counter() + sol.seconds > deadline:
        return best  # no time for a second plan: the tightened bounds only
    stages = hb.stages()
    fn = cand_fn.with_guides(hb.guides, *(
        side_guides(inst, prefs, cand_fn.optimum, side, stages) for side in SIDES)
    ).with_extra(pair_candidates(inst, tight.pairs, cand_fn.optimum))
    try:
        sides = _solve_sides(inst, configs, prefs, fn, False, max_states, keep_directions)
    except PlanningError:
        return best
    actions = _actions(inst, configs, sides)
    report = validate_plan(inst, actions, prefs)
    if report.violations or not report.score < best.score:
        return best
    return replace(best, actions=actions, sides=sides, report=report,
                   bounds=hb.evaluate(report.score))


def _actions(inst: Instance, configs, sides: list[SideSolution]) -> list[Action]:
    """The segments at the sides' configuration starts and both sides' actions, in order."""
    actions = segment_actions(inst, event_starts(inst, configs, sides[0].starts))
    for s in sides:
        actions.extend(s.actions)
    actions.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return actions


def _serial(inst: Instance, configs, prefs: Preferences, cand_fn, guides: bool, greedy: bool,
            max_states: int, keep_directions: bool | None
            ) -> tuple[HorizonBounds | None, list[SideSolution]]:
    try:
        hb: HorizonBounds | None = horizon_bounds(inst, prefs, cand_fn.optimum)
    except PlanningError:
        hb = None  # a configuration with no legal state: the search below says which
    if guides and not greedy and hb is not None:
        stages = hb.stages()
        cand_fn = cand_fn.with_guides(hb.guides, *(
            side_guides(inst, prefs, cand_fn.optimum, side, stages, hb.guides)
            for side in SIDES))
    return hb, _solve_sides(inst, configs, prefs, cand_fn, greedy, max_states, keep_directions)
