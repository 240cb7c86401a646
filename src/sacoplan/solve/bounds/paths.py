"""Per-joint shortest paths over the projections, under the relaxed costs (``relax``).

Why: each joint's least key is its part of the plan-tier bound, and its least sequence is a
guide the solver proposes candidate states from (``guides``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from sacoplan.model.joints import A, Target
from sacoplan.optimize.keys import INF
from sacoplan.rules.preferences import PLAN_LEVELS
from sacoplan.solve.bounds.codec import A_INT, K3, K_INT, PlanCodec, state_arrays
from sacoplan.solve.bounds.relax import edge_column, stage_costs_many


def joint_paths(initials: list[Target], stages: list[list[list[Target]]], rides: list[bool],
                codec: PlanCodec) -> list[tuple[int, Callable[[], list[Target]]]]:
    """``joint_path`` of several joints over the same configurations, the forward passes
    in step (``stage_costs_many``): per joint its least key and a function giving one
    least sequence (the backtracks, run only when asked: all joints' in step when every
    joint has one, ``_backtrack_many``, else joint by joint)."""
    joints = len(initials)
    pm, pa = state_arrays(initials)
    every = np.arange(joints)
    jx = every
    cost = np.full((joints, 3), INF, dtype=np.int64)
    cost[every, [1 if m == A else 0 for m, _ in initials]] = 0
    history = [(pm, pa, cost, np.arange(joints + 1), jx)]
    for i in range(len(stages[0]) if stages else 0):
        row = [st[i] for st in stages]
        ym, ya = state_arrays([x for r in row for x in r])
        sizes = [len(r) for r in row]
        jy = np.repeat(every, sizes)
        cost = stage_costs_many(cost, pm, pa, jx, ym, ya, jy, joints, rides[i], codec)
        pm, pa, jx = ym, ya, jy
        history.append((pm, pa, cost, np.concatenate([[0], np.cumsum(sizes)]), jx))

    def own(j: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        return [(m[off[j]:off[j + 1]], a[off[j]:off[j + 1]], c[off[j]:off[j + 1]])
                for m, a, c, off, _ in history]

    last, off = history[-1][2], history[-1][3]
    bests = [int(last[off[j]:off[j + 1]].min()) for j in range(joints)]
    every_path = all(b < INF for b in bests)
    memo: list = []

    def path_of(j: int, best: int) -> Callable[[], list[Target]]:
        def path() -> list[Target]:
            if best >= INF:
                return []
            if not every_path:
                return backtrack(own(j), stages[j], rides, codec)
            if not memo:
                memo.append(_backtrack_many(history, stages, rides, codec))
            return list(memo[0][j])
        return path

    return [(best, path_of(j, best)) for j, best in enumerate(bests)]


def _backtrack_many(history: Sequence[tuple[np.ndarray, ...]],
                    stages: list[list[list[Target]]], rides: list[bool], codec: PlanCodec
                    ) -> list[list[Target]]:
    """``backtrack`` of every joint of ``joint_paths`` at once (each has a least key below
    INF, so every stage gives each joint at least one state): per stage one set of
    ``edge_column`` calls over all joints' previous states, each into its own joint's
    state and direction, and the first least (direction, state) of each joint's part, as
    ``argmin`` over ``edge_column``'s (3, nx) picks it. The same sequences (a test checks
    them against ``joint_path``): 5 joints a stage in one set of calls instead of five."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    joints = len(stages)
    last, off = history[-1][2], history[-1][3]
    flat = [int(last[off[j]:off[j + 1]].argmin()) for j in range(joints)]
    y = np.array([f // 3 for f in flat], dtype=np.int64)
    e = np.array([f % 3 for f in flat], dtype=np.int64)
    seqs: list[list[Target]] = [[] for _ in range(joints)]
    for i in range(len(history) - 1, 0, -1):
        ys = y.tolist()
        for j in range(joints):
            seqs[j].append(stages[j][i - 1][ys[j]])
        ym_all, ya_all, ycost, yoff, _ = history[i]
        at = yoff[:-1] + y  # each joint's state in the stacked arrays
        want = ycost[at, e]
        my, ya = ym_all[at], ya_all[at]
        xm, xa, xcost, xoff, jx = history[i - 1]
        nx = np.diff(xoff)
        mj, yj, ej = my[jx], ya[jx], e[jx]  # per previous state: its joint's target
        x_fixed = xm != A_INT
        lock = np.where(mj == K_INT, c_lc, 0)
        d_pos = (yj - xa) % 360
        d_neg = (xa - yj) % 360
        pos_e, neg_e = ej == 1, ej == 2
        turned = np.where(pos_e, d_pos, d_neg)
        turned[turned == 0] = 360  # a full turn back to the same angle
        one = turned * c_td + lock  # one turn, before its change
        two = np.minimum(d_pos, d_neg) * c_td + lock + c_dc  # two turns, one change more
        dcp, dcn = pos_e * c_dc, neg_e * c_dc  # a change: positive after k = 2, negative k = 1
        turns = np.empty((3, len(xm)), dtype=np.int64)  # per previous direction k
        np.minimum(one, two, out=turns[0])
        np.minimum(one + dcn, two + dcp, out=turns[1])
        np.minimum(one + dcp, two + dcn, out=turns[2])
        ride_ok = (xm == A_INT) | (x_fixed & rides[i - 1])
        edge = np.minimum(np.where(x_fixed, turns, INF), np.where(ride_ok, lock + dcn, INF))
        edge[:, ej == 0] = INF
        hold = np.where(x_fixed & (d_pos == 0),
                        np.where((mj == K_INT) & (xm != K_INT), c_lc, 0), INF)
        cols = np.arange(len(xm))
        edge[ej, cols] = np.minimum(edge[ej, cols], hold)
        y_auto = mj == A_INT
        edge[:, y_auto] = INF
        edge[:, y_auto & (ej == 1)] = 0  # an autotrack: no degree, positive
        tot = np.where(edge < INF, xcost.T + edge, INF)  # (3, N)
        least = np.minimum.reduceat(tot.min(axis=0), xoff[:-1])
        assert (least == want).all(), "backtrack disagrees with the forward pass"
        # the first least in (direction, state) order within each joint's part
        local = cols - xoff[:-1][jx]
        rank = np.where(tot == least[jx], K3[:, None] * nx[jx] + local, len(xm) * 3)
        first = np.minimum.reduceat(rank.min(axis=0), xoff[:-1])
        e, y = np.divmod(first, nx)
    for s in seqs:
        s.reverse()
    return seqs


def backtrack(history: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
              stages: list[list[Target]], rides: list[bool], codec: PlanCodec
              ) -> list[Target]:
    """One least sequence of a joint from its forward pass (``edge_column`` back)."""
    y, e = divmod(int(history[-1][2].argmin()), 3)
    seq: list[Target] = []
    for i in range(len(stages), 0, -1):
        seq.append(stages[i - 1][y])
        xm, xa, xcost = history[i - 1]
        edge = edge_column(xm, xa, stages[i - 1][y], rides[i - 1], codec, e)  # (3, nx)
        tot = np.where(edge < INF, xcost.T + edge, INF)
        k, x = divmod(int(tot.argmin()), tot.shape[1])
        assert tot[k, x] == history[i][2][y, e], "backtrack disagrees with the forward pass"
        y, e = x, k
    seq.reverse()
    return seq

