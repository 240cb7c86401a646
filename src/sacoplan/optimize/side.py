"""The exact best state of one side (one SARJ, its four BGAs and arrays) in one configuration.

Why a decomposition: a side has 360⁵ orientations × 3⁵ modes, far too many to enumerate. Once
the SARJ's mode and angle are fixed, every array's colour and legality depends only on its own
BGA, so each BGA is optimised on its own and the four minima add up (the score order is
compatible with addition, see ``keys``). The exact optimum is then the best over the 2n + 1
SARJ states (autotrack, park at α, lock at α) of the SARJ mode cost plus four per-BGA minima —
a few numpy reductions over n × n arrays, no Python loop over angles.

States are indexed in the one layout of ``layout`` (autotrack, then park, then lock, by
angle: index order is also the tie order); an array's cells are read as ``codes``, ties broken
by ``distance`` from the current angles (``ties``), memos kept in a ``memo.SideMemo``.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from sacoplan.errors import PlanningError
from sacoplan.model.joints import K as LOCK
from sacoplan.model.joints import P as PARK
from sacoplan.model.joints import Target
from sacoplan.optimize.codes import (
    ILLEGAL,
    NEEDS_LOCK,
    NO_CODE,
    ArrayCells,
    ArrayData,
    array_cells,
    colour_levels,
    colours_of,
    side_arrays,
)
from sacoplan.optimize.distance import FAR, layout_distance, layout_distances, ring_distances
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.optimize.layout import (
    Current,
    ModeKeys,
    format_state,
    sarj_costs,
    state_index,
    state_of,
)
from sacoplan.optimize.memo import SideMemo
from sacoplan.optimize.report import SideInfeasibility, diagnose_side
from sacoplan.optimize.ties import tie_masks
from sacoplan.rules.colours import ArrayTables
from sacoplan.rules.preferences import CONFIG_LEVELS, MODE_COST, Preferences

# the names callers import from here (the layout, the cells' codes)
__all__ = [
    "ILLEGAL", "NEEDS_LOCK", "ArrayCells", "Current", "ModeKeys", "SideChoice", "SideOptimum",
    "array_cells", "format_state", "optimize_side", "state_index", "state_of",
]


@dataclass(frozen=True)
class SideChoice:
    """A concrete side state: the SARJ's and each BGA's (mode, angle), with its score."""

    sarj: Target
    bgas: tuple[Target, ...]  # the four arrays in side order
    colours: tuple[tuple[int, int, int, int], ...]  # (P, L, S, E) read for each array
    levels: dict[str, int]
    score: tuple[int, ...]
    key: int
    distance: int  # angular distance (in table steps) from the current angles: the tie-break

    def describe(self, names: Sequence[str] | None = None) -> str:
        """The choice in words, for summaries and messages."""
        names = names or [f"array{i + 1}" for i in range(len(self.bgas))]
        bgas = ", ".join(f"{nm} {format_state(b)}" for nm, b in zip(names, self.bgas,
                                                                    strict=True))
        return f"SARJ {format_state(self.sarj)}; {bgas}; score {self.score}"




_ROWS = np.arange(8)[:, None]  # row indices of the BGAs' option rows



@dataclass(frozen=True)
class SideOptimum:
    """The exact optimum of one side, and everything needed to pick among its optima.

    ``side_keys[s]``: best key of the whole side with the SARJ in state ``s`` (layout index),
    ``INF`` where no legal side state has that SARJ state. ``best_bga[i, s]``: the same for
    array ``i`` alone (its BGA's best option under SARJ state ``s``, BGA mode cost included).
    """

    n: int
    contingency: bool
    prefs: Preferences
    codec: KeyCodec
    tables: list[ArrayTables]
    names: tuple[str, ...]
    side: str | None
    best_bga: np.ndarray  # (4, 2n+1)
    side_keys: np.ndarray  # (2n+1,)
    key: int  # best key (INF when infeasible)
    infeasible: SideInfeasibility | None
    _arrays: list[ArrayData] = field(repr=False)
    # the four arrays' ff_code as one (4, n, n) block (each array's is a view of it), their
    # bga_latch (4, n) and fa (4, n): ``_fixed_ties`` judges the four BGAs in one pass
    _codes: np.ndarray = field(repr=False)
    _latch: np.ndarray = field(repr=False)
    _fa: np.ndarray = field(repr=False)
    _memo: SideMemo = field(default_factory=SideMemo, repr=False)  # see ``memo``

    # --- the optimum -------------------------------------------------------------------
    @property
    def feasible(self) -> bool:
        """Has the side a legal state at all?"""
        return self.infeasible is None

    @cached_property
    def best(self) -> SideChoice:
        """The optimum with ties broken towards angle 0 (``choose`` to break them otherwise)."""
        return self.choose()

    @property
    def score(self) -> tuple[int, ...]:
        """The score of the optimum."""
        return self.best.score

    @property
    def levels(self) -> dict[str, int]:
        """The preference levels of the optimum."""
        return self.best.levels

    # --- keys for a solver -------------------------------------------------------------
    @property
    def sarj_keys(self) -> ModeKeys:
        """Best side key for each SARJ state (autotrack: one value)."""
        return ModeKeys.from_layout(self.side_keys, self.n)

    def bga_keys(self, sarj_mode: int, alpha: int | None, i: int) -> ModeKeys:
        """Keys of BGA ``i``'s options (its array's colour + its own mode cost) given the SARJ
        state; the SARJ's own mode cost is not included."""
        s = state_index(sarj_mode, alpha, self.n)
        return ModeKeys.from_layout(self.option_keys(i, np.array([s]))[0], self.n)

    def option_keys(self, i: int, states: np.ndarray) -> np.ndarray:
        """Keys of every option of BGA ``i`` (columns, layout order) under each SARJ state of
        ``states`` (rows). The one place that applies the SARJ-mode requirement (public:
        ``solve.tighten`` reads the option rows of two sides)."""
        n, a = self.n, self._arrays[i]
        c_park, c_lock = self.codec.mode_key(PARK), self.codec.mode_key(LOCK)
        out = np.full((len(states), 2 * n + 1), INF, dtype=np.int64)
        auto = states == 0
        if auto.any():
            # SARJ autotracking: the fixed BGA only needs Park (RULINGS §4)
            out[auto, 0] = a.aa
            out[auto, 1:n + 1] = a.af + c_park
            out[auto, n + 1:] = a.af + c_lock
        fixed = ~auto
        if fixed.any():
            s = states[fixed]
            alpha = np.where(s <= n, s - 1, s - 1 - n)
            locked = (s > n)[:, None]
            out[fixed, 0] = a.fa[alpha]  # BGA autotracking: the fixed SARJ only needs Park
            ff, needs_lock = a.ff_keys(alpha)
            sarj_ok = locked | ~needs_lock
            out[fixed, 1:n + 1] = np.where(sarj_ok & ~a.bga_latch[alpha][:, None],
                                           ff + c_park, INF)
            out[fixed, n + 1:] = np.where(sarj_ok, ff + c_lock, INF)
        np.minimum(out, INF, out=out)
        return out

    def sarj_cost(self) -> np.ndarray:
        """The SARJ's mode key of each layout state (public: ``solve.tighten`` adds two sides'
        keys itself)."""
        return sarj_costs(self.n, self.codec)

    # --- materialising choices ---------------------------------------------------------
    def _currents(self, current: Current | None) -> list[int | None]:
        if current is None:
            return [None] * (1 + len(self._arrays))
        cur = list(current)
        if len(cur) != 1 + len(self._arrays):
            raise ValueError(f"current angles: expected SARJ + {len(self._arrays)} BGAs, got "
                             f"{len(cur)} values")
        return cur

    def _check(self) -> None:
        if self.infeasible is not None:
            raise PlanningError(self.infeasible.message())

    def _tie_distances(self, states: np.ndarray, cur: list[int | None]
                       ) -> tuple[np.ndarray, list[np.ndarray]]:
        """For each SARJ state: the least total distance among its optimal BGA options, and
        each BGA's chosen option (least key, then least distance, then layout order).

        Memoised by (states, current angles): the horizon solver asks the same optimum for
        its k best and its per-SARJ best from the same joints' angles, stage after stage."""
        memo_key = (states.tobytes(), tuple(cur))
        hit = self._memo.ties.get(memo_key)
        if hit is None:
            hit = self._memo.ties[memo_key] = self._tie_distances_uncached(states, cur)
            if len(self._memo.ties) > 64:
                self._memo.ties.pop(next(iter(self._memo.ties)))
        return hit

    def _nearest_first(self, states: np.ndarray, cur: list[int | None], k: int,
                       batch: int | None = None
                       ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
        """``_tie_distances`` of enough of ``states`` that the ``k`` least by (key, distance,
        state) are among them: those states, their distances and picks.

        Why: hundreds of SARJ states often tie on the key, and the distances of all of them
        were most of a ``k_best``. A state's distance is at least its SARJ's own
        (``layout_distance``; the BGAs' add to it), so the states are taken in order of (key, SARJ
        distance, state), a batch at a time, until the ``k``-th least (key, distance, state)
        found is below the next state's (key, SARJ distance, state): no later state can come
        before it. Rows are independent, so every distance is the one of the whole set.
        ``batch``: the first batch's size (doubling after), default ``max(2k, 16)``."""
        keys = self.side_keys[states]
        lb = layout_distance(self.n, cur[0])[states]
        order = np.lexsort((states, lb, keys))
        states, keys, lb = states[order], keys[order], lb[order]
        done = 0
        size = batch or max(2 * k, 16)
        parts: list[tuple[np.ndarray, list[np.ndarray]]] = []
        while done < len(states):
            part = states[done:done + size]
            parts.append(self._tie_distances(part, cur))
            done += len(part)
            size *= 2
            if done >= k and done < len(states):
                total = np.concatenate([p[0] for p in parts])
                kth = np.lexsort((states[:done], total, keys[:done]))[k - 1]
                if ((int(keys[kth]), int(total[kth]), int(states[kth]))
                        < (int(keys[done]), int(lb[done]), int(states[done]))):
                    break
        total = np.concatenate([p[0] for p in parts])
        picks = [np.concatenate([p[1][i] for p in parts]) for i in range(len(parts[0][1]))]
        return states[:done], total, picks

    def _tie_distances_uncached(self, states: np.ndarray, cur: list[int | None]
                                ) -> tuple[np.ndarray, list[np.ndarray]]:
        """Per array, the least distance among the options keyed ``best_bga`` and the first
        such option in layout order (``argmin`` over the option row). Rows with a fixed SARJ
        are read off the byte codes (n × n, not the (2n+1)-wide int64 rows of
        ``option_keys``), the autotracking SARJ's from its four option rows' ties, kept
        (``_auto_ties``): a hard-1 solve asks this for a few states at a time, a thousand
        times, so the number of numpy calls is its cost."""
        n = self.n
        total = layout_distance(n, cur[0])[states]  # a copy (fancy indexing)
        m = len(self._arrays)
        pick = np.zeros((m, len(states)), dtype=np.intp)
        at = np.flatnonzero(states == 0)  # the autotracking SARJ: at most one row
        fixed = np.flatnonzero(states) if len(at) else slice(None)
        if len(at):
            dist = np.where(self._auto_ties, layout_distances(n, tuple(cur[1:])), FAR)
            pick[:, at[0]] = dist.argmin(axis=1)
            total[at[0]] += int(dist.min(axis=1).sum())
        s_f = states[fixed]
        if len(s_f):
            options, dists = self._fixed_ties(s_f, cur[1:])
            total[fixed] += dists.sum(axis=0)
            pick[:, fixed] = options
        return total, list(pick)

    @cached_property
    def _auto_keys(self) -> np.ndarray:
        """(4, 2n+1): ``option_keys`` of each BGA with the SARJ autotracking (the fixed BGA
        only needs Park, RULINGS §4), the four at once."""
        n = self.n
        c_park, c_lock = self._mode_keys.tolist()
        af = np.stack([a.af for a in self._arrays])
        keys = np.empty((len(af), 2 * n + 1), dtype=np.int64)
        keys[:, 0] = [a.aa for a in self._arrays]
        keys[:, 1:n + 1] = af + c_park
        keys[:, n + 1:] = af + c_lock
        np.minimum(keys, INF, out=keys)
        keys.flags.writeable = False
        return keys

    @cached_property
    def _auto_ties(self) -> np.ndarray:
        """(4, 2n+1): which options of each BGA are keyed its least with the SARJ
        autotracking."""
        keys = self._auto_keys
        return keys == keys.min(axis=1, keepdims=True)

    def _fixed_ties(self, s_f: np.ndarray, current: Sequence[int | None]
                    ) -> tuple[np.ndarray, np.ndarray]:
        """For fixed SARJ states ``s_f``, each BGA's first option (layout index) among those
        keyed ``best_bga`` at the least distance from its ``current`` angle, and that
        distance: (4, rows) each. The four BGAs in one pass over the (4, n, n) block, both
        fixed modes in one comparison (``tie_masks``'s rules, a test checks them against the
        full option rows): most calls are for a few rows, where the numpy calls, not the
        cells, are the cost.

        A cell ties in Park when its code is the rank of ``best - c_park`` and in Latch when
        it is the rank of ``best - c_lock``, its NEEDS_LOCK bit allowed only under a locked
        SARJ: OR-ing the bit into the cells and the wanted codes of locked rows makes both
        one equality. Park options come before Latch ones in the layout, so the first least
        distance over the two halves side by side is the park-first, angle-first pick."""
        n, m = self.n, len(self._arrays)
        alpha = (s_f - 1) % n
        bit = np.where(s_f > n, np.uint8(NEEDS_LOCK), np.uint8(0))[:, None]  # (rows, 1)
        best = self.best_bga[:, s_f]  # (4, rows)
        want = best[..., None] - self._mode_keys  # (4, rows, 2): Park, Latch
        sorted_keys = self._arrays[0].ff_table[:ILLEGAL]  # one codec: one table
        rank = np.minimum(np.searchsorted(sorted_keys, want), ILLEGAL - 1).astype(np.uint8)
        wanted = np.where(sorted_keys[rank] == want, rank | bit, NO_CODE)
        wanted[..., 0][self._latch[:, alpha]] = NO_CODE  # a latched BGA cannot park
        code = self._codes[:, alpha] | bit  # (4, rows, n)
        ties = code[:, :, None, :] == wanted[..., None]  # (4, rows, 2, n)
        rings = ring_distances(n, tuple(current))
        if rings.dtype == np.uint8:  # 0 - 1 wraps to 255, above every distance
            dist = (ties.view(np.uint8) - np.uint8(1)) | rings
        else:
            dist = np.where(ties, rings, np.iinfo(rings.dtype).max)
        dist = dist.reshape(m, len(s_f), 2 * n)
        first = dist.argmin(axis=2)
        least = dist.min(axis=2)
        tie_auto = self._fa[:, alpha] == best  # an autotracking BGA: index 0, distance 0
        return (np.where(tie_auto, 0, first + 1),
                np.where(tie_auto, 0, least).astype(np.int64))

    @cached_property
    def _mode_keys(self) -> np.ndarray:
        """The BGA's Park and Latch mode keys, as the (2,) row the tie reads subtract."""
        return np.array([self.codec.mode_key(PARK), self.codec.mode_key(LOCK)], dtype=np.int64)

    def optimal_options(self, i: int, states: np.ndarray) -> np.ndarray:
        """Which options of BGA ``i`` (a bool per layout index) are optimal for it under some
        SARJ state of ``states``: ``option_keys(i, states)`` against its row minima, with
        fixed-SARJ rows read off the byte codes as ``_fixed_ties`` does (the bounds project
        every side optimum onto its joints, a few hundred SARJ states at a time)."""
        n = self.n
        out = np.zeros(2 * n + 1, dtype=bool)
        auto = states == 0
        if auto.any():
            keys = self.option_keys(i, states[auto])
            best = keys.min(axis=1, keepdims=True)
            out |= ((keys == best) & (best < INF)).any(axis=0)
        s_f = states[~auto]
        if len(s_f):
            best = self.best_bga[i, s_f]
            feasible = best < INF
            s_f, best = s_f[feasible], best[feasible]
            alpha = np.where(s_f <= n, s_f - 1, s_f - 1 - n)
            locked = (s_f > n)[:, None]
            t_auto, t_park, t_lock = tie_masks(self._arrays[i], best, alpha, locked,
                                                self.codec.mode_key(PARK),
                                                self.codec.mode_key(LOCK))
            out[0] |= bool(t_auto.any())
            out[1:n + 1] |= t_park.any(axis=0)
            out[n + 1:] |= t_lock.any(axis=0)
        return out

    def optimal_options_all(self, states: np.ndarray) -> np.ndarray:
        """``optimal_options(i, states)`` of every BGA, (4, 2n+1), in one set of calls over
        the (4, n, n) block (``_fixed_ties``'s codes; a test checks them against
        ``optimal_options``)."""
        n, m = self.n, len(self._arrays)
        out = np.zeros((m, 2 * n + 1), dtype=bool)
        auto = states == 0
        if auto.any():
            out |= self._auto_ties & (self._auto_keys.min(axis=1) < INF)[:, None]
        s_f = states[~auto]
        if len(s_f):
            alpha = (s_f - 1) % n
            bit = np.where(s_f > n, np.uint8(NEEDS_LOCK), np.uint8(0))[:, None]
            best = self.best_bga[:, s_f]  # (4, rows)
            feasible = best < INF
            want = best[..., None] - self._mode_keys
            sorted_keys = self._arrays[0].ff_table[:ILLEGAL]
            rank = np.minimum(np.searchsorted(sorted_keys, want), ILLEGAL - 1).astype(np.uint8)
            wanted = np.where((sorted_keys[rank] == want) & feasible[..., None], rank | bit,
                              NO_CODE)
            wanted[..., 0][self._latch[:, alpha]] = NO_CODE
            code = self._codes[:, alpha] | bit
            ties = (code[:, :, None, :] == wanted[..., None]).any(axis=1)  # (4, 2, n)
            out[:, 1:] |= ties.reshape(m, 2 * n)
            out[:, 0] |= ((self._fa[:, alpha] == best) & feasible).any(axis=1)
        return out

    def _materialise(self, s: int, options: Sequence[int], distance: int) -> SideChoice:
        """The choice of SARJ state ``s`` and BGA ``options`` (layout indices), its parts
        memoised (the lists of one optimum repeat most of their choices from stage to stage);
        each choice gets its own ``levels``."""
        memo_key = (s, *options)
        hit = self._memo.choices.get(memo_key)
        if hit is None:
            if len(self._memo.choices) >= 256:
                self._memo.choices.clear()
            hit = self._memo.choices[memo_key] = self._choice_parts(s, options)
        sarj, bgas, cols, levels, score, key = hit
        return SideChoice(sarj=sarj, bgas=bgas, colours=cols, levels=dict(levels), score=score,
                          key=key, distance=int(distance))

    def _choice_parts(self, s: int, options: Sequence[int]) -> tuple:
        n = self.n
        sarj = state_of(int(s), n)
        levels = {name: 0 for name in CONFIG_LEVELS}
        levels["mode"] += MODE_COST[sarj[0]]
        bgas, cols = [], []
        s_mode, alpha = sarj[0], sarj[1] or 0
        for t, o in zip(self.tables, options, strict=True):
            bga = state_of(int(o), n)
            cc = colours_of(t, s_mode, alpha, bga[0], bga[1] or 0)
            for name, v in colour_levels(cc):
                levels[name] += v
            levels["mode"] += MODE_COST[bga[0]]
            bgas.append(bga)
            cols.append(cc)
        if self.codec.prefs is self.prefs:
            score, key = self.codec.score_and_key(levels)
        else:
            score, key = self.prefs.score(levels), self.codec.encode(levels)
        return sarj, tuple(bgas), tuple(cols), levels, score, key

    def choose(self, current: Current | None = None, sarj: Target | None = None
               ) -> SideChoice:
        """An optimal side state; among ties, the one nearest the current angles.

        ``current``: the SARJ's and the four BGAs' present angles (None where unknown);
        nearness is the sum of circular distances (in table steps) of the fixed joints, an
        autotracking joint counting 0; remaining ties go to the layout order (autotrack,
        then park, then lock, by angle). ``sarj``: optimise with the SARJ in this state.
        """
        self._check()
        cur = self._currents(current)
        if sarj is None:
            states = np.flatnonzero(self.side_keys == self.key)
            if all(c is None for c in cur):
                states = states[:1]  # no distances: the first optimal state in layout order
        else:
            s = state_index(sarj[0], sarj[1], self.n)
            if self.side_keys[s] >= INF:
                raise PlanningError(f"{self._where()}: no legal state with the SARJ "
                                    f"{format_state(sarj)}")
            states = np.array([s])
        total, picks = self._tie_distances(states, cur)
        j = int(total.argmin())
        return self._materialise(int(states[j]), [int(p[j]) for p in picks], int(total[j]))

    def k_best(self, k: int, current: Current | None = None, per_sarj: bool = False
               ) -> list[SideChoice]:
        """The ``k`` best distinct side states, in order of (score, distance to ``current``).

        Distinct: no two share the SARJ state and all four BGA states (an autotracking joint
        has no angle, so it is one state). With ``per_sarj``, only the best state for each
        distinct SARJ state is listed. Exact: a best-first enumeration of the sum of the
        sorted per-BGA option lists (each state generated once, from a unique parent).
        """
        self._check()
        if k <= 0:
            return []
        cur = self._currents(current)
        states, totals, picks = self._ranked(k, cur)
        if per_sarj:
            return [self._materialise(s, p, d)
                    for s, d, p in zip(states, totals, picks, strict=True)]
        d_sarj = layout_distance(self.n, cur[0])
        d_bga = layout_distances(self.n, tuple(cur[1:]))
        keys = self.side_keys[states].tolist()
        heap: list[tuple[int, int, int, tuple[int, ...] | None]] = [
            (keys[j], totals[j], states[j], None)
            for j in range(len(states))]  # a state beyond the first k cannot contribute
        heapq.heapify(heap)
        lists: dict[int, list[tuple[list[int], list[int], list[int]]]] = {}
        cost = self.sarj_cost()
        out: list[SideChoice] = []
        m = len(self._arrays)
        while heap and len(out) < k:
            key, dist, s, idx = heapq.heappop(heap)
            if idx is None:
                lists[s] = self._sorted_options(s, d_bga, k)
                idx = (0,) * m
            ls = lists[s]
            out.append(self._materialise(s, [ls[i][0][idx[i]] for i in range(m)], dist))
            last = max((p for p in range(m) if idx[p] > 0), default=0)
            for p in range(last, m):
                if idx[p] + 1 < len(ls[p][0]):
                    child = idx[:p] + (idx[p] + 1,) + idx[p + 1:]
                    ck = int(cost[s]) + sum(ls[i][1][child[i]] for i in range(m))
                    cd = int(d_sarj[s]) + sum(ls[i][2][child[i]] for i in range(m))
                    heapq.heappush(heap, (ck, cd, s, child))
        return out

    def _ranked(self, k: int, cur: list[int | None]
                ) -> tuple[list[int], list[int], list[list[int]]]:
        """The first ``k`` SARJ states by (key, distance, state), their distances and picks,
        as Python ints. Memoised by (k, current angles): ``k_best`` and
        ``k_best(per_sarj=True)`` start from the same ones (the candidate lists ask both)."""
        memo_key = (k, tuple(cur))
        hit = self._memo.ranked.get(memo_key)
        if hit is None:
            feasible = self._within_kth(k)
            feasible, total, picks = self._nearest_first(feasible, cur, k)
            order = np.lexsort((feasible, total, self.side_keys[feasible]))[:k]
            hit = (feasible[order].tolist(), total[order].tolist(),
                   np.stack(picks)[:, order].T.tolist())
            self._memo.ranked[memo_key] = hit
            if len(self._memo.ranked) > 64:
                self._memo.ranked.pop(next(iter(self._memo.ranked)))
        return hit

    def _within_kth(self, k: int) -> np.ndarray:
        """The feasible SARJ states keyed no worse than the ``k``-th best: only they can be
        among the first ``k``. Kept in ``_memo.ranked`` under the bare ``k`` (the ranked
        lists' keys are pairs), recomputed should it be the oldest entry dropped."""
        hit = self._memo.ranked.get(k)
        if hit is None:
            hit = np.flatnonzero(self.side_keys < INF)
            if len(hit) > k:
                kth = np.partition(self.side_keys[hit], k - 1)[k - 1]
                hit = hit[self.side_keys[hit] <= kth]
            self._memo.ranked[k] = hit
        return hit

    def _sorted_options(self, s: int, d_bga: np.ndarray, k: int
                        ) -> list[tuple[list[int], list[int], list[int]]]:
        """Per BGA under SARJ state ``s``: its first ``k`` legal options by (key, distance
        ``d_bga``, layout index), their keys and distances, as Python ints (``k_best``'s
        enumeration reads them one at a time)."""
        keys = self._option_rows(s)
        order = np.lexsort((d_bga, keys))[:, :k]
        rows = _ROWS[:len(keys)]
        ks, ds = keys[rows, order], d_bga[rows, order]
        legal = (ks < INF).sum(axis=1).tolist()  # illegal options sort last
        order, ks, ds = order.tolist(), ks.tolist(), ds.tolist()
        return [(order[i][:c], ks[i][:c], ds[i][:c]) for i, c in enumerate(legal)]

    def _option_rows(self, s: int) -> np.ndarray:
        """``option_keys(i, [s])[0]`` of the four BGAs, (4, 2n+1), from the (4, n, n) block
        in one set of calls (a test checks them)."""
        if s == 0:
            return self._auto_keys
        n = self.n
        alpha = (s - 1) % n
        c_park, c_lock = self._mode_keys.tolist()
        code = self._codes[:, alpha]  # (4, n)
        ff = self._arrays[0].ff_table[code]
        out = np.empty((len(code), 2 * n + 1), dtype=np.int64)
        out[:, 0] = self._fa[:, alpha]
        if s > n:  # locked: every fixed cell may be
            out[:, 1:n + 1] = np.where(self._latch[:, alpha, None], INF, ff + c_park)
            out[:, n + 1:] = ff + c_lock
        else:
            ok = code < NEEDS_LOCK
            out[:, 1:n + 1] = np.where(ok & ~self._latch[:, alpha, None], ff + c_park, INF)
            out[:, n + 1:] = np.where(ok, ff + c_lock, INF)
        return np.minimum(out, INF, out=out)

    def _where(self) -> str:
        return f"side {self.side}" if self.side else "side"


def optimize_side(tables: Sequence[ArrayTables], contingency: bool, prefs: Preferences, *,
                  codec: KeyCodec | None = None, names: Sequence[str] | None = None,
                  side: str | None = None, cells: Sequence[ArrayCells] | None = None
                  ) -> SideOptimum:
    """Exact best state of one side, for square tables of any size n.

    Never raises on infeasibility: the result then carries ``infeasible`` (a report naming
    the arrays and tables that rule every state out) and ``choose``/``k_best`` raise a
    ``PlanningError`` with its message. ``cells``: ``array_cells`` of each table, when the
    caller runs the same tables under several preference orders.
    """
    tables = list(tables)
    if len(tables) != 4:
        raise ValueError(f"a side has 4 arrays, got {len(tables)}")
    n = tables[0].P.cells.shape[0]
    for t in tables:
        for x in (t.P, t.L, t.S, t.E):
            if x.cells.shape != (n, n):
                raise ValueError(f"tables of one side must all be {n} × {n}, got "
                                 f"{x.cells.shape}")
    codec = codec or KeyCodec.build(prefs)
    names = tuple(names) if names is not None else tuple(f"array{i + 1}" for i in range(4))
    arrays, block, best_bga = side_arrays(tables, contingency, codec, cells or [None] * 4)
    side_keys = sarj_costs(n, codec) + best_bga.sum(axis=0)
    side_keys[(best_bga >= INF).any(axis=0)] = INF
    key = int(side_keys.min())
    infeasible = diagnose_side(tables, best_bga, names, side) if key >= INF else None
    return SideOptimum(n=n, contingency=contingency, prefs=prefs, codec=codec, tables=tables,
                       names=names, side=side, best_bga=best_bga, side_keys=side_keys,
                       key=key, infeasible=infeasible, _arrays=arrays, _codes=block,
                       _latch=np.stack([a.bga_latch for a in arrays]),
                       _fa=np.stack([a.fa for a in arrays]))
