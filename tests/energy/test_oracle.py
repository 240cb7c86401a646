"""Thresholds checked against the independent oracle (tests/energy/oracle.py) on generated
scenarios: nights, saturation at Emax, tight energy, several stations, merged acquisitions,
deletions on and off, cancelled downloads next to other downloads.

For every optional activity a of the ground plan: starting a with its written θ(a) carries out
a and reaches the next mandatory activity with the oracle's θ there, never below Emin; with
θ(a) − δ (δ the rounding step) it does not, unless θ(a) = Emin. The onboard loop accepts an
optional activity only from a projected energy ≥ θ and rejects it only below θ (or when the rules
or the state model refuse it), and the trace it executes never goes below Emin.
"""

from __future__ import annotations

import math
import os

import oracle
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from sacoplan.energy.ground import plan_ground
from sacoplan.energy.model import EnergyModel
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.scenario import scenario_from_dict

# about 4 s for 400 examples; SACOPLAN_ORACLE_EXAMPLES=5000 for a longer hunt
EXAMPLES = int(os.environ.get("SACOPLAN_ORACLE_EXAMPLES", "400"))


@st.composite
def scenarios(draw) -> dict:
    """A small scenario in the documented TOML layout, energy tight enough that phase 1 drops
    candidates and phase 2 adds optional ones."""
    i = st.integers
    horizon = draw(i(1500, 3000))
    nights = []
    t = draw(i(0, 400))
    for _ in range(draw(i(0, 3))):
        length = draw(i(100, 600))
        if t + length >= horizon:
            break
        nights.append([t, t + length])
        t += length + draw(i(150, 700))
    emin = float(draw(st.sampled_from([0, 1, 5])))
    emax = emin + draw(i(4, 16))
    man = {k: draw(i(3, 15)) for k in ("sb", "mis", "dl")}
    from_sb = max(man["mis"], man["dl"]) + draw(i(0, 5))
    to_sb = man["sb"] + draw(i(0, 5))
    # the payload's lead (payload_on) shorter or longer than the platform's (maxDuFromStandby)
    payload_on, payload_off = draw(i(2, 30)), draw(i(2, 8))
    du_min_off = draw(i(20, 300))
    on = draw(i(1, 10)) / 1000
    standby = draw(i(15, 50)) / 1000
    cands = []
    for k in range(draw(i(3, 9))):
        dur = draw(i(5, 40))
        cands.append({"name": f"c{k}", "start": draw(i(50, horizon - 300)), "duration": dur,
                      "rank": draw(i(1, 20))})
    windows = []
    for station in range(draw(i(1, 3))):
        for _ in range(draw(i(1, 3))):
            s = draw(i(100, horizon - 150))
            windows.append({"station": station, "start": s, "end": s + draw(i(80, 400))})
    return {
        "nights": nights,
        "horizon": {"start": 0, "end": horizon},
        "energy": {"emin": emin, "emax": emax,
                   "initial": emin + draw(i(20, 100)) / 100 * (emax - emin),
                   "final_min": emin + draw(i(0, 40)) / 100 * (emax - emin)},
        "durations": {"download": draw(i(10, 50)), "remove": draw(i(0, 15)),
                      "payload_on": payload_on, "payload_off": payload_off,
                      "maneuver_to_standby": man["sb"], "maneuver_to_mission": man["mis"],
                      "maneuver_to_downlink": man["dl"], "max_du_from_standby": from_sb,
                      "max_du_to_standby": to_sb},
        "rules": {"du_min_standby": draw(i(20, 200)), "du_min_off": du_min_off,
                  "du_max_optional": draw(i(20, 120)), "merge_gap": draw(i(0, 30)),
                  "delete_after_download": draw(st.booleans()),
                  "threshold_decimals": draw(i(1, 3))},
        "ground_rules": {"lead_mission": from_sb + draw(i(0, 20)),
                         "lead_downlink": from_sb + draw(i(0, 40)),
                         "lead_payload_on": payload_on + draw(i(0, 30)),
                         "du_min_off": du_min_off + draw(i(0, 200))},
        # any payload power table: switching (OFF_ON, ON_OFF) from free to ten times ON, OFF
        # from free to above ON (the ground predicts the onboard's switching exactly)
        "power": {"platform": draw(i(1, 8)) / 1000,
                  "payload": {"OFF": on * draw(st.sampled_from([0, 0, 50, 150])) / 100,
                              "ON": on, "OFF_ON": on * draw(i(0, 1000)) / 100,
                              "ON_OFF": on * draw(i(0, 1000)) / 100,
                              # one acquisition or download costs a good share of the battery
                              "ACQUISITION": (emax - emin) * draw(i(5, 40)) / 1000,
                              "DOWNLOAD": (emax - emin) * draw(i(2, 20)) / 1000,
                              "REMOVE": on + draw(i(0, 10)) / 1000},
                  "production": {"STANDBY": standby,
                                 "MISSION": standby * draw(i(0, 100)) / 100,
                                 "DOWNLINK": standby * draw(i(0, 100)) / 100,
                                 "MANEUVER": standby * draw(i(0, 100)) / 100}},
        "memory": {"capacity": draw(st.sampled_from([60, 120, 10**6])), "data_rate": 1},
        "models": {"M1": {"production_factor": 0.85, "consumption_factor": 1.0},
                   "M2": {"production_factor": draw(i(100, 160)) / 100,
                          "consumption_factor": draw(i(50, 100)) / 100}},
        "actual": {"production_factor": 1.0, "consumption_factor": 1.0},
        "acquisition": cands,
        "window": windows,
    }


def payload_cases(sc) -> list[str]:
    """Which of the payload cases the old safety argument excluded this scenario has."""
    pay = sc.system.power.payload
    cases = []
    if pay["OFF_ON"] > pay["ON"]:
        cases.append("OFF_ON above ON")
    if pay["ON_OFF"] > pay["ON"]:
        cases.append("ON_OFF above ON")
    if pay["OFF"] > pay["ON"]:
        cases.append("OFF above ON")
    lead = "longer" if sc.system.du_on > sc.max_du_from_standby else "not longer"
    cases.append(f"payload lead {lead} than the platform's")
    return cases


def check_thresholds(sc, plan) -> int:
    """Every written θ is safe and tight by the oracle; returns the number checked."""
    acts = oracle.acts_of(plan)
    theta = oracle.thresholds(sc, acts)
    delta = 10.0 ** -sc.threshold_decimals
    emin = sc.system.emin
    checked = 0
    for i, a in enumerate(acts):
        if a.mandatory:
            continue
        required = oracle.required_after(acts, theta, i, sc)
        seg = oracle.segment(sc, acts, i)
        assert seg is not None and not math.isinf(required), f"{a}: no segment"
        assert oracle.reaches(seg.pieces, a.threshold, sc, required), (
            f"{a}: θ = {a.threshold} too low, the oracle needs {theta[i]:.6g}")
        below = max(emin, a.threshold - delta)
        # tight: one step lower does not reach, unless the oracle's θ sits on that step up to
        # floating-point error (then rounding up from either side of it is right)
        if a.threshold > emin and abs(theta[i] - below) > 1e-9:
            assert not oracle.reaches(seg.pieces, below, sc, required, tol=0.0), (
                f"{a}: θ = {a.threshold} not tight, the oracle needs {theta[i]:.6g}")
        checked += 1
    assert oracle.start_requirement(sc, acts) <= sc.e0 + 1e-7, "mandatory chain unsafe"
    return checked


def check_onboard(sc, plan, actual: EnergyModel) -> None:
    res = run_onboard(sc, plan, actual=actual)
    for d in res.decisions:
        if d.syn.mandatory:
            continue
        event(f"onboard {actual.name}: optional {'accepted' if d.accepted else 'rejected'} "
              f"({d.reason})")
        if d.accepted:
            assert d.projected >= d.syn.threshold, d
        else:
            assert d.projected < d.syn.threshold or d.reason != "threshold", d
    assert not res.mandatory_lost, res.mandatory_lost
    assert res.world is not None and res.world.valid, res.world.error
    low, high = oracle.executed_range(sc, actual, res.sent, sc.e0)
    assert low >= sc.system.emin - 1e-7, f"executed trace reaches {low:.6g} < Emin"
    if high >= sc.system.emax - 1e-9:
        event(f"onboard {actual.name}: saturates at Emax")
    rejected_dl = {d.syn.time for d in res.decisions if d.syn.kind == "DL" and not d.accepted}
    if any(tc.name == "TC_CU_RM" and tc.time in rejected_dl for tc in res.sent):
        event(f"onboard {actual.name}: file of a rejected download deleted")


def _merged(plan, sc) -> list[list]:
    """Candidates grouped by the acquisition they ended in."""
    acqs = [s for s in plan if s.kind == "ACQ"]
    return [[c for c in sc.candidates if a.time <= c.start and c.end <= a.time + a.duration]
            for a in acqs]


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(scenarios())
def test_thresholds_and_onboard_against_the_oracle(data):
    sc = scenario_from_dict(data, "<generated>")
    # the platform alone must survive the day under M1 (else no plan is safe, not even the empty)
    idle = oracle.rate_pieces(sc, sc.m1, [], sc.start, sc.end)
    assume(oracle.reaches(idle, sc.e0, sc, sc.e_final))
    g = plan_ground(sc)
    n = check_thresholds(sc, g.synthetic)
    event(f"optional activities: {min(n, 3)}{'+' if n >= 3 else ''}")
    stations = {s.station for s in g.synthetic if s.kind == "DL"}
    event(f"stations used: {len(stations)}")
    event(f"deletions {'on' if sc.ground_rules.delete else 'off'}")
    if sc.system.nights:
        event("nights")
    for label in payload_cases(sc):
        event(label)
    if any(len(c) > 1 for c in _merged(g.synthetic, sc)):
        event("merged acquisitions")
    check_onboard(sc, g.synthetic, sc.m1)
    check_onboard(sc, g.synthetic, EnergyModel("rich", ((0, 1.1),), 0.9))
