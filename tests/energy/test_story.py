"""The records the energy report draws (energy/story.py), against hand-worked values and the
onboard loop's own simulation."""

from __future__ import annotations

import dataclasses

from sacoplan.energy.model import EnergyModel
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.story import energy_series, mode_spans, story
from sacoplan.energy.tc import BasicTC, parse_tc_line


def test_figure_10_modes_as_the_trace_sends_them(fig9_scenario, fig9_plan):
    """Figure 10: Mission from 170 (maneuver 160-170), Standby again from 190 (maneuver
    180-190), Downlink 0 over [680, 730], Standby from 740; payload on at 165 (OFF_ON until
    170), acquisition 170-180, off 180 (ON_OFF until 185), on 675, download 680-730, deletion
    730-740, on until the switch-off at 880."""
    res = run_onboard(fig9_scenario, fig9_plan, 30)
    spans = mode_spans(fig9_scenario, res.sent)
    pointing = [(s.state, s.start, s.end) for s in spans if s.row == "pointing"]
    payload = [(s.state, s.start, s.end) for s in spans if s.row == "payload"]
    assert pointing == [("Standby", 0, 160), ("maneuver", 160, 170), ("Mission", 170, 180),
                        ("maneuver", 180, 190), ("Standby", 190, 670), ("maneuver", 670, 680),
                        ("Downlink 0", 680, 730), ("maneuver", 730, 740),
                        ("Standby", 740, 1000)]
    assert payload == [("OFF", 0, 165), ("OFF_ON", 165, 170), ("ACQUISITION", 170, 180),
                       ("ON_OFF", 180, 185), ("OFF", 185, 675), ("OFF_ON", 675, 680),
                       ("DOWNLOAD", 680, 730), ("REMOVE", 730, 740), ("ON", 740, 880),
                       ("ON_OFF", 880, 885), ("OFF", 885, 1000)]


def test_story_matches_the_onboard_loops_world(fig9_scenario, fig9_plan):
    res = run_onboard(fig9_scenario, fig9_plan, 30)
    st = story(fig9_scenario, fig9_plan, res.sent, "t", result=res)
    assert abs(st.actual.minimum - res.world.min_energy) < 1e-12
    assert abs(st.actual.levels[-1] - res.world.energy) < 1e-12
    assert st.error is None
    by_status = {b.tc: (b.status, b.reason) for b in st.activities}
    assert by_status == {"TC_CU_ACQ+(170,2,10,-1,10,10)": ("mandatory", "mandatory"),
                         "TC_CU_ACQ+(180,3,20,5.2,10,10)": ("rejected", "threshold"),
                         "TC_CU_DL+(680,2,0,-1,10,10)": ("mandatory", "mandatory"),
                         "TC_CU_DL+(900,3,0,0,10,10)": ("rejected", "state")}


def test_series_shows_where_the_battery_saturates(fig9_scenario):
    """From E0 = 9.5 in Standby sunlight, M1's net power 0.03·0.85 − 0.008 − 0.0025 = 0.015
    reaches Emax = 10 after 0.5 / 0.015 = 33.33 time units, then stays flat until the night."""
    sc = dataclasses.replace(fig9_scenario, e0=9.5)
    s = energy_series(sc, sc.m1, [], "m1")
    assert abs(s.times[1] - 0.5 / 0.015) < 1e-9 and s.levels[1] == 10.0
    assert s.levels[s.times.index(200.0)] == 10.0
    # the actual profile's trace is a different model on the same TCs
    rich = energy_series(sc, EnergyModel("x", ((0, 1.0),), 1.0), [], "x")
    assert abs(rich.times[1] - 0.5 / 0.0195) < 1e-9


def test_instantiated_story_has_every_activity_activated(fig9_scenario, fig9_plan):
    tcs = [BasicTC("TC_CU_ON", 100)]
    st = story(fig9_scenario, fig9_plan, tcs, "t")
    assert [b.status for b in st.activities] == ["mandatory", "accepted", "mandatory",
                                                 "accepted"]
    assert [b.threshold for b in st.activities] == [None, 5.2, None, 0.0]
    assert str(parse_tc_line(st.activities[1].tc)) == st.activities[1].tc
