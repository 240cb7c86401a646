"""Schedule one side's transition between two planned states, as late as the rules allow.

Late placement keeps each configuration's planned state in force as long as possible and puts
turns just before the configuration that needs them. Rules applied (RULINGS §5): turns at the
joint's rate, avoiding no-turn events; on a side, SARJ turns end before BGA turns start (so the
BGAs are placed first and the SARJ is fitted before them); lock/latch and unlock take 1200 s;
an autotrack lasts at least 5400 s and ends where tracking has taken the joint.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import NamedTuple

from sacoplan.model.joints import TURN_NEG, TURN_POS, A, K, P, Target
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules.timing import (
    AUTOTRACK_MIN_SECONDS,
    LOCK_SECONDS,
    autotrack_end_angle,
    distance,
    turn_seconds,
)

SCAN_STEP = 30  # seconds between tried stop times of an autotracking joint
_AFTER_ALL = float("inf")  # a window end past every window's


class JointLabel(NamedTuple):
    """A joint's state after the actions so far. A tuple, like ``Target``: a search makes and
    hashes tens of thousands, and a frozen dataclass's ``__init__`` and ``__hash__`` are
    Python calls. Hashed as the tuple of its fields, as the dataclass was; unlike it, equal to
    a plain tuple of the same fields (no caller mixes the two)."""

    mode: int  # A, P or K
    angle: int  # parked/locked angle, or the angle its current autotrack started from
    since: int  # when the current mode began (autotrack: its start)
    free_at: int  # when the joint's last action ended
    last_dir: int = 0  # +1 / -1: direction of the joint's last motion (autotrack is +1)

    def angle_at(self, t: int, rate: int) -> int:
        """The joint's angle at ``t`` (autotrack moves at ``rate``)."""
        if self.mode == A:
            return autotrack_end_angle(self.angle, t - self.since, rate)
        return self.angle


Step = tuple[int, str | bool, tuple[int, ...], int]  # an action, as JointPlan keeps it


@dataclass(slots=True)
class JointPlan:
    """One joint's actions into its target, and what they cost.

    The actions are kept as steps (start, name, angles, duration; a lock change's name is
    True for lock/latch, False for unlock/unlatch) and made into ``Action`` records when
    asked: a search builds tens of thousands of joint plans, and only its returned path's
    plans become actions (making them for every plan was a quarter of ``plan_joint``)."""

    joint: str
    steps: tuple[Step, ...]
    label: JointLabel
    turn: tuple[int, int] | None  # (start, end) of its turn, if any
    distance: int = 0
    direction_change: int = 0
    locks: int = 0

    @property
    def actions(self) -> list[Action]:
        """The plan's actions, in the order they were placed."""
        joint = self.joint
        return [Action(start, name if isinstance(name, str) else _lock_name(joint, name),
                       (joint, *[angle_name(a) for a in angles]), duration)
                for start, name, angles, duration in self.steps]


def _overlaps(a: int, b: int, windows: list[tuple[int, int]]) -> tuple[int, int] | None:
    """The first no-turn window that the turn [a, b) overlaps. ``windows`` are configurations
    in time order (disjoint, so sorted by end too): a bisection, not a scan — the scan was 23 %
    of a 52-week solve (docs/scale.md), quadratic in the horizon. The first window ending
    after ``a`` is the last one starting by ``a`` if that one ends after it (disjoint windows:
    no other can), else the next; the pairs are compared as tuples (a ``key`` function was
    called at every step)."""
    i = bisect.bisect_right(windows, (a, _AFTER_ALL))  # windows starting by a
    if i and windows[i - 1][1] > a:
        i -= 1
    if i < len(windows) and windows[i][0] < b:
        return windows[i]
    return None


def _lock_name(joint: str, on: bool) -> str:
    sarj = joint.startswith("sarj")
    return ("lock" if on else "unlock") if sarj else ("latch" if on else "unlatch")


def plan_joint(joint: str, label: JointLabel, target: Target, rate: int, lo: int,
               deadline: int, turn_lo: int, no_turn: list[tuple[int, int]],
               mode_from: int | None = None, ride_from: int | None = None,
               first: int = 0, distance_first: bool = False) -> JointPlan | None:
    """Actions taking one joint from ``label`` to ``target`` by ``deadline``.

    ``lo``: nothing starts before it; ``turn_lo``: no turn starts before it (the SARJ's turn
    end, for a BGA); ``mode_from``: an autotrack toward the target starts no earlier (the
    target configuration's start: a joint does not autotrack through the configuration before,
    docs/rules.md); ``ride_from``: when the transition runs in an Attitude Hold, the earliest
    start of an autotrack that carries a fixed joint to its new angle instead of a turn
    (``ride_joint``); ``first``: the direction (+1 / -1) of a joint's first motion, which
    costs no direction change either way (0: the shorter way). None when it cannot be done in
    the time given. ``distance_first``: the preferences rank turn distance above direction
    changes, so a turn goes the shorter way even against the joint's direction.
    """
    lo = max(lo, label.free_at)
    if target.mode == A:
        if label.mode == A:
            return JointPlan(joint, (), label, None)
        earliest = max(lo + (LOCK_SECONDS if label.mode == K else 0),
                       deadline if mode_from is None else mode_from)
        start = earliest
        if start > deadline:
            return None
        steps: tuple[Step, ...] = ()
        if label.mode == K:
            steps = ((start - LOCK_SECONDS, False, (label.angle,), LOCK_SECONDS),)
        change = int(label.last_dir == -1)
        new = JointLabel(A, label.angle, start, start, +1)
        return JointPlan(joint, steps, new, None, direction_change=change)

    b = target.angle
    assert b is not None
    lock_after = LOCK_SECONDS if target.mode == K else 0
    if label.mode != A and label.angle == b:
        if label.mode == target.mode:
            return JointPlan(joint, (), label, None)
        # only a mode change at the same angle: as late as possible
        t0 = deadline - LOCK_SECONDS
        if t0 < lo:
            return None
        on = target.mode == K
        new = JointLabel(target.mode, label.angle, deadline, deadline, label.last_dir)
        return JointPlan(joint, ((t0, on, (b,), LOCK_SECONDS),), new, None, locks=int(on))

    unlock = LOCK_SECONDS if label.mode == K else 0
    if ride_from is not None and label.mode != A:
        ride = ride_joint(joint, label, target, rate, max(lo, label.free_at), deadline,
                          ride_from)
        if ride is not None:
            return ride
    s_min = max(lo + unlock, turn_lo)
    if label.mode == A:
        s_min = max(s_min, label.since + AUTOTRACK_MIN_SECONDS)
    end_max = deadline - lock_after
    found = _place_turn(label, b, rate, s_min, end_max, no_turn, first, distance_first)
    if found is None:
        return None
    s, a, dist, positive, d = found
    acts: list[Step] = []
    if label.mode == A:
        acts.append((label.since, "autotrack", (label.angle, a), s - label.since))
    if unlock:
        acts.append((s - unlock, False, (a,), unlock))
    direction = 0
    change = 0
    last = label.last_dir if label.mode != A else +1
    if dist:
        direction = +1 if positive else -1
        acts.append((s, TURN_POS if positive else TURN_NEG, (a, b), d))
        change = int(last != 0 and direction != last)
    end = s + d
    if lock_after:
        acts.append((end, True, (b,), lock_after))
    free = end + lock_after
    new = JointLabel(target.mode, b, free, free, direction or last)
    return JointPlan(joint, tuple(acts), new, (s, end) if dist else None, distance=dist,
                     direction_change=change, locks=int(bool(lock_after)))


def ride_joint(joint: str, label: JointLabel, target: Target, rate: int, lo: int,
               deadline: int, ride_from: int) -> JointPlan | None:
    """A fixed joint carried to its target angle by an autotrack instead of a turn: no
    degree turned and no direction change (autotrack is positive motion, never counted as a
    change), the same locks. Possible inside an Attitude Hold (AUTOTRACK-START), when the
    autotrack (at least 90 minutes) fits between ``ride_from`` and the deadline; it ends the
    latest time tracking passes the target angle."""
    b = target.angle
    assert b is not None and label.mode != A
    unlock = LOCK_SECONDS if label.mode == K else 0
    lock_after = LOCK_SECONDS if target.mode == K else 0
    start = max(lo + unlock, ride_from)
    end_max = deadline - lock_after
    if end_max - start < AUTOTRACK_MIN_SECONDS:
        return None
    end = _ride_to(label.angle, start, b, rate, start + AUTOTRACK_MIN_SECONDS, end_max)
    if end is None:
        return None
    acts: list[Step] = []
    if unlock:
        acts.append((start - unlock, False, (label.angle,), unlock))
    acts.append((start, "autotrack", (label.angle, b), end - start))
    if lock_after:
        acts.append((end, True, (b,), lock_after))
    free = end + lock_after
    return JointPlan(joint, tuple(acts), JointLabel(target.mode, b, free, free, +1), None,
                     locks=int(bool(lock_after)))


def _place_turn(label: JointLabel, b: int, rate: int, s_min: int, end_max: int,
                no_turn: list[tuple[int, int]], first: int = 0,
                distance_first: bool = False) -> tuple[int, int, int, bool, int] | None:
    """Latest turn start s ≥ s_min with the turn ending by end_max outside no-turn events.

    Returns (start, from angle, distance, positive, duration). Both ways round are tried,
    keeping the joint's direction first (a direction change outranks distance, RULINGS §6).
    """
    last = +1 if label.mode == A else label.last_dir or first
    if label.mode != A:
        a = label.angle
        for dist, positive in _ways(a, b, last, distance_first):
            d = turn_seconds(dist, rate)
            s = end_max - d
            while s >= s_min:
                hit = _overlaps(s, s + d, no_turn) if d else None
                if hit is None:
                    return s, a, dist, positive, d
                s = hit[0] - d
        return None
    ride = _ride_to(label.angle, label.since, b, rate, s_min, end_max)
    if ride is not None:
        return ride, b, 0, True, 0
    s = end_max
    while s >= s_min:
        a = label.angle_at(s, rate)
        for dist, positive in _ways(a, b, last, distance_first):
            d = turn_seconds(dist, rate)
            if s + d <= end_max and (d == 0 or _overlaps(s, s + d, no_turn) is None):
                return s, a, dist, positive, d
        s -= SCAN_STEP
    return None


def _ways(a: int, b: int, last: int, distance_first: bool) -> list[tuple[int, bool]]:
    """Both ways round from ``a`` to ``b``, (distance, positive), the one to try first
    first: the one that keeps the joint's last direction ``last`` (0: none yet), then the
    shorter; with ``distance_first`` the shorter, then the one keeping the direction; the
    positive way on a tie. Compared, not sorted by a key function (the sort was about 8 % of
    ``plan_joint``)."""
    pos, neg = distance(a, b, True), distance(a, b, False)
    change_pos, change_neg = last == -1, last == +1  # turning that way changes direction
    if distance_first:
        neg_first = (neg, change_neg) < (pos, change_pos)
    else:
        neg_first = (change_neg, neg) < (change_pos, pos)
    return [(neg, False), (pos, True)] if neg_first else [(pos, True), (neg, False)]


def _ride_to(angle: int, since: int, b: int, rate: int, s_min: int, end_max: int
             ) -> int | None:
    """Latest time in [s_min, end_max] at which a joint autotracking from ``angle`` since
    ``since`` passes angle ``b``.

    Turning the positive way runs at the tracking rate, so stopping early and turning on ends
    exactly when tracking would have reached ``b``: riding the autotrack there is never worse
    (no distance, no direction change), and it is found without scanning.
    """
    per_rev = 360 * 60 / rate  # seconds per revolution
    first = since + ((b - angle) % 360) * 60 / rate
    if first > end_max:
        return None
    k = int((end_max - first) // per_rev)
    while k >= 0:
        t = int(round(first + k * per_rev))
        for cand in (t, t - 1, t + 1):
            if (s_min <= cand <= end_max
                    and autotrack_end_angle(angle, cand - since, rate) == b):
                return cand
        if first + k * per_rev < s_min:
            return None
        k -= 1
    return None


@dataclass
class SidePlan:
    """One side's actions into its targets, and what they cost."""

    actions: list[Action]
    labels: list[JointLabel]
    distance: int
    direction_changes: int
    locks: int


def plan_side(joints: list[str], labels: list[JointLabel], targets: list[Target],
              rates: list[int], lo: int, deadline: int, no_turn: list[tuple[int, int]],
              mode_from: int | None = None, ride_from: int | None = None,
              first: tuple[int, ...] | None = None, cache: dict | None = None,
              distance_first: bool = False) -> SidePlan | None:
    """joints[0] is the SARJ, joints[1:] its BGAs. ``mode_from``, ``ride_from``, ``first``
    (per joint): see ``plan_joint``. ``cache``: a dict kept by the caller for one horizon
    (one ``no_turn`` list), where each joint's plan is memoised: candidates that share a
    joint's target share its plan."""
    first = first or (0,) * len(joints)

    def joint(j: str, lab: JointLabel, tgt: Target, r: int, dl: int, f: int
              ) -> JointPlan | None:
        if cache is None:
            return plan_joint(j, lab, tgt, r, lo, dl, lo, no_turn, mode_from, ride_from, f,
                              distance_first)
        key = (j, lab, tgt, lo, dl, mode_from, ride_from, f)
        if key not in cache:
            cache[key] = plan_joint(j, lab, tgt, r, lo, dl, lo, no_turn, mode_from,
                                    ride_from, f, distance_first)
        return cache[key]

    bga_plans = []
    for j, lab, tgt, r, f in zip(joints[1:], labels[1:], targets[1:], rates[1:], first[1:],
                                 strict=True):
        p = joint(j, lab, tgt, r, deadline, f)
        if p is None:
            return None
        bga_plans.append(p)
    turn_starts = [p.turn[0] for p in bga_plans if p.turn]
    sarj_deadline = deadline
    if turn_starts:
        # SARJ turn must end before the first BGA turn starts; its lock may follow later
        sarj_deadline = min(deadline, min(turn_starts) + (LOCK_SECONDS if targets[0].mode == K
                                                          else 0))
    sp = joint(joints[0], labels[0], targets[0], rates[0],
               sarj_deadline if targets[0].mode != A else deadline, first[0])
    if sp is None and turn_starts:
        return None
    if sp is None:
        return None
    if sp.turn and turn_starts and sp.turn[1] > min(turn_starts):
        return None
    plans = [sp] + bga_plans
    return SidePlan(actions=[a for p in plans for a in p.actions],
                    labels=[p.label for p in plans],
                    distance=sum(p.distance for p in plans),
                    direction_changes=sum(p.direction_change for p in plans),
                    locks=sum(p.locks for p in plans))


def close_autotracks(joints: list[str], labels: list[JointLabel], end: int,
                     rates: list[int]) -> list[Action] | None:
    """Autotrack actions still running at the horizon end; None if one is under 90 min."""
    acts = []
    for j, lab, r in zip(joints, labels, rates, strict=True):
        if lab.mode == A:
            if end - lab.since < AUTOTRACK_MIN_SECONDS:
                return None
            acts.append(Action(lab.since, "autotrack", (j, angle_name(lab.angle),
                                                        angle_name(lab.angle_at(end, r))),
                               end - lab.since))
    return acts


__all__ = ["A", "K", "P", "JointLabel", "Target", "plan_joint", "plan_side", "SidePlan",
           "close_autotracks"]
