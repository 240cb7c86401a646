"""Events and thruster settings as read from the timeline, with their time windows.

Times are absolute minutes (see ``timefmt``). A fixed event has a start and a stop; a flexible
one only a latest start (spec §2.2). Because the timeline has no gaps, an event ends when the next
one starts; ``start_window`` gives, for each event, the earliest and latest start the rest of the
timeline allows (each event lasting at least one minute).
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.model.vocabulary import NO_TURN_KINDS, EventName

HORIZON_TAIL_MINUTES = 90  # horizon end after a flexible last event (RULINGS §1)


@dataclass(frozen=True)
class Event:
    """One row of the event timeline, with the attitude and rates that hold during it."""

    number: int  # timeline row '#', 1-based
    name: EventName
    start: int | None  # fixed start (absolute minutes), None when flexible
    stop: int | None  # fixed stop, or None
    latest_start: int | None  # for a flexible event
    solar_beta: int
    yaw: float
    pitch: float
    roll: float
    attitude: str
    frame: str
    contingency: bool
    sarj_rate: int

    @property
    def id(self) -> str:
        """Plan-file identifier (RULINGS §8): e01, e02, ..."""
        return f"e{self.number:02d}"

    @property
    def fixed(self) -> bool:
        """Does the event have a fixed start (else only a latest start)?"""
        return self.start is not None

    @property
    def nominal_start(self) -> int:
        """Its start as given: the fixed start, or the latest start of a flexible event."""
        if self.start is not None:
            return self.start
        if self.latest_start is None:  # the reader makes every row one or the other
            raise ValueError(f"event row {self.number} has neither a start nor a latest start")
        return self.latest_start

    @property
    def no_turn(self) -> bool:
        """May no joint turn during this event (docking, undocking, reboost, maneuver)?"""
        return self.name.kind in NO_TURN_KINDS


@dataclass(frozen=True)
class ThrusterRow:
    """One row of the thruster configuration timeline: an axis's thruster from its start."""

    number: int
    axis: str  # R, P or Y
    start: int
    stop: int | None
    value: str  # canonical: ISS-SM, ISS-CMG, Docked Progress DC1


@dataclass(frozen=True)
class Timeline:
    """The two tables of ``timeline.pdf`` as read, with what is derived from them when built:
    the horizon end (a command line may override it) and, once ``windows.scheduled`` has
    checked the timeline, each event's ``(earliest, latest)`` start."""

    events: tuple[Event, ...]
    thrusters: tuple[ThrusterRow, ...]
    source: str = "timeline.pdf"
    horizon_end_override: int | None = None
    windows: tuple[tuple[int, int], ...] = ()  # see windows.scheduled

    def __post_init__(self) -> None:
        for name in ("events", "thrusters", "windows"):  # read-only, whatever was passed
            object.__setattr__(self, name, tuple(getattr(self, name)))

    @property
    def horizon_start(self) -> int:
        """Absolute minute at which planning starts: the first event's start."""
        return self.events[0].nominal_start

    @property
    def horizon_end(self) -> int:
        """Absolute minute at which planning ends (RULINGS §1), the override if one was given."""
        if self.horizon_end_override is not None:
            return self.horizon_end_override
        last = self.events[-1]
        if last.stop is not None:
            return last.stop
        return last.nominal_start + HORIZON_TAIL_MINUTES

    @property
    def sarj_rate(self) -> int:
        """The SARJ turn rate (deg/min), constant over the horizon (checked by
        ``schedule_windows``)."""
        return self.events[0].sarj_rate

    def nominal_boundaries(self) -> list[int]:
        """Start of each event at its nominal time, then the horizon end.

        Nominal is the latest start the timeline allows (``windows``, once computed): a
        flexible event right after a fixed stop is pinned to that stop, whatever its row says.
        """
        if self.windows:
            starts = [hi for _, hi in self.windows]
        else:
            starts = [e.nominal_start for e in self.events]
        return starts + [self.horizon_end]
