"""``solve --exact``: search the whole horizon until every tier is proven or the limit comes,
keeping the best valid plan found so far (anytime), and say per tier what is proven.

Three parts, each with what it can claim (docs/optimizer.md, "--exact"):

1. Widening rounds of the horizon DP (``solve``; k candidates per configuration and side,
   states carried over: (6, 10), (12, 20), …), at most a third of the time, the first one
   with the default solve's coupled pass over every no-turn pair: a good plan fast (hard-1's
   optimum, every tier proven, in the first round). No claim.
2. The bounds of ``solve.bounds`` tightened by the no-turn coupling (``solve.tighten``).
   Where a tier's value meets its bound (and every tier above does), it is **proven
   optimal over every legal plan**; elsewhere the gap is an upper limit on how much any
   legal plan can gain on that tier (given the tiers above).
3. Branch and bound per side (``solve.search``) over a declared space: the optimizer's
   ``list_k`` best states per configuration and side, the per-SARJ best ones, the guide,
   every DP round's states, the no-turn pairs' coupled optima (and the states nearest them
   just before) and "stay where you are", at the best plan's configuration starts,
   transitions by ``plan_side``. When it covers the space it proves the plan
   optimal *within that space* only (``space_complete``), which is said as such; it never
   turns into "proven optimal" without the bound.

Every plan kept is validated like every plan (``validate_plan``): the combined plan of the
search replaces the best one only if the validator scores it better.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field, replace

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.vocabulary import SIDES
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import TierBound, horizon_bounds
from sacoplan.solve.candidates import make_candidate_fn
from sacoplan.solve.search import SearchResult, search_side
from sacoplan.solve.segments import segment_actions
from sacoplan.solve.solver import Solution, event_starts, solve
from sacoplan.solve.tighten import nearest_candidate, state_candidate, tighten


@dataclass(frozen=True)
class ExactRun:
    """What ``--exact`` found and what it can claim: the plan, the DP rounds, the tightened
    bounds' raises and the search's coverage, for the summary and the bench. Built once,
    when the search is over."""

    solution: Solution  # the best valid plan; its ``bounds`` are the tightened ones
    rounds: tuple[tuple[int, int, float, tuple[int, ...]], ...] = ()
    # (k, max_states, seconds, score) per DP round
    seconds: float = 0.0
    proven: bool = False  # every tier meets its bound: optimal over every legal plan
    searches: tuple[SearchResult, ...] = ()
    all_states: bool = False  # the lists of every side searched held every legal state
    raised: tuple = ()  # no-turn pairs that raised the bound
    improved: bool = False  # the search found a better valid plan than the DP rounds
    plans: tuple = field(default=(), repr=False)  # each DP round's sides

    def proven_tiers(self) -> list[str]:
        """The tiers proven optimal over every legal plan (by the bounds)."""
        return [b.tier for b in self.solution.bounds if b.optimal]

    @property
    def space_complete(self) -> bool:
        """The search covered its whole space on both sides (see ``solve.search``)."""
        return bool(self.searches) and all(s.complete for s in self.searches)

    def tier_lines(self) -> list[str]:
        """Per tier: proven optimal (every legal plan), or the gap that remains."""
        out, above = [], True
        for b in self.solution.bounds:
            out.append(tier_status(b, above))
            above = b.optimal
        return out

    def space_line(self) -> str:
        """What the search covered, worded so that it is not read as a proof."""
        nodes = sum(s.nodes for s in self.searches)
        if not self.searches:
            return "search: not run (every tier proven, or no time left)"
        what = ("every legal state of each configuration" if self.all_states
                else "the listed states of each configuration")
        if self.space_complete:
            return (f"search: complete after {nodes} transitions: optimal among plans over "
                    f"{what}, at these configuration starts, transitions as plan_side "
                    "places them (not a proof over every legal plan)")
        return f"search: stopped by the limit after {nodes} transitions (space not covered)"


def tier_status(b: TierBound, above: bool = True) -> str:
    """``above``: every tier above is proven optimal, so the bound holds for the plans that
    compete on this tier and the gap is how much any legal plan could gain on it."""
    if b.optimal:
        return f"{b.tier}: {b.value} proven optimal"
    if b.bound is None:
        return f"{b.tier}: {b.value} (no bound)"
    if above:
        return f"{b.tier}: {b.value}, gap <= {b.gap} (bound {b.bound})"
    return f"{b.tier}: {b.value} (bound {b.bound} on this tier alone; a tier above has a gap)"


def _rounds(inst: Instance, prefs: Preferences, budget: float, k: int, max_rounds: int,
            couple: bool = True
            ) -> tuple[Solution, list[tuple[int, int, float, tuple[int, ...]]], list]:
    """The DP at growing widths while the budget allows: the best plan, then per round
    (k, max_states, seconds, score) and its sides."""
    t0 = time.perf_counter()
    best: Solution | None = None
    rounds: list[tuple[int, int, float, tuple[int, ...]]] = []
    plans: list = []
    width, states, last = k, 10, 0.0
    for _ in range(max_rounds):
        elapsed = time.perf_counter() - t0
        if best is not None and elapsed + 3 * last > budget:
            break
        t1 = time.perf_counter()
        try:
            sol = solve(inst, prefs, k=width, max_states=states,
                        keep_directions=True if rounds else None,
                        couple=couple and not rounds,  # the coupled pass: the first round
                        deadline=t0 + budget)
        except PlanningError:
            if best is None:
                raise
            break
        last = time.perf_counter() - t1
        rounds.append((width, states, last, sol.score))
        plans.append(sol.sides)
        if best is None or sol.score < best.score:
            best = sol
        if all(b.optimal for b in best.bounds):
            break
        width, states = 2 * width, 2 * states
    assert best is not None
    return best, rounds, plans


def solve_exact(inst: Instance, prefs: Preferences, *, time_limit: float = 60.0, k: int = 6,
                max_rounds: int = 6, list_k: int = 24, node_limit: int | None = None,
                rounds: int | None = None, couple: bool = True) -> ExactRun:
    """``time_limit``: seconds in all; ``node_limit``: transitions the search may schedule
    per side (a stop that does not depend on the machine's speed); ``list_k``: states per
    configuration and side in the search's space; ``rounds``: DP rounds (default: as many as
    a third of the time allows, at most ``max_rounds``); ``couple``: the first round makes
    the default solve's coupled pass (``solve.solve``'s ``couple``). Where the DP finds no
    plan (a no-turn event whose state it cannot carry into the next configuration), the
    search starts without one at the nominal starts; if it finds none either, the DP's
    error."""
    from sacoplan.validate import validate_plan

    t0 = time.perf_counter()
    deadline = t0 + time_limit
    failure: PlanningError | None = None
    best: Solution | None = None
    dp_rounds: list = []
    dp_plans: list = []
    try:
        best, dp_rounds, dp_plans = _rounds(inst, prefs, time_limit / 3, k,
                                            rounds or max_rounds, couple)
    except PlanningError as exc:
        failure = exc
    cand_fn = make_candidate_fn(inst, prefs, list_k)
    hb = best.horizon if best is not None else None
    if hb is None:
        try:
            hb = horizon_bounds(inst, prefs, cand_fn.optimum)
        except PlanningError:
            if best is None:
                assert failure is not None  # no plan: the DP rounds raised
                raise failure from None
    pairs: dict = {}
    raised: list = []
    if hb is not None:
        tight = tighten(hb, inst.configurations, hb._optimum)
        hb, raised, pairs = tight.bounds, tight.raised, tight.pairs
        cand_fn = cand_fn.with_guides(hb.guides)
        if best is not None:
            best = replace(best, horizon=hb, bounds=hb.evaluate(best.score))
    searches: list[SearchResult] = []
    all_states = improved = False
    if (best is None or not all(b.optimal for b in best.bounds)) and (
            time.perf_counter() < deadline or node_limit is not None):
        starts = best.sides[0].starts if best else [c.start_s for c in inst.configurations]
        found, searches, all_states = _search(
            inst, prefs, cand_fn, best.sides if best else [None, None], starts, raised,
            dp_plans, deadline, node_limit, pairs, list_k)
        if found is not None:
            actions, sides = found
            report = validate_plan(inst, actions, prefs)
            if not report.violations and (best is None or report.score < best.score):
                best = Solution(actions=actions, sides=sides, report=report,
                                seconds=0.0, greedy=False, horizon=hb,
                                bounds=hb.evaluate(report.score) if hb else [])
                improved = True
            elif report.violations:  # a bug in the search: say so, keep the valid plan
                print(f"exact: the search's plan breaks {len(report.violations)} rule(s) "
                      f"({report.violations[0]}); kept the previous plan", file=sys.stderr)
    if best is None:
        assert failure is not None  # no plan: the DP rounds raised and the search found none
        raise failure
    best = replace(best, seconds=time.perf_counter() - t0)
    return ExactRun(solution=best, rounds=tuple(dp_rounds), seconds=best.seconds,
                    proven=bool(best.bounds) and all(b.optimal for b in best.bounds),
                    searches=tuple(searches), all_states=all_states, raised=tuple(raised),
                    improved=improved, plans=tuple(dp_plans))


def _search(inst: Instance, prefs: Preferences, cand_fn, incumbents: list, starts: list[int],
            raised: list, plans: list, deadline: float, node_limit: int | None, pairs: dict,
            list_k: int) -> tuple[tuple[list, list] | None, list[SearchResult], bool]:
    """Branch and bound on each side at the given starts; the combined actions and sides if
    every side has a plan and one improved on its incumbent (``incumbents``: the best plan's
    sides, or None), else None; then each side's search and whether its lists held every
    legal state. ``pairs``: the coupled optima across no-turn events (``tighten``, which
    also gives ``raised``), whose states join the lists, as do those of the DP rounds'
    ``plans``: the optimizer's own lists rarely hold a state of a no-turn configuration that
    keeps the angles the next one wants."""
    configs = inst.configurations
    sides = list(incumbents)
    changed = False
    searches: list[SearchResult] = []
    all_states = True
    for si, side in enumerate(SIDES):
        incumbent = incumbents[si]
        optima = [cand_fn.optimum(cfg, side).score for cfg in configs]
        for i, sd, d in raised:  # a coupled pair costs more than its two optima:
            if sd == side:  # a node before the pair must still pay it (``search_side``)
                optima[i] = tuple(a + b for a, b in zip(optima[i], d, strict=True))
        floor = tuple(map(sum, zip(*optima, strict=True)))
        if incumbent is not None and prefs.score(incumbent.levels) == floor:
            # the side meets its own bound on every tier: nothing to search
            searches.append(SearchResult(side, None, None, True, 0))
            continue
        lists = []
        for ci, cfg in enumerate(configs):
            if node_limit is None and time.perf_counter() > deadline:
                return None, searches, all_states  # no time left (no lists built either)
            opt = cand_fn.optimum(cfg, side)
            lst = list(cand_fn(cfg, side, None))
            # the states of every DP round's plan (the best one's included)
            extra = [p[si].states[ci] for p in plans]
            for (i, sd), po in pairs.items():
                if sd == side and ci in (i, i + 1):
                    extra += [state_candidate(inst, cfg, side, ex[ci - i]) for ex in po.examples]
                if sd == side and ci == i - 1:  # into a no-turn pair: meet its optima
                    extra += [nearest_candidate(opt, ex[0])
                              for ex in po.examples]
            for c in extra:
                if c is not None and all(c.targets != d.targets for d in lst):
                    lst.append(c)
            lists.append(lst)
            if all_states and ci and len(opt.k_best(list_k)) >= list_k:
                # (configuration 0 holds the initial state in every plan)
                all_states = False
        share = (deadline - time.perf_counter()) / (len(SIDES) - si)
        side_deadline = time.perf_counter() + share

        def past_deadline(d: float = side_deadline) -> bool:
            return time.perf_counter() > d

        res = search_side(inst, side, configs, prefs, lists, starts, optima,
                          prefs.score(incumbent.levels) if incumbent else None,
                          node_limit=node_limit, stop=past_deadline)
        searches.append(res)
        if res.solution is not None:
            sides[si] = res.solution
            changed = True
    if not changed or any(s is None for s in sides):
        return None, searches, all_states
    actions = segment_actions(inst, event_starts(inst, configs, starts))
    for s in sides:
        actions.extend(s.actions)
    actions.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return (actions, sides), searches, all_states


__all__ = ["ExactRun", "solve_exact", "tier_status"]
