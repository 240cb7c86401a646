"""Monte-Carlo comparison of the robust ground-only plan with the hybrid plan (the paper's point).

The robust plan is phase 1 alone (model M1, no optional activity), executed as the ground
instantiated it, as in the autonomy-free system. The hybrid plan is phase 1 + phase 2 with
thresholds, executed through the onboard loop. Both meet the same sampled actual energy profiles:
production factor drawn per orbit in [M1's factor, ``actual_max``], consumption factor per run in
[``consumption_min``, M1's]. Actual profiles are never worse than M1: that is what M1 promises.
"""

from __future__ import annotations

import random
import statistics
from dataclasses import dataclass, field
from typing import Any

from sacoplan.energy.ground import GroundPlan, plan_ground
from sacoplan.energy.model import EnergyModel, Simulator, initial_state
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.rules import activity, instantiate
from sacoplan.energy.scenario import Scenario, load_scenario, scenario_from_dict
from sacoplan.execute import run_tasks

DAY = 86400
ORBIT = 5760
ECLIPSE = 2100


def generate_day(seed: int = 1, n_candidates: int = 90) -> dict[str, Any]:
    """A one-day scenario (time in seconds): 15 orbits with eclipses, random candidate
    acquisitions, two ground stations with four passes each."""
    rng = random.Random(seed)
    nights = [[k * ORBIT + 3000, k * ORBIT + 3000 + ECLIPSE] for k in range(DAY // ORBIT)]
    cands = []
    starts = sorted(rng.sample(range(600, DAY - 3000, 30), n_candidates))
    for i, s in enumerate(starts):
        cands.append({"name": f"c{i + 1:03d}", "start": s, "duration": rng.randrange(20, 91, 5),
                      "rank": rng.random()})
    windows = []
    for station, offset in ((0, 2000), (1, 4500)):
        for k in range(4):
            start = offset + k * 4 * ORBIT + rng.randrange(0, 1200, 60)
            windows.append({"station": station, "start": start, "end": start + 540})
    return {
        "nights": nights,
        "horizon": {"start": 0, "end": DAY},
        "energy": {"emin": 20.0, "emax": 100.0, "initial": 60.0, "final_min": 50.0},
        "durations": {"download": 60, "remove": 10, "payload_on": 10, "payload_off": 10,
                      "maneuver_to_standby": 60, "maneuver_to_mission": 60,
                      "maneuver_to_downlink": 60, "max_du_from_standby": 90,
                      "max_du_to_standby": 90},
        "rules": {"du_min_standby": 300, "du_min_off": 600, "du_max_optional": 120,
                  "merge_gap": 30, "delete_after_download": True, "threshold_decimals": 2},
        "ground_rules": {"lead_mission": 120, "lead_downlink": 120, "lead_payload_on": 30,
                         "du_min_off": 900},
        "onboard": {"latency": 30},
        "power": {"platform": 0.004,
                  "payload": {"OFF": 0.0, "ON": 0.01, "OFF_ON": 0.01, "ON_OFF": 0.01,
                              "ACQUISITION": 0.12, "DOWNLOAD": 0.08, "REMOVE": 0.01},
                  "production": {"STANDBY": 0.014, "MISSION": 0.005, "DOWNLINK": 0.006,
                                 "MANEUVER": 0.005}},
        "memory": {"capacity": 2000, "data_rate": 1},
        "models": {"M1": {"production_factor": 0.85, "consumption_factor": 1.0},
                   "M2": {"production_factor": 1.0, "consumption_factor": 0.95}},
        "actual": {"production_factor": 1.0, "consumption_factor": 1.0},
        "acquisition": cands,
        "window": windows,
        "simulate": {"actual_max": 1.1, "consumption_min": 0.9, "block": ORBIT},
    }


def sample_actual(sc: Scenario, rng: random.Random) -> EnergyModel:
    """One sampled actual energy profile for a simulation run."""
    sim = sc.raw.get("simulate", {})
    lo = sc.m1.factor_at(sc.start)
    hi = float(sim.get("actual_max", 1.1))
    block = int(sim.get("block", ORBIT))
    steps = tuple((t, rng.uniform(lo, hi)) for t in range(sc.start, sc.end, block))
    cf_hi = sc.m1.consumption_factor
    cf = rng.uniform(min(float(sim.get("consumption_min", 0.9)), cf_hi), cf_hi)
    return EnergyModel("actual", steps, cf)


@dataclass
class Report:
    """What ``energy simulate`` found over its runs, the same for the same seed."""

    runs: int
    seed: int
    mandatory: int
    optional: int
    robust: dict[str, list[float]] = field(default_factory=dict)
    hybrid: dict[str, list[float]] = field(default_factory=dict)
    emin: float = 0.0

    def to_json(self) -> dict:
        """The JSON form ``energy simulate --json`` prints."""
        def summary(d: dict[str, list[float]]) -> dict:
            return {"acquisitions_mean": statistics.fmean(d["acq"]),
                    "downloads_mean": statistics.fmean(d["dl"]),
                    "mandatory_lost_total": sum(d["lost"]),
                    "min_energy": min(d["emin"]),
                    "invalid_runs": sum(d["invalid"])}
        return {"runs": self.runs, "seed": self.seed, "emin": self.emin,
                "mandatory_activities": self.mandatory, "optional_activities": self.optional,
                "robust": summary(self.robust), "hybrid": summary(self.hybrid)}


def _robust_run(sc: Scenario, plan, actual: EnergyModel) -> tuple[int, int, int, float, bool]:
    acts = [activity(s, sc.system, sc.ground_rules.delete) for s in plan]
    tcs = instantiate(acts, sc.system, sc.ground_rules, sc.start)
    state = initial_state(sc.system, sc.start, sc.e0)
    Simulator(sc.system, actual).run(state, tcs, sc.end)
    n_acq = sum(1 for t in tcs if t.name == "TC_CU_ACQ")
    n_dl = sum(1 for t in tcs if t.name == "TC_CU_DL")
    return n_acq, n_dl, 0 if state.valid else len(plan), state.min_energy, state.valid


@dataclass(frozen=True)
class MonteCarlo:
    """What every run shares: the scenario and its ground plan (shipped to each worker once)."""

    scenario: Scenario
    ground: GroundPlan
    latency: int | None


def simulate_run(mc: MonteCarlo, actual: EnergyModel) -> tuple[tuple, tuple]:
    """One sampled profile met by both plans: (robust, hybrid) outcomes as
    (acquisitions, downloads, mandatory lost, min energy, invalid). Top level, so a process
    pool or a Dask worker can run it."""
    sc = mc.scenario
    a, d, lost, emin, valid = _robust_run(sc, mc.ground.robust, actual)
    res = run_onboard(sc, mc.ground.synthetic, mc.latency, actual)
    w = res.world
    assert w is not None
    return ((a, d, lost, emin, not valid),
            (res.acquisitions, res.downloads, len(res.mandatory_lost), w.min_energy,
             not w.valid))


def simulate(scenario: str | None = None, runs: int = 20, seed: int = 1,
             latency: int | None = None, *, scheduler: str | None = None,
             workers: int | None = 1) -> Report:
    """``runs`` sampled profiles, run through ``sacoplan.execute`` (``workers`` local
    processes, or the Dask cluster at ``scheduler``). The profiles are drawn here, in order,
    before any run starts, so the report is the same wherever the runs go."""
    sc = load_scenario(scenario) if scenario else scenario_from_dict(generate_day(seed),
                                                                    "<generated day>")
    g = plan_ground(sc)
    rng = random.Random(seed * 7919 + 1)
    actuals = [sample_actual(sc, rng) for _ in range(runs)]
    outcomes: list = [None] * runs
    for i, out in run_tasks(simulate_run, MonteCarlo(sc, g, latency), actuals,
                            scheduler=scheduler, workers=workers):
        outcomes[i] = out
    rep = Report(runs, seed, len(g.robust), sum(1 for s in g.synthetic if not s.mandatory),
                 emin=sc.system.emin)
    for d in (rep.robust, rep.hybrid):
        for k in ("acq", "dl", "lost", "emin", "invalid"):
            d[k] = []
    for robust, hybrid in outcomes:
        for d, vals in ((rep.robust, robust), (rep.hybrid, hybrid)):
            for k, v in zip(("acq", "dl", "lost", "emin", "invalid"), vals, strict=True):
                d[k].append(v)
    return rep


def format_report(rep: Report) -> str:
    """The report as the text ``energy simulate`` prints."""
    j = rep.to_json()
    lines = [f"runs={rep.runs} seed={rep.seed} mandatory activities={rep.mandatory} "
             f"optional activities={rep.optional} Emin={rep.emin:g}",
             f"{'plan':8} {'acq mean':>9} {'dl mean':>8} {'mand. lost':>10} {'min energy':>10} "
             f"{'invalid':>7}"]
    for name in ("robust", "hybrid"):
        s = j[name]
        lines.append(f"{name:8} {s['acquisitions_mean']:9.2f} {s['downloads_mean']:8.2f} "
                     f"{s['mandatory_lost_total']:10d} {s['min_energy']:10.2f} "
                     f"{s['invalid_runs']:7d}")
    return "\n".join(lines) + "\n"
