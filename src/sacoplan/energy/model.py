"""System model of the paper's §2 and Table 1: what each basic TC does to the satellite state,
and how the state and the energy level evolve as time flows.

One model serves everybody: the ground checks its fully instantiated plans with it (model M1 or
M2), the onboard planner projects its state with it (no-production model), and the Monte-Carlo
simulator plays the actual energy profile with it. Only the ``EnergyModel`` changes.
"""

from __future__ import annotations

import bisect
import copy
from dataclasses import dataclass, field

from sacoplan.energy.tc import N_IDS, BasicTC

# Pointing modes, with the TC_PF_PTG mode codes of the paper (0 Standby, 1 Mission, 2 Downlink).
STANDBY, MISSION, DOWNLINK = 0, 1, 2
MANEUVER = 3  # transient: an ongoing TC_PF_PTG

PAYLOAD_MODES = ("OFF", "ON", "OFF_ON", "ON_OFF", "ACQUISITION", "DOWNLOAD", "REMOVE")

# The one allowance for floating-point error on an energy level (docs/energy.md, "Tolerance").
# Two computations of the same level (the ground's recursion over pieces, the simulator's sums
# step by step) differ by ~1e-13 over a day; every decision (thresholds rounded up, the
# onboard's comparison with θ, the ground's checks) is exact, and only the state model, the
# judge of a trace, allows this much below Emin, so noise never flags a plan and a flag is a
# real shortfall.
ENERGY_TOLERANCE = 1e-9


def below_emin(level: float, emin: float) -> bool:
    """Is ``level`` below Emin by more than floating-point error (``ENERGY_TOLERANCE``)?"""
    return level < emin - ENERGY_TOLERANCE


@dataclass(frozen=True)
class Power:
    """Power (energy per time unit): produced by pointing mode in the sun, used by payload mode."""

    platform: float
    payload: dict[str, float]
    production: dict[int, float]  # keys STANDBY, MISSION, DOWNLINK, MANEUVER


@dataclass(frozen=True)
class EnergyModel:
    """A way of predicting energy: the conservative M1, the expected M2, the onboard no-production
    projection, or one sampled actual profile.

    ``production_factor`` is a step function given by breakpoints ``(time, factor)``; before the
    first breakpoint the factor is 1. Consumption is scaled by ``consumption_factor``.
    """

    name: str
    production_factor: tuple[tuple[int, float], ...] = ((0, 1.0),)
    consumption_factor: float = 1.0
    no_production: bool = False

    def factor_at(self, t: int) -> float:
        """The production factor in force at ``t`` (1 before the first breakpoint)."""
        times = [b[0] for b in self.production_factor]
        i = bisect.bisect_right(times, t) - 1
        return self.production_factor[i][1] if i >= 0 else 1.0


@dataclass(frozen=True)
class System:
    """The satellite: energy bounds, durations of the transient modes, powers, night periods."""

    emin: float
    emax: float
    du_download: int
    du_remove: int
    du_on: int  # OFF_ON transition
    du_off: int  # ON_OFF transition
    maneuver: dict[int, int]  # actual maneuver duration by target mode
    power: Power
    nights: tuple[tuple[int, int], ...] = ()
    data_rate: int = 1  # memory units per acquisition time unit
    memory_capacity: int = 10**9

    def sun(self, t: int) -> bool:
        """Is the satellite in sunlight at ``t`` (outside every night)?"""
        return not any(a <= t < b for a, b in self.nights)


@dataclass(frozen=True)
class Piece:
    """A stretch of time with constant production and consumption (eq. 4's [t_k, t_k+1])."""

    t0: int
    t1: int
    production: float
    consumption: float

    @property
    def net(self) -> float:
        """Production minus consumption: the rate at which the battery charges."""
        return self.production - self.consumption


@dataclass
class SatState:
    """Table 1 of the paper, plus the minimum energy seen so far and the first error."""

    time: int
    energy: float  # energyLowerBound
    memory_available: int
    recorded: list[bool] = field(default_factory=lambda: [False] * N_IDS)
    downloaded: list[bool] = field(default_factory=lambda: [False] * N_IDS)
    volume: list[int] = field(default_factory=lambda: [0] * N_IDS)
    pf_mode: int = STANDBY
    pf_target: int = STANDBY
    pointed_station: int = -1
    active_pf_clock: bool = False
    pf_clock_next_time: int = 0
    max_du_to_standby: int = 0
    cu_mode: str = "OFF"
    cu_next_mode: str = "OFF"
    ongoing_acq_id: int = -1
    active_cu_clock: bool = False
    cu_clock_next_time: int = 0
    valid: bool = True
    error: str | None = None
    min_energy: float = float("inf")
    pending_record: int = -1  # acquisition finishing at cu_clock_next_time
    pending_remove: int = -1
    pending_download: int = -1

    def copy(self) -> SatState:
        """An independent copy, so a projection can run ahead without touching the real state."""
        return copy.deepcopy(self)

    def fail(self, message: str) -> None:
        """Record the first failure (energy, memory, timing) and keep it: later ones follow from
        it."""
        if self.valid:
            self.valid = False
            self.error = f"t={self.time}: {message}"


def initial_state(system: System, time: int, energy: float) -> SatState:
    """The satellite at the scenario start: its energy, an empty memory."""
    return SatState(time=time, energy=energy, memory_available=system.memory_capacity,
                    min_energy=energy)


class Simulator:
    """Advance a ``SatState`` through time and basic TCs under one energy model."""

    def __init__(self, system: System, model: EnergyModel, check_energy: bool = True):
        self.system = system
        self.model = model
        self.check_energy = check_energy
        bps = {t for n in system.nights for t in n}
        if not model.no_production:
            bps |= {t for t, _ in model.production_factor}
        self._breaks = sorted(bps)

    def rates(self, state: SatState, t: int) -> tuple[float, float]:
        """(production, consumption) at ``t`` in this state, under this energy model."""
        p = self.system.power
        cons = self.model.consumption_factor * (p.platform + p.payload.get(state.cu_mode, 0.0))
        if self.model.no_production or not self.system.sun(t):
            return 0.0, cons
        return self.model.factor_at(t) * p.production[state.pf_mode], cons

    def advance(self, state: SatState, t: int, pieces: list[Piece] | None = None) -> None:
        """Let time flow to ``t``: integrate energy with saturation at Emax, fire mode clocks."""
        sysm = self.system
        while state.time < t:
            nxt = t
            if state.active_pf_clock and state.pf_clock_next_time < nxt:
                nxt = max(state.pf_clock_next_time, state.time)
            if state.active_cu_clock and state.cu_clock_next_time < nxt:
                nxt = max(state.cu_clock_next_time, state.time)
            i = bisect.bisect_right(self._breaks, state.time)
            if i < len(self._breaks) and self._breaks[i] < nxt:
                nxt = self._breaks[i]
            if nxt > state.time:
                prod, cons = self.rates(state, state.time)
                if pieces is not None:
                    pieces.append(Piece(state.time, nxt, prod, cons))
                e = state.energy + (prod - cons) * (nxt - state.time)
                if e > sysm.emax:
                    e = sysm.emax
                state.energy = e
                state.time = nxt
                state.min_energy = min(state.min_energy, e)
                if self.check_energy and below_emin(e, sysm.emin):
                    state.fail(f"energy {e:.4g} below Emin {sysm.emin:g}")
            self._fire_clocks(state)
        self._fire_clocks(state)

    def _fire_clocks(self, state: SatState) -> None:
        if state.active_pf_clock and state.pf_clock_next_time <= state.time:
            state.active_pf_clock = False
            state.pf_mode = state.pf_target
        if state.active_cu_clock and state.cu_clock_next_time <= state.time:
            state.active_cu_clock = False
            mode = state.cu_mode
            state.cu_mode = state.cu_next_mode
            if mode == "ACQUISITION" and state.pending_record >= 0:
                state.recorded[state.pending_record] = True
                state.pending_record = -1
            elif mode == "DOWNLOAD" and state.pending_download >= 0:
                state.downloaded[state.pending_download] = True
                state.pending_download = -1
            elif mode == "REMOVE" and state.pending_remove >= 0:
                i = state.pending_remove
                state.recorded[i] = False
                state.downloaded[i] = False
                state.memory_available += state.volume[i]
                state.volume[i] = 0
                state.pending_remove = -1
            state.ongoing_acq_id = -1

    def _cu_transition(self, state: SatState, mode: str, duration: int, after: str) -> None:
        state.cu_mode = mode
        state.cu_next_mode = after
        state.active_cu_clock = True
        state.cu_clock_next_time = state.time + duration

    def apply(self, state: SatState, tc: BasicTC, pieces: list[Piece] | None = None) -> None:
        """Execute ``tc`` at its time tag (time flows to it first)."""
        self.advance(state, tc.time, pieces)
        sysm = self.system
        name, args = tc.name, tc.args
        if name == "TC_PF_PTG":
            mode, station = args
            if state.cu_mode in ("ACQUISITION", "DOWNLOAD"):
                state.fail(f"{tc} during an ongoing {state.cu_mode.lower()}")
            if not state.active_pf_clock and state.pf_mode == mode and (
                    mode != DOWNLINK or state.pointed_station == station):
                return
            state.pf_mode = MANEUVER
            state.pf_target = mode
            state.pointed_station = station
            state.active_pf_clock = True
            state.pf_clock_next_time = tc.time + sysm.maneuver[mode]
        elif name == "TC_CU_ON":
            if state.cu_mode != "OFF":
                state.fail(f"{tc} while the payload is {state.cu_mode}")
                return
            self._cu_transition(state, "OFF_ON", sysm.du_on, "ON")
        elif name == "TC_CU_OFF":
            if state.cu_mode != "ON":
                state.fail(f"{tc} while the payload is {state.cu_mode}")
                return
            self._cu_transition(state, "ON_OFF", sysm.du_off, "OFF")
        elif name == "TC_CU_ACQ":
            acq_id, duration = args
            volume = duration * sysm.data_rate
            if state.cu_mode != "ON":
                state.fail(f"{tc} while the payload is {state.cu_mode}")
            elif state.pf_mode != MISSION:
                state.fail(f"{tc} without the Mission pointing")
            elif state.recorded[acq_id]:
                state.fail(f"{tc}: file identifier {acq_id} already holds data")
            elif volume > state.memory_available:
                state.fail(f"{tc}: mass memory full")
            if not state.valid:
                return
            state.memory_available -= volume
            state.volume[acq_id] = volume
            state.ongoing_acq_id = acq_id
            state.pending_record = acq_id
            self._cu_transition(state, "ACQUISITION", duration, "ON")
        elif name == "TC_CU_DL":
            acq_id, station = args
            if state.cu_mode != "ON":
                state.fail(f"{tc} while the payload is {state.cu_mode}")
            elif state.pf_mode != DOWNLINK or state.pointed_station != station:
                state.fail(f"{tc} without the Downlink pointing to station {station}")
            elif not state.recorded[acq_id]:
                state.fail(f"{tc}: no data recorded under identifier {acq_id}")
            if not state.valid:
                return
            state.ongoing_acq_id = acq_id
            state.pending_download = acq_id
            self._cu_transition(state, "DOWNLOAD", sysm.du_download, "ON")
        elif name == "TC_CU_RM":
            (acq_id,) = args
            if state.cu_mode != "ON":
                state.fail(f"{tc} while the payload is {state.cu_mode}")
                return
            if not state.recorded[acq_id]:
                state.fail(f"{tc}: no data recorded under identifier {acq_id}")
                return
            state.ongoing_acq_id = acq_id
            state.pending_remove = acq_id
            self._cu_transition(state, "REMOVE", sysm.du_remove, "ON")
        else:  # pragma: no cover - parse_tc_line rejects unknown names
            raise ValueError(name)

    def run(self, state: SatState, tcs: list[BasicTC], until: int,
            pieces: list[Piece] | None = None) -> SatState:
        """Apply ``tcs`` (any order, run in time order) and let time flow to ``until``."""
        for tc in sorted(tcs, key=lambda x: x.sort_key):
            if tc.time > until:
                break
            self.apply(state, tc, pieces)
        self.advance(state, until, pieces)
        return state


def timeline(system: System, model: EnergyModel, tcs: list[BasicTC], start: int, end: int,
             energy: float | None = None) -> tuple[list[Piece], SatState]:
    """Constant-rate pieces of a fully instantiated plan over ``[start, end]``, final state."""
    state = initial_state(system, start, system.emax if energy is None else energy)
    pieces: list[Piece] = []
    Simulator(system, model, check_energy=False).run(state, tcs, end, pieces)
    return pieces, state
