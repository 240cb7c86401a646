"""A search guide for TAMER on window problems: a heuristic of our own (up-tamer's ``solve``
takes a Python function of the search state) that counts what each joint still has to do to
reach the state its side's candidate plans at the window's end.

Why (issue 9, item 3; docs/planners.md): medium-2 window 12 had no plan from TAMER's own
``hadd`` (nor ``hmax``, ``hff``, other weights) in 300 s. With this guide in its first form,
which saw only that a joint was turning (``turning-neg ?j``), not where to, TAMER still found
none: tens of thousands of states sat at one value with a BGA's turn running that never
ended. A turn toward the other candidate's angle (bga-p1: 340 s to a188 instead of 140 s to
a248) counted as much as one toward the chosen candidate's. The narrowed copy therefore marks
where a running turn heads (``narrow.mark_headings``: a fact no condition reads), and the
guide counts a turn as progress only when it heads to the chosen candidate's angle: 784
heuristic calls, 3.2 s of CPU.

The guide is a heuristic, not a pruning rule of the problem: TAMER still finds every action
itself and the problem is unchanged. Its ``None`` (a dead end to TAMER) is sound, in three
cases:

- ``window-open`` is false (``closed_end.ClosedEnd``): no action that moves, locks
  or stops a joint can start, so a joint that is not where its candidate wants it never will
  be;
- a joint must turn when its side's turns have passed on (SARJ-BEFORE-BGA: the SARJ after
  ``sc-bga-turns-*``, a BGA when neither it nor its SARJ holds ``may-turn``): no timed
  literal of a window gives them back (medium-2 window 4, its port SARJ turns, then its BGAs:
  without this the search went round states where the BGAs had taken the turns first);
- a carried autotrack whose every stop that leads to its candidate's angle (at it, or turns
  away) has passed (``narrow.mark_past_stops``; medium-1 window 1, eleven stops in turn).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sacoplan.model.joints import SIDE_JOINTS
from sacoplan.planners.engines.profiles.tamer.closed_end import WINDOW_OPEN
from sacoplan.planners.engines.profiles.tamer.narrow import HEADING, PAST

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model

__all__ = ["WindowGuide", "window_guide"]

# steps counted for a joint that is not yet where its candidate wants it: each bookkeeping
# action and each physical action is one step (the check at the window's end included)
CHECK = 1


@dataclass(frozen=True)
class WindowGuide:
    """up-tamer's ``heuristic`` for a window problem (``window_guide``), made in the worker
    on the problem the engine solves (after the closed end and the narrowing, whose marks it
    reads)."""

    def heuristic(self, pb: unified_planning.model.Problem
                  ) -> Callable[[unified_planning.model.State], int | None]:
        """The search heuristic for ``pb``."""
        return window_guide(pb)


def window_guide(pb: unified_planning.model.Problem
                 ) -> Callable[[unified_planning.model.State], int | None]:
    """The heuristic for window problem ``pb``: per side, the chosen candidate's (or the
    cheapest candidate's, plus one to choose it) sum over the joints with a ``held`` goal of
    the steps each still needs; ``None`` in a dead end (the module docstring's three)."""
    from sacoplan.pddl.domain import (
        CAN_TURN,
        CAND_LOCK,
        CAND_PARK,
        CAND_SIDE,
        CAND_TRACK,
        CARRY,
        CHOSEN,
        DIRECTION,
        HELD,
        IDLE_LOCK,
        IDLE_TURN,
        LOCKED,
        MAY_TURN,
        PARKED,
        STOP_OPEN,
        TRACKING,
        TURN_SIGNS,
        TURNING,
    )

    facts = [(k.fluent().name, tuple(str(a) for a in k.args))
             for k, v in pb.explicit_initial_values.items()
             if v.is_bool_constant() and v.bool_constant_value()]
    held = [g for g in pb.goals if HELD.names(g)]
    goals = {str(g.arg(0)): str(g.arg(1)) for g in held}
    cands: dict[str, list[str]] = {}
    for name, args in facts:
        if name in (CAND_SIDE[0].name, CAND_SIDE[1].name) and args[1] in goals.values():
            cands.setdefault(name, []).append(args[0])
    wants: dict[str, dict[str, tuple[str, str | None]]] = {}
    for name, args in facts:
        if name == CAND_PARK.name:
            wants.setdefault(args[0], {})[args[1]] = ("park", args[2])
        elif name in (CAND_LOCK[0].name, CAND_LOCK[1].name):
            wants.setdefault(args[0], {})[args[1]] = ("lock", args[2])
        elif name == CAND_TRACK.name:
            wants.setdefault(args[0], {})[args[1]] = ("track", None)
    fluents = {f.name for f in pb.fluents}
    # SARJ-BEFORE-BGA: a side's turns pass from its SARJ to its BGAs once (sc-bga-turns-*);
    # only a timed literal gives them back (none in a window; checked)
    sarj_of = {j: joints[0] for joints in SIDE_JOINTS.values() for j in joints}
    # a carried autotrack's stops (joint -> angles) and the turns between angles
    stops: dict[str, set[str]] = {}
    for es in pb.timed_effects.values():
        for e in es:
            if STOP_OPEN.names(e.fluent) and e.value.is_true():
                stops.setdefault(str(e.fluent.arg(0)), set()).add(str(e.fluent.arg(1)))
    leads = _turn_closure({(args[0], args[1], args[2]) for name, args in facts
                           if name in {CAN_TURN[s].name for s in TURN_SIGNS}})
    regained = {str(e.fluent.arg(0)) for es in pb.timed_effects.values() for e in es
                if MAY_TURN.names(e.fluent) and e.value.is_true()}
    exprs: dict[tuple[str, tuple[str, ...]], object] = {}

    def fact(state, name: str, *args: str) -> bool:
        if name not in fluents:
            return False
        key = (name, args)
        if key not in exprs:
            exprs[key] = pb.fluent(name)(*(pb.object(a) for a in args))
        return state.get_value(exprs[key]).bool_constant_value()

    def may_turn(state, j: str) -> bool:
        """Can ``j`` still turn in this window: it holds the side's turns, or (a BGA) its
        SARJ still does and will pass them on."""
        if j in regained or fact(state, MAY_TURN.name, j):
            return True
        sarj = sarj_of.get(j, j)
        return sarj != j and sarj not in regained and fact(state, MAY_TURN.name, sarj)

    def parked_at(state, j: str, a: str) -> int | None:
        """Steps until ``j`` is parked at ``a`` and checked; None when it can no longer."""
        if fact(state, PARKED.name, j, a):
            return CHECK + (0 if fact(state, IDLE_TURN.name, j) else 1)
        if fact(state, LOCKED.name, j, a):
            return CHECK + 1  # unlock
        for sign in reversed(TURN_SIGNS):
            if fact(state, TURNING[sign].name, j):
                if fact(state, HEADING, j, a):  # the turn ends there (+ its direction)
                    return CHECK + 1 + (0 if fact(state, DIRECTION[sign].name, j) else 1)
                # heading elsewhere: end it, turn again
                return CHECK + 6 if may_turn(state, j) else None
        if fact(state, TRACKING.name, j):
            if not fact(state, CARRY.name, j):
                return CHECK + 4
            # its stop (then a turn when the stop is not at the target); None when every
            # stop that leads to the target has passed
            ways = [1 if x == a else 1 + 3 for x in stops.get(j, ())
                    if (x == a or (j, x, a) in leads) and not fact(state, PAST, j, x)]
            return CHECK + min(ways) if ways else None
        if not may_turn(state, j):
            return None
        # parked or locked elsewhere: (unlock,) turn, its direction, SARJ-before-BGA
        return CHECK + 3 + (0 if fact(state, MAY_TURN.name, j) else 1)

    def steps(state, j: str, want: tuple[str, str | None]) -> int | None:
        """Steps joint ``j`` still needs to be in state ``want`` (checked included); None
        when it can no longer get there."""
        kind, a = want
        if kind == "park":
            assert a is not None
            return parked_at(state, j, a)
        if kind == "lock":
            assert a is not None
            if fact(state, LOCKED.name, j, a):
                return CHECK + (0 if fact(state, IDLE_LOCK.name, j) else 1)
            if fact(state, PARKED.name, j, a):
                return CHECK + (2 if fact(state, IDLE_LOCK.name, j) else 1)  # its lock
            # there first (a turn heading there counts), then the lock: started, ended
            there = parked_at(state, j, a)
            return None if there is None else there + 2
        if fact(state, TRACKING.name, j):
            return CHECK
        return CHECK + 2

    def guide(state) -> int | None:
        closed = WINDOW_OPEN in fluents and not fact(state, WINDOW_OPEN)
        total = 0
        for ks in cands.values():
            chosen = [k for k in ks if fact(state, CHOSEN.name, k)]
            best = None
            for k in chosen or ks:
                cost: int | None = 0
                for j, want in wants.get(k, {}).items():
                    if j not in goals or fact(state, HELD.name, j, goals[j]):
                        continue
                    n = steps(state, j, want)
                    if n is None or cost is None or closed and n > CHECK:  # closed: checks only
                        cost = None
                        break
                    cost += n
                if cost is not None and (best is None or cost < best):
                    best = cost
            if best is None:
                return None
            total += best + (1 if best and not chosen else 0)  # choosing it
        return total

    return guide


def _turn_closure(turns: set[tuple[str, str, str]]) -> set[tuple[str, str, str]]:
    """(joint, from, to) for every angle reached from ``from`` by one turn or several."""
    out = set(turns)
    grown = True
    while grown:
        extra = {(j, a, c) for j, a, b in out for j2, b2, c in out
                 if j2 == j and b2 == b and a != c} - out
        out |= extra
        grown = bool(extra)
    return out
