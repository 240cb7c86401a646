"""``apply_changes``: a new instance with the changes made, the given one untouched.

The configurations are derived from the events, so a changed timeline goes through the same
builders as loading (``sacoplan.instance.configure``): windows, configurations, tables. Tables and
headers are shared with the original (they are read-only). The rules for a move are those of
docs/whatif.md: the moved event keeps its length; an Attitude Hold next to it gives or takes the
time; any other fixed neighbour keeps its times, so overlapping it or leaving a gap beside it is
an error; thruster rows that start or stop on the moved event's boundaries move with it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from sacoplan.errors import InputError
from sacoplan.instance import HEADERS_FILE, Instance, configure
from sacoplan.model.joints import PARK, JointState
from sacoplan.model.restrictions import FailedJoint
from sacoplan.model.timeline import Event, ThrusterRow, Timeline
from sacoplan.model.vocabulary import ATTITUDE_HOLD, EventName
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.segments import nominal_event_starts, segment_actions
from sacoplan.timefmt import format_minutes as fm
from sacoplan.whatif.changes import (
    CancelEvent,
    Change,
    MoveEvent,
    PreferencesChange,
    StuckJoint,
)

MIN_EVENT_MINUTES = 1


def apply_changes(instance: Instance, changes: Iterable[Change]) -> Instance:
    """The instance as it would be after ``changes`` (in order). Bad changes (an unknown
    event, a time outside the horizon, a move that breaks the timeline) raise ``InputError``
    naming the change."""
    changes = list(changes)
    events = list(instance.timeline.events)
    thrusters = list(instance.timeline.thrusters)
    initial = dict(instance.initial_state)
    failures = list(instance.restrictions)
    timeline_changed = False
    for ch in changes:
        if isinstance(ch, MoveEvent):
            events, thrusters = _move(instance, events, thrusters, ch)
            timeline_changed = True
        elif isinstance(ch, CancelEvent):
            i = _index(instance, ch.event, ch.text())
            if events[i].name.kind == ATTITUDE_HOLD:
                raise InputError(f"{ch.event} is already an Attitude Hold", where=ch.text())
            events[i] = replace(events[i], name=EventName(ATTITUDE_HOLD, ()))
            timeline_changed = True
        elif isinstance(ch, StuckJoint):
            failure = _failure(instance, ch)
            if any(f.joint == ch.joint for f in failures):
                raise InputError(f"{ch.joint} is stuck twice", where=ch.text())
            failures.append(failure)
            if failure.from_s == 0:  # failed before the horizon: it starts there, parked
                initial[ch.joint] = JointState(PARK, ch.angle)
        elif isinstance(ch, PreferencesChange):
            pass  # not part of the instance: changed_preferences
        else:
            raise TypeError(f"not a change: {ch!r}")
    out = replace(instance, initial_state=initial, restrictions=tuple(failures))
    if timeline_changed:
        old = instance.timeline
        timeline = Timeline(events=events, thrusters=thrusters, source=old.source,
                            horizon_end_override=instance.horizon_end)
        what = ", ".join(c.text() for c in changes if isinstance(c, MoveEvent | CancelEvent))
        try:
            timeline, configs, unresolved = configure(timeline, instance.headers,
                                                      str(instance.path / HEADERS_FILE))
        except InputError as exc:
            raise InputError(f"the changed timeline does not hold: {exc}", where=what) from None
        out = replace(out, timeline=timeline, configurations=configs, unresolved=unresolved)
    return out


def changed_preferences(changes: Iterable[Change], base: Preferences) -> Preferences:
    """The preferences a what-if scores with: the last ``PreferencesChange``, else ``base``."""
    prefs = base
    for ch in changes:
        if isinstance(ch, PreferencesChange):
            prefs = ch.preferences
    return prefs


def _index(instance: Instance, event_id: str, where: str) -> int:
    events = instance.timeline.events
    for i, e in enumerate(events):
        if e.id == event_id:
            return i
    raise InputError(f"unknown event {event_id} (the timeline has {events[0].id} ... "
                     f"{events[-1].id})", where=where)


def _in_horizon(instance: Instance, t: int, where: str) -> None:
    if not instance.horizon_start <= t < instance.horizon_end:
        raise InputError(f"{fm(t)} is outside the horizon {fm(instance.horizon_start)} - "
                         f"{fm(instance.horizon_end)}", where=where)


def _failure(instance: Instance, ch: StuckJoint) -> FailedJoint:
    at = instance.horizon_start if ch.at is None else ch.at
    _in_horizon(instance, at, ch.text())
    return FailedJoint(ch.joint, ch.angle, (at - instance.horizon_start) * 60)


def _describe(e: Event) -> str:
    times = f"{fm(e.start)}-{fm(e.stop)}" if e.start is not None and e.stop is not None else (
        fm(e.nominal_start))
    return f"{e.id} {e.name} ({times})"


def _move(instance: Instance, events: list[Event], thrusters: list[ThrusterRow],
          ch: MoveEvent) -> tuple[list[Event], list[ThrusterRow]]:
    where = ch.text()
    i = _index(instance, ch.event, where)
    _in_horizon(instance, ch.start, where)
    if i == 0:
        raise InputError(f"{ch.event} starts the horizon; it cannot move", where=where)
    e = events[i]
    t = ch.start
    events = list(events)
    if e.fixed:
        delta = t - e.start  # type: ignore[operator]
        stop = e.stop + delta if e.stop is not None else None
        if stop is not None and stop > instance.horizon_end:
            raise InputError(f"{ch.event} would stop at {fm(stop)}, after the horizon end "
                             f"{fm(instance.horizon_end)}", where=where)
        if stop is not None and i == len(events) - 1 and stop != instance.horizon_end:
            raise InputError(f"{ch.event} ends the horizon at {fm(instance.horizon_end)}; it "
                             "cannot move", where=where)
        moved = replace(e, start=t, stop=stop)
    else:  # a flexible event: pinned to the new start (the next event's start ends it)
        delta = 0
        stop = None
        moved = replace(e, start=t, stop=None, latest_start=None)
    events[i] = moved
    prev = events[i - 1]
    if prev.stop is not None and prev.stop != t:
        if prev.name.kind != ATTITUDE_HOLD:
            kind = "overlaps" if t < prev.stop else "leaves a gap after"
            raise InputError(f"{ch.event} at {fm(t)} {kind} fixed event {_describe(prev)}",
                             where=where)
        if prev.start is not None and t - prev.start < MIN_EVENT_MINUTES:
            raise InputError(f"{ch.event} at {fm(t)} overlaps {_describe(prev)}", where=where)
        events[i - 1] = replace(prev, stop=t)
    if i + 1 < len(events):
        nxt = events[i + 1]
        if stop is not None and nxt.start is not None and nxt.start != stop:
            if nxt.name.kind != ATTITUDE_HOLD:
                kind = "overlaps" if stop > nxt.start else "leaves a gap before"
                raise InputError(f"{ch.event} until {fm(stop)} {kind} fixed event "
                                 f"{_describe(nxt)}", where=where)
            end = nxt.stop if nxt.stop is not None else (
                events[i + 2].nominal_start if i + 2 < len(events) else instance.horizon_end)
            if end - stop < MIN_EVENT_MINUTES:
                raise InputError(f"{ch.event} until {fm(stop)} overlaps {_describe(nxt)}",
                                 where=where)
            events[i + 1] = replace(nxt, start=stop)
        elif nxt.start is not None and nxt.start <= t:
            raise InputError(f"{ch.event} at {fm(t)} overlaps fixed event {_describe(nxt)}",
                             where=where)
    if delta and e.start is not None:
        edges = {e.start, e.stop}
        thrusters = [replace(r, start=r.start + delta if r.start in edges else r.start,
                             stop=r.stop + delta if r.stop in edges and r.stop is not None
                             else r.stop) for r in thrusters]
    return events, thrusters


def plan_under_change(original: Instance, changed: Instance, actions: list[Action]
                      ) -> list[Action]:
    """The given plan as it would run on the changed timeline: its joint actions as they are,
    its ``segment``s following the events where the change put them (an event keeps the time
    the plan gave it where the changed timeline still allows it, else takes its new nominal
    time). Without this a moved event would only show as SEGMENTS findings, and the joints
    would be judged at the old times."""
    if changed.timeline is original.timeline:
        return list(actions)
    h0 = changed.horizon_start
    planned = {a.args[0]: a.start for a in actions if a.name == "segment"}
    nominal = nominal_event_starts(changed)
    starts = []
    for e, (lo, hi), nom in zip(changed.timeline.events, changed.timeline.windows, nominal,
                                strict=True):
        t = planned.get(e.id)
        ok = t is not None and (lo - h0) * 60 <= t <= (hi - h0) * 60
        starts.append(t if ok else nom)
    if any(b <= a for a, b in zip(starts, starts[1:], strict=False)):
        starts = nominal
    return [a for a in actions if a.name != "segment"] + segment_actions(changed, starts)
