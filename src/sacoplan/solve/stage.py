"""The edges of one stage of the horizon search, with every joint plan computed once.

Why: a stage of ``horizon.solve_side`` tries every candidate state from every node of the
frontier (hundreds of edges per configuration); the five joint plans of an edge depend only on
that joint's label (and the node's start), its target, the start time and the first-turn
direction, so they repeat across edges. ``transition.plan_side`` memoised them in a dict
keyed by whole labels and targets, and hashing those keys cost more than the plans
(docs/scale.md). Here labels and targets are numbered once per stage and the memo is keyed by
small integers; the edge's totals come first, its actions and labels only when it improves a
node (``side_plan``). The rules are ``plan_side``'s, line for line.

Scores are compared as one integer (``ScoreKey``): every tier of a score is a weighted sum of
levels with non-negative weights and levels, so it is a non-negative integer, and with each
tier given ``ScoreKey.BITS`` bits the integer order is the tuples' lexicographic order.
"""

from __future__ import annotations

from collections.abc import Sequence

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
                 targets: Sequence[Sequence[Target]]) -> None:
        """``sources``: each node's labels and start; ``targets``: each candidate's targets
        (SARJ first). ``ride``: the stage follows an Attitude Hold (``plan_joint``'s
        ``ride_from`` is then the node's start + 1)."""
        self.joints = list(joints)
        self.rates = list(rates)
        self.no_turn = no_turn
        self.ride = ride
        self.distance_first = distance_first
        m = len(self.joints)
        # per joint: distinct (label, node start) and distinct targets, numbered
        label_no: list[dict[tuple[JointLabel, int], int]] = [{} for _ in range(m)]
        target_no: list[dict[Target, int]] = [{} for _ in range(m)]
        self.node_ix = [tuple(label_no[j].setdefault((lab, lo), len(label_no[j]))
                              for j, lab in enumerate(labels)) for labels, lo in sources]
        self.cand_ix = [tuple(target_no[j].setdefault(t, len(target_no[j]))
                              for j, t in enumerate(tg)) for tg in targets]
        self._labels = [list(d) for d in label_no]  # index -> (label, node start)
        self._targets = [list(d) for d in target_no]  # index -> target
        self._sarj_mode = [t.mode for t in self._targets[0]]
        self._sarj_lock = [LOCK_SECONDS if t.mode == K else 0 for t in self._targets[0]]
        # BGA plans: per joint, a row per (label, start t, first direction), indexed by
        # target; SARJ plans: per (label, t, first direction), keyed (target, deadline)
        self._rows: list[dict] = [{} for _ in range(m)]

    def _plan(self, j: int, li: int, ti: int, deadline: int, t: int, f: int
              ) -> JointPlan | None:
        lab, lo = self._labels[j][li]
        return plan_joint(self.joints[j], lab, self._targets[j][ti], self.rates[j], lo,
                          deadline, lo, self.no_turn, t, lo + 1 if self.ride else None, f,
                          self.distance_first)

    def _row(self, j: int, li: int, t: int, f: int) -> list | dict:
        rows = self._rows[j]
        row = rows.get((li, t, f))
        if row is None:
            row = rows[li, t, f] = {} if j == 0 else [_MISSING] * len(self._targets[j])
        return row

    def edge(self, node: int, cand: int, t: int, first: tuple[int, ...] | None
             ) -> tuple[int, int, int, int, list[JointPlan]] | None:
        """(direction changes, distance, locks, directions, joint plans SARJ first) of the
        transition
        from node ``node`` to candidate ``cand`` by ``t`` (``plan_side``'s deadline and
        mode start); None when it cannot be scheduled. Directions: the joints' last
        directions after it, as one number (base 3, SARJ first)."""
        li = self.node_ix[node]
        f = first or (0,) * len(li)
        rows = [self._row(j, li[j], t, f[j]) for j in range(len(li))]
        return self._edge(li, f, rows, self.cand_ix[cand], t)

    def edges_from(self, node: int, t: int, skip: Sequence[bool] | None = None
                   ) -> list[tuple[int, int, int, int, int, list[JointPlan]]]:
        """Every schedulable edge from ``node`` by ``t`` with the default first directions:
        (candidate, ``edge``'s five values), in candidate order; ``skip[c]``: leave
        candidate c out (the search knows no edge to it can be kept)."""
        li = self.node_ix[node]
        f = (0,) * len(li)
        rows = [self._row(j, li[j], t, f[j]) for j in range(len(li))]
        out = []
        for c, ti in enumerate(self.cand_ix):
            if skip is not None and skip[c]:
                continue
            e = self._edge(li, f, rows, ti, t)
            if e is not None:
                out.append((c, *e))
        return out

    def _edge(self, li: tuple[int, ...], f: tuple[int, ...], rows: list, ti: tuple[int, ...],
              t: int) -> tuple[int, int, int, int, list[JointPlan]] | None:
        m = len(li)
        plans: list[JointPlan] = [None] * m  # type: ignore[list-item]
        turn_min = None
        for j in range(1, m):
            row = rows[j]
            p = row[ti[j]]
            if p is _MISSING:
                p = row[ti[j]] = self._plan(j, li[j], ti[j], t, t, f[j])
            if p is None:
                return None
            plans[j] = p
            if p.turn and (turn_min is None or p.turn[0] < turn_min):
                turn_min = p.turn[0]
        s = ti[0]
        deadline = t
        if turn_min is not None and self._sarj_mode[s] != A:
            # SARJ turn must end before the first BGA turn starts; its lock may follow later
            deadline = min(t, turn_min + self._sarj_lock[s])
        row = rows[0]
        sp = row.get((s, deadline), _MISSING)
        if sp is _MISSING:
            sp = row[s, deadline] = self._plan(0, li[0], s, deadline, t, f[0])
        if sp is None:
            return None
        if sp.turn and turn_min is not None and sp.turn[1] > turn_min:
            return None
        plans[0] = sp
        dc = dist = locks = dirs = 0
        for p in plans:
            dc += p.direction_change
            dist += p.distance
            locks += p.locks
            dirs = dirs * 3 + p.label.last_dir + 1
        return dc, dist, locks, dirs, plans

    @staticmethod
    def side_plan(dc: int, dist: int, locks: int, plans: list[JointPlan]) -> SidePlan:
        """The transition of a kept edge, as ``plan_side`` gives it (built only for those)."""
        return SidePlan(actions=[a for p in plans for a in p.actions],
                        labels=[p.label for p in plans], distance=dist,
                        direction_changes=dc, locks=locks)
