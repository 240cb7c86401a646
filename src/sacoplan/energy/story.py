"""The energy story of one plan as records, for the report to draw: the energy over time (the
ground's pessimistic prediction and the actual trace), each activity with its decision and
threshold, the pointing and payload states, the TCs sent.

Every number comes from the model the planners use (``model.Simulator``), run on the TCs that
were sent, so the picture is what the planners judged, not a redrawing of it.
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.energy.model import (
    DOWNLINK,
    MANEUVER,
    MISSION,
    STANDBY,
    EnergyModel,
    Simulator,
    initial_state,
)
from sacoplan.energy.onboard import Decision, OnboardResult
from sacoplan.energy.scenario import Scenario
from sacoplan.energy.tc import BasicTC, SyntheticTC

POINTING_NAMES = {STANDBY: "Standby", MISSION: "Mission", DOWNLINK: "Downlink",
                  MANEUVER: "maneuver"}


@dataclass(frozen=True)
class Series:
    """Energy at the given times, linear in between (saturation kinks included)."""

    name: str
    times: tuple[float, ...]
    levels: tuple[float, ...]

    @property
    def minimum(self) -> float:
        """The lowest level of the series."""
        return min(self.levels)


@dataclass(frozen=True)
class ActivityBar:
    """One synthetic activity: when it runs, what was decided and why.

    ``status`` is ``mandatory``, ``accepted`` or ``rejected`` (an optional activity);
    ``threshold`` is None for a mandatory one; ``projected`` is the onboard's pessimistic
    projection at its start (None where no onboard decided it)."""

    tc: str
    kind: str
    start: int
    end: int
    status: str
    threshold: float | None
    reason: str
    projected: float | None


@dataclass(frozen=True)
class Span:
    """A stretch in one pointing mode (``row`` "pointing") or payload mode ("payload")."""

    row: str
    state: str
    start: float
    end: float


@dataclass(frozen=True)
class EnergyStory:
    """Everything one energy picture shows."""

    title: str
    start: int
    end: int
    emin: float
    emax: float
    nights: tuple[tuple[int, int], ...]
    predicted: Series
    actual: Series
    activities: tuple[ActivityBar, ...]
    spans: tuple[Span, ...]
    sent: tuple[BasicTC, ...]
    error: str | None  # the actual trace's first failure, if any


def energy_series(sc: Scenario, model: EnergyModel, tcs: list[BasicTC], name: str) -> Series:
    """Φ of ``tcs`` from E0 under ``model``, with the point where a charging piece reaches
    Emax, so a saturated battery draws flat."""
    sysm = sc.system
    state = initial_state(sysm, sc.start, sc.e0)
    pieces: list = []
    Simulator(sysm, model, check_energy=False).run(state, tcs, max(sc.end, state.time), pieces)
    times, levels = [float(sc.start)], [sc.e0]
    e = sc.e0
    for p in pieces:
        nxt = e + p.net * (p.t1 - p.t0)
        if nxt > sysm.emax and e < sysm.emax and p.net > 0:
            times.append(p.t0 + (sysm.emax - e) / p.net)
            levels.append(sysm.emax)
        e = min(sysm.emax, nxt)
        times.append(float(p.t1))
        levels.append(e)
    return Series(name, tuple(times), tuple(levels))


def _clock_ends(sc: Scenario, tc: BasicTC) -> int:
    """When the transition ``tc`` starts is over (a maneuver, a payload operation)."""
    sysm = sc.system
    if tc.name == "TC_PF_PTG":
        return tc.time + sysm.maneuver[tc.args[0]]
    if tc.name == "TC_CU_ACQ":
        return tc.time + tc.args[1]
    durations = {"TC_CU_ON": sysm.du_on, "TC_CU_OFF": sysm.du_off,
                 "TC_CU_DL": sysm.du_download, "TC_CU_RM": sysm.du_remove}
    return tc.time + durations[tc.name]


def mode_spans(sc: Scenario, tcs: list[BasicTC]) -> tuple[Span, ...]:
    """The pointing and payload modes over the horizon when ``tcs`` run (modes change only at
    a TC or at the end of the transition it starts)."""
    sim = Simulator(sc.system, sc.m1, check_energy=False)
    state = initial_state(sc.system, sc.start, sc.e0)
    end = max([sc.end, *(tc.time for tc in tcs)])
    cuts = sorted({sc.start, end, *(t for tc in tcs for t in (tc.time, _clock_ends(sc, tc))
                                    if sc.start <= t <= end)})
    ordered = sorted(tcs, key=lambda tc: tc.sort_key)
    k = 0
    marks: list[tuple[int, str, str]] = []
    for t in cuts:
        sim.advance(state, t)
        while k < len(ordered) and ordered[k].time <= t:
            sim.apply(state, ordered[k])
            k += 1
        pointing = POINTING_NAMES[state.pf_mode]
        if state.pf_mode == DOWNLINK:
            pointing += f" {state.pointed_station}"
        marks.append((t, pointing, state.cu_mode))
    spans: list[Span] = []
    for row, col in (("pointing", 1), ("payload", 2)):
        run_start, run_state = marks[0][0], str(marks[0][col])
        for mark in marks[1:]:
            if str(mark[col]) != run_state:
                spans.append(Span(row, run_state, run_start, mark[0]))
                run_start, run_state = mark[0], str(mark[col])
        if end > run_start:
            spans.append(Span(row, run_state, run_start, end))
    return tuple(spans)


def _extent(sc: Scenario, s: SyntheticTC) -> int:
    return s.time + (s.duration if s.kind == "ACQ" else sc.system.du_download)


def activity_bars(sc: Scenario, plan: list[SyntheticTC], result: OnboardResult | None
                  ) -> tuple[ActivityBar, ...]:
    """One bar per synthetic activity. With an onboard ``result``: its decisions (a mandatory
    activity it could not place is ``rejected``, reason ``lost``); without: every activity
    activated, as the ground instantiates the plan."""
    decided: dict[SyntheticTC, Decision] = {}
    if result is not None:
        for made in result.decisions:
            decided[made.syn] = made
    bars = []
    for s in sorted(plan, key=lambda s: (s.time, s.kind != "ACQ")):
        d = decided.get(s)
        threshold = None if s.mandatory else s.threshold
        if result is None:
            status = "mandatory" if s.mandatory else "accepted"
            reason, projected = "every activity activated (fully instantiated plan)", None
        elif d is None:
            status = "mandatory" if s.mandatory else "rejected"
            reason, projected = "never decided (after the horizon)", None
        else:
            ok = d.accepted
            status = "mandatory" if s.mandatory and ok else ("accepted" if ok else "rejected")
            reason = "lost: the rules cannot place it" if s.mandatory and not ok else d.reason
            projected = None if d.projected != d.projected else d.projected  # NaN: not placed
        bars.append(ActivityBar(str(s), s.kind, s.time, _extent(sc, s), status, threshold,
                                reason, projected))
    return tuple(bars)


def story(sc: Scenario, plan: list[SyntheticTC], tcs: list[BasicTC], title: str,
          result: OnboardResult | None = None, actual: EnergyModel | None = None
          ) -> EnergyStory:
    """The story of ``tcs`` (what the onboard sent, ``result``; or the ground's fully
    instantiated plan) for the synthetic ``plan``: M1's prediction, the actual profile's trace
    (``actual``, default the scenario's), the modes, the decisions."""
    actual = actual or sc.actual
    state = initial_state(sc.system, sc.start, sc.e0)
    Simulator(sc.system, actual).run(state, tcs, sc.end)
    return EnergyStory(
        title=title, start=sc.start, end=sc.end, emin=sc.system.emin, emax=sc.system.emax,
        nights=sc.system.nights,
        predicted=energy_series(sc, sc.m1, tcs, "ground prediction (M1)"),
        actual=energy_series(sc, actual, tcs, f"actual ({actual.name})"),
        activities=activity_bars(sc, plan, result), spans=mode_spans(sc, tcs),
        sent=tuple(sorted(tcs, key=lambda tc: tc.sort_key)), error=state.error)
