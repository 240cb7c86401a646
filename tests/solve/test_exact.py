"""``solve --exact``: the no-turn coupling of the bound, the branch and bound, the limits.

The tiny instances and the brute force are those of ``test_bounds`` (every legal port side
state of every configuration, every sequence, every turn direction; hours per transition).
Here configuration 1 may be a docking: no joint turns during it, so a joint fixed at its start
is at the same angle when configuration 2 starts (no joint can autotrack in these instances).
The brute force is given that constraint as a filter on sequences, independent of the code
under test.
"""

from __future__ import annotations

import pytest
from test_bounds import KINDS, _check_bounds, _legal_side_states, brute_force, tiny_instance

from sacoplan.errors import PlanningError
from sacoplan.model.joints import A, K, P, Target
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.bounds import horizon_bounds
from sacoplan.solve.candidates import make_candidate_fn
from sacoplan.solve.evaluate import side_levels
from sacoplan.solve.exact import solve_exact
from sacoplan.solve.search import search_side
from sacoplan.solve.segments import segment_actions
from sacoplan.solve.solver import event_starts, solve
from sacoplan.solve.tighten import pair_optimum
from sacoplan.validate import validate_plan

DOCKING = [KINDS[0], ("Docking", ("Soyuz", "SM")), KINDS[1], KINDS[3]]


def coupled(x, y) -> bool:
    """Joint by joint: autotracking in one of the two, or fixed at one angle in both."""
    return all(a[0] == A or b[0] == A or a[1] == b[1] for a, b in zip(x, y, strict=True))


def _norm(state) -> tuple:
    """A joint state with no angle when autotracking (the brute force writes 0)."""
    return (A, None) if state[0] == A else (state[0], state[1])


def keep_docking(seq) -> bool:
    return coupled(seq[1], seq[2])


def _add(a: dict, b: dict) -> dict:
    return {k: a.get(k, 0) + b.get(k, 0) for k in set(a) | set(b)}


@pytest.mark.parametrize(("seed", "n"), [(2, 3), (7, 3), (8, 3), (9, 3), (13, 4)])
def test_pair_optimum_is_the_best_coupled_pair_of_legal_states(seed: int, n: int) -> None:
    inst = tiny_instance(seed, n=n, configs=3, kinds=DOCKING)
    first, second = _legal_side_states(inst, 1, n), _legal_side_states(inst, 2, n)
    best = min((DEFAULT.score(_add(l1, l2)) for l1, x in first for l2, y in second
                if coupled(x, y)), default=None)
    fn = make_candidate_fn(inst, DEFAULT, 6)
    cfgs = inst.configurations
    po = pair_optimum(fn.optimum(cfgs[1], "port"), fn.optimum(cfgs[2], "port"), DEFAULT)
    if best is None:
        assert po is None
        return
    assert po is not None and po.score == best
    separate = DEFAULT.score(_add(min(first, key=lambda s: DEFAULT.score(s[0]))[0],
                                  min(second, key=lambda s: DEFAULT.score(s[0]))[0]))
    assert po.separate == separate <= po.score
    for x, y in po.examples:  # each materialised pair is legal, coupled and optimal
        lx = side_levels(inst, cfgs[1], "port", [Target(*s) for s in x])
        ly = side_levels(inst, cfgs[2], "port", [Target(*s) for s in y])
        assert lx is not None and ly is not None and coupled(x, y)
        assert DEFAULT.score(_add(lx, ly)) == best


@pytest.mark.parametrize("seed", [2, 9])
def test_exact_reaches_the_brute_force_optimum_across_a_docking_and_proves_it(seed) -> None:
    inst = tiny_instance(seed, n=3, configs=3, kinds=DOCKING)
    score, *_ = brute_force(inst, DEFAULT, 3, keep=keep_docking)
    run = solve_exact(inst, DEFAULT, time_limit=60)
    assert not run.solution.report.violations and run.solution.score == score
    _check_bounds(run.solution.bounds, score)
    assert run.proven and all("proven optimal" in line for line in run.tier_lines())
    # the coupling is what proves it: the per-configuration bound alone does not meet
    assert run.raised
    plain = horizon_bounds(inst, DEFAULT, make_candidate_fn(inst, DEFAULT, 6).optimum)
    assert not all(b.optimal for b in plain.evaluate(score))


@pytest.mark.parametrize("seed", [2, 8, 9])
def test_the_default_solve_tightens_its_bounds_and_reaches_the_optimum_across_a_docking(
        seed) -> None:
    """The default solve's coupled pass (``solve(couple=...)``): the bounds it reports are
    the tightened ones, every one at most the brute-force optimum; the plan is valid and,
    on these instances, the optimum, proven on every tier. Without the pass the same solve
    reports the per-configuration bound only."""
    inst = tiny_instance(seed, n=3, configs=3, kinds=DOCKING)
    score, *_ = brute_force(inst, DEFAULT, 3, keep=keep_docking)
    sol = solve(inst, DEFAULT)
    assert not sol.report.violations and sol.score == score
    _check_bounds(sol.bounds, score)
    assert all(b.optimal for b in sol.bounds)
    plain = solve(inst, DEFAULT, couple=False)
    assert not plain.report.violations and plain.score >= score
    _check_bounds(plain.bounds, score)
    if plain.score == score:
        assert not all(b.optimal for b in plain.bounds)  # the coupling is what proves it


@pytest.mark.parametrize("seed", [2, 9])
def test_any_subset_of_the_coupled_pairs_gives_bounds_below_the_optimum(seed) -> None:
    """``tighten(skip=...)``: skipping every pair gives the per-configuration bound, coupling
    it gives the tightened one, and either stays below the brute-force optimum."""
    from sacoplan.solve.tighten import tighten

    inst = tiny_instance(seed, n=3, configs=3, kinds=DOCKING)
    score, *_ = brute_force(inst, DEFAULT, 3, keep=keep_docking)
    fn = make_candidate_fn(inst, DEFAULT, 6)
    hb = horizon_bounds(inst, DEFAULT, fn.optimum)
    none = tighten(hb, inst.configurations, fn.optimum, skip=lambda i, side: True)
    assert not none.pairs and not none.raised
    assert [b.bound for b in none.bounds.evaluate(score)] == [
        b.bound for b in hb.evaluate(score)]
    every = tighten(hb, inst.configurations, fn.optimum)
    assert every.raised
    for tight in (none, every):
        _check_bounds(tight.bounds.evaluate(score), score)


@pytest.mark.parametrize(("seed", "n"), [(2, 3), (8, 3), (9, 3), (13, 4)])
def test_pair_projections_hold_every_state_of_a_coupled_optimum(seed: int, n: int) -> None:
    """``first`` / ``second`` (the tightened plan-tier stages) are exactly the joint states
    of the coupled optimal pairs (with the lock at each parked angle), against every pair
    of legal states."""
    inst = tiny_instance(seed, n=n, configs=3, kinds=DOCKING)
    first, second = _legal_side_states(inst, 1, n), _legal_side_states(inst, 2, n)
    pairs = [(DEFAULT.score(_add(l1, l2)), x, y) for l1, x in first for l2, y in second
             if coupled(x, y)]
    fn = make_candidate_fn(inst, DEFAULT, 6)
    cfgs = inst.configurations
    po = pair_optimum(fn.optimum(cfgs[1], "port"), fn.optimum(cfgs[2], "port"), DEFAULT)
    if not pairs:
        assert po is None
        return
    best = min(p[0] for p in pairs)
    for j in range(5):
        for got, side in ((po.first[j], 1), (po.second[j], 2)):
            want = {_norm(p[side][j]) for p in pairs if p[0] == best}
            have = {_norm(t) for t in got}
            assert want <= have
            parked = {(K, a) for m, a in want if m == P}  # the held lock at a parked angle
            assert have <= want | parked


def test_search_improves_a_narrow_plan_to_the_optimum_over_every_legal_state() -> None:
    """One DP round with one candidate and no coupled pass misses the optimum (seed 8: yellow
    loads 7 vs 6); the search over every legal state (the lists are not cut) finds it and
    covers its space."""
    inst = tiny_instance(8, n=3, configs=3, kinds=DOCKING)
    score, *_ = brute_force(inst, DEFAULT, 3, keep=keep_docking)
    run = solve_exact(inst, DEFAULT, time_limit=120, k=1, rounds=1, list_k=5000,
                      couple=False)
    assert run.rounds[0][3] > score, "the narrow round must miss (else this tests nothing)"
    assert run.improved and run.solution.score == score
    assert not run.solution.report.violations
    assert run.all_states and run.space_complete and "complete" in run.space_line()
    assert run.proven


def test_a_node_limit_stops_the_search_with_a_valid_plan_and_its_gap() -> None:
    inst = tiny_instance(8, n=3, configs=3, kinds=DOCKING)
    score, *_ = brute_force(inst, DEFAULT, 3, keep=keep_docking)
    run = solve_exact(inst, DEFAULT, time_limit=600, k=1, rounds=1, node_limit=40,
                      couple=False)
    sol = run.solution
    assert run.searches and not run.space_complete and "stopped" in run.space_line()
    assert not sol.report.violations and sol.score >= score
    assert not run.proven
    _check_bounds(sol.bounds, score)
    for b, opt in zip(sol.bounds, score, strict=True):
        assert b.gap == b.value - b.bound
        if b.bound != opt:
            break
        assert b.value - opt <= b.gap  # the true gap is within the reported one
    first_gap = next(b for b in sol.bounds if not b.optimal)
    assert f"gap <= {first_gap.gap}" in run.tier_lines()[sol.bounds.index(first_gap)]


def test_no_plan_from_the_dp_and_no_search_left_is_the_dp_error() -> None:
    inst = tiny_instance(2, n=3, configs=3, kinds=DOCKING)
    with pytest.raises(PlanningError, match="no reachable legal state"):
        solve_exact(inst, DEFAULT, k=1, rounds=1, node_limit=0)


@pytest.mark.parametrize(("seed", "n", "m"), [(0, 3, 3), (6, 3, 3)])
def test_search_side_covers_every_legal_state_and_reaches_the_brute_force(seed, n, m) -> None:
    """``search_side`` alone on the port side (the starboard side is all green: its DP plan
    is optimal), without an incumbent, over every legal state."""
    inst = tiny_instance(seed, n=n, configs=m)
    score, *_ = brute_force(inst, DEFAULT, n)
    fn = make_candidate_fn(inst, DEFAULT, 100000)
    cfgs = inst.configurations
    base = solve(inst, DEFAULT)
    starts = [c.start_s for c in cfgs]
    lists = [fn(c, "port", None) for c in cfgs]
    assert all(len(fn.optimum(c, "port").k_best(100000)) < 100000 for c in cfgs)
    optima = [fn.optimum(c, "port").score for c in cfgs]
    res = search_side(inst, "port", cfgs, DEFAULT, lists, starts, optima)
    assert res.complete and res.solution is not None
    assert res.score <= DEFAULT.score(base.sides[0].levels)  # never worse than the DP
    again = search_side(inst, "port", cfgs, DEFAULT, lists, starts, optima, res.score)
    assert again.complete and again.solution is None  # nothing strictly better
    actions = segment_actions(inst, event_starts(inst, cfgs, starts))
    actions += res.solution.actions + base.sides[1].actions
    actions.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    report = validate_plan(inst, actions, DEFAULT)
    assert not report.violations and report.score == score


def test_node_limit_goes_with_exact(tmp_path) -> None:
    from support import INSTANCES

    from sacoplan.cli import main

    easy = str(INSTANCES / "easy-1")
    assert main(["solve", easy, "-o", str(tmp_path / "a"), "--node-limit", "5"]) == 2
    assert main(["solve", easy, "-o", str(tmp_path / "b"), "--exact", "--node-limit",
                 "-1"]) == 2
