"""Earliest/latest start of every event, and the consistency checks of the timeline.

A forward pass gives earliest starts (one minute after the previous start, or the fixed start),
a backward pass the latest ones (the given latest start, which must leave the next event its
minute); an empty window, a latest start the next event does not leave room for, a gap or an
overlap between fixed events is an input error naming the rows.
"""

from __future__ import annotations

from dataclasses import replace

from sacoplan.errors import InputError
from sacoplan.model.timeline import Timeline
from sacoplan.timefmt import format_minutes as fm

MIN_EVENT_MINUTES = 1


def schedule_windows(timeline: Timeline) -> list[tuple[int, int]]:
    """Validate the event timeline and return ``(earliest, latest)`` start per event."""
    events = timeline.events
    src = timeline.source
    if not events:
        raise InputError("the event table has no rows", file=src)
    first = events[0]
    if not first.fixed and first.latest_start is None:
        raise InputError("the first event has no start time", file=src, where="event row 1")
    for a, b in zip(events, events[1:], strict=False):
        if a.stop is not None and b.start is not None and a.stop != b.start:
            kind = "gap" if a.stop < b.start else "overlap"
            raise InputError(
                f"{kind} between fixed events: row {a.number} stops at {fm(a.stop)} but row "
                f"{b.number} starts at {fm(b.start)} (the timeline has no gaps)",
                file=src, where=f"event rows {a.number}-{b.number}")
        if a.start is not None and a.stop is not None and a.stop <= a.start:
            raise InputError(f"stop {fm(a.stop)} is not after start {fm(a.start)}",
                             file=src, where=f"event row {a.number}")
    rates = {e.sarj_rate for e in events}
    if len(rates) != 1:
        raise InputError(f"SARJ turn rate must be constant over the horizon, found "
                         f"{sorted(rates)}", file=src)
    rate = rates.pop()
    if not 9 <= rate <= 30:
        raise InputError(f"SARJ turn rate {rate} outside 9-30 deg/min", file=src)

    n = len(events)
    earliest = [0] * n
    latest = [0] * n
    # forward: a start pinned by the previous event's stop, or one minute after its start
    for i, e in enumerate(events):
        pinned = events[i - 1].stop if i > 0 else None
        if e.start is not None:
            earliest[i] = e.start
        elif pinned is not None:
            earliest[i] = pinned
        elif i == 0:
            earliest[i] = e.nominal_start
        else:
            earliest[i] = earliest[i - 1] + MIN_EVENT_MINUTES
    end = timeline.horizon_end
    for i in range(n - 1, -1, -1):
        e = events[i]
        nxt = latest[i + 1] if i + 1 < n else end
        pinned = events[i - 1].stop if i > 0 else None
        if e.start is not None:
            latest[i] = e.start
        elif pinned is not None:
            latest[i] = pinned
        elif i == 0:
            latest[i] = e.nominal_start
        elif i + 1 < n and e.nominal_start > nxt - MIN_EVENT_MINUTES:
            raise InputError(
                f"latest start {fm(e.nominal_start)} cannot be honoured: the next event (row "
                f"{events[i + 1].number}) starts by {fm(nxt)} and this one lasts at least "
                f"{MIN_EVENT_MINUTES} minute (the start is not clamped)",
                file=src, where=f"event row {e.number}")
        else:
            latest[i] = min(e.nominal_start, nxt - MIN_EVENT_MINUTES)
        if e.stop is not None and i + 1 < n and events[i + 1].start is None:
            pass  # next event pinned to this stop, handled by its own 'pinned'
    for i, e in enumerate(events):
        nxt_latest = latest[i + 1] if i + 1 < n else end
        if earliest[i] > latest[i] or earliest[i] + MIN_EVENT_MINUTES > nxt_latest:
            lo = fm(earliest[i])
            raise InputError(
                f"event {e.name} cannot fit: it cannot start before {lo} but must start by "
                f"{fm(latest[i])} and leave the next event its place "
                f"(next starts by {fm(nxt_latest)})",
                file=src, where=f"event row {e.number}")
    return list(zip(earliest, latest, strict=True))


def scheduled(timeline: Timeline) -> Timeline:
    """The timeline checked and complete with its windows: what every later stage reads."""
    return replace(timeline, windows=tuple(schedule_windows(timeline)))
