"""Lower bounds on every score tier of a whole-horizon plan, and the gap of a plan to them.

Why: the solver's optimality is exact per configuration, but a horizon plan chains states
through schedules; a bound says how far from the optimum a plan can be, and where it meets
the plan's value, that tier is proven optimal. The argument is in docs/optimizer.md
("Lower bounds"); in short:

- configuration tiers: every side of every configuration scores at least its exact optimum
  (``optimize_side``), and lexicographic order is compatible with addition, so the sum of the
  optima bounds the configuration tiers lexicographically; when a plan meets it on every
  configuration tier, each of its side states is one of the optimal ones;
- plan tiers (direction changes, turn distance, lock cycles), given that: each joint's own
  sequence of planned states is drawn from the projection of the optimal side states onto that
  joint, so a shortest path per joint over those projections, with a relaxed transition cost
  (no schedule, no other joint, turns at least as cheap as any real way of moving), is a lower
  bound on that joint's part; the joints' parts add up.

The per-joint shortest paths are also what the solver uses to propose candidate states that
are aware of turn distance and direction (``guides``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import MODE_CODE, A, K, P, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import ATTITUDE_HOLD, SIDES
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.optimize.side import SideOptimum, array_cells, optimize_side, state_of
from sacoplan.rules.colours import required_fixed_modes
from sacoplan.rules.preferences import CONFIG_LEVELS, PLAN_LEVELS, Preferences
from sacoplan.rules.timing import AUTOTRACK_MIN_SECONDS
from sacoplan.solve.evaluate import side_levels

OptimumFn = Callable[[Configuration, str], SideOptimum]
NO_ANGLE = -1


@dataclass(frozen=True)
class TierBound:
    """One tier of a plan against its lower bound (``bound`` None: no valid bound known)."""

    tier: str
    value: int
    bound: int | None
    optimal: bool  # value meets the bound on this tier and on every tier above

    @property
    def gap(self) -> int | None:
        """Value minus bound: how far the plan may be from optimal on this tier."""
        return None if self.bound is None else self.value - self.bound

    def as_dict(self) -> dict:
        """The JSON form plan.json writes."""
        return {"tier": self.tier, "value": self.value, "bound": self.bound, "gap": self.gap,
                "optimal": self.optimal}


# ---------------------------------------------------------------- projections of the optima

def side_projections(opt: SideOptimum) -> list[list[Target]]:
    """For the SARJ and each BGA of the side, the states it holds in some optimal side state,
    plus, for each parked angle, the lock at that angle (a lock held through neighbouring
    configurations where it is not required scores as Park, docs/preferences.md). In layout
    order, which is ``_with_locks``'s (autotrack, park, lock, by angle): read off masks over
    the layout (``side_projections_by_lists`` is the reference)."""
    n = opt.n
    optimal = opt.side_keys == opt.key
    masks = np.concatenate([optimal[None], opt.optimal_options_all(np.flatnonzero(optimal))])
    masks[:, n + 1:] |= masks[:, 1:n + 1]  # the lock at each parked angle
    every = _layout_states(n)
    return [[every[i] for i in row] for row in
            (np.flatnonzero(mask).tolist() for mask in masks)]


def side_projections_by_lists(opt: SideOptimum) -> list[list[Target]]:
    """``side_projections`` one BGA at a time, through lists of states and ``_with_locks``."""
    n = opt.n
    sarj = np.flatnonzero(opt.side_keys == opt.key)
    out = [_with_locks([state_of(int(s), n) for s in sarj])]
    for i in range(len(opt.tables)):
        cols = np.flatnonzero(opt.optimal_options(i, sarj))
        out.append(_with_locks([state_of(int(c), n) for c in cols]))
    return out


@lru_cache(maxsize=8)
def _layout_states(n: int) -> tuple[Target, ...]:
    """``state_of`` of every layout index."""
    return tuple(state_of(i, n) for i in range(2 * n + 1))


def _with_locks(states: list[Target]) -> list[Target]:
    have = set(states)
    extra = [Target(K, a) for m, a in states if m == P and Target(K, a) not in have]
    return sorted(have | set(extra), key=lambda s: (s[0], -1 if s[1] is None else s[1]))


# ---------------------------------------------------------------- per-joint relaxation

@dataclass(frozen=True)
class PlanCodec:
    """Plan tiers of a Preferences as one int64 (mixed radix), like ``optimize.keys``."""

    tiers: tuple[int, ...]  # indices into prefs.tiers
    radices: tuple[int, ...]
    places: tuple[int, ...]
    coef: dict[str, int]

    @classmethod
    def build(cls, prefs: Preferences, tiers: list[int], configs: int) -> PlanCodec | None:
        """None when the keys would not fit an int64 (then no plan-tier bound is given)."""
        top = {"direction-changes": 2 * configs, "turn-distance": 360 * configs,
               "lock-cycles": configs}
        radices = [sum(w * top[name] for name, w in prefs.tiers[t]) + 1 for t in tiers]
        places = [1] * len(tiers)
        total = 1
        for i in range(len(tiers) - 1, -1, -1):
            places[i] = total
            total *= radices[i]
        if total >= 1 << 61:
            return None
        coef = {name: sum(w * places[i] for i, t in enumerate(tiers)
                          for nm, w in prefs.tiers[t] if nm == name) for name in PLAN_LEVELS}
        return cls(tuple(tiers), tuple(radices), tuple(places), coef)

    def decode(self, key: int) -> list[int]:
        """The tier values a key stands for."""
        return [(int(key) // p) % r for p, r in zip(self.places, self.radices, strict=True)]


DIRS = (0, 1, -1)  # index 0: no motion yet, 1: last motion positive, 2: negative
# the modes as plain ints for numpy: comparing arrays with the IntEnum members made numpy
# look attributes up on them, call after call (a sixth of the per-joint paths' time)
_A, _P, _K = int(A), int(P), int(K)
_RAMP = np.arange(720, dtype=np.int64)  # the circle unrolled twice
_CH_POS = np.array([[0], [0], [1]], dtype=np.int64)  # _change(k, +1), k = 0, 1, 2
_CH_NEG = np.array([[0], [1], [0]], dtype=np.int64)  # _change(k, -1)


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


def _change(k: int, e: int) -> int:
    """1 when a turn the ``e`` way counts as a direction change after last direction k."""
    return int(DIRS[k] != 0 and DIRS[k] != e)


def _arrays(states: list[Target]) -> tuple[np.ndarray, np.ndarray]:
    mode = np.array([m for m, _ in states], dtype=np.int64)
    ang = np.array([NO_ANGLE if a is None else a for _, a in states], dtype=np.int64)
    return mode, ang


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
    x_fixed = xm != _A
    lock = c_lc if my == K else 0
    if my == A:
        out[:, :, 1] = 0  # autotrack starts (or goes on): positive motion, no degree
        return out
    ride_ok = (xm == _A) | (x_fixed & ride)
    d_pos = (ya - xa) % 360
    d_neg = (xa - ya) % 360
    circ = np.minimum(d_pos, d_neg)
    for k in range(3):
        hold = x_fixed & (d_pos == 0)
        hk = np.where(hold, np.where((my == K) & (xm != _K), c_lc, 0), INF)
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
    x_fixed = xm != _A
    lock = c_lc if my == K else 0
    d_pos = (ya - xa) % 360
    hold = np.where(x_fixed & (d_pos == 0),
                    np.where((my == K) & (xm != _K), c_lc, 0), INF)
    out = np.full((3, nx), INF, dtype=np.int64)
    if e:
        sign = DIRS[e]
        d_neg = (xa - ya) % 360
        dist = d_pos if sign == 1 else d_neg
        circ = np.minimum(d_pos, d_neg)
        ch = _CH_POS if sign == 1 else _CH_NEG  # _change(k, e) per previous direction k
        ch_back = _CH_NEG if sign == 1 else _CH_POS  # _change(k, -e)
        turned = np.where(dist == 0, 360, dist)  # a full turn back to the same angle
        one = np.where(x_fixed, turned * c_td + ch * c_dc + lock, INF)
        two = np.where(x_fixed, circ * c_td + (ch_back + 1) * c_dc + lock, INF)
        ride_ok = (xm == _A) | (x_fixed & ride)
        rides = np.where(ride_ok, lock + (c_dc if e == 2 else 0), INF)
        out = np.minimum(np.minimum(one, two), rides)
    out[e] = np.minimum(out[e], hold)
    return out


def _stage_costs(cost: np.ndarray, pm: np.ndarray, pa: np.ndarray, ym: np.ndarray,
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
    fixed_prev = pm != _A
    y_fixed = ym != _A
    lock = np.where(ym == _K, c_lc, 0)
    b = np.where(y_fixed, ya, 0)
    auto = ~fixed_prev
    auto_prev = cost[auto].min(axis=0) if auto.any() else np.full(3, big)
    new[~y_fixed, 1] = cost.min()  # any previous state, then an autotrack
    g = np.full((2, 3, 360), big, dtype=np.int64)  # [park / lock, direction k, angle]
    for mi, m in enumerate((_P, _K)):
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
    ramp = _RAMP * c_td
    shifted = np.where(h < big, h - ramp, big)
    run = np.minimum.accumulate(shifted, axis=1)[:, 359:719]  # strictly before b
    turns = np.minimum(np.where(run < big, run + ramp[360:], big), big)
    pos = turns[:3][:, b]
    neg = turns[3:, ::-1][:, b]
    hold = np.minimum(g[0][:, b] + lock, g[1][:, b])  # (3, ny): keeps direction k
    circ = np.minimum(np.minimum(pos, neg), g_all[:, b])  # two turns: at least the shorter
    rides = (np.minimum(auto_prev, g_all.min(axis=1) if ride else big)[:, None]
             + lock).min(axis=0)
    one = (np.concatenate([pos + _CH_POS * c_dc, circ + (_CH_NEG + 1) * c_dc])
           + lock).min(axis=0)
    two = (np.concatenate([neg + _CH_NEG * c_dc, circ + (_CH_POS + 1) * c_dc])
           + lock).min(axis=0)
    # keys at or past INF stand for "no way": the final minimum clips them
    for ke, m in ((0, hold[0]),
                  (1, np.minimum(np.minimum(one, rides), hold[1])),
                  (2, np.minimum(np.minimum(two, rides + c_dc), hold[2]))):
        new[:, ke] = np.minimum(new[:, ke], np.where(y_fixed, m, big))
    return np.minimum(new, big)


_K3 = np.arange(3)


def _stage_costs_many(cost: np.ndarray, pm: np.ndarray, pa: np.ndarray, jx: np.ndarray,
                      ym: np.ndarray, ya: np.ndarray, jy: np.ndarray, joints: int,
                      ride: bool, codec: PlanCodec) -> np.ndarray:
    """``_stage_costs`` of several joints' stages at once, their states stacked: ``jx``,
    ``jy`` the joint of each previous and next state (0 … ``joints`` - 1). The same numbers,
    element by element (a test checks them against ``_stage_costs`` joint by joint): the
    stage is a few dozen numpy calls, and ten joints in one set of calls instead of ten
    cost less (a 52-week solve makes 25,000 joint stages). The turns skip ``_stage_costs``'s
    masks and are read only at the next states, and the lock cost, the same in every term,
    is added after the minima: 0.18-0.19 -> 0.11-0.12 s for hard-1's 376 stages."""
    c_dc, c_td, c_lc = (codec.coef[n] for n in PLAN_LEVELS)
    big = INF
    ny = len(ym)
    new = np.empty((ny, 3), dtype=np.int64)
    fixed_prev = pm != _A
    y_fixed = ym != _A
    lock = np.where(ym == _K, c_lc, 0)
    b = np.where(y_fixed, ya, 0)
    auto = ~fixed_prev
    auto_prev = np.full((joints, 3), big, dtype=np.int64)
    if auto.any():
        np.minimum.at(auto_prev, jx[auto], cost[auto])
    g = np.full((joints, 2, 3, 360), big, dtype=np.int64)  # [joint, park / lock, k, angle]
    sel = np.flatnonzero(fixed_prev)
    if len(sel):
        js, mi, at = jx[sel], (pm[sel] == _K).astype(np.intp), pa[sel]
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
        acc = np.minimum.accumulate(h - _RAMP * c_td, axis=2).reshape(-1)
        base = (jy * 6)[:, None] + _K3  # (ny, 3) rows of h
        pos = acc.take(base * 720 + (359 + b)[:, None])  # turns[:, :3] at b
        pos += ((360 + b) * c_td)[:, None]
        np.minimum(pos, big, out=pos)
        neg = acc.take((base + 3) * 720 + (718 - b)[:, None])  # reversed circle at b
        neg += ((719 - b) * c_td)[:, None]
        np.minimum(neg, big, out=neg)
    else:
        ramp = _RAMP * c_td
        shifted = np.where(h < big, h - ramp, big)
        run = np.minimum.accumulate(shifted, axis=2)[:, :, 359:719]  # strictly before b
        turns = np.minimum(np.where(run < big, run + ramp[360:], big), big)
        jc = jy[:, None]
        pos = turns[jc, _K3, b[:, None]]
        neg = turns[:, 3:, ::-1][jc, _K3, b[:, None]]
    gbase = ((jy * 6)[:, None] + _K3) * 360 + b[:, None]  # (ny, 3) into g: parked; locked +1080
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
    # _CH_POS, _CH_NEG written out, the lock cost (the same in every term) after the minima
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


def joint_paths(initials: list[Target], stages: list[list[list[Target]]], rides: list[bool],
                codec: PlanCodec) -> list[tuple[int, Callable[[], list[Target]]]]:
    """``joint_path`` of several joints over the same configurations, the forward passes
    in step (``_stage_costs_many``): per joint its least key and a function giving one
    least sequence (the backtracks, run only when asked: all joints' in step when every
    joint has one, ``_backtrack_many``, else joint by joint)."""
    joints = len(initials)
    pm, pa = _arrays(initials)
    every = np.arange(joints)
    jx = every
    cost = np.full((joints, 3), INF, dtype=np.int64)
    cost[every, [1 if m == A else 0 for m, _ in initials]] = 0
    history = [(pm, pa, cost, np.arange(joints + 1), jx)]
    for i in range(len(stages[0]) if stages else 0):
        row = [st[i] for st in stages]
        ym, ya = _arrays([x for r in row for x in r])
        sizes = [len(r) for r in row]
        jy = np.repeat(every, sizes)
        cost = _stage_costs_many(cost, pm, pa, jx, ym, ya, jy, joints, rides[i], codec)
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
                return _backtrack(own(j), stages[j], rides, codec)
            if not memo:
                memo.append(_backtrack_many(history, stages, rides, codec))
            return list(memo[0][j])
        return path

    return [(best, path_of(j, best)) for j, best in enumerate(bests)]


def _backtrack_many(history: Sequence[tuple[np.ndarray, ...]],
                    stages: list[list[list[Target]]], rides: list[bool], codec: PlanCodec
                    ) -> list[list[Target]]:
    """``_backtrack`` of every joint of ``joint_paths`` at once (each has a least key below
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
        x_fixed = xm != _A
        lock = np.where(mj == _K, c_lc, 0)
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
        ride_ok = (xm == _A) | (x_fixed & rides[i - 1])
        edge = np.minimum(np.where(x_fixed, turns, INF), np.where(ride_ok, lock + dcn, INF))
        edge[:, ej == 0] = INF
        hold = np.where(x_fixed & (d_pos == 0), np.where((mj == _K) & (xm != _K), c_lc, 0), INF)
        cols = np.arange(len(xm))
        edge[ej, cols] = np.minimum(edge[ej, cols], hold)
        y_auto = mj == _A
        edge[:, y_auto] = INF
        edge[:, y_auto & (ej == 1)] = 0  # an autotrack: no degree, positive
        tot = np.where(edge < INF, xcost.T + edge, INF)  # (3, N)
        least = np.minimum.reduceat(tot.min(axis=0), xoff[:-1])
        assert (least == want).all(), "backtrack disagrees with the forward pass"
        # the first least in (direction, state) order within each joint's part
        local = cols - xoff[:-1][jx]
        rank = np.where(tot == least[jx], _K3[:, None] * nx[jx] + local, len(xm) * 3)
        first = np.minimum.reduceat(rank.min(axis=0), xoff[:-1])
        e, y = np.divmod(first, nx)
    for s in seqs:
        s.reverse()
    return seqs


def _backtrack(history: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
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


def joint_path(initial: Target, stages: list[list[Target]], rides: list[bool],
               codec: PlanCodec, *, path: bool = True) -> tuple[int, list[Target]]:
    """Least plan-tier key of one joint over sequences x_0 = ``initial``, x_i ∈ stages[i-1],
    with the relaxed transition costs of ``edge_keys``, and one least sequence.

    ``rides[i-1]``: an autotrack may run between stage i-1 and stage i (``ride_possible``).
    Forward by per-angle running minima (linear in the angles), back by ``edge_keys``.
    One joint at a time: the reference for ``joint_paths``, which the bounds use.
    """
    pm, pa = _arrays([initial])
    cost = np.full((1, 3), INF, dtype=np.int64)
    cost[0, 1 if initial[0] == A else 0] = 0
    history = [(pm, pa, cost)]
    for stage, ride in zip(stages, rides, strict=True):
        ym, ya = _arrays(stage)
        cost = _stage_costs(cost, pm, pa, ym, ya, ride, codec)
        pm, pa = ym, ya
        history.append((pm, pa, cost))
    best = int(cost.min())
    if best >= INF or not path:
        return best, []
    return best, _backtrack(history, stages, rides, codec)


# ---------------------------------------------------------------- the bounds of an instance

@dataclass
class HorizonBounds:
    """What the bounds of one instance need, computed once: the optima, their projections,
    and the per-joint paths for the lexicographic plan tiers."""

    prefs: Preferences
    config_levels: dict[str, int]  # Σ over configurations and sides of the optimum's levels
    plan_tiers: list[int]  # tiers made of plan levels only, when all config tiers precede
    plan_bound: list[int] | None  # lexicographic per-joint bound on those tiers (summed)
    guides: dict[str, list[Target]]  # joint -> a least relaxed state per configuration
    _stages: dict[str, list[list[Target]]]
    _rides: list[bool]
    _initial: dict[str, Target]
    _single: dict[int, int]
    _optimum: OptimumFn
    _inst: Instance
    config_extra: tuple[int, ...] | None = None  # raise of the configuration bound (tighten)
    _lazy_sides: tuple[str, ...] = ()  # sides whose ``_stages`` are recomputed when asked

    def stages(self) -> dict[str, list[list[Target]]]:
        """Each joint's projections per configuration from configuration 1 on (the sides
        computed in another process recomputed here, on the first call)."""
        if self._lazy_sides:
            have = dict(self._stages)
            for side in self._lazy_sides:
                have.update({j: s[1:] for j, s in
                             side_stages(self._inst, self._optimum, side)[1].items()})
            self._stages.clear()
            for j in [j for side in SIDES for j in (sarj_of(side), *side_bgas(side))]:
                if j in have:
                    self._stages[j] = have[j]
            self._lazy_sides = ()
        return self._stages

    def evaluate(self, score: tuple[int, ...] | list[int]) -> list[TierBound]:
        """Each tier of a plan's score against its bound, in preference order."""
        prefs = self.prefs
        names = prefs.tier_names()
        cfg_part = prefs.score({k: v for k, v in self.config_levels.items()
                                if k in CONFIG_LEVELS})
        if self.config_extra:
            cfg_part = tuple(a + b for a, b in zip(cfg_part, self.config_extra, strict=True))
        out: list[TierBound] = []
        tight = True
        config_tight = True
        for t, (tier, value) in enumerate(zip(prefs.tiers, score, strict=True)):
            has_cfg = any(n in CONFIG_LEVELS for n, _ in tier)
            if t in self.plan_tiers:
                j = self.plan_tiers.index(t)
                if not config_tight:
                    bound = 0  # the plan's states need not be optimal ones: no path bound
                elif tight and self.plan_bound is not None:
                    bound = self.plan_bound[j]
                else:
                    bound = self._single_plan_tier(t)
            elif tight or not has_cfg:
                bound = cfg_part[t]  # plan levels in a mixed tier counted 0
            else:
                bound = self._single_config_tier(t)
            tight = tight and value == bound
            if has_cfg:
                config_tight = config_tight and value == bound
            out.append(TierBound(names[t], int(value), bound, tight))
        return out

    def _single_config_tier(self, t: int) -> int:
        """Σ over configurations of the least config part of tier t alone (valid whatever
        the tiers above do). ``evaluate`` asks this for every tier with configuration levels
        after the first one the plan misses, so they are computed together, in one pass
        over the side optima sharing each array's cells (``array_cells``)."""
        if t not in self._single:
            later = [u for u in range(t, len(self.prefs.tiers)) if u not in self._single
                     and u not in self.plan_tiers
                     and any(n in CONFIG_LEVELS for n, _ in self.prefs.tiers[u])]
            if t not in later:
                later.insert(0, t)
            ones = [Preferences(tiers=(self.prefs.tiers[u],)) for u in later]
            codecs = [KeyCodec.build(one) for one in ones]
            memo: dict[int, list[int]] = {}
            totals = [0] * len(later)
            for cfg in self._inst.configurations:
                for side in SIDES:
                    opt = self._optimum(cfg, side)
                    hit = memo.get(id(opt))
                    if hit is None:
                        cells = [array_cells(x) for x in opt.tables]
                        hit = memo[id(opt)] = [
                            optimize_side(opt.tables, opt.contingency, one, codec=codec,
                                          names=opt.names, side=side, cells=cells).score[0]
                            for one, codec in zip(ones, codecs, strict=True)]
                    totals = [a + b for a, b in zip(totals, hit, strict=True)]
            for u, total in zip(later, totals, strict=True):
                self._single[u] = total
        return int(self._single[t])

    def _single_plan_tier(self, t: int) -> int:
        key = -1 - t
        if key not in self._single:
            codec = PlanCodec.build(self.prefs, [t], len(self._inst.configurations))
            if codec is None:
                self._single[key] = 0
            else:
                stages = self.stages()
                names = list(stages)
                total = 0
                for k, _ in joint_paths([self._initial[j] for j in names],
                                        [stages[j] for j in names], self._rides, codec):
                    total += codec.decode(k)[0] if k < INF else 0
                self._single[key] = total
        return int(self._single[key] or 0)


def initial_levels(inst: Instance, cfg: Configuration, side: str) -> dict[str, int] | None:
    """Configuration levels of the initial state in the first configuration, which every
    plan holds there (judged at time 0); a lock the loads rules do not require counts as Park
    (it may be held on). None if the initial state breaks a rule there."""
    joints = [sarj_of(side), *side_bgas(side)]
    targets = []
    for j in joints:
        s = inst.initial_state[j]
        m = MODE_CODE[s.mode]
        targets.append(Target(m, None if m == A else s.angle))
    levels = side_levels(inst, cfg, side, targets)
    if levels is None:
        return None
    sarj = targets[0]
    required = set()
    for i, (array, bga) in enumerate(zip(SIDES[side], targets[1:], strict=True)):
        if sarj.mode != A and bga.mode != A:
            assert sarj.angle is not None and bga.angle is not None  # fixed: an angle
            need_s, need_b = required_fixed_modes(inst.array_tables(cfg, array).L,
                                                  sarj.angle, bga.angle)
            if need_s == K:
                required.add(0)
            if need_b == K:
                required.add(1 + i)
    for i, t in enumerate(targets):
        if t.mode == K and i not in required:
            levels["mode"] -= 1
    return levels


@dataclass(frozen=True)
class SideBounds:
    """One side's part of the bounds (``side_bounds``): the two sides share nothing but the
    instance, so each can be computed where that side is planned (``solve.split``)."""

    side: str
    config_levels: dict[str, int]  # Σ over configurations of this side's optimum's levels
    plan_bound: list[int] | None  # Σ over its joints; None: a joint has no path (or no codec)
    complete: bool  # every joint has a path (False: ``guides`` stops before the first without)
    guides: dict[str, list[Target]]
    stages: dict[str, list[list[Target]]] | None  # None: not carried (``HorizonBounds.stages``)


@dataclass(frozen=True)
class _PlanSetup:
    initial: dict[str, Target]
    rides: list[bool]
    plan_tiers: list[int]
    codec: PlanCodec | None


def _plan_setup(inst: Instance, prefs: Preferences) -> _PlanSetup:
    configs = inst.configurations
    initial = {j: Target(MODE_CODE[s.mode], None if MODE_CODE[s.mode] == A else s.angle)
               for j, s in inst.initial_state.items()}
    rides = [ride_possible(inst, configs, i) for i in range(1, len(configs))]
    cfg_idx = [t for t, tier in enumerate(prefs.tiers) if any(n in CONFIG_LEVELS
                                                              for n, _ in tier)]
    plan_idx = [t for t, tier in enumerate(prefs.tiers) if any(n in PLAN_LEVELS
                                                               for n, _ in tier)]
    ordered = not cfg_idx or not plan_idx or max(cfg_idx) < min(plan_idx)
    plan_tiers = plan_idx if ordered else []
    codec = PlanCodec.build(prefs, plan_tiers, len(configs)) if plan_tiers else None
    return _PlanSetup(initial, rides, plan_tiers, codec)


def side_stages(inst: Instance, optimum: OptimumFn, side: str
                ) -> tuple[dict[str, int], dict[str, list[list[Target]]]]:
    """The side's configuration levels (Σ of its optima; the initial state's in configuration
    0) and each of its joints' projections per configuration. Raises the optimizer's
    PlanningError where a configuration has no legal state on this side."""
    levels = dict.fromkeys(CONFIG_LEVELS, 0)
    joints = [sarj_of(side), *side_bgas(side)]
    stages: dict[str, list[list[Target]]] = {j: [] for j in joints}
    memo: dict[int, list[list[Target]]] = {}
    for ci, cfg in enumerate(inst.configurations):
        opt = optimum(cfg, side)
        if opt.infeasible is not None:
            raise PlanningError(opt.infeasible.message())
        first = initial_levels(inst, cfg, side) if ci == 0 else None
        for k, v in (first or opt.levels).items():
            levels[k] += v
        proj = memo.get(id(opt))
        if proj is None:
            proj = memo[id(opt)] = side_projections(opt)
        for j, states in zip(joints, proj, strict=True):
            stages[j].append(states)
    return levels, stages


def side_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn, side: str, *,
                keep_stages: bool = True, setup: _PlanSetup | None = None) -> SideBounds:
    """One side's part of ``horizon_bounds``. ``keep_stages``: keep the projections (a
    megabyte for four weeks; a process that sends the part elsewhere leaves them out, and
    ``HorizonBounds.stages`` recomputes them should a bound need them). ``setup``: the
    instance's ``_plan_setup``, when the caller has it."""
    setup = setup or _plan_setup(inst, prefs)
    levels, stages = side_stages(inst, optimum, side)
    later = {j: s[1:] for j, s in stages.items()}  # configuration 0 holds the initial state
    guides: dict[str, list[Target]] = {}
    plan_bound = None
    complete = True
    codec = setup.codec
    if codec is not None:
        plan_bound = [0] * len(setup.plan_tiers)
        names = list(later)
        paths = joint_paths([setup.initial[j] for j in names], [later[j] for j in names],
                            setup.rides, codec)
        for j, (k, path_of) in zip(names, paths, strict=True):
            if k >= INF:
                plan_bound = None  # no sequence of optimal states at all: no plan meets the
                complete = False  # configuration bound, and its tiers are judged without it
                break
            guides[j] = [setup.initial[j], *path_of()]
            plan_bound = [a + b for a, b in zip(plan_bound, codec.decode(k), strict=True)]
    return SideBounds(side, levels, plan_bound, complete, guides,
                      later if keep_stages else None)


def combine_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn,
                   parts: list[SideBounds], setup: _PlanSetup | None = None) -> HorizonBounds:
    """The bounds of ``inst`` from its sides' parts (in ``SIDES`` order). The guides stop at
    the first joint without a path, as one pass over every joint would."""
    setup = setup or _plan_setup(inst, prefs)
    levels = dict.fromkeys(CONFIG_LEVELS, 0)
    guides: dict[str, list[Target]] = {}
    plan_bound: list[int] | None = [0] * len(setup.plan_tiers) if setup.codec else None
    complete = True
    stages: dict[str, list[list[Target]]] = {}
    lazy = []
    for part in parts:
        for k, v in part.config_levels.items():
            levels[k] += v
        if complete:
            guides.update(part.guides)
            complete = part.complete
        if plan_bound is not None:
            plan_bound = (None if part.plan_bound is None else
                          [a + b for a, b in zip(plan_bound, part.plan_bound, strict=True)])
        if part.stages is None:
            lazy.append(part.side)
        else:
            stages.update(part.stages)
    return HorizonBounds(prefs=prefs, config_levels=levels, plan_tiers=setup.plan_tiers,
                         plan_bound=plan_bound, guides=guides, _stages=stages,
                         _rides=setup.rides, _initial=setup.initial, _single={},
                         _optimum=optimum, _inst=inst, _lazy_sides=tuple(lazy))


def horizon_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn) -> HorizonBounds:
    """Bounds of ``inst`` under ``prefs``; ``optimum(cfg, side)`` gives each side's exact
    optimum (the candidate function's memoised one). Raises the optimizer's PlanningError
    where a configuration has no legal state (the first such, in configuration order)."""
    for cfg in inst.configurations:
        for side in SIDES:
            opt = optimum(cfg, side)
            if opt.infeasible is not None:
                raise PlanningError(opt.infeasible.message())
    setup = _plan_setup(inst, prefs)
    return combine_bounds(inst, prefs, optimum,
                          [side_bounds(inst, prefs, optimum, side, setup=setup)
                           for side in SIDES], setup)


def bounds_text(bounds: list[TierBound]) -> list[str]:
    """The summary's lines: per tier value, bound, gap, and "optimal" where they meet."""
    lines = ["bounds     (lower bound per tier given the tiers above, docs/optimizer.md)",
             f"  {'tier':<40} {'value':>8} {'bound':>8} {'gap':>8}"]
    for b in bounds:
        bound = "-" if b.bound is None else str(b.bound)
        gap = "-" if b.gap is None else str(b.gap)
        lines.append(f"  {b.tier:<40} {b.value:>8} {bound:>8} {gap:>8}"
                     + ("  optimal" if b.optimal else ""))
    return lines
