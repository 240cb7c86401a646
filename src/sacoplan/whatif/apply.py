"""``apply_changes``: a new instance with the changes made, the given one untouched.

The configurations are derived from the events, so a changed timeline goes through the same
builders as loading (``sacoplan.instance.configure``): windows, configurations, tables. Tables and
headers are shared with the original (they are read-only). The rules for a move are those of
docs/whatif.md: the moved event keeps its length; an Attitude Hold next to it gives or takes the
time; any other fixed neighbour keeps its times, so overlapping it or leaving a gap beside it is
an error; thruster rows that start or stop on the moved event's boundaries move with it. An
inserted event goes into the Attitude Hold it lands in and splits or shortens it (``_insert``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from sacoplan.errors import InputError
from sacoplan.instance import HEADERS_FILE, Instance, configure
from sacoplan.model.configurations import Unresolved
from sacoplan.model.joints import PARK, JointState
from sacoplan.model.restrictions import FailedJoint
from sacoplan.model.timeline import Event, ThrusterRow, Timeline
from sacoplan.model.vocabulary import ATTITUDE_HOLD, TABLE_TYPE_NAMES, EventName
from sacoplan.model.windows import scheduled
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.segments import nominal_event_starts, segment_actions
from sacoplan.timefmt import format_minutes as fm
from sacoplan.whatif.changes import (
    CancelEvent,
    Change,
    InsertEvent,
    MoveEvent,
    PreferencesChange,
    StuckJoint,
)

MIN_EVENT_MINUTES = 1


def apply_changes(instance: Instance, changes: Iterable[Change]) -> Instance:
    """The instance as it would be after ``changes``: moves and cancels (which name the given
    timeline's events), then inserts, then failures, each kind in the order given. Bad
    changes (an unknown event, a time outside the horizon, a move that breaks the timeline,
    an insert outside an Attitude Hold or with no table for some array) raise ``InputError``
    naming the change."""
    order = (MoveEvent, CancelEvent, InsertEvent, StuckJoint, PreferencesChange)
    changes = sorted(changes, key=lambda ch: next(
        (i for i, kind in enumerate(order) if isinstance(ch, kind)), len(order)))
    events = list(instance.timeline.events)
    thrusters = list(instance.timeline.thrusters)
    initial = dict(instance.initial_state)
    failures = list(instance.restrictions)
    timeline_changed = False
    inserted: dict[int, InsertEvent] = {}  # the new events' row numbers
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
        elif isinstance(ch, InsertEvent):
            events, thrusters, number = _insert(instance, events, thrusters, ch)
            inserted[number] = ch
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
        timeline = Timeline(events=tuple(events), thrusters=tuple(thrusters), source=old.source,
                            horizon_end_override=instance.horizon_end)
        what = ", ".join(c.text() for c in changes
                         if isinstance(c, MoveEvent | CancelEvent | InsertEvent))
        headers_file = str(instance.path / HEADERS_FILE)
        try:
            timeline, configs, unresolved = configure(timeline, list(instance.headers),
                                                      headers_file, strict=False)
        except InputError as exc:
            raise InputError(f"the changed timeline does not hold: {exc}", where=what) from None
        for u in unresolved:  # an inserted event's tables first: its keys are what to fix
            if configs[u.configuration].event.number in inserted:
                raise InputError(_no_table(u, configs[u.configuration], headers_file),
                                 where=inserted[configs[u.configuration].event.number].text())
        if unresolved:
            raise InputError(f"the changed timeline does not hold: "
                             f"{unresolved[0].message(headers_file)}", where=what)
        out = replace(out, timeline=timeline, configurations=tuple(configs),
                      unresolved=tuple(unresolved))
    return out


def _no_table(u: Unresolved, cfg, headers_file: str) -> str:
    """An inserted event's missing table: the array, the type and every header key tried."""
    c = cfg.context
    keys = (f"event {c.event}, solar beta {c.solar_beta}, attitude {c.attitude}/{c.frame}, "
            f"YPR {c.yaw:.1f}/{c.pitch:.1f}/{c.roll:.1f}, thrusters R {c.roll_thruster} "
            f"P {c.pitch_thruster} Y {c.yaw_thruster}, contingency "
            f"{'Y' if c.contingency else 'N'}")
    what = ("no header row matches" if u.reason == "no table"
            else f"header rows {', '.join(map(str, u.candidates))} match equally")
    rows = ", ".join(map(str, u.candidates)) or "none"
    return (f"array {u.array} has no {TABLE_TYPE_NAMES[u.type]} ({u.type}) table for the "
            f"inserted event at {u.time}: {what} in {headers_file} for keys {keys} "
            f"(rows of {u.array} {u.type}: {rows})")


def new_events(original: Instance, changed: Instance) -> list[Event]:
    """The changed timeline's events that the original does not have (by row number): the
    inserted events and the second part of a hold an insert split."""
    known = {e.number for e in original.timeline.events}
    return [e for e in changed.timeline.events if e.number not in known]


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
    if e.start is not None:  # a fixed event
        delta = t - e.start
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


def _insert(instance: Instance, events: list[Event], thrusters: list[ThrusterRow],
            ch: InsertEvent) -> tuple[list[Event], list[ThrusterRow], int]:
    """The event placed into the Attitude Hold whose span (on the nominal timeline: flexible
    events at their latest start) holds all of ``[start, stop)``. The hold keeps its row
    number for the part before the event; a part after it is a new row numbered after the
    inserted one; a part of no length is not kept. Returns the new event's row number."""
    where = ch.text()
    _in_horizon(instance, ch.start, where)
    if ch.stop > instance.horizon_end:
        raise InputError(f"it would end at {fm(ch.stop)}, after the horizon end "
                         f"{fm(instance.horizon_end)}", where=where)
    try:
        draft = scheduled(Timeline(events=tuple(events), thrusters=tuple(thrusters),
                                   source=instance.timeline.source,
                                   horizon_end_override=instance.horizon_end))
    except InputError as exc:
        raise InputError(f"the changed timeline does not hold: {exc}", where=where) from None
    bounds = draft.nominal_boundaries()
    i = max(k for k in range(len(events)) if bounds[k] <= ch.start)
    hold, begin, end = events[i], bounds[i], bounds[i + 1]
    span = f"{fm(begin)}-{fm(end)}"
    if hold.name.kind != ATTITUDE_HOLD:
        raise InputError(f"{fm(ch.start)} falls in {hold.id} {hold.name} ({span}), not an "
                         "Attitude Hold: an event is inserted into an Attitude Hold",
                         where=where)
    if ch.stop > end:
        after = events[i + 1]
        raise InputError(f"until {fm(ch.stop)} it overlaps {after.id} {after.name} (from "
                         f"{fm(end)}): it must fit in the Attitude Hold {hold.id} ({span})",
                         where=where)
    top = max(e.number for e in events)
    number = top + 1
    yaw, pitch, roll = ch.ypr if ch.ypr is not None else (hold.yaw, hold.pitch, hold.roll)
    new = replace(hold, number=number, name=ch.kind, start=ch.start, stop=ch.stop,
                  latest_start=None, yaw=yaw, pitch=pitch, roll=roll,
                  attitude=ch.attitude or hold.attitude, frame=ch.frame or hold.frame,
                  solar_beta=hold.solar_beta if ch.beta is None else ch.beta,
                  contingency=hold.contingency if ch.contingency is None else ch.contingency)
    pieces = []
    if ch.start > begin:  # the hold until the event: its window as the timeline allowed it
        pieces.append(replace(hold, stop=ch.start if hold.stop is not None else None,
                              latest_start=None if hold.start is not None else
                              draft.windows[i][1]))
    pieces.append(new)
    if ch.stop < end:  # the hold from the event's stop on: pinned there, its stop kept
        rest = replace(hold, start=ch.stop, stop=hold.stop, latest_start=None)
        pieces.append(rest if ch.start == begin else replace(rest, number=top + 2))
    events = events[:i] + pieces + events[i + 1:]
    if ch.thrusters:  # later rows override earlier ones for the event's span
        first = max((r.number for r in thrusters), default=0) + 1
        thrusters = list(thrusters) + [ThrusterRow(first + k, axis, ch.start, ch.stop, value)
                                       for k, (axis, value) in enumerate(ch.thrusters)]
    return events, thrusters, number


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
    starts: list[int] = []
    for e, (lo, hi), nom in zip(changed.timeline.events, changed.timeline.windows, nominal,
                                strict=True):
        t = planned.get(e.id)
        ok = t is not None and (lo - h0) * 60 <= t <= (hi - h0) * 60
        starts.append(t if t is not None and ok else nom)
    if any(b <= a for a, b in zip(starts, starts[1:], strict=False)):
        starts = nominal
    return [a for a in actions if a.name != "segment"] + segment_actions(changed, starts)
