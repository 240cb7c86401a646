"""Figures 9b and 10 of the paper, compared line by line."""

from __future__ import annotations

import dataclasses

from sacoplan.energy.ground import plan_ground
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.rules import activity, instantiate
from sacoplan.energy.tc import SyntheticTC

# Figure 9b, as printed (latest first)
FIG9B = """TC_PF_PTG(960,0,-1)
TC_CU_OFF(960)
TC_CU_RM(950,3)
TC_CU_DL(900,3,0)
TC_CU_RM(730,2)
TC_CU_DL(680,2,0)
TC_PF_PTG(600,2,0)
TC_PF_PTG(200,0,-1)
TC_CU_ACQ(180,3,20)
TC_CU_ACQ(170,2,10)
TC_PF_PTG(150,1,-1)
TC_CU_ON(100)""".splitlines()

# Figure 10's ACCEPT / REJECT / SEND lines (the extraction's "TC CU ON" read as "TC_CU_ON")
FIG10 = """ACCEPT synthetic TC: TC_CU_ACQ+(170,2,10,-1,10,10)
REJECT synthetic TC: TC_CU_ACQ+(180,3,20,5.2,10,10)
SEND TC_PF_PTG(160,1,-1)
SEND TC_CU_ON(165)
SEND TC_CU_ACQ(170,2,10)
SEND TC_CU_OFF(180)
SEND TC_PF_PTG(180,0,-1)
ACCEPT synthetic TC: TC_CU_DL+(680,2,0,-1,10,10)
SEND TC_PF_PTG(670,2,0)
SEND TC_CU_ON(675)
SEND TC_CU_DL(680,2,0)
SEND TC_PF_PTG(730,0,-1)
REJECT synthetic TC: TC_CU_DL+(900,3,1,0,10,10)
SEND TC_CU_OFF(880)""".splitlines()

FIG10_PLAN_LINES = [
    (0, 40, 70), (40, 70, 100), (70, 100, 130), (100, 130, 160), (130, 160, 190),
    (160, 480, 510), (480, 510, 540), (510, 540, 570), (540, 570, 600), (570, 600, 630),
    (600, 630, 660), (630, 660, 690), (660, 730, 760), (730, 760, 790), (760, 790, 820),
    (790, 820, 850), (820, 850, 880), (850, 880, 910), (880, 910, 1000)]


def decisions(trace: list[str]) -> list[str]:
    return [ln for ln in trace if not ln.startswith("Plan [")]


def test_fully_instantiated_plan_is_figure_9b(fig9_scenario, fig9_plan):
    sc = fig9_scenario
    acts = [activity(s, sc.system, sc.ground_rules.delete) for s in fig9_plan]
    tcs = instantiate(acts, sc.system, sc.ground_rules, sc.start)
    assert [str(tc) for tc in tcs] == list(reversed(FIG9B))


def test_ground_planner_finds_figure_9a(fig9_scenario, fig9_plan):
    g = plan_ground(fig9_scenario)
    assert [str(s) for s in g.synthetic] == [str(s) for s in fig9_plan]
    assert [s for s in g.robust if s.kind == "ACQ"][0].acq_id == 2  # acquisition 3 is optional


def test_onboard_trace_is_figure_10_with_deletion(fig9_scenario, fig9_plan):
    """Decision: the deletion TC follows every performed download (§4.3's text, Figure 9b),
    so our trace has one SEND line more than Figure 10; the station of the last REJECT line is
    9a's (0), the TC being echoed as received."""
    res = run_onboard(fig9_scenario, fig9_plan, 30)
    got = decisions(res.trace)
    assert "SEND TC_CU_RM(730,2)" in got
    assert got.index("SEND TC_CU_RM(730,2)") == got.index("SEND TC_CU_DL(680,2,0)") + 1
    expected = [ln.replace("TC_CU_DL+(900,3,1,", "TC_CU_DL+(900,3,0,") for ln in FIG10]
    assert [ln for ln in got if ln != "SEND TC_CU_RM(730,2)"] == expected
    # no deletion for download 3: its acquisition was cancelled, nothing is on board
    assert not any(ln.startswith("SEND TC_CU_RM(") and ",3)" in ln for ln in got)
    plans = [ln for ln in res.trace if ln.startswith("Plan [")]
    assert plans == [f"Plan [curTime={a}, commitEndTime={b}, decisionEndTime={c}]"
                     for a, b, c in FIG10_PLAN_LINES]
    assert res.world is not None and res.world.valid


def test_station_one_variant_gives_figure_10_verbatim(fig9_scenario, fig9_plan):
    """With the station Figure 10 prints (1) and deletions disabled, the trace is Figure 10."""
    plan = [dataclasses.replace(s, station=1) if (s.kind, s.time) == ("DL", 900) else s
            for s in fig9_plan]
    rules = dataclasses.replace(fig9_scenario.onboard_rules, delete=False)
    sc = dataclasses.replace(fig9_scenario, onboard_rules=rules)
    assert decisions(run_onboard(sc, plan, 30).trace) == FIG10


def test_acquisition_3_is_accepted_when_energy_allows(fig9_scenario, fig9_plan):
    """The rejection comes from the energy profile, not from the rules."""
    from sacoplan.energy.model import EnergyModel

    rich = EnergyModel("rich", ((0, 1.0),), 1.0)
    sc = dataclasses.replace(fig9_scenario, e0=4.0)
    res = run_onboard(sc, fig9_plan, 30, rich)
    accepted = {str(s) for s in res.accepted}
    assert "TC_CU_ACQ+(180,3,20,5.2,10,10)" in accepted
    assert "TC_CU_DL+(900,3,0,0,10,10)" in accepted
    assert "SEND TC_CU_RM(950,3)" in res.trace


def test_figure_9a_thresholds_are_the_grounds(fig9_scenario, fig9_plan):
    from sacoplan.energy.thresholds import round_up, thresholds

    th = thresholds(fig9_scenario, fig9_plan)
    by = {str(s): t for s, t in zip(fig9_plan, th, strict=True)}
    assert round_up(by["TC_CU_ACQ+(180,3,20,5.2,10,10)"], 1) == 5.2
    assert by["TC_CU_DL+(900,3,0,0,10,10)"] == fig9_scenario.system.emin


def test_mandatory_tc_is_never_rejected(fig9_scenario, fig9_plan):
    from sacoplan.energy.model import EnergyModel

    poor = EnergyModel("poor", ((0, 0.0),), 1.0)
    res = run_onboard(fig9_scenario, fig9_plan, 30, poor)
    assert not res.mandatory_lost
    assert {s.time for s in res.accepted if s.mandatory} == {170, 680}
    assert all(isinstance(s, SyntheticTC) for s in res.rejected)
