"""What a compiled problem lets a joint do: turns, autotracks, stops, lock angles, with their
integer durations (static ``can-*`` facts), so no duration inequality is needed.

Offered: turns between the joint's states in consecutive configurations (from the embedded
plans' states and the best candidate to every candidate, both ways round, if they fit the
transition), autotracks from the configuration where tracking starts for up to ``MAX_RUN``
configurations, stopping as late as a turn to each next state allows (``SCAN_STEP`` steps), or
running to the horizon end; lock angles of locked candidates; every action of the embedded
plans with its own duration.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from sacoplan.model.joints import JOINTS, LOCK_ACTIONS, MODE_CODE, TURN_ACTIONS, A, K, Target
from sacoplan.pddl.candidates import PlanningModel
from sacoplan.pddl.plans import JointStart
from sacoplan.plan.actions import Action
from sacoplan.rules.timing import (
    AUTOTRACK_MIN_SECONDS,
    LOCK_SECONDS,
    autotrack_end_angle,
    distance,
    turn_seconds,
)
from sacoplan.solve.transition import SCAN_STEP  # SCAN_STEP: the solver's stops

MAX_RUN = 3  # an autotrack alternative spans at most this many configurations

__all__ = ["Options", "horizon_options", "window_options", "initially_tracking", "SCAN_STEP"]

Stop = tuple[int, int, bool, int]  # (stop time, stop angle, positive, turn seconds)


@dataclass
class Options:
    """Groundings offered to the planner, with their integer durations (being collected)."""

    turn: dict[tuple[str, str, int, int], int] = field(default_factory=dict)
    autotrack: dict[tuple[str, int, int], int] = field(default_factory=dict)  # first duration
    # every duration offered per grounding when there are several (whole revolutions apart)
    spans: dict[tuple[str, int, int], list[int]] = field(default_factory=dict)
    # (joint, stop angle) of a carried autotrack -> the stop's plan time in the window
    untrack: dict[tuple[str, int], int] = field(default_factory=dict)
    track: set[tuple[str, int]] = field(default_factory=set)
    lock: set[tuple[str, int]] = field(default_factory=set)

    def add_turn(self, sign: str, j: str, a: int, b: int, d: int) -> None:
        """Offer one turn; the first duration given for a grounding stands."""
        self.turn.setdefault((sign, j, a, b), d)

    def add_autotrack(self, j: str, a: int, b: int, d: int) -> None:
        """Offer (autotrack j a b) [d]; a grounding's first duration is the fluent's initial
        value, the others are reached with sc-autotrack-span."""
        old = self.autotrack.setdefault((j, a, b), d)
        if old != d:
            ds = self.spans.setdefault((j, a, b), [old])
            if d not in ds:
                ds.append(d)

    def add_stop(self, j: str, stop: Stop, target: Target) -> None:
        """The turn after an autotrack's stop, and the lock angle if the target is locked."""
        _, ang, positive, d = stop
        if d:
            self.add_turn("pos" if positive else "neg", j, ang, target[1], d)  # type: ignore
        if target[0] == K:
            self.lock.add((j, target[1]))  # type: ignore[arg-type]


def fixed_to_fixed(model: PlanningModel, opts: Options, j: str, rests: Iterable[Target],
                   targets: Iterable[Target], span: int) -> None:
    """Offer the turns from the fixed states ``rests`` to the fixed ``targets`` of the next
    configuration, within ``span`` seconds."""
    rate = model.rate(j)
    targets = [t for t in targets if t[0] != A]
    for m1, a in rests:
        if m1 == A:
            continue
        for m2, b in targets:
            if m1 == K:
                opts.lock.add((j, a))  # type: ignore[arg-type]
            if m2 == K:
                opts.lock.add((j, b))  # type: ignore[arg-type]
            if a == b:
                continue
            extra = LOCK_SECONDS * ((m1 == K) + (m2 == K))
            for positive in (True, False):
                d = turn_seconds(distance(a, b, positive), rate)  # type: ignore[arg-type]
                if d + extra <= span:
                    opts.add_turn("pos" if positive else "neg", j, a, b, d)  # type: ignore


def stops(model: PlanningModel, j: str, t0: int, frm: int, target: Target, lo: int,
          deadline: int) -> list[Stop]:
    """Latest stop times of an autotrack (started at t0 from frm) then a turn to target,
    both ways round."""
    rate = model.rate(j)
    m, b = target
    end_max = deadline - (LOCK_SECONDS if m == K else 0)
    s_min = max(t0 + AUTOTRACK_MIN_SECONDS, lo)
    out = []
    for positive in (True, False):
        s = end_max
        while s >= s_min:
            a = autotrack_end_angle(frm, s - t0, rate)
            d = turn_seconds(distance(a, b, positive), rate)  # type: ignore[arg-type]
            if s + d <= end_max and (d == 0 or model.turn_ok(s, d)):
                out.append((s, a, positive, d))
                break
            s -= SCAN_STEP
    return out


def initially_tracking(model: PlanningModel) -> dict[str, tuple[int, int]]:
    """Joints in Autotrack at the horizon start -> (0, FROM): the horizon problem carries
    their first autotrack in, as a window does, and ``sc-untrack`` stops it."""
    return {j: (0, model.inst.initial_state[j].angle) for j in JOINTS
            if MODE_CODE[model.inst.initial_state[j].mode] == A}


def _plan_actions(opts: Options, plan: list[Action], lo: int, hi: int,
                  carried: dict[str, tuple[int, int]], end: int) -> None:
    # in time order, so a grounding's first use in the plan gets the fluent's initial
    # duration (complete_plan switches the others with sc-autotrack-span before them)
    for a in sorted(plan, key=lambda x: (x.start, x.end)):
        if a.joint is None or not (lo <= a.start < hi):
            continue
        if a.name in TURN_ACTIONS and a.duration > 0:
            opts.add_turn(a.name[5:], a.joint, a.from_angle, a.to_angle, a.duration)
        elif a.name == "autotrack" and carried.get(a.joint) == (a.start, a.from_angle):
            if a.end < end:  # the carried autotrack's stop (one running on has none)
                opts.untrack.setdefault((a.joint, a.to_angle), a.end)
        elif a.name == "autotrack":
            opts.add_autotrack(a.joint, a.from_angle, a.to_angle, a.duration)
        elif a.name in LOCK_ACTIONS:
            opts.lock.add((a.joint, a.to_angle))


def horizon_options(model: PlanningModel) -> Options:
    """Everything the whole-horizon problem offers: the embedded plans' actions and the
    transitions into each configuration's candidates."""
    opts = Options()
    carried = initially_tracking(model)
    for p in model.plans:
        _plan_actions(opts, p, 0, model.end + 1, carried, model.end)
    C = len(model.cfgs)
    for ci in range(1, C):
        span = model.starts[ci] - model.starts[ci - 1]
        for j in JOINTS:
            # from the embedded plans' states and the best candidate to every candidate
            # (all pairs would make the horizon problem too big for engines)
            fixed_to_fixed(model, opts, j, model.joint_targets(j, ci - 1, top=1),
                           model.joint_targets(j, ci), span)
    for j in JOINTS:
        init = model.inst.initial_state[j]
        for a in range(C):
            if (A, None) not in model.joint_targets(j, a):
                continue
            if a == 0:
                if MODE_CODE[init.mode] == K:
                    continue
                froms = {init.angle}
            else:
                froms = {ang for m, ang in model.joint_targets(j, a - 1)
                         if m != A and ang is not None}
                if MODE_CODE[init.mode] == A and all(
                        (A, None) in model.joint_targets(j, x) for x in range(a)):
                    continue  # tracking since the start: covered by a = 0
            for b in range(a + 1, min(a + MAX_RUN, C) + 1):
                if (A, None) not in model.joint_targets(j, b - 1):
                    break
                _run(model, opts, j, a, b, froms, carried=a == 0 and j in carried)
    return opts


def _run(model: PlanningModel, opts: Options, j: str, a: int, b: int, froms: set[int],
         carried: bool = False) -> None:
    """Autotracks of ``j`` from configuration ``a``'s start, stopping in configuration b-1
    (or running to the horizon end); ``carried``: the joint's autotrack since the horizon
    start, whose stops are ``sc-untrack`` options."""
    t0 = model.starts[a]
    rate = model.rate(j)
    for frm in froms:
        if b == len(model.cfgs):
            d = model.end - t0
            if d >= AUTOTRACK_MIN_SECONDS and not carried:
                opts.add_autotrack(j, frm, autotrack_end_angle(frm, d, rate), d)
            continue
        for tgt in model.joint_targets(j, b):
            if tgt[0] == A:
                continue
            for stop in stops(model, j, t0, frm, tgt, model.starts[b - 1], model.starts[b]):
                if carried:
                    opts.untrack.setdefault((j, stop[1]), stop[0])
                else:
                    opts.add_autotrack(j, frm, stop[1], stop[0] - t0)
                opts.add_stop(j, stop, tgt)


def window_options(model: PlanningModel, ci: int, start: dict[str, JointStart]
                   ) -> tuple[Options, dict[str, tuple[int, int]]]:
    """Window ``ci``'s options from the joints' ``start`` states, and the autotracks carried
    into it (joint -> (absolute start, FROM)), which ``sc-untrack`` ends."""
    lo, dl = model.starts[ci - 1], model.starts[ci]
    opts = Options()
    carried: dict[str, tuple[int, int]] = {}
    for j in JOINTS:
        st = start[j]
        targets = model.joint_targets(j, ci)
        if st.mode == A:
            carried[j] = (st.since, st.angle)
            for tgt in targets:
                if tgt[0] == A:
                    continue
                for stop in stops(model, j, st.since, st.angle, tgt, lo, dl):
                    if stop[0] - lo < 1:
                        continue
                    opts.untrack.setdefault((j, stop[1]), stop[0] - lo)
                    opts.add_stop(j, stop, tgt)
        else:
            fixed_to_fixed(model, opts, j, [Target(st.mode, st.angle)], targets, dl - lo)
            if (A, None) in targets:
                if st.mode == K:
                    opts.lock.add((j, st.angle))
                opts.track.add((j, st.angle))
    for p in model.plans:
        for a in p:
            if a.joint is None or not (lo <= a.start < dl):
                continue
            if a.name in TURN_ACTIONS and a.duration > 0:
                opts.add_turn(a.name[5:], a.joint, a.from_angle, a.to_angle, a.duration)
            elif a.name in LOCK_ACTIONS:
                opts.lock.add((a.joint, a.to_angle))
            elif a.name == "autotrack" and a.end > dl:
                opts.track.add((a.joint, a.from_angle))
        for a in p:  # the carried autotrack's end, if inside this window (the same autotrack:
            # same start and FROM; hard-1: LPG's track from a001 was offered the built-in
            # plan's stop for its track from a000, one degree off — AUTOTRACK-ANGLE)
            if (a.name == "autotrack" and a.joint in carried
                    and (a.start, a.from_angle) == carried[a.joint] and lo < a.end <= dl):
                opts.untrack.setdefault((a.joint, a.to_angle), a.end - lo)
    return opts, carried
