"""The ground predicts the onboard's payload switching exactly (issue 25): whatever the power
table, the prediction is what the onboard sends, so the thresholds and the mandatory plan hold.

The regression case: switching the payload on costs ten times keeping it on, the ground's own
plan switches on 40 before the download (ground_rules.lead_payload_on) and the onboard 10
before. Predicted with the ground's lead, the mandatory download looked safe (minimum +0.055)
and the actual battery went to -0.395.
"""

from __future__ import annotations

import math
from pathlib import Path

import oracle
from hypothesis import Phase, find, settings
from test_oracle import check_thresholds, payload_cases, scenarios

from sacoplan.energy.ground import plan_ground
from sacoplan.energy.model import timeline
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.propagation import forward
from sacoplan.energy.rules import activity, instantiate
from sacoplan.energy.scenario import load_scenario, scenario_from_dict
from sacoplan.energy.tc import SyntheticTC
from sacoplan.energy.thresholds import predict

CASE = Path(__file__).parent / "data" / "switch-on-costlier-than-on.toml"
MANDATORY = [SyntheticTC("ACQ", 100, 0, -1, 10, 10, duration=10),
             SyntheticTC("DL", 500, 0, -1, 10, 10, station=0)]


def _minimum(sc, tcs) -> float:
    pieces, _ = timeline(sc.system, sc.m1, tcs, sc.start, sc.end, sc.e0)
    return forward(pieces, sc.e0, sc.system.emax).minimum


def test_prediction_is_what_the_onboard_sends():
    """With the acquisition and its download mandatory, the prediction sends exactly the
    onboard's TCs (switch-on 10 before the download, not the ground's 40), and under M1 (the
    actual profile here) both reach -0.395 at the night's end."""
    sc = load_scenario(CASE)
    acts = [activity(s, sc.system) for s in MANDATORY]
    predicted = predict(sc, acts)
    res = run_onboard(sc, MANDATORY)
    assert [str(tc) for tc in predicted if tc.time < sc.end] == [str(tc) for tc in res.sent]
    assert "TC_CU_ON(490)" in {str(tc) for tc in predicted}
    assert math.isclose(_minimum(sc, predicted), -0.395, abs_tol=1e-9)
    assert math.isclose(res.world.min_energy, -0.395, abs_tol=1e-9)
    # the ground's own instantiation (payload on at 460) is what looked safe
    ground = instantiate(acts, sc.system, sc.ground_rules, sc.start)
    assert "TC_CU_ON(460)" in {str(tc) for tc in ground}
    assert math.isclose(_minimum(sc, ground), 0.055, abs_tol=1e-9)


def test_regression_plan_is_safe_onboard():
    """Phase 1 now refuses the candidate; phase 2 keeps it optional with thresholds the oracle
    finds safe and tight, and the onboard run stays above Emin (it rejects the download and
    deletes the file)."""
    sc = load_scenario(CASE)
    g = plan_ground(sc)
    assert g.robust == []
    assert [str(s) for s in g.synthetic] == ["TC_CU_ACQ+(100,0,10,0.44,10,10)",
                                             "TC_CU_DL+(500,0,0,4.94,10,10)"]
    assert check_thresholds(sc, g.synthetic) == 2
    res = run_onboard(sc, g.synthetic)
    assert res.world.valid and res.world.min_energy >= sc.system.emin
    low, _ = oracle.executed_range(sc, sc.actual, res.sent, sc.e0)
    assert low >= sc.system.emin
    assert [d.accepted for d in res.decisions] == [True, False]
    assert "TC_CU_RM(500,0)" in {str(tc) for tc in res.sent}


def test_the_property_test_generates_the_excluded_payload_cases():
    """The generator of test_oracle.py produces every case the old argument left out."""
    wanted = ["OFF_ON above ON", "ON_OFF above ON", "OFF above ON",
              "payload lead longer than the platform's",
              "payload lead not longer than the platform's"]
    for case in wanted:
        found = find(scenarios(), lambda d, c=case: c in payload_cases(
            scenario_from_dict(d, "<generated>")),
            settings=settings(database=None, max_examples=2000, derandomize=True,
                           phases=[Phase.generate]))
        assert case in payload_cases(scenario_from_dict(found, "<generated>"))
