"""Scenario builder: a nominal ops schedule -> event rows, thruster rows and configurations.

The builder walks a nominal schedule forward (it always knows the current time, attitude, solar
beta, docked vehicles and thruster selection), so scenario scripts read like an ops summary:
``b.hold(240); b.dock("Progress", "DC1")``. ``finish()`` turns the schedule into the written rows:
flexible events get a *latest start* (a little after their nominal start, never past the next
event), and thruster changes are asserted to sit on boundaries that no flexible choice can move,
so every event has exactly one thruster configuration (one configuration per event).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .model import AXES, NO_TURN_EVENTS, Config, Event, ThrusterRow

#: Torque-equilibrium-like nominal YPR (yaw, pitch, roll) per attitude / frame.
NOMINAL_YPR: dict[tuple[str, str], tuple[float, float, float]] = {
    ("XVV", "LVLH"): (355.0, 357.3, 358.0),
    ("XVV", "XPOP"): (12.0, 0.0, 3.5),
    ("XPH", "LVLH"): (0.0, 270.0, 0.0),
    ("XPH", "XPOP"): (2.5, 355.0, 0.0),
    ("YVV", "LVLH"): (90.0, 357.0, 0.0),
    ("YVV", "XPOP"): (88.0, 0.0, 359.0),
}
#: YPR flown during a reboost (thrust along the velocity vector), per attitude.
REBOOST_YPR: dict[tuple[str, str], tuple[float, float, float]] = {
    ("XVV", "LVLH"): (5.1, 357.2, 0.0),
    ("XVV", "XPOP"): (8.0, 1.5, 3.5),
    ("XPH", "LVLH"): (3.0, 272.5, 0.0),
    ("XPH", "XPOP"): (4.5, 356.5, 1.0),
    ("YVV", "LVLH"): (92.4, 355.1, 0.0),
    ("YVV", "XPOP"): (90.5, 1.0, 359.0),
}

PROPULSIVE = ("Progress", "ATV")


@dataclass
class _Seg:
    name: str
    params: tuple[str, ...]
    start: int
    dur: int
    flexible: bool
    ypr: tuple[float, float, float]
    attitude: str
    frame: str
    beta: int
    contingency: bool


@dataclass
class ScenarioBuilder:
    """Accumulates a nominal schedule; see the module docstring."""

    start: int
    beta_of: Callable[[int], int]
    rng: np.random.Generator
    sarj_rate: int = 9
    attitude: str = "XVV"
    frame: str = "LVLH"
    contingency: bool = False
    cmg_quiet: bool = False  # CMGs hold attitude in quiet periods (thrusters only for events)
    docked: dict[str, str] = field(default_factory=dict)  # port -> spacecraft
    t: int = 0
    segs: list[_Seg] = field(default_factory=list)
    rows: list[ThrusterRow] = field(default_factory=list)
    _thr: dict[str, ThrusterRow] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.t = self.start
        self._apply_thrusters(self._baseline())

    # ----------------------------------------------------------------- thrusters
    def _baseline(self) -> dict[str, ThrusterRow]:
        """Thruster selection between events, from what is docked (spec Figure 3 pattern)."""
        t = self.t
        if self.cmg_quiet:
            return {ax: ThrusterRow(t, ax, "ISS-CMG") for ax in AXES}
        for port, sc in sorted(self.docked.items()):
            if sc == "Orbiter":
                return {ax: ThrusterRow(t, ax, "Docked", sc, port) for ax in AXES}
        for port in ("DC1", "SM", "FGB"):
            sc = self.docked.get(port)
            if sc in PROPULSIVE:
                return {
                    "R": ThrusterRow(t, "R", "ISS-SM"),
                    "P": ThrusterRow(t, "P", "Docked", sc, port),
                    "Y": ThrusterRow(t, "Y", "Docked", sc, port),
                }
        return {ax: ThrusterRow(t, ax, "ISS-SM") for ax in AXES}

    def _apply_thrusters(self, sel: dict[str, ThrusterRow]) -> None:
        for ax in AXES:
            new = sel[ax]
            old = self._thr.get(ax)
            if old is not None and old.start == self.t:
                # two changes at one instant: the later wins, the earlier row disappears
                self.rows.remove(old)
                prev = [r for r in self.rows if r.axis == ax]
                old = prev[-1] if prev else None
                if old is not None:
                    self._thr[ax] = old
            if old is None or old.value != new.value:
                row = ThrusterRow(self.t, ax, new.thruster, new.spacecraft, new.port)
                self.rows.append(row)
                self._thr[ax] = row

    # ----------------------------------------------------------------- events
    def seg(
        self,
        name: str,
        dur: int,
        params: tuple[str, ...] = (),
        *,
        flexible: bool = False,
        ypr: tuple[float, float, float] | None = None,
        beta: int | None = None,
    ) -> None:
        """Append one event of nominal duration ``dur`` minutes at the current time
        (``beta``: the event's solar beta when not the drift's value now)."""
        if ypr is None:
            ypr = self.nominal_ypr()
        if beta is None:
            beta = int(self.beta_of(self.t))
        self.segs.append(
            _Seg(name, params, self.t, dur, flexible, ypr, self.attitude, self.frame,
                 beta, self.contingency)
        )
        self.t += dur

    def nominal_ypr(self) -> tuple[float, float, float]:
        return NOMINAL_YPR[(self.attitude, self.frame)]

    def hold(self, dur: int, *, flexible: bool = False) -> None:
        self.seg("Attitude Hold", dur, flexible=flexible)

    def hold_on(self, dur: int) -> None:
        """A fixed Attitude Hold in the previous event's YPR and solar beta: the station stays
        as the event left it (say in reboost attitude) for a while, so its power and shadowing
        tables carry over and a state held through a no-turn event stays legal after it."""
        last = self.segs[-1]
        self.seg("Attitude Hold", dur, ypr=last.ypr, beta=last.beta)

    def dock(self, spacecraft: str, port: str, *, approach: int = 120, dur: int = 45,
             flexible_approach: bool = True) -> None:
        """Approach (flexible) then a fixed Docking; thrusters switch once it is hard-docked."""
        self.seg("Approach", approach, (spacecraft,), flexible=flexible_approach)
        self._firing_thrusters()
        self.seg("Docking", dur, (spacecraft, port))
        self.docked[port] = spacecraft
        self._apply_thrusters(self._baseline())

    def undock(self, spacecraft: str, *, dur: int = 40, port: str | None = None) -> None:
        if port is None:
            port = next(p for p, s in sorted(self.docked.items()) if s == spacecraft)
        assert self.docked.get(port) == spacecraft, f"{spacecraft} is not docked at {port}"
        self._firing_thrusters()
        self.seg("Undocking", dur, (spacecraft,))
        del self.docked[port]
        self._apply_thrusters(self._baseline())

    def reboost(self, dur: int = 60) -> None:
        """Reboost on the aft port's engines if a propulsive vehicle is there, else the SM's."""
        sc = self.docked.get("SM")
        pitch = (ThrusterRow(self.t, "P", "Docked", sc, "SM") if sc in PROPULSIVE
                 else ThrusterRow(self.t, "P", "ISS-SM"))
        self._apply_thrusters({"R": ThrusterRow(self.t, "R", "ISS-SM"), "P": pitch,
                               "Y": ThrusterRow(self.t, "Y", "ISS-SM")})
        self.seg("Reboost", dur, ypr=REBOOST_YPR.get((self.attitude, self.frame)))
        self._apply_thrusters(self._baseline())

    def maneuver(self, kind: str, *, dur: int = 40, attitude: tuple[str, str] | None = None
                 ) -> None:
        """A fixed Maneuver; an attitude maneuver ends in the new attitude (carried by its row)."""
        self._firing_thrusters()
        if attitude is not None:
            self.attitude, self.frame = attitude
        self.seg("Maneuver", dur, (kind,))
        self._apply_thrusters(self._baseline())

    def _firing_thrusters(self) -> None:
        """During firing events the CMGs hand over to jets (only matters with ``cmg_quiet``)."""
        if self.cmg_quiet:
            self.cmg_quiet = False
            self._apply_thrusters(self._baseline())
            self.cmg_quiet = True

    # ----------------------------------------------------------------- output
    def finish(self, *, last_flexible: bool = False) -> tuple[list[Event], list[ThrusterRow]]:
        """Write the rows: fixed events keep start/stop, flexible ones get a latest start."""
        events: list[Event] = []
        n = len(self.segs)
        for i, s in enumerate(self.segs):
            flexible = s.flexible or (last_flexible and i == n - 1)
            if i == 0:
                flexible = False  # the horizon starts at a fixed time
            if flexible:
                prev_fixed = not self.segs[i - 1].flexible
                slack = 0
                if not prev_fixed:
                    # latest start somewhat after the nominal one, leaving >= 30 min of event
                    room = s.dur - 30
                    if room > 0:
                        slack = int(self.rng.integers(0, min(room, 90) + 1)) // 5 * 5
                latest = s.start + slack
                events.append(self._event(s, latest, None))
            else:
                events.append(self._event(s, s.start, s.start + s.dur))
        self._check(events)
        return events, list(self.rows)

    def _event(self, s: _Seg, start: int, stop: int | None) -> Event:
        return Event(start=start, stop=stop, name=s.name, params=s.params, beta=s.beta,
                     yaw=s.ypr[0], pitch=s.ypr[1], roll=s.ypr[2], attitude=s.attitude,
                     frame=s.frame, contingency=s.contingency, sarj_rate=self.sarj_rate,
                     nominal_start=s.start, nominal_stop=s.start + s.dur)

    def _check(self, events: list[Event]) -> None:
        fixed_boundaries = fixed_boundary_times(events)
        for row in self.rows:
            assert row.start in fixed_boundaries, (
                f"thruster change at {row.start} is not on a fixed event boundary")
        for e in events:
            if e.name in NO_TURN_EVENTS:
                assert e.fixed, f"{e.full_name} should be fixed"
        latest = [e.start for e in events]
        assert all(a < b for a, b in zip(latest, latest[1:], strict=False)), "starts must increase"


def fixed_boundary_times(events: list[Event]) -> set[int]:
    """Times no flexible choice can move: the horizon start and both ends of fixed events."""
    times = {events[0].start}
    for e in events:
        if e.fixed:
            times.add(e.start)
            assert e.stop is not None
            times.add(e.stop)
    return times


def thruster_state(rows: list[ThrusterRow], t: int) -> tuple[str, str, str]:
    """Value of each axis at time ``t`` (the last row of the axis starting at or before t)."""
    out: dict[str, str] = {}
    for ax in AXES:
        cands = [r for r in rows if r.axis == ax and r.start <= t]
        assert cands, f"no thruster row for axis {ax} at {t}"
        out[ax] = max(cands, key=lambda r: r.start).value
    return (out["R"], out["P"], out["Y"])


def configurations(events: list[Event], rows: list[ThrusterRow]) -> list[Config]:
    """One configuration per event (thruster changes sit on fixed boundaries, see module doc)."""
    return [
        Config(event=e.full_name, beta=e.beta, attitude=e.attitude, frame=e.frame, yaw=e.yaw,
               pitch=e.pitch, roll=e.roll, contingency=e.contingency,
               thrusters=thruster_state(rows, e.nominal_start))
        for e in events
    ]
