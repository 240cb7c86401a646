"""Hand-made plans for the three readings of π[a_i → a_j] that generated scenarios seldom hit
(docs/energy.md, "Thresholds"), each checked against the oracle and against the onboard loop.

Plan (time order): optional acquisition X (file 1), mandatory acquisition M1 (file 2), optional
acquisition Y (file 4) and its optional download, mandatory download of M1 to station 0, X's
optional download to station 1, mandatory acquisition M2 (file 3), optional acquisition Z,
mandatory download of M2.
"""

from __future__ import annotations

import copy
import dataclasses

import oracle
import pytest

from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.scenario import scenario_from_dict
from sacoplan.energy.tc import SyntheticTC
from sacoplan.energy.thresholds import predict, segment_activities, thresholds

BASE = {
    "nights": [[450, 1000]],
    "horizon": {"start": 0, "end": 1000},
    "energy": {"emin": 0.0, "emax": 20.0, "initial": 10.0, "final_min": 0.0},
    "durations": {"download": 30, "remove": 10, "payload_on": 5, "payload_off": 5,
                  "maneuver_to_standby": 10, "maneuver_to_mission": 10,
                  "maneuver_to_downlink": 10, "max_du_from_standby": 10,
                  "max_du_to_standby": 10},
    "rules": {"du_min_standby": 50, "du_min_off": 100, "threshold_decimals": 2},
    "ground_rules": {"lead_mission": 20, "lead_downlink": 20, "lead_payload_on": 30,
                     "du_min_off": 200},
    "power": {"platform": 0.004,
              "payload": {"ON": 0.01, "OFF_ON": 0.01, "ON_OFF": 0.01, "ACQUISITION": 0.05,
                          "DOWNLOAD": 0.03, "REMOVE": 0.01},
              "production": {"STANDBY": 0.03, "MISSION": 0.0, "DOWNLINK": 0.0,
                             "MANEUVER": 0.0}},
}


def acq(t: int, file: int, duration: int, threshold: float) -> SyntheticTC:
    return SyntheticTC("ACQ", t, file, threshold, 10, 10, duration=duration)


def dl(t: int, file: int, station: int, threshold: float) -> SyntheticTC:
    return SyntheticTC("DL", t, file, threshold, 10, 10, station=station)


PLAN = [acq(100, 1, 10, 5.0), acq(150, 2, 10, -1), acq(200, 4, 20, 5.0), dl(300, 4, 0, 5.0),
        dl(400, 2, 0, -1), dl(700, 1, 1, 5.0), acq(760, 3, 10, -1), acq(850, 5, 10, 5.0),
        dl(900, 3, 0, -1)]


def scenario(nights=None, remove_power=None, **ground_rules):
    data = copy.deepcopy(BASE)
    data["ground_rules"].update(ground_rules)
    if nights is not None:
        data["nights"] = nights
    if remove_power is not None:
        data["power"]["payload"]["REMOVE"] = remove_power
    return scenario_from_dict(data, "<cases>")


def segment_tcs(sc, i: int) -> list[str]:
    acts, end = segment_activities(sc, PLAN, i)
    tcs = predict(sc, acts)
    return [str(tc) for tc in tcs if PLAN[i].time <= tc.time <= end]


def theta_pair(sc, i: int) -> tuple[float, float]:
    return thresholds(sc, PLAN)[i], oracle.thresholds(sc, oracle.acts_of(PLAN))[i]


def test_standby_with_the_switch_off_when_a_cancelled_download_is_deleted():
    """θ(download of M1): X's download is cancelled but its file may be on board, so it is
    deleted at 700. The onboard decides about the platform while that download (to station 1)
    is pending: payload off and Standby together at 440, after the deletion of M1's file. The
    old model went back to Standby at 430 and counted production the onboard never gets."""
    sc = scenario()
    tcs = segment_tcs(sc, 4)
    assert "TC_CU_OFF(440)" in tcs and "TC_PF_PTG(440,0,-1)" in tcs
    assert "TC_PF_PTG(430,0,-1)" not in tcs and "TC_CU_RM(700,1)" in tcs
    code, independent = theta_pair(sc, 4)
    assert code == pytest.approx(independent, abs=1e-6)
    # what the onboard does in that situation: X taken (its file on board), its download
    # rejected (threshold above Emax's reach of the projection)
    plan = [dataclasses.replace(s, threshold=0.0) if s.time == 100 else s for s in PLAN]
    plan = [s for s in plan if s.time not in (200, 300, 850)]
    plan = [dataclasses.replace(s, threshold=20.0) if s.time == 700 else s for s in plan]
    sent = [str(tc) for tc in run_onboard(sc, plan, 30).sent]
    assert "TC_CU_OFF(440)" in sent and "TC_PF_PTG(440,0,-1)" in sent


def test_threshold_counts_the_deletion_of_the_activitys_own_file():
    """θ(Y): Y's download is cancelled before the next mandatory activity, so Y's file is
    deleted at 300 (§4.3); θ(Y) pays for it (here a deletion costs more than the idle payload,
    and the night makes the download of M1 the binding requirement)."""
    sc = scenario(nights=[[230, 1000]], remove_power=0.05)
    assert "TC_CU_RM(300,4)" in segment_tcs(sc, 2)
    code, independent = theta_pair(sc, 2)
    assert code == pytest.approx(independent, abs=1e-6)
    without = [s for s in PLAN if s.time != 300]
    assert code > thresholds(sc, without)[2] + 0.3


def test_a_pending_optional_activity_keeps_the_payload_on():
    """θ(M2): Z is cancelled, but until the onboard decides it (at 840, its latest preparation
    time) the payload stays on for it, as Figure 10 keeps it on for a download it rejects; the
    ground's π[M2 → download of M2] keeps it on too."""
    sc = scenario(lead_payload_on=5, du_min_off=100)
    tcs = segment_tcs(sc, 6)
    assert not any(tc.startswith("TC_CU_OFF(") for tc in tcs)
    code, independent = theta_pair(sc, 6)
    assert code == pytest.approx(independent, abs=1e-6)
    without = [s for s in PLAN if s.time != 850]
    assert code > thresholds(sc, without)[6] + 1.0
    # the onboard, rejecting Z, indeed keeps the payload on until the download of M2
    plan = [dataclasses.replace(s, threshold=20.0) if not s.mandatory else s for s in PLAN]
    sent = run_onboard(sc, plan, 30).sent
    assert not [tc for tc in sent if tc.name == "TC_CU_OFF" and 770 <= tc.time < 900]
