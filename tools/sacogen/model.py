"""Plain data of an instance: events, thruster rows, header rows and configurations.

Times are absolute minutes since day 0, 00:00 GMT, so ``DDD/HH:MM`` is a direct conversion and
the day of year survives (the parsers count minutes from the horizon start; we do not need to).
"""

from __future__ import annotations

from dataclasses import dataclass, field

ARRAYS: tuple[str, ...] = ("P1", "P2", "P3", "P4", "S1", "S2", "S3", "S4")
SIDES: dict[str, tuple[str, ...]] = {
    "port": ("P1", "P2", "P3", "P4"),
    "stbd": ("S1", "S2", "S3", "S4"),
}
TYPES: tuple[str, ...] = ("P", "L", "S", "E")
AXES: tuple[str, ...] = ("R", "P", "Y")

#: Events during which no joint may turn (RULINGS §5); the generator keeps them short and
#: surrounds them with turnable events long enough for a SARJ turn plus a lock.
NO_TURN_EVENTS: frozenset[str] = frozenset({"Docking", "Undocking", "Reboost", "Maneuver"})
#: Events whose thruster firings create loads (L tables) and plumes (E tables).
FIRING_EVENTS: frozenset[str] = NO_TURN_EVENTS


def fmt_time(t: int, *, short_hour: bool = False) -> str:
    """Absolute minutes -> ``DDD/HH:MM`` (``DDD/H:MM`` with ``short_hour``, as spec Figure 2)."""
    day, rem = divmod(t, 1440)
    hh, mm = divmod(rem, 60)
    return f"{day:03d}/{hh}:{mm:02d}" if short_hour else f"{day:03d}/{hh:02d}:{mm:02d}"


def at(day: int, hh: int = 0, mm: int = 0) -> int:
    """``DDD/HH:MM`` -> absolute minutes."""
    return day * 1440 + hh * 60 + mm


@dataclass
class Event:
    """One row of the event timeline (spec Figure 2).

    ``stop is None`` makes the event flexible: ``start`` is then its *latest* start.
    ``nominal_start``/``nominal_stop`` record the schedule the generator had in mind (used only
    to place thruster changes and to describe the instance; they are not written).
    """

    start: int
    stop: int | None
    name: str
    params: tuple[str, ...] = ()
    beta: int = 0
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    attitude: str = "XVV"
    frame: str = "LVLH"
    contingency: bool = False
    sarj_rate: int = 9
    nominal_start: int = 0
    nominal_stop: int = 0

    @property
    def full_name(self) -> str:
        """The event name as written: ``Docking (Soyuz, SM)``."""
        return f"{self.name} ({', '.join(self.params)})" if self.params else self.name

    @property
    def fixed(self) -> bool:
        return self.stop is not None

    @property
    def ypr(self) -> tuple[float, float, float]:
        return (self.yaw, self.pitch, self.roll)


@dataclass
class ThrusterRow:
    """One row of the thruster configuration timeline (spec Figure 3)."""

    start: int
    axis: str
    thruster: str  # ISS-SM | ISS-CMG | Docked
    spacecraft: str | None = None
    port: str | None = None
    stop: int | None = None

    @property
    def value(self) -> str:
        """The axis value as the header file spells it: ``Docked Progress DC1``."""
        if self.thruster == "Docked":
            return f"Docked {self.spacecraft} {self.port}"
        return self.thruster


@dataclass
class HeaderRow:
    """One row of ``headers.xlsx``; ``None`` is a wildcard (written blank or ``*``)."""

    array: str
    type: str
    file: str
    beta: int | None = None
    attitude: str | None = None
    frame: str | None = None
    roll: float | None = None
    pitch: float | None = None
    yaw: float | None = None
    event: str | None = None
    roll_thruster: str | None = None
    pitch_thruster: str | None = None
    yaw_thruster: str | None = None
    contingency: bool | None = None


@dataclass(frozen=True)
class Config:
    """What selects tables: everything of an event row plus the thruster value of each axis."""

    event: str  # full name with parameters
    beta: int
    attitude: str
    frame: str
    yaw: float
    pitch: float
    roll: float
    contingency: bool
    thrusters: tuple[str, str, str]  # R, P, Y

    @property
    def event_base(self) -> str:
        return self.event.split("(")[0].strip()

    @property
    def docked_thrusters(self) -> tuple[str, ...]:
        """Distinct docked vehicles controlling some axis (their jets make plumes)."""
        return tuple(sorted({t for t in self.thrusters if t.startswith("Docked")}))


@dataclass(frozen=True)
class TableKey:
    """The header fields (other than array/type/file) shared by the 8 tables of one context.

    ``salt`` only perturbs the drawing (bumped when a feasibility check fails); it is not a
    header field.
    """

    type: str
    beta: int | None = None
    attitude: str | None = None
    frame: str | None = None
    roll: float | None = None
    pitch: float | None = None
    yaw: float | None = None
    event: str | None = None
    thrusters: tuple[str, str, str] | None = None
    contingency: bool | None = None

    def header(self, array: str, file: str) -> HeaderRow:
        thr = self.thrusters or (None, None, None)
        return HeaderRow(
            array=array,
            type=self.type,
            file=file,
            beta=self.beta,
            attitude=self.attitude,
            frame=self.frame,
            roll=self.roll,
            pitch=self.pitch,
            yaw=self.yaw,
            event=self.event,
            roll_thruster=thr[0],
            pitch_thruster=thr[1],
            yaw_thruster=thr[2],
            contingency=self.contingency,
        )


@dataclass
class Instance:
    """Everything written for one bundled instance."""

    name: str
    seed: int
    title: str
    events: list[Event]
    thrusters: list[ThrusterRow]
    headers: list[HeaderRow] = field(default_factory=list)
    tables: dict[str, object] = field(default_factory=dict)  # file -> np.ndarray
    readme: str = ""
