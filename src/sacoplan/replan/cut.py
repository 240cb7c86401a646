"""The horizon from an instant on: the instance, the state and a committed plan, cut there.

Decisions (docs/decisions.md, "Re-planning"): the re-plan starts when every joint is at rest —
at ``--at``, or when the last turn running then ends (rounded up to the minute); that instant
is the cut instance's horizon start, time 0 of its plan. The event in progress then starts
there (its stop, if fixed, stays); events before it are gone; later events keep their rows
(flexible ones their latest starts). Which event is in progress comes from the committed plan's
segments when a plan is given (what was really done), else from the nominal times. An
autotrack running at the cut goes on as the cut instance's initial autotrack (at least 90
minutes from the cut: the solver does not credit the minutes already tracked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from sacoplan.errors import InputError
from sacoplan.instance import HEADERS_FILE, Instance, configure
from sacoplan.model.joints import AUTOTRACK, JOINTS, PARK, TURN, JointState, LiveJoint
from sacoplan.model.timeline import Timeline
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules import timing
from sacoplan.timefmt import format_minutes


@dataclass(frozen=True)
class RunningTurn:
    """A turn under way at ``--at``: it ends at ``end_s`` (seconds from the original horizon
    start), the joint parked at ``to``."""

    joint: str
    angle: int  # where the joint is at --at
    to: int
    positive: bool
    start_s: int
    end_s: int


def running_turns(live: dict[str, LiveJoint], at_s: int, sarj_rate: int) -> list[RunningTurn]:
    """The live state's turns under way at the cut, as records the re-plan starts from."""
    out = []
    for j in JOINTS:
        s = live[j]
        if s.mode != TURN:
            continue
        assert s.to is not None
        positive = s.positive if s.positive is not None else timing.shortest(s.angle, s.to)[1]
        d = timing.turn_seconds(timing.distance(s.angle, s.to, positive),
                                timing.rate(j, sarj_rate))
        out.append(RunningTurn(j, s.angle, s.to, positive, at_s, at_s + d))
    return out


def rest_instant(at_s: int, turns: list[RunningTurn]) -> int:
    """Seconds from the original horizon start at which every joint is at rest: ``at_s``, or
    the last running turn's end rounded up to the minute (the model counts minutes)."""
    end = max([at_s] + [t.end_s for t in turns])
    return math.ceil(end / 60) * 60


def rest_state(live: dict[str, LiveJoint], wait_s: int, sarj_rate: int
               ) -> dict[str, JointState]:
    """Each joint's state at the re-plan start, ``wait_s`` after ``--at``: a turning joint
    parked where its turn ends, an autotracking one where tracking has taken it."""
    out = {}
    for j, s in live.items():
        if s.mode == TURN and s.to is not None:
            out[j] = JointState(PARK, s.to)
        elif s.mode == AUTOTRACK:
            out[j] = JointState(AUTOTRACK, timing.autotrack_end_angle(
                s.angle, wait_s, timing.rate(j, sarj_rate)))
        else:
            out[j] = JointState(s.mode, s.angle)
    return out


def cut_instance(inst: Instance, t0_s: int, initial: dict[str, JointState],
                 event_starts_s: list[int] | None = None) -> Instance:
    """``inst`` from ``t0_s`` (seconds from its horizon start, a whole minute) to its end."""
    t0 = inst.horizon_start + t0_s // 60
    if not inst.horizon_start <= t0 < inst.horizon_end:
        raise InputError(f"{format_minutes(t0)} is outside the horizon "
                         f"{format_minutes(inst.horizon_start)} - "
                         f"{format_minutes(inst.horizon_end)}")
    events = inst.timeline.events
    starts = ([inst.horizon_start + s // 60 for s in event_starts_s] if event_starts_s
              else inst.timeline.nominal_boundaries()[:-1])
    k = max(i for i, s in enumerate(starts) if s <= t0)
    current = events[k]
    stop = current.stop if current.stop is not None and current.stop > t0 else None
    first = replace(current, start=t0, stop=stop, latest_start=None)
    timeline = Timeline(events=(first, *events[k + 1:]),
                        thrusters=tuple(inst.timeline.thrusters),
                        source=inst.timeline.source, horizon_end_override=inst.horizon_end)
    try:
        timeline, configs, unresolved = configure(timeline, list(inst.headers),
                                                  str(inst.path / HEADERS_FILE))
    except InputError as exc:
        raise InputError(f"the horizon cut at {format_minutes(t0)} does not hold: {exc}") \
            from None
    return replace(inst, timeline=timeline, configurations=tuple(configs),
                   unresolved=tuple(unresolved), initial_state=dict(initial))


def cut_plan(actions: list[Action], t0_s: int, initial: dict[str, JointState]
             ) -> tuple[list[Action], set[str]]:
    """A committed plan from ``t0_s`` on, in the cut instance's time (``t0_s`` = 0).

    Actions ending by ``t0_s`` are done. A segment running then is cut to start at 0. An
    autotrack running then goes on from the joint's angle at the cut (``initial``, the cut
    instance's initial state; its TO is the plan's, so a
    joint that is not where the plan expects it breaks AUTOTRACK-ANGLE or the next action's
    FROM-ANGLE). A turn or lock change running then is the past the live state describes, and
    is dropped. Returns the actions and the joints whose autotrack was cut (their
    ``AUTOTRACK-MIN`` at 0 is no finding: they tracked before the cut)."""
    out, cut_tracks = [], set()
    for a in actions:
        if a.end <= t0_s and not (a.name == "segment" and a.start >= t0_s):
            continue
        if a.start >= t0_s:
            out.append(replace(a, start=a.start - t0_s))
        elif a.name == "segment":
            out.append(replace(a, start=0, duration=a.end - t0_s))
        elif a.name == "autotrack":
            out.append(replace(a, start=0, duration=a.end - t0_s,
                               args=(a.args[0], angle_name(initial[a.args[0]].angle),
                                     a.args[2])))
            cut_tracks.add(a.args[0])
    return out, cut_tracks


def span_instance(inst: Instance, t0_s: int, t1_s: int, initial: dict[str, JointState]
                  ) -> Instance:
    """``inst`` from ``t0_s`` to one minute past ``t1_s`` (seconds from its horizon start,
    whole minutes), its events fixed at their nominal times: the stretch one compiled window
    problem covers (``sacoplan validate --compiled`` of a window plan), judged from the
    window's joint states ``initial`` to the configuration that starts at ``t1_s``, held
    there for a minute (the next window's plan takes over from its start)."""
    cut = cut_instance(inst, t0_s, initial)
    end = inst.horizon_start + t1_s // 60 + 1
    starts = cut.timeline.nominal_boundaries()[:-1]
    kept = [(e, s) for e, s in zip(cut.timeline.events, starts, strict=True) if s < end]
    bounds = [s for _, s in kept[1:]] + [end]
    events = [replace(e, start=s, stop=b, latest_start=None)
              for (e, s), b in zip(kept, bounds, strict=True)]
    timeline = Timeline(events=tuple(events), thrusters=tuple(inst.timeline.thrusters),
                        source=inst.timeline.source, horizon_end_override=end)
    try:
        timeline, configs, unresolved = configure(timeline, list(inst.headers),
                                                  str(inst.path / HEADERS_FILE))
    except InputError as exc:
        raise InputError(f"the span {format_minutes(cut.horizon_start)} - "
                         f"{format_minutes(end)} does not hold: {exc}") from None
    return replace(cut, timeline=timeline, configurations=tuple(configs),
                   unresolved=tuple(unresolved))
