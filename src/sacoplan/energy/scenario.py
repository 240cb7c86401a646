"""Scenario files (TOML): the satellite, the energy models, the rules, the candidates.

See ``docs/energy.md`` for every key. Everything a user can get wrong is reported as an
``InputError`` naming the file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sacoplan.energy.model import (
    DOWNLINK,
    MANEUVER,
    MISSION,
    PAYLOAD_MODES,
    STANDBY,
    EnergyModel,
    Power,
    System,
)
from sacoplan.energy.rules import Rules
from sacoplan.energy.tc import N_IDS, SyntheticTC
from sacoplan.errors import InputError
from sacoplan.parse.toml_schema import load_toml


@dataclass(frozen=True)
class Candidate:
    """A candidate acquisition of the ground planner: fixed times, a rank (1 = best)."""

    name: str
    start: int
    duration: int
    rank: float
    file_id: int | None = None

    @property
    def end(self) -> int:
        """The time at which the acquisition is over."""
        return self.start + self.duration


@dataclass(frozen=True)
class Window:
    """A visibility window of a ground station: downloads must fit inside."""

    station: int
    start: int
    end: int


@dataclass(frozen=True)
class Scenario:
    """One energy scenario as read from its TOML file: the system, horizon, activities and
    energy models."""

    system: System
    start: int
    end: int
    e0: float
    e_final: float
    max_du_from_standby: int
    max_du_to_standby: int
    onboard_rules: Rules
    ground_rules: Rules
    du_max_optional: int
    merge_gap: int
    latency: int
    initial_commit_end: int | None
    m1: EnergyModel
    m2: EnergyModel
    actual: EnergyModel
    candidates: tuple[Candidate, ...] = ()
    windows: tuple[Window, ...] = ()
    threshold_decimals: int = 2
    source: str = ""
    raw: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def prediction_rules(self) -> Rules:
        """The rules of the ground's prediction of the onboard (π[a_i → a_j], phase 1's second
        check): the onboard's own, pointing and payload alike — it leaves Standby
        maxDuFromStandby before an activity, switches the payload on ``payload_on`` before it
        and off after DuMinOff — so the prediction holds whatever the power table (a margin
        on the payload is safe only when ON is the costliest idle payload mode)."""
        return self.onboard_rules

    @property
    def first_commit_end(self) -> int:
        """T1 of the onboard's first episode: it sends no TC before (the ground's prediction
        places none there either; it assumes the scenario's latency)."""
        if self.initial_commit_end is not None:
            return self.initial_commit_end
        return self.start + self.latency

    @property
    def no_production(self) -> EnergyModel:
        """The onboard projection model: no production, M1's (maximal) consumption."""
        return EnergyModel("no-production", consumption_factor=self.m1.consumption_factor,
                           no_production=True)

    def check_synthetic(self, plan: list[SyntheticTC], file: str | None = None) -> None:
        """Reject plans the onboard cannot run: thresholds outside [Emin, Emax], downloads of
        data never acquired, activities outside the horizon."""
        sysm = self.system
        acquired: set[int] = set()
        for tc in plan:
            where = f"{tc}"
            if not tc.mandatory and not sysm.emin <= tc.threshold <= sysm.emax:
                raise InputError(f"energy threshold {tc.threshold:g} outside [Emin, Emax] = "
                                 f"[{sysm.emin:g}, {sysm.emax:g}] (use -1 for mandatory)",
                                 file=file, where=where)
            if tc.threshold < 0 and tc.threshold != -1:
                raise InputError(f"energy threshold {tc.threshold:g} outside [Emin, Emax] = "
                                 f"[{sysm.emin:g}, {sysm.emax:g}]; only -1 marks a mandatory "
                                 "activity", file=file, where=where)
            if not self.start <= tc.time <= self.end:
                raise InputError(f"time {tc.time} outside the horizon [{self.start}, {self.end}]",
                                 file=file, where=where)
            if tc.kind == "ACQ":
                acquired.add(tc.acq_id)
            elif tc.acq_id not in acquired:
                raise InputError(f"download of acquisition {tc.acq_id}, never acquired before "
                                 f"t={tc.time}", file=file, where=where)


class _Reader:
    def __init__(self, data: dict[str, Any], file: str):
        self.data = data
        self.file = file

    def get(self, dotted: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
        node: Any = self.data
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                if default is ...:
                    raise InputError(f"missing key {dotted!r}", file=self.file)
                return default
            node = node[part]
        if kind is float and isinstance(node, int) and not isinstance(node, bool):
            node = float(node)
        if not isinstance(node, kind) or isinstance(node, bool) and kind is not bool:
            raise InputError(f"key {dotted!r} must be {getattr(kind, '__name__', kind)}, got "
                             f"{node!r}", file=self.file)
        return node

    def nonneg(self, dotted: str, default: Any = ...) -> int:
        v = self.get(dotted, int, default)
        if v < 0:
            raise InputError(f"key {dotted!r} must be >= 0, got {v}", file=self.file)
        return v


def _model(r: _Reader, key: str, name: str, default_pf: float) -> EnergyModel:
    pf = r.get(f"{key}.production_factor", (float, int, list), default_pf)
    if isinstance(pf, list):
        steps = []
        for item in pf:
            if (not isinstance(item, list) or len(item) != 2
                    or not all(isinstance(x, int | float) for x in item)):
                raise InputError(f"{key}.production_factor: expected [[time, factor], ...], got "
                                 f"{item!r}", file=r.file)
            steps.append((int(item[0]), float(item[1])))
        steps.sort()
    else:
        steps = [(-(10**12), float(pf))]
    cf = r.get(f"{key}.consumption_factor", float, 1.0)
    if any(f < 0 for _, f in steps) or cf < 0:
        raise InputError(f"{key}: factors must be >= 0", file=r.file)
    return EnergyModel(name, tuple(steps), cf)


def scenario_from_dict(data: dict[str, Any], file: str = "<scenario>") -> Scenario:
    """A scenario from parsed TOML, checked field by field with one-line errors."""
    r = _Reader(data, file)
    start = r.get("horizon.start", int, 0)
    end = r.get("horizon.end", int)
    if end <= start:
        raise InputError("horizon.end must be after horizon.start", file=file)
    emin, emax = r.get("energy.emin", float), r.get("energy.emax", float)
    if emax <= emin:
        raise InputError("energy.emax must be above energy.emin", file=file)
    e0 = r.get("energy.initial", float)
    e_final = r.get("energy.final_min", float, emin)
    for k, v in (("energy.initial", e0), ("energy.final_min", e_final)):
        if not emin <= v <= emax:
            raise InputError(f"{k} = {v:g} outside [Emin, Emax] = [{emin:g}, {emax:g}]", file=file)
    payload = {}
    for mode in PAYLOAD_MODES:
        payload[mode] = r.get(f"power.payload.{mode}", float, 0.0)
    unknown = set(r.get("power.payload", dict, {})) - set(PAYLOAD_MODES)
    if unknown:
        raise InputError(f"power.payload: unknown payload modes {sorted(unknown)} (known: "
                         f"{', '.join(PAYLOAD_MODES)})", file=file)
    prod = {STANDBY: r.get("power.production.STANDBY", float),
            MISSION: r.get("power.production.MISSION", float),
            DOWNLINK: r.get("power.production.DOWNLINK", float)}
    prod[MANEUVER] = r.get("power.production.MANEUVER", float, min(prod.values()))
    nights = []
    for item in r.get("nights", list, []):
        if not (isinstance(item, list) and len(item) == 2 and all(isinstance(x, int) for x in item)
                and item[0] < item[1]):
            raise InputError(f"nights: expected [[start, end], ...] with start < end, got {item!r}",
                             file=file)
        nights.append((item[0], item[1]))
    system = System(
        emin=emin, emax=emax,
        du_download=r.nonneg("durations.download"), du_remove=r.nonneg("durations.remove"),
        du_on=r.nonneg("durations.payload_on"), du_off=r.nonneg("durations.payload_off"),
        maneuver={STANDBY: r.nonneg("durations.maneuver_to_standby"),
                  MISSION: r.nonneg("durations.maneuver_to_mission"),
                  DOWNLINK: r.nonneg("durations.maneuver_to_downlink")},
        power=Power(r.get("power.platform", float), payload, prod),
        nights=tuple(sorted(nights)),
        data_rate=r.nonneg("memory.data_rate", 1),
        memory_capacity=r.nonneg("memory.capacity", 10**9),
    )
    from_sb = r.nonneg("durations.max_du_from_standby")
    to_sb = r.nonneg("durations.max_du_to_standby")
    if from_sb < max(system.maneuver[MISSION], system.maneuver[DOWNLINK]):
        raise InputError("durations.max_du_from_standby is below an actual maneuver duration",
                         file=file)
    if to_sb < system.maneuver[STANDBY]:
        raise InputError("durations.max_du_to_standby is below the maneuver to Standby", file=file)
    delete = r.get("rules.delete_after_download", bool, True)
    du_min_standby = r.nonneg("rules.du_min_standby")
    onboard_rules = Rules(lead_on=system.du_on, du_min_off=r.nonneg("rules.du_min_off"),
                          du_min_standby=du_min_standby, delete=delete)
    ground_rules = Rules(
        lead_on=r.nonneg("ground_rules.lead_payload_on", system.du_on),
        du_min_off=r.nonneg("ground_rules.du_min_off", onboard_rules.du_min_off),
        du_min_standby=du_min_standby,
        lead_mission=r.nonneg("ground_rules.lead_mission", from_sb),
        lead_downlink=r.nonneg("ground_rules.lead_downlink", from_sb),
        delete=delete,
        onboard=onboard_rules,
    )
    if (ground_rules.lead_on < onboard_rules.lead_on
            or ground_rules.du_min_off < onboard_rules.du_min_off
            or (ground_rules.lead_mission or 0) < from_sb
            or (ground_rules.lead_downlink or 0) < from_sb):
        raise InputError("ground_rules must be at least as conservative as the onboard rules "
                         "(leads >= maxDuFromStandby / payload_on, du_min_off >= rules.du_min_off)",
                         file=file)
    candidates = []
    for i, c in enumerate(r.get("acquisition", list, [])):
        cr = _Reader(c, file)
        where = f"acquisition #{i + 1}"
        try:
            cand = Candidate(str(c.get("name", f"a{i + 1}")), cr.get("start", int),
                             cr.nonneg("duration"), float(cr.get("rank", float, i + 1)),
                             cr.get("file_id", int, None))
        except InputError as exc:
            raise InputError(str(exc).split(": ", 1)[-1], file=file, where=where) from None
        if cand.duration <= 0 or not start <= cand.start < cand.end <= end:
            raise InputError("acquisition must have duration > 0 and lie inside the horizon",
                             file=file, where=where)
        if cand.file_id is not None and not 0 <= cand.file_id < N_IDS:
            raise InputError(f"unknown acquisition id {cand.file_id} (0..{N_IDS - 1})", file=file,
                             where=where)
        candidates.append(cand)
    windows = []
    for i, w in enumerate(r.get("window", list, [])):
        wr = _Reader(w, file)
        win = Window(wr.nonneg("station"), wr.get("start", int), wr.get("end", int))
        if win.end <= win.start:
            raise InputError("window end must be after its start", file=file,
                             where=f"window #{i + 1}")
        windows.append(win)
    init_commit = r.get("onboard.initial_commit_end", int, None)
    return Scenario(
        system=system, start=start, end=end, e0=e0, e_final=e_final,
        max_du_from_standby=from_sb, max_du_to_standby=to_sb,
        onboard_rules=onboard_rules, ground_rules=ground_rules,
        du_max_optional=r.nonneg("rules.du_max_optional", 10**9),
        merge_gap=r.nonneg("rules.merge_gap", 0),
        latency=r.nonneg("onboard.latency", 30), initial_commit_end=init_commit,
        m1=_model(r, "models.M1", "M1", 0.85), m2=_model(r, "models.M2", "M2", 1.0),
        actual=_model(r, "actual", "actual", 1.0),
        candidates=tuple(candidates), windows=tuple(sorted(windows, key=lambda w: w.start)),
        threshold_decimals=r.nonneg("rules.threshold_decimals", 2),
        source=file, raw=data,
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read with the shared TOML reader (a folder, bad UTF-8, nesting too deep are input
    errors); the scenario's own keys are checked by ``scenario_from_dict``."""
    return scenario_from_dict(load_toml(path), str(path))
