"""Reference implementations of the bounds' kernels, which only the tests call: each is the
plain form a faster kernel of ``sacoplan.solve.bounds`` is checked against.
"""

from __future__ import annotations

import numpy as np

from sacoplan.model.joints import A, K, Target
from sacoplan.optimize.keys import INF
from sacoplan.optimize.side import SideOptimum, state_of
from sacoplan.rules.preferences import PLAN_LEVELS
from sacoplan.solve.bounds.codec import A_INT, DIRS, K_INT, NO_ANGLE, P_INT, PlanCodec, state_arrays
from sacoplan.solve.bounds.paths import backtrack
from sacoplan.solve.bounds.project import with_locks
from sacoplan.solve.bounds.relax import CH_NEG, CH_POS, RAMP


def side_projections_by_lists(opt: SideOptimum) -> list[list[Target]]:
    """``side_projections`` one BGA at a time, through lists of states and ``with_locks``."""
    n = opt.n
    sarj = np.flatnonzero(opt.side_keys == opt.key)
    out = [with_locks([state_of(int(s), n) for s in sarj])]
    for i in range(len(opt.tables)):
        cols = np.flatnonzero(opt.optimal_options(i, sarj))
        out.append(with_locks([state_of(int(c), n) for c in cols]))
    return out


def _change(k: int, e: int) -> int:
    """1 when a turn the ``e`` way counts as a direction change after last direction k."""
    return int(DIRS[k] != 0 and DIRS[k] != e)


def edge_keys(xm: np.ndarray, xa: np.ndarray, y: Target, ride: bool,
              codec: PlanCodec) -> np.ndarray:
    """Relaxed cost of reaching the single state ``y`` from each previous state (modes
    ``xm``, angles ``xa``): an array (3 previous directions, nx, 3 new directions) of plan
    keys, INF where no way is offered. The options (docs/optimizer.md, "Lower bounds"):
    hold (same angle, no motion), one turn either way, two turns (the last one either way, at
    least the shorter distance, one more change), an autotrack ride (no degree; possible from
    or to autotrack, or between fixed states when ``ride``), a ride then a negative turn."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    nx = len(xm)
    out = np.full((3, nx, 3), INF, dtype=np.int64)
    my, ya = y
    ya = NO_ANGLE if ya is None else ya
    x_fixed = xm != A_INT
    lock = c_lc if my == K else 0
    if my == A:
        out[:, :, 1] = 0  # autotrack starts (or goes on): positive motion, no degree
        return out
    ride_ok = (xm == A_INT) | (x_fixed & ride)
    d_pos = (ya - xa) % 360
    d_neg = (xa - ya) % 360
    circ = np.minimum(d_pos, d_neg)
    for k in range(3):
        hold = x_fixed & (d_pos == 0)
        hk = np.where(hold, np.where((my == K) & (xm != K_INT), c_lc, 0), INF)
        out[k, :, k] = np.minimum(out[k, :, k], hk)
        for e, dist in ((1, d_pos), (-1, d_neg)):
            ke = DIRS.index(e)
            # a full turn back to the same angle is offered as the transforms offer it
            turned = np.where(dist == 0, 360, dist)
            one = np.where(x_fixed, turned * c_td + _change(k, e) * c_dc + lock, INF)
            two = np.where(x_fixed, circ * c_td + (_change(k, -e) + 1) * c_dc + lock, INF)
            out[k, :, ke] = np.minimum(out[k, :, ke], np.minimum(one, two))
        out[k, :, 1] = np.minimum(out[k, :, 1], np.where(ride_ok, lock, INF))
        out[k, :, 2] = np.minimum(out[k, :, 2], np.where(ride_ok, lock + c_dc, INF))
    return out


def stage_costs(cost: np.ndarray, pm: np.ndarray, pa: np.ndarray, ym: np.ndarray,
                ya: np.ndarray, ride: bool, codec: PlanCodec) -> np.ndarray:
    """Least keys (ny, 3) after one stage, by per-angle transforms instead of all pairs.

    Per previous direction k, g[k, a]: the least key of a fixed state at angle a; a turn to
    b the positive way costs min over a ≠ b of g[k, a] + c·(degrees from a to b), a running
    minimum over the circle unrolled twice (a full turn from b to b is offered too, harmless:
    it is never cheaper than staying); the negative way is the same on the reversed circle.
    The three directions and both ways are one (6, 720) array: the stage is a few dozen
    numpy calls on small arrays, so their number is its cost (a 52-week solve makes 25,000
    stages)."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    big = INF
    ny = len(ym)
    new = np.full((ny, 3), big, dtype=np.int64)
    fixed_prev = pm != A_INT
    y_fixed = ym != A_INT
    lock = np.where(ym == K_INT, c_lc, 0)
    b = np.where(y_fixed, ya, 0)
    auto = ~fixed_prev
    auto_prev = cost[auto].min(axis=0) if auto.any() else np.full(3, big)
    new[~y_fixed, 1] = cost.min()  # any previous state, then an autotrack
    g = np.full((2, 3, 360), big, dtype=np.int64)  # [park / lock, direction k, angle]
    for mi, m in enumerate((P_INT, K_INT)):
        sel = np.flatnonzero(fixed_prev & (pm == m))
        if len(sel):
            at = pa[sel]
            if len(at) == 1 or bool((np.diff(at) > 0).all()):  # distinct angles
                g[mi][:, at] = cost[sel].T
            else:
                for k in range(3):
                    np.minimum.at(g[mi, k], at, cost[sel, k])
    g_all = g.min(axis=0)
    h = np.empty((6, 720), dtype=np.int64)  # rows 0-2 positive turns, 3-5 negative
    h[:3, :360] = g_all
    h[3:, :360] = g_all[:, ::-1]
    h[:, 360:] = h[:, :360]
    ramp = RAMP * c_td
    shifted = np.where(h < big, h - ramp, big)
    run = np.minimum.accumulate(shifted, axis=1)[:, 359:719]  # strictly before b
    turns = np.minimum(np.where(run < big, run + ramp[360:], big), big)
    pos = turns[:3][:, b]
    neg = turns[3:, ::-1][:, b]
    hold = np.minimum(g[0][:, b] + lock, g[1][:, b])  # (3, ny): keeps direction k
    circ = np.minimum(np.minimum(pos, neg), g_all[:, b])  # two turns: at least the shorter
    rides = (np.minimum(auto_prev, g_all.min(axis=1) if ride else big)[:, None]
             + lock).min(axis=0)
    one = (np.concatenate([pos + CH_POS * c_dc, circ + (CH_NEG + 1) * c_dc])
           + lock).min(axis=0)
    two = (np.concatenate([neg + CH_NEG * c_dc, circ + (CH_POS + 1) * c_dc])
           + lock).min(axis=0)
    # keys at or past INF stand for "no way": the final minimum clips them
    for ke, m in ((0, hold[0]),
                  (1, np.minimum(np.minimum(one, rides), hold[1])),
                  (2, np.minimum(np.minimum(two, rides + c_dc), hold[2]))):
        new[:, ke] = np.minimum(new[:, ke], np.where(y_fixed, m, big))
    return np.minimum(new, big)


def joint_path(initial: Target, stages: list[list[Target]], rides: list[bool],
               codec: PlanCodec, *, path: bool = True) -> tuple[int, list[Target]]:
    """Least plan-tier key of one joint over sequences x_0 = ``initial``, x_i ∈ stages[i-1],
    with the relaxed transition costs of ``edge_keys``, and one least sequence.

    ``rides[i-1]``: an autotrack may run between stage i-1 and stage i (``ride_possible``).
    Forward by per-angle running minima (linear in the angles), back by ``edge_keys``.
    One joint at a time: the reference for ``joint_paths``, which the bounds use.
    """
    pm, pa = state_arrays([initial])
    cost = np.full((1, 3), INF, dtype=np.int64)
    cost[0, 1 if initial[0] == A else 0] = 0
    history = [(pm, pa, cost)]
    for stage, ride in zip(stages, rides, strict=True):
        ym, ya = state_arrays(stage)
        cost = stage_costs(cost, pm, pa, ym, ya, ride, codec)
        pm, pa = ym, ya
        history.append((pm, pa, cost))
    best = int(cost.min())
    if best >= INF or not path:
        return best, []
    return best, backtrack(history, stages, rides, codec)

