"""The relaxed transition costs between one joint's states: no schedule, no other joint,
turns at least as cheap as any real way of moving (docs/optimizer.md, "Lower bounds").

Why: a shortest path per joint under these costs is a lower bound on that joint's part of the
plan tiers (``paths``); ``edge_column`` is one edge's costs, ``stage_costs_many`` a whole
stage's by per-angle transforms. Their reference forms (``edge_keys``, ``stage_costs``) are
in tests/solve/bounds_reference.py.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import A, K, Target
from sacoplan.model.vocabulary import ATTITUDE_HOLD
from sacoplan.optimize.keys import INF
from sacoplan.rules.preferences import PLAN_LEVELS
from sacoplan.rules.timing import AUTOTRACK_MIN_SECONDS
from sacoplan.solve.bounds.codec import A_INT, DIRS, K3, K_INT, NO_ANGLE, PlanCodec

RAMP = np.arange(720, dtype=np.int64)  # the circle unrolled twice
CH_POS = np.array([[0], [0], [1]], dtype=np.int64)  # _change(k, +1), k = 0, 1, 2
CH_NEG = np.array([[0], [1], [0]], dtype=np.int64)  # _change(k, -1)


def ride_possible(inst: Instance, configs: Sequence[Configuration], i: int) -> bool:
    """Whether a joint fixed at configuration i-1's start and fixed at configuration i's could
    autotrack in between (turning no degree): an autotrack starts only at 0, at a
    configuration start (the joint would then be judged autotracking) or inside an Attitude
    Hold, and lasts at least 90 minutes, within configuration i-1's earliest start and
    configuration i's latest start (or later, if configuration i is an Attitude Hold that
    lets it run on)."""
    prev, cur = configs[i - 1], configs[i]
    if prev.event.name.kind != ATTITUDE_HOLD:
        return False
    if cur.event.name.kind == ATTITUDE_HOLD:
        return True
    w_prev, w_cur = _window(inst, configs, i - 1), _window(inst, configs, i)
    if w_prev is None or w_cur is None:
        return True  # times not known: allow the ride (a weaker bound, still a bound)
    return w_cur[1] - w_prev[0] >= AUTOTRACK_MIN_SECONDS


def _first_of_event(configs: Sequence[Configuration], i: int) -> bool:
    return i == 0 or configs[i - 1].event is not configs[i].event


def _window(inst: Instance, configs: Sequence[Configuration], i: int
            ) -> tuple[int, int] | None:
    """(earliest, latest) start of configuration i in seconds; None when not known (an
    instance whose timeline windows do not list its events, as a cut horizon may)."""
    c = configs[i]
    if not _first_of_event(configs, i):
        return c.start_s, c.start_s
    k = _position(inst.timeline.events, c.event)
    if k is None or k >= len(inst.timeline.windows):
        return None
    if k == 0:
        return c.start_s, c.start_s
    lo, hi = inst.timeline.windows[k]
    h0 = inst.horizon_start
    return min(c.start_s, (lo - h0) * 60), max(c.start_s, (hi - h0) * 60)


_positions: list = [None, {}]  # [the events list last asked about, id(event) -> its index]


def _position(events: Sequence[object], event: object) -> int | None:
    """Index of ``event`` (by identity) in ``events``: a per-list table, checked on every use
    (a scan per configuration was quadratic in the horizon)."""
    if _positions[0] is not events:
        _positions[0], _positions[1] = events, {id(e): n for n, e in enumerate(events)}
    k = _positions[1].get(id(event))
    if k is not None and k < len(events) and events[k] is event:
        return k
    return next((n for n, e in enumerate(events) if e is event), None)


def edge_column(xm: np.ndarray, xa: np.ndarray, y: Target, ride: bool, codec: PlanCodec,
                e: int) -> np.ndarray:
    """``edge_keys(xm, xa, y, ride, codec)[:, :, e]``: the costs into ``y`` that end with
    direction index ``e``, (3 previous directions, nx), without the other two (a path's
    backtrack reads one column per stage)."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    nx = len(xm)
    my, ya = y
    if my == A:
        return np.full((3, nx), 0 if e == 1 else INF, dtype=np.int64)
    ya = NO_ANGLE if ya is None else ya
    x_fixed = xm != A_INT
    lock = c_lc if my == K else 0
    d_pos = (ya - xa) % 360
    hold = np.where(x_fixed & (d_pos == 0),
                    np.where((my == K) & (xm != K_INT), c_lc, 0), INF)
    out = np.full((3, nx), INF, dtype=np.int64)
    if e:
        sign = DIRS[e]
        d_neg = (xa - ya) % 360
        dist = d_pos if sign == 1 else d_neg
        circ = np.minimum(d_pos, d_neg)
        ch = CH_POS if sign == 1 else CH_NEG  # _change(k, e) per previous direction k
        ch_back = CH_NEG if sign == 1 else CH_POS  # _change(k, -e)
        turned = np.where(dist == 0, 360, dist)  # a full turn back to the same angle
        one = np.where(x_fixed, turned * c_td + ch * c_dc + lock, INF)
        two = np.where(x_fixed, circ * c_td + (ch_back + 1) * c_dc + lock, INF)
        ride_ok = (xm == A_INT) | (x_fixed & ride)
        rides = np.where(ride_ok, lock + (c_dc if e == 2 else 0), INF)
        out = np.minimum(np.minimum(one, two), rides)
    out[e] = np.minimum(out[e], hold)
    return out


def stage_costs_many(cost: np.ndarray, pm: np.ndarray, pa: np.ndarray, jx: np.ndarray,
                     ym: np.ndarray, ya: np.ndarray, jy: np.ndarray, joints: int,
                     ride: bool, codec: PlanCodec) -> np.ndarray:
    """``stage_costs`` of several joints' stages at once, their states stacked: ``jx``,
    ``jy`` the joint of each previous and next state (0 … ``joints`` - 1). The same numbers,
    element by element (a test checks them against ``stage_costs`` joint by joint): the
    stage is a few dozen numpy calls, and ten joints in one set of calls instead of ten
    cost less (a 52-week solve makes 25,000 joint stages). The turns skip ``stage_costs``'s
    masks and are read only at the next states, and the lock cost, the same in every term,
    is added after the minima: 0.18-0.19 -> 0.11-0.12 s for hard-1's 376 stages."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    big = INF
    ny = len(ym)
    new = np.empty((ny, 3), dtype=np.int64)
    fixed_prev = pm != A_INT
    y_fixed = ym != A_INT
    lock = np.where(ym == K_INT, c_lc, 0)
    b = np.where(y_fixed, ya, 0)
    auto = ~fixed_prev
    auto_prev = np.full((joints, 3), big, dtype=np.int64)
    if auto.any():
        np.minimum.at(auto_prev, jx[auto], cost[auto])
    g = np.full((joints, 2, 3, 360), big, dtype=np.int64)  # [joint, park / lock, k, angle]
    sel = np.flatnonzero(fixed_prev)
    if len(sel):
        js, mi, at = jx[sel], (pm[sel] == K_INT).astype(np.intp), pa[sel]
        slot = (js * 2 + mi) * 360 + at
        if len(slot) == 1 or bool((np.diff(slot) > 0).all()):  # distinct states
            g[js, mi, :, at] = cost[sel]
        else:
            for k in range(3):
                np.minimum.at(g[:, :, k, :], (js, mi, at), cost[sel, k])
    g_all = g.min(axis=1)  # (joints, 3, 360)
    g_least = g_all.min(axis=2)  # (joints, 3)
    with_auto = np.minimum(auto_prev, g_least)
    least = with_auto.min(axis=1)
    h = np.empty((joints, 6, 720), dtype=np.int64)  # rows 0-2 positive turns, 3-5 negative
    h[:, :3, :360] = g_all
    h[:, 3:, :360] = g_all[:, :, ::-1]
    h[:, :, 360:] = h[:, :, :360]
    if c_td < 1 << 52:  # every codec PlanCodec.build makes: big + 720·c_td fits an int64
        # without the masks, a no-way entry (big) that wins a running minimum comes out at
        # big + c_td or more, clipped to big; a finite key it beats would have come out
        # past big too: the same numbers (a test checks keys near big)
        acc = np.minimum.accumulate(h - RAMP * c_td, axis=2).reshape(-1)
        base = (jy * 6)[:, None] + K3  # (ny, 3) rows of h
        pos = acc.take(base * 720 + (359 + b)[:, None])  # turns[:, :3] at b
        pos += ((360 + b) * c_td)[:, None]
        np.minimum(pos, big, out=pos)
        neg = acc.take((base + 3) * 720 + (718 - b)[:, None])  # reversed circle at b
        neg += ((719 - b) * c_td)[:, None]
        np.minimum(neg, big, out=neg)
    else:
        ramp = RAMP * c_td
        shifted = np.where(h < big, h - ramp, big)
        run = np.minimum.accumulate(shifted, axis=2)[:, :, 359:719]  # strictly before b
        turns = np.minimum(np.where(run < big, run + ramp[360:], big), big)
        jc = jy[:, None]
        pos = turns[jc, K3, b[:, None]]
        neg = turns[:, 3:, ::-1][jc, K3, b[:, None]]
    gbase = ((jy * 6)[:, None] + K3) * 360 + b[:, None]  # (ny, 3) into g: parked; locked +1080
    gf = g.reshape(-1)
    park = gf.take(gbase)
    lk = gf.take(gbase + 1080)
    hold = np.minimum(park + lock[:, None], lk)  # keeps direction k
    circ = np.minimum(np.minimum(pos, neg), np.minimum(park, lk))
    least_auto = with_auto if ride else auto_prev
    rides = least_auto.min(axis=1)[jy] + lock
    p0, p1, p2 = pos[:, 0], pos[:, 1], pos[:, 2]
    n0, n1, n2 = neg[:, 0], neg[:, 1], neg[:, 2]
    c0, c1, c2 = circ[:, 0], circ[:, 1], circ[:, 2]
    # CH_POS, CH_NEG written out, the lock cost (the same in every term) after the minima
    one = np.minimum(np.minimum(np.minimum(p0, p1), p2 + c_dc),
                     np.minimum(np.minimum(c0, c2), c1 + c_dc) + c_dc) + lock
    two = np.minimum(np.minimum(np.minimum(n0, n2), n1 + c_dc),
                     np.minimum(np.minimum(c0, c1), c2 + c_dc) + c_dc) + lock
    new[:, 0] = hold[:, 0]
    new[:, 1] = np.minimum(np.minimum(one, rides), hold[:, 1])
    new[:, 2] = np.minimum(np.minimum(two, rides + c_dc), hold[:, 2])
    auto_y = ~y_fixed
    if auto_y.any():
        new[auto_y, 0] = big
        new[auto_y, 1] = least[jy[auto_y]]  # any previous state, then an autotrack
        new[auto_y, 2] = big
    return np.minimum(new, big, out=new)
