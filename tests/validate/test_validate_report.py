"""Validator: the judged states and the score (RULINGS §6, docs/preferences.md), and the report
as users read it (docs/validator.md "Text output", "JSON output").
"""

from __future__ import annotations

import dataclasses

import examples as tv  # the shared in-memory instances (tests/examples.py)
import pytest
from examples import act, track, turn

from sacoplan.model.joints import JOINTS, JointState
from sacoplan.timefmt import format_seconds
from sacoplan.validate import PlanViolation, ValidationReport, validate_plan


@pytest.fixture(scope="module")
def base():
    return tv.make_instance(tv.EVENTS)


def numbered(plan):
    return [dataclasses.replace(a, line=i) for i, a in enumerate(plan, start=1)]


# ------------------------------------------------------------------------- judged states

def test_judged_states_of_the_busy_plan(base):
    rep = validate_plan(base, tv.busy_plan(base))
    assert rep.valid, rep.text()
    by_event = {c.event: c for c in rep.configurations}
    sarj = {e: (c.joints["sarj-port"].mode, c.joints["sarj-port"].angle,
                c.joints["sarj-port"].mode_cost) for e, c in by_event.items()}
    # e01: the initial autotrack at a000; e02, e03: locked at a270 (7800-20000 s), one lock
    # over both configurations, not required by the (green) loads: costs Park
    assert sarj["e01"] == ("autotrack", 0, 0)
    assert sarj["e02"] == ("lock", 270, 1) and sarj["e03"] == ("lock", 270, 1)
    # e04 at 28800 s: autotracking since 23000 s from a200 at 10 deg/min:
    # 200 + 10 * 5800 / 60 = 1166.7 -> 1167 mod 360 = 87
    assert sarj["e04"] == ("autotrack", 87, 0)
    assert [(c.index, c.event, c.start_s, c.end_s) for c in rep.configurations] == [
        (i, f"e{i + 1:02d}", s, e) for i, (s, e) in enumerate(zip(
            [0, 14400, 16200, 28800, 30600, 36000, 38400, 39600, 41400, 54000],
            [14400, 16200, 28800, 30600, 36000, 38400, 39600, 41400, 54000, 64800],
            strict=True))]
    assert rep.configurations[1].colours["P1"] == {"P": 0, "L": 0, "S": 0, "E": 0}


def _parked(events):
    return tv.make_instance(events, {}, {j: JointState("park", 0) for j in JOINTS})


TWO = [tv.ev(1, "Attitude Hold", start=0, stop=300),
       tv.ev(2, "Water Dump", ("Lab",), start=300, stop=600)]


def test_an_autotrack_ending_as_a_turn_starts_is_judged_parked():
    # docs/validator.md: the state at an instant where one action ends and the next starts is
    # the one that holds on from it; an autotrack ending at e02's start (18000 s) and a turn
    # starting then leave the joint parked at the autotrack's end angle at that instant
    inst = _parked(TWO)
    plan = [track("bga-p1", 12600, 0, 5400), turn("bga-p1", 18000, 180, 190)]
    rep = validate_plan(inst, plan + tv.segments(inst))
    assert rep.valid, rep.text()
    j = rep.configurations[1].joints["bga-p1"]
    assert (j.mode, j.angle, j.at_s, j.mode_cost) == ("park", 180, 18000, 1)


def test_an_autotrack_has_not_moved_at_its_start():
    # at the fastest SARJ rate (30 deg/min, RULINGS §5) one second is half a degree: an
    # autotrack starting with e02 is judged at its start angle
    events = [dataclasses.replace(e, sarj_rate=30) for e in TWO]
    inst = _parked(events)
    plan = [track("sarj-port", 18000, 0, 5400, rate=30)] + tv.segments(inst)
    rep = validate_plan(inst, plan)
    assert rep.valid, rep.text()
    j = rep.configurations[1].joints["sarj-port"]
    assert (j.mode, j.angle, j.at_s) == ("autotrack", 0, 18000)


def test_configurations_as_json(base):
    inst = _parked(TWO)
    rep = validate_plan(inst, tv.segments(inst))
    d = rep.as_dict(with_configurations=True)
    c1 = d["configurations"][1]
    assert set(c1) == {"index", "event", "start", "start_s", "end_s", "joints", "colours"}
    assert (c1["index"], c1["event"], c1["start"], c1["start_s"], c1["end_s"]) == (
        1, "e02", "170/11:00:00", 18000, 36000)
    assert c1["joints"]["bga-p1"] == {"mode": "park", "angle": 0, "at_s": 18000, "mode_cost": 1}
    assert c1["colours"]["P1"] == {"P": "green", "L": "green", "S": "green", "E": "green"}
    assert "configurations" not in rep.as_dict()


# -------------------------------------------------------------------------------- score

def test_direction_changes_counted_per_joint(base):
    # autotrack is positive motion; a turn of 0 deg is no motion; a first turn follows nothing
    plan = [a for a in tv.all_autotrack(base) if a.args[0] not in ("bga-s1", "bga-s2", "bga-s3")]
    plan += [track("bga-s1", 0, 0, 5400),  # a180
             act(6000, "turn-neg", "bga-s1", "a180", "a180", d=0),
             turn("bga-s1", 6100, 180, 185),  # positive after positive: 0
             track("bga-s2", 0, 0, 5400),
             turn("bga-s2", 6000, 180, 179, positive=False),  # 1 deg negative: 1
             track("bga-s3", 0, 0, 5400),
             act(6000, "turn-pos", "bga-s3", "a180", "a180", d=0),
             turn("bga-s3", 6100, 180, 170, positive=False)]  # negative after positive: 1
    rep = validate_plan(base, numbered(plan))
    assert rep.valid, rep.text()
    assert rep.levels["direction-changes"] == 2
    assert rep.levels["turn-distance"] == 5 + 1 + 10


def test_direction_changes_follow_time_not_kind():
    # bga-p2 parked at a000: turn-neg (no previous motion), autotrack (positive), turn-pos
    inst = _parked(TWO)
    plan = numbered([turn("bga-p2", 600, 0, 350, positive=False), track("bga-p2", 1000, 350, 5400),
                     turn("bga-p2", 7000, 170, 180)] + tv.segments(inst))
    rep = validate_plan(inst, plan)
    assert rep.valid, rep.text()
    assert rep.levels["direction-changes"] == 0 and rep.levels["turn-distance"] == 20


# ------------------------------------------------------------------------------- report

H = tv.H0 * 60


def _report(violations, score=(3, 0), tiers=("mode", "lock-cycles")):
    return ValidationReport(violations=list(violations), levels={"mode": 3, "lock-cycles": 0},
                            score=score, tiers=list(tiers), configurations=[],
                            horizon_start_s=H)


V1 = PlanViolation("SEGMENTS", None, 60, "event e01 starts at 60 s", 11)
V2 = PlanViolation("OVERLAP", "bga-p1", 7200,
                   "latch starts at 7200 s while turn-neg (line 9) runs until 7300 s", 10)
V3 = PlanViolation("TURN-RATE", "bga-p1", 7300, "turn-neg of 90° ... (line 12) ...", 12)
V4 = PlanViolation("IN-POSITION", "bga-p2", 41400, "configuration 8 ...")


def _line(v, where=""):
    return (f"{v.rule:<17} {v.joint or '-':<10} {format_seconds(H + v.time_s)}  "
            f"{v.message}{where}")


def test_text_report():
    rep = _report([V1, V2, V3, V4])
    assert rep.text().splitlines() == [
        "SEGMENTS          -          170/06:01:00  event e01 starts at 60 s (line 11)",
        _line(V2, " (line 10)"),
        _line(V3),  # the message names its line already
        _line(V4),  # built in memory: no line
        "plan is INVALID: 4 violations of 4 rules",
        "score (most important tier first):",
        "   1. mode: 3",
        "   2. lock-cycles: 0",
    ]
    assert rep.text(limit=1).splitlines()[:3] == [_line(V1, " (line 11)"), "... and 3 more",
                                                  "plan is INVALID: 4 violations of 4 rules"]
    assert "more" not in rep.text(limit=4)


def test_text_report_counts_and_plurals():
    assert _report([V1]).text().splitlines()[-4] == "plan is INVALID: 1 violation of 1 rule"
    two = _report([V2, dataclasses.replace(V2, time_s=7300)])
    assert two.text().splitlines()[-4] == "plan is INVALID: 2 violations of 1 rule"
    valid = _report([], score=(), tiers=())
    assert valid.text() == "plan is valid"
    unscored = _report([V1], score=(), tiers=())  # an unreadable plan has no score
    assert unscored.text() == _line(V1, " (line 11)") + "\nplan is INVALID: 1 violation of 1 rule"
    assert _report([]).text().splitlines()[0] == "plan is valid"


def test_violation_forms():
    assert str(V1) == "SEGMENTS - at 60 s: event e01 starts at 60 s"
    assert str(V2).startswith("OVERLAP bga-p1 at 7200 s: latch starts")
    assert V2.as_dict(H) == {"rule": "OVERLAP", "joint": "bga-p1", "time": "170/08:00:00",
                             "time_s": 7200, "message": V2.message, "line": 10}
    with pytest.raises(ValueError, match="unknown rule id 'NOPE'"):
        PlanViolation("NOPE", None, 0, "")
    d = _report([V1]).as_dict()
    assert d == {"valid": False, "violations": [V1.as_dict(H)],
                 "score": {"mode": 3, "lock-cycles": 0}, "score_vector": [3, 0],
                 "tiers": ["mode", "lock-cycles"]}
