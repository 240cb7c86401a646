"""A tighter configuration bound: side states coupled across a no-turn event.

Why: the bound of ``solve.bounds`` sums per-configuration optima, as if every configuration
could have its own best state. No joint turns during a Docking, Undocking, Reboost or
Maneuver (RULINGS §5), and an autotrack may start only at 0, at a configuration's start or
inside an Attitude Hold (AUTOTRACK-START). So a joint fixed when a no-turn configuration i
starts is at the same angle when configuration i + 1 starts (its judged state there, Attitude
Hold or not: whatever starts before i + 1's start and within i is a lock or unlock), unless
it is autotracking in one of the two. Where the best states of i and i + 1 disagree on such a
joint's angle, no plan reaches both optima: medium-1 (docking e09 then the Attitude Hold e10,
and twice more) and hard-1 lose ``mode`` that way. The argument and its limits are in
docs/optimizer.md ("No-turn coupling").

The coupled optimum of a pair (i, i + 1) is exact: with the two SARJ states fixed (either
autotracking, or both fixed at one angle), the four BGAs are independent again, each choosing
its two options (either autotracking, or both fixed at one angle).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import SIDES
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.optimize.side import SideOptimum, optimize_side, state_of
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import (
    HorizonBounds,
    OptimumFn,
    PlanCodec,
    joint_paths,
    with_locks,
)
from sacoplan.solve.evaluate import side_levels
from sacoplan.solve.horizon import Candidate


@dataclass(frozen=True)
class PairOptimum:
    """The best score of a side over two configurations with angles coupled, and the joint
    states (SARJ first) of configuration i and i + 1 in some coupled optimum."""

    score: tuple[int, ...]
    separate: tuple[int, ...]  # the two per-configuration optima added
    first: list[list[Target]]
    second: list[list[Target]]
    examples: list[tuple[tuple[Target, ...], tuple[Target, ...]]]  # a few coupled optima


    @property
    def tighter(self) -> bool:
        """Whether the coupling costs something over the two optima (it raises the bound)."""
        return self.score != self.separate


def pair_blocks(configs: Sequence[Configuration]) -> list[int]:
    """Disjoint pairs (i, i + 1) with configuration i a no-turn event, i ≥ 1 (configuration 0
    holds the initial state, bounded apart)."""
    out, i = [], 1
    while i + 1 < len(configs):
        if configs[i].event.no_turn:
            out.append(i)
            i += 2
        else:
            i += 1
    return out


def _clip(x: np.ndarray) -> np.ndarray:
    return np.minimum(x, INF)


def pair_optimum(opt1: SideOptimum, opt2: SideOptimum, prefs: Preferences
                 ) -> PairOptimum | None:
    """Coupled optimum of one side over configurations i (``opt1``, a no-turn event) and
    i + 1 (``opt2``); None when no coupled pair of states is legal."""
    codec = KeyCodec.build(prefs, capacity=2)  # two sides' keys added stay exact
    o1 = optimize_side(opt1.tables, opt1.contingency, prefs, codec=codec, names=opt1.names,
                       side=opt1.side)
    o2 = optimize_side(opt2.tables, opt2.contingency, prefs, codec=codec, names=opt2.names,
                       side=opt2.side)
    if not (o1.feasible and o2.feasible):
        return None
    n = o1.n
    every = np.arange(2 * n + 1)
    fixed = np.arange(n)
    # SARJ pairs allowed: one autotracking (any other), or both fixed at one angle
    p1 = np.concatenate([np.zeros(2 * n + 1, int), every[1:],
                         1 + fixed, 1 + fixed, 1 + n + fixed, 1 + n + fixed])
    p2 = np.concatenate([every, np.zeros(2 * n, int),
                         1 + fixed, 1 + n + fixed, 1 + fixed, 1 + n + fixed])
    total = _clip(o1.sarj_cost()[p1] + o2.sarj_cost()[p2])
    per_bga = []
    for k in range(len(o1.tables)):
        k1, k2 = o1.option_keys(k, every), o2.option_keys(k, every)
        f1 = np.minimum(k1[:, 1:n + 1], k1[:, n + 1:])  # best fixed mode per angle
        f2 = np.minimum(k2[:, 1:n + 1], k2[:, n + 1:])
        a1, m1, a2, m2 = k1[:, 0], k1.min(axis=1), k2[:, 0], k2.min(axis=1)
        f = np.minimum(np.minimum(_clip(a1[p1] + m2[p2]), _clip(m1[p1] + a2[p2])),
                       _clip(f1[p1] + f2[p2]).min(axis=1))
        per_bga.append((k1, k2, f))
        total = _clip(total + f)
    best = int(total.min())
    if best >= INF:
        return None
    separate = tuple(a + b for a, b in zip(codec.decode(o1.key), codec.decode(o2.key),
                                           strict=True))
    where = np.flatnonzero(total == best)
    examples = [_example(int(p1[i]), int(p2[i]), per_bga, n)
                for i in where[np.linspace(0, len(where) - 1, min(EXAMPLES, len(where)))
                               .astype(int)]]
    w1, w2 = p1[where], p2[where]
    first = [sorted({state_of(int(s), n) for s in w1})]
    second = [sorted({state_of(int(s), n) for s in w2})]
    for k1, k2, f in per_bga:
        target = f[where][:, None]
        for rows, others, out in ((k1[w1], k2[w2], first), (k2[w2], k1[w1], second)):
            # each option's best partner: any if autotracking, else the same angle
            out.append([state_of(int(b), n) for b in np.flatnonzero(
                (_clip(rows + _partners(others, n)) == target).any(axis=0))])
    return PairOptimum(score=codec.decode(best), separate=separate,
                       first=[with_locks(sorted(s, key=_order)) for s in first],
                       second=[with_locks(sorted(s, key=_order)) for s in second],
                       examples=examples)


def _partners(others: np.ndarray, n: int) -> np.ndarray:
    """Per row of option keys of the other configuration (layout order), the least key of a
    partner of each option: any option for autotrack, else autotrack or the same angle."""
    at = np.minimum(others[:, :1], np.minimum(others[:, 1:n + 1], others[:, n + 1:]))
    return np.concatenate([others.min(axis=1, keepdims=True), at, at], axis=1)


EXAMPLES = 6  # coupled optimal pairs materialised per pair of configurations


def _example(s1: int, s2: int, per_bga: list, n: int
             ) -> tuple[tuple[Target, ...], tuple[Target, ...]]:
    """One coupled optimum with SARJ states s1, s2: per BGA, the first best option of
    configuration i with its best partner in i + 1 (fixed at the same angle where it can)."""
    x, y = [state_of(s1, n)], [state_of(s2, n)]
    for k1, k2, _ in per_bga:
        row, other = k1[s1], k2[s2]
        at = np.minimum(other[0], np.minimum(other[1:n + 1], other[n + 1:]))
        partner = np.concatenate([[other.min()], at, at])
        ok = np.flatnonzero(_clip(row + partner) == _clip(row + partner).min())
        fixed = ok[ok > 0]
        b1 = int(fixed[0] if len(fixed) else ok[0])
        if b1 == 0:
            allowed = np.arange(2 * n + 1)
        else:
            a = (b1 - 1) % n
            allowed = np.array([1 + a, 1 + n + a, 0])  # same angle first
        b2 = int(allowed[np.argmin(other[allowed])])
        x.append(state_of(b1, n))
        y.append(state_of(b2, n))
    return tuple(x), tuple(y)


def _order(s: Target) -> tuple[int, int]:
    return (s[0], -1 if s[1] is None else s[1])


@dataclass
class Tightened:
    """The tightened bounds and where they came from, for ``--exact``'s output and search."""

    bounds: HorizonBounds
    raised: list[tuple[int, str, tuple[int, ...]]]  # (configuration i, side, the raise)
    pairs: dict[tuple[int, str], PairOptimum]  # every coupled pair computed


def tighten(hb: HorizonBounds, configs: Sequence[Configuration], optimum: OptimumFn,
            skip: Callable[[int, str], bool] | None = None) -> Tightened:
    """``hb`` with the no-turn coupling: the configuration bound raised by what each coupled
    pair costs over its two optima, the plan-tier paths recomputed on the coupled optimal
    states of every pair; the pairs that raised the configuration bound; every pair's
    coupled optimum. ``skip(i, side)``: pairs left uncoupled (their two configurations
    bounded apart, as without the coupling: any subset of pairs gives a valid bound, and
    the default solve skips those its plan already holds optimal states in)."""
    prefs = hb.prefs
    extra = [0] * len(prefs.tiers)
    stages = {j: list(s) for j, s in hb.stages().items()}
    raised = []
    memo: dict[tuple[int, int], PairOptimum | None] = {}
    pairs: dict[tuple[int, str], PairOptimum] = {}
    for i in pair_blocks(configs):
        for side in SIDES:
            if skip is not None and skip(i, side):
                continue
            opt1, opt2 = optimum(configs[i], side), optimum(configs[i + 1], side)
            key = (id(opt1), id(opt2))
            if key not in memo:
                memo[key] = pair_optimum(opt1, opt2, prefs)
            po = memo[key]
            if po is None:
                continue
            pairs[(i, side)] = po
            # a plan at the bound holds a coupled optimum here, raised or not: a subset of
            # the two configurations' optimal states
            for j, f, s in zip([sarj_of(side), *side_bgas(side)], po.first, po.second,
                               strict=True):
                stages[j][i - 1] = f  # stages start at configuration 1
                stages[j][i] = s
            if po.tighter:
                d = tuple(a - b for a, b in zip(po.score, po.separate, strict=True))
                assert d > (0,) * len(d), "a coupled optimum below the separate ones"
                extra = [a + b for a, b in zip(extra, d, strict=True)]
                raised.append((i, side, d))
    if not pairs:
        return Tightened(hb, [], pairs)
    plan_bound = hb.plan_bound
    guides = hb.guides  # the solver's candidates stay as they were
    if hb.plan_tiers:
        codec = PlanCodec.build(prefs, hb.plan_tiers, len(configs))
        if codec is not None:
            plan_bound = [0] * len(hb.plan_tiers)
            names = list(stages)
            for k, _ in joint_paths([hb._initial[j] for j in names],
                                    [stages[j] for j in names], hb._rides, codec):
                if k >= INF:
                    plan_bound = None
                    break
                plan_bound = [a + b for a, b in zip(plan_bound, codec.decode(k), strict=True)]
    return Tightened(replace(hb, plan_bound=plan_bound, guides=guides, _stages=stages,
                             _single={}, _lazy_sides=(),
                             config_extra=tuple(extra) if raised else hb.config_extra),
                     raised, pairs)


def pair_candidates(inst: Instance, pairs: dict[tuple[int, str], PairOptimum],
                    optimum: OptimumFn) -> dict[tuple[int, str], list[Candidate]]:
    """Per (configuration index, side), states for the solver's lists that reach the coupled
    optima of the no-turn pairs: each pair's materialised optima in both configurations,
    and in the configuration before the pair the optimal states nearest its first states
    (the optimizer's own lists rarely hold a no-turn state that keeps the angles the next
    configuration wants, nor one already there)."""
    configs = inst.configurations
    out: dict[tuple[int, str], list[Candidate]] = {}
    for (i, side), po in pairs.items():
        for first, second in po.examples:
            for ci, states in ((i, first), (i + 1, second)):
                c = state_candidate(inst, configs[ci], side, states)
                if c is not None:
                    out.setdefault((ci, side), []).append(c)
            if i >= 2:  # configuration 0 holds the initial state
                out.setdefault((i - 1, side), []).append(
                    nearest_candidate(optimum(configs[i - 1], side), first))
    return out


def nearest_candidate(opt: SideOptimum, targets) -> Candidate:
    """The optimal side state nearest the given one's angles (equal where one is optimal)."""
    ch = opt.choose([t[1] for t in targets])
    return Candidate((Target(*ch.sarj),) + tuple(Target(*b) for b in ch.bgas),
                     tuple(ch.levels.items()))


def state_candidate(inst: Instance, cfg: Configuration, side: str, states
                    ) -> Candidate | None:
    """The given side state as a candidate with its levels; None where it is illegal."""
    targets = tuple(Target(m, a) for m, a in states)
    levels = side_levels(inst, cfg, side, list(targets))
    return None if levels is None else Candidate(targets, tuple(levels.items()))
