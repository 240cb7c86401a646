"""The edges of one stage of the horizon search, with every joint plan computed once.

Why: a stage of ``horizon.solve_side`` tries every candidate state from every node of the
frontier (hundreds of edges per configuration); the five joint plans of an edge depend only on
that joint's label (and the node's start), its target, the start time and the first-turn
direction, so they repeat across edges. ``transition.plan_side`` memoised them in a dict
keyed by whole labels and targets, and hashing those keys cost more than the plans
(docs/scale.md). Here labels and targets are numbered once per stage and the memo is keyed by
small integers. A hard-1 solve makes 198 k edges from 84 k joint plans, so what an edge reads
of a plan (its cost as a score key, its turn, its part of the directions) is worked out once
per plan, candidates with the same BGA targets share the BGAs' part, and an edge's actions,
labels and totals are put together only for the edges that are kept (``side_plan``). The rules
are ``plan_side``'s, line for line (tests/solve/test_stage.py holds them to it).

Scores are compared as one integer (``ScoreKey``): every tier of a score is a weighted sum of
levels with non-negative weights and levels, so it is a non-negative integer, and with each
tier given ``ScoreKey.BITS`` bits the integer order is the tuples' lexicographic order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from sacoplan.model.joints import A, K, Target
from sacoplan.rules.timing import LOCK_SECONDS
from sacoplan.solve.transition import JointLabel, JointPlan, SidePlan, plan_joint

_MISSING = object()


class ScoreKey:
    """Score tuples as integers with the same order (see the module docstring)."""

    BITS = 96  # a tier would need a value past 2^96 to break the order: far beyond any plan

    def __init__(self, tiers: int) -> None:
        self.shifts = [self.BITS * (tiers - 1 - t) for t in range(tiers)]

    def key(self, score: Sequence[int]) -> int:
        """The integer of a score tuple: comparing keys compares the tuples."""
        out = 0
        for v, s in zip(score, self.shifts, strict=True):
            if v < 0:
                raise ValueError(f"score {tuple(score)}: tiers are never negative")
            out += v << s
        return out


class StagePlans:
    """Joint plans of one stage of one side: ``edge`` gives an edge's totals, ``side_plan``
    the full transition of an edge that is kept."""

    def __init__(self, joints: Sequence[str], rates: Sequence[int],
                 no_turn: list[tuple[int, int]], ride: bool, distance_first: bool,
                 sources: Sequence[tuple[Sequence[JointLabel], int]],
                 targets: Sequence[Sequence[Target]], weights: Sequence[int]) -> None:
        """``sources``: each node's labels and start; ``targets``: each candidate's targets
        (SARJ first). ``ride``: the stage follows an Attitude Hold (``plan_joint``'s
        ``ride_from`` is then the node's start + 1). ``weights``: what one direction change,
        one degree turned and one lock cycle add to an edge's cost (score keys)."""
        self.joints = list(joints)
        self.rates = list(rates)
        self.no_turn = no_turn
        self.ride = ride
        self.distance_first = distance_first
        self.weights = tuple(weights)
        m = len(self.joints)
        # per joint: distinct (label, node start) and distinct targets, numbered
        label_no: list[dict[tuple[JointLabel, int], int]] = [{} for _ in range(m)]
        target_no: list[dict[Target, int]] = [{} for _ in range(m)]
        self.node_ix = [tuple(label_no[j].setdefault((lab, lo), len(label_no[j]))
                              for j, lab in enumerate(labels)) for labels, lo in sources]
        self.cand_ix = [tuple(target_no[j].setdefault(t, len(target_no[j]))
                              for j, t in enumerate(tg)) for tg in targets]
        # candidates that share their BGAs' targets share the BGAs' part of an edge
        bga_no: dict[tuple[int, ...], int] = {}
        self._bga_of = [bga_no.setdefault(ti[1:], len(bga_no)) for ti in self.cand_ix]
        self._bga_count = len(bga_no)
        self._labels = [list(d) for d in label_no]  # index -> (label, node start)
        self._targets = [list(d) for d in target_no]  # index -> target
        self._sarj_mode = [t.mode for t in self._targets[0]]
        self._sarj_lock = [LOCK_SECONDS if t.mode == K else 0 for t in self._targets[0]]
        self._digit = [3 ** (m - 1 - j) for j in range(m)]  # a joint's place in ``dirs``
        # memoised entries (``_entry``) of the joint plans: per joint, a row per (label,
        # start t, first direction); BGA rows are lists indexed by target, SARJ rows dicts
        # keyed (target, deadline)
        self._rows: list[dict] = [{} for _ in range(m)]
        # per (node, t, first directions): its rows and its BGA parts (``_bgas``, per
        # distinct BGA targets), for all its edges (``edge`` is asked one at a time). A BGA
        # part depends on the node only through its BGAs' labels: nodes that share them
        # (``_bga_labels``, numbered) share their parts (hard-1: 110 k parts -> 57 k)
        self._node_rows: dict[tuple, tuple[list, list]] = {}
        bga_labels: dict[tuple[int, ...], int] = {}
        self._bga_labels = [bga_labels.setdefault(li[1:], len(bga_labels))
                            for li in self.node_ix]
        self._parts: dict[tuple, list] = {}

    def _entry(self, j: int, li: int, ti: int, deadline: int, t: int, f: int
               ) -> tuple[JointPlan, int | None, int, int] | None:
        """A joint plan with what an edge reads of it: (plan, its turn's start for a BGA or
        end for the SARJ (None without a turn), its cost, its last direction's part of
        ``dirs``); None when it cannot be scheduled. Computed once per plan, not per edge."""
        lab, lo = self._labels[j][li]
        p = plan_joint(self.joints[j], lab, self._targets[j][ti], self.rates[j], lo,
                       deadline, lo, self.no_turn, t, lo + 1 if self.ride else None, f,
                       self.distance_first)
        if p is None:
            return None
        wd, wt, wl = self.weights
        return (p, None if p.turn is None else p.turn[1 if j == 0 else 0],
                p.direction_change * wd + p.distance * wt + p.locks * wl,
                (p.label.last_dir + 1) * self._digit[j])

    def _row(self, j: int, li: int, t: int, f: int) -> list | dict:
        rows = self._rows[j]
        row = rows.get((li, t, f))
        if row is None:
            row = rows[li, t, f] = {} if j == 0 else [_MISSING] * len(self._targets[j])
        return row

    def edge(self, node: int, cand: int, t: int, first: tuple[int, ...] | None
             ) -> tuple[int, int, JointPlan, list[JointPlan]] | None:
        """(cost, directions, SARJ plan, BGA plans) of the transition from node ``node`` to
        candidate ``cand`` by ``t`` (``plan_side``'s deadline and mode start); None when it
        cannot be scheduled. Cost: the direction changes, distance and locks weighed by
        ``weights``; directions: the joints' last directions after it, as one number (base
        3, SARJ first). The BGA plans' list is shared by edges: a kept edge's plans are
        ``[sarj, *bgas]`` (most edges are dropped)."""
        found = self._edges(node, t, first or (0,) * len(self.joints), (cand,))
        return found[0][2:] if found else None

    def edges_from(self, node: int, t: int, cands: Iterable[int] | None = None
                   ) -> list[tuple[int, int, int, int, JointPlan, list[JointPlan]]]:
        """Every schedulable edge from ``node`` by ``t`` to the candidates ``cands`` (default
        all; the search leaves out those it knows no edge to can be kept) with the default
        first directions: (candidate, 0, ``edge``'s four values), in the order of ``cands``
        (0: the default first directions, the first of ``horizon._first_directions``)."""
        return self._edges(node, t, (0,) * len(self.joints),
                           range(len(self.cand_ix)) if cands is None else cands)

    def _edges(self, node: int, t: int, f: tuple[int, ...], cands: Iterable[int]
               ) -> list[tuple[int, int, int, int, JointPlan, list[JointPlan]]]:
        """``edges_from``'s edges, with first directions ``f``."""
        li = self.node_ix[node]
        found = self._node_rows.get((node, t, f))
        if found is None:
            rows = [self._row(j, li[j], t, f[j]) for j in range(len(li))]
            key = (self._bga_labels[node], t, f[1:])
            parts = self._parts.get(key)
            if parts is None:
                parts = self._parts[key] = [_MISSING] * self._bga_count
            found = self._node_rows[node, t, f] = (rows, parts)
        rows, parts = found
        sarj_row = rows[0]
        assert isinstance(sarj_row, dict)  # the SARJ's row (j == 0) is a dict, see ``_row``
        bga_of, cand_ix = self._bga_of, self.cand_ix
        sarj_mode, sarj_lock = self._sarj_mode, self._sarj_lock
        out = []
        for c in cands:
            ti = cand_ix[c]
            bgas = parts[bga_of[c]]
            if bgas is _MISSING:
                bgas = parts[bga_of[c]] = self._bgas(li, f, rows, ti, t)
            if bgas is None:
                continue
            cost, dirs, turn_min, plans = bgas
            s = ti[0]
            deadline = t
            if turn_min is not None and sarj_mode[s] != A:
                # SARJ turn must end before the first BGA turn starts; its lock may follow
                deadline = min(t, turn_min + sarj_lock[s])
            e = sarj_row.get((s, deadline), _MISSING)
            if e is _MISSING:
                e = sarj_row[s, deadline] = self._entry(0, li[0], s, deadline, t, f[0])
            if e is None:
                continue
            p, turn, sarj_cost, sarj_dirs = e
            if turn is not None and turn_min is not None and turn > turn_min:
                continue
            out.append((c, 0, cost + sarj_cost, dirs + sarj_dirs, p, plans))
        return out

    def _bgas(self, li: tuple[int, ...], f: tuple[int, ...], rows: list, ti: tuple[int, ...],
              t: int) -> tuple[int, int, int | None, list[JointPlan]] | None:
        """The BGAs' part of an edge: (cost, directions, their first turn's start, plans);
        None when one cannot be scheduled."""
        turn_min = None
        cost = dirs = 0
        plans = []
        for j in range(1, len(ti)):
            row = rows[j]
            e = row[ti[j]]
            if e is _MISSING:
                e = row[ti[j]] = self._entry(j, li[j], ti[j], t, t, f[j])
            if e is None:
                return None
            p, turn, c, d = e
            if turn is not None and (turn_min is None or turn < turn_min):
                turn_min = turn
            cost += c
            dirs += d
            plans.append(p)
        return cost, dirs, turn_min, plans

    @staticmethod
    def totals(plans: Sequence[JointPlan]) -> tuple[int, int, int]:
        """(direction changes, distance, locks) of an edge's joint plans."""
        return (sum(p.direction_change for p in plans), sum(p.distance for p in plans),
                sum(p.locks for p in plans))

    @staticmethod
    def side_plan(plans: list[JointPlan]) -> SidePlan:
        """The transition of a kept edge, as ``plan_side`` gives it (built only for those)."""
        dc, dist, locks = StagePlans.totals(plans)
        return SidePlan(actions=[a for p in plans for a in p.actions],
                        labels=[p.label for p in plans], distance=dist,
                        direction_changes=dc, locks=locks)
