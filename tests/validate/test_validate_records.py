"""Validator: each per-action and cross-joint rule reported as one complete record.

``test_validate.py`` checks *which* rule a broken plan breaks; here each violation is checked
whole — rule, joint, time, plan line and the message saying what was expected and what was
found (docs/validator.md "Text output") — with every number worked out by hand from
docs/rules.md and RULINGS §5/§8. The plan lines are the actions' positions in the plan list, as
if the list were the plan file.
"""

from __future__ import annotations

import dataclasses
import time

import examples as tv  # the shared in-memory instances (tests/examples.py)
import pytest
from examples import act, lock, track, turn, unlock

from sacoplan.model.joints import JOINTS, JointState
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import Preferences
from sacoplan.validate import validate_plan, validate_plan_text
from sacoplan.validate.simulate import well_formed


@pytest.fixture(scope="module")
def base():
    return tv.make_instance(tv.EVENTS)


def numbered(plan: list[Action]) -> list[Action]:
    """The plan as a file would give it: each action carries its line (1, 2, ...)."""
    return [dataclasses.replace(a, line=i) for i, a in enumerate(plan, start=1)]


def line_of(plan: list[Action], match) -> int:
    (hit,) = [a.line for a in plan if match(a)]
    return hit


def records(inst, plan, prefs=None) -> list[tuple]:
    rep = validate_plan(inst, plan) if prefs is None else validate_plan(inst, plan, prefs)
    return [(v.rule, v.joint, v.time_s, v.line, v.message) for v in rep.violations]


def busy(inst, name: str, joint: str, at: int | None, **fields) -> list[Action]:
    """The busy plan of test_validate, with lines, one action (name, joint, start) changed."""
    return numbered(tv.replace(tv.busy_plan(inst), tv.is_(name, joint, at), **fields))


# ------------------------------------------------------------------- per-action timing rules

def test_turn_rate_record(base):
    # 90 deg at 10 deg/min: 540 s; 90 deg at the BGA's 18 deg/min: 300 s
    plan = busy(base, "turn-pos", "sarj-port", 6000, duration=539)
    assert records(base, plan) == [
        ("TURN-RATE", "sarj-port", 6000, 2,
         "turn-pos of 90° from a180 to a270 needs at least 540 s at 10°/min, the plan gives "
         "539 s")]
    plan = numbered(tv.replace(tv.busy_plan(base), tv.is_("turn-neg", "bga-p1"), duration=299))
    assert records(base, plan) == [
        ("TURN-RATE", "bga-p1", 7000, 9,
         "turn-neg of 90° from a180 to a090 needs at least 300 s at 18°/min, the plan gives "
         "299 s")]


def test_lock_duration_record(base):
    plan = numbered(tv.replace(tv.busy_plan(base), tv.is_("lock", "sarj-port"), duration=1199))
    assert records(base, plan) == [
        ("LOCK-DURATION", "sarj-port", 6600, 3,
         "lock takes exactly 1200 s (20 min), the plan gives 1199 s")]


def test_autotrack_min_record(base):
    # 5000 s from a200 at 10 deg/min: 200 + 833.3 = 1033 -> a313; the turn on goes a313 -> a150
    # the positive way (197 deg, 1182 s), into the Attitude Hold e10 (allowed)
    plan = tv.replace(tv.busy_plan(base), tv.is_("autotrack", "sarj-port", 23000),
                      duration=5000, args=("sarj-port", "a200", "a313"))
    plan = numbered(tv.replace(plan, tv.is_("turn-pos", "sarj-port", 53900),
                               args=("sarj-port", "a313", "a150"), duration=1182))
    assert records(base, plan) == [
        ("AUTOTRACK-MIN", "sarj-port", 23000, 6,
         "autotrack lasts 5000 s, at least 5400 s (90 min) needed")]


def test_autotrack_angle_record(base):
    # 5400 s at 18 deg/min = 1620 deg: a000 -> a180
    plan = numbered(tv.replace(tv.busy_plan(base), tv.is_("autotrack", "bga-p1", 0),
                               args=("bga-p1", "a000", "a179")))
    assert records(base, plan) == [
        ("AUTOTRACK-ANGLE", "bga-p1", 0, 8,
         "autotrack from a000 for 5400 s at 18°/min ends at a180, the plan says a179")]


def test_overlap_record(base):
    plan = numbered(tv.replace(tv.busy_plan(base), tv.is_("latch", "bga-p1"), start=7200))
    assert records(base, plan) == [
        ("OVERLAP", "bga-p1", 7200, 10,
         "latch starts at 7200 s while turn-neg (line 9) runs until 7300 s")]
    # actions built in memory have no line to name
    plan = tv.replace(tv.busy_plan(base), tv.is_("latch", "bga-p1"), start=7200)
    assert records(base, plan) == [
        ("OVERLAP", "bga-p1", 7200, 0, "latch starts at 7200 s while turn-neg runs until 7300 s")]


def test_from_angle_records(base):
    plan = numbered(tv.replace(tv.busy_plan(base), tv.is_("latch", "bga-p1"),
                               args=("bga-p1", "a091")))
    assert records(base, plan) == [
        ("FROM-ANGLE", "bga-p1", 8000, 10,
         "latch needs the joint parked at a091, it is parked at a090")]
    # the mode precondition: lock/latch from a locked joint, unlatch from a parked one; two
    # violations at one time are ordered by rule, then joint
    plan = numbered(tv.busy_plan(base) + [lock("bga-p1", 10000, 90), lock("sarj-port", 10000, 270),
                                          unlock("bga-p2", 20000, 200),
                                          unlock("sarj-port", 31000, 120)])
    n = len(plan)
    assert records(base, plan) == [
        ("FROM-ANGLE", "bga-p1", 10000, n - 3,
         "latch needs the joint parked at a090, it is latched at a090"),
        ("FROM-ANGLE", "sarj-port", 10000, n - 2,
         "lock needs the joint parked at a270, it is locked at a270"),
        ("FROM-ANGLE", "bga-p2", 20000, n - 1,
         "unlatch needs the joint latched at a200, it is parked at a200"),
        ("FROM-ANGLE", "sarj-port", 31000, n,
         "unlock needs the joint locked at a120, it is parked at a120")]


def test_initial_autotrack_records(base):
    msg = ("{j} starts the horizon autotracking at a000: its first action must be an autotrack "
           "from a000 starting at 0")
    plan = numbered([a for a in tv.all_autotrack(base) if a.args[0] not in ("sarj-port",
                                                                             "bga-p1")])
    # same time, same rule: ordered by joint name
    assert records(base, plan) == [("FROM-ANGLE", "bga-p1", 0, 0, msg.format(j="bga-p1")),
                                   ("FROM-ANGLE", "sarj-port", 0, 0, msg.format(j="sarj-port"))]
    late = numbered(tv.replace(tv.all_autotrack(base), tv.is_("autotrack", "bga-s4"), start=60))
    line = line_of(late, tv.is_("autotrack", "bga-s4"))
    assert ("FROM-ANGLE", "bga-s4", 60, line, msg.format(j="bga-s4")) in records(base, late)
    # the initial autotrack from another angle: 64800 s at 18 deg/min is 54 turns, a000 -> a000
    wrong = numbered(tv.replace(tv.all_autotrack(base), tv.is_("autotrack", "bga-s4"),
                                args=("bga-s4", "a010", "a010")))
    line = line_of(wrong, tv.is_("autotrack", "bga-s4"))
    assert records(base, wrong) == [
        ("AUTOTRACK-ANGLE", "bga-s4", 0, line,
         "autotrack from a000 for 64800 s at 18°/min ends at a000, the plan says a010"),
        ("FROM-ANGLE", "bga-s4", 0, line,
         "autotrack needs the joint parked at a010, it is autotracking at a000 (its initial "
         "state)")]


# ------------------------------------------------------------------------ no-turn events

def test_no_turn_records(base):
    plan = busy(base, "turn-pos", "bga-p2", None, start=15000)
    assert records(base, plan) == [
        ("NO-TURN-DOCKING", "bga-p2", 15000, 12,
         "turn-pos (15000-15067 s) overlaps e02 Docking (Soyuz, SM) (14400-16200 s): no joint "
         "turns then")]
    # a turn running into the docking is reported when the docking starts (and the joint is
    # not in position then)
    plan = busy(base, "turn-pos", "bga-p2", None, start=14350)
    assert records(base, plan) == [
        ("IN-POSITION", "bga-p2", 14400, 12,
         "configuration 1 (e02 Docking (Soyuz, SM)) starts while bga-p2 is still in turn-pos "
         "(14350-14417 s (line 12)); only an Attitude Hold lets a transition run on"),
        ("NO-TURN-DOCKING", "bga-p2", 14400, 12,
         "turn-pos (14350-14417 s) overlaps e02 Docking (Soyuz, SM) (14400-16200 s): no joint "
         "turns then")]


def test_a_turn_may_touch_a_no_turn_event(base):
    # ending exactly when the docking starts, starting exactly when the undocking ends: no
    # overlap of positive length (docs/validator.md); a turn starting exactly at a
    # configuration start leaves the joint in position then
    for start in (14400 - 67, 30600):
        plan = busy(base, "turn-pos", "bga-p2", None, start=start)
        assert records(base, plan) == []


def test_no_turn_checks_every_turn_of_a_joint(base):
    # sarj-port's last turn moved into the reboost e08 (39600-41400 s): its lock and unlock
    # come first among its moves and are not turns, the turn is still checked
    plan = busy(base, "turn-pos", "sarj-port", 53900, start=40000)
    assert records(base, plan) == [
        ("NO-TURN-REBOOST", "sarj-port", 40000, 7,
         "turn-pos (40000-40180 s) overlaps e08 Reboost (39600-41400 s): no joint turns then")]


# ------------------------------------------------------------------------ SARJ before BGA

def test_sarj_before_bga_record(base):
    plan = busy(base, "turn-neg", "bga-p1", None, start=6500)
    assert records(base, plan) == [
        ("SARJ-BEFORE-BGA", "bga-p1", 6500, 9,
         "turn-neg starts at 6500 s before sarj-port's turn-pos ends at 6540 s (line 2) in the "
         "transition into configuration 1 at 14400 s")]


def _starboard(inst, stbd: list[Action]) -> list[Action]:
    """The busy plan with the starboard SARJ and bga-s1 replaced by ``stbd``."""
    keep = [a for a in tv.busy_plan(inst) if a.args[0] not in ("sarj-stbd", "bga-s1")]
    return numbered(keep + stbd)


def test_sarj_before_bga_measures_the_last_sarj_turn(base):
    # two SARJ turns in one transition (6000-6060, 7000-7060 s): the BGA turn at 6500 starts
    # before the second one ends. The port side, checked first, has transitions with SARJ
    # turns only (into configurations 3 and 9); they do not stop the check.
    plan = _starboard(base, [track("sarj-stbd", 0, 0, 5400), turn("sarj-stbd", 6000, 180, 190),
                             turn("sarj-stbd", 7000, 190, 200), track("bga-s1", 0, 0, 5400),
                             turn("bga-s1", 6500, 180, 190)])
    second = line_of(plan, tv.is_("turn-pos", "sarj-stbd", 7000))
    assert records(base, plan) == [
        ("SARJ-BEFORE-BGA", "bga-s1", 6500, len(plan),
         f"turn-pos starts at 6500 s before sarj-stbd's turn-pos ends at 7060 s (line {second}) "
         "in the transition into configuration 1 at 14400 s")]


def test_sarj_before_bga_after_the_last_configuration_start(base):
    plan = _starboard(base, [track("sarj-stbd", 0, 0, 5400), turn("sarj-stbd", 55000, 180, 190),
                             track("bga-s1", 0, 0, 5400), turn("bga-s1", 55030, 180, 190)])
    sarj = line_of(plan, tv.is_("turn-pos", "sarj-stbd"))
    assert records(base, plan) == [
        ("SARJ-BEFORE-BGA", "bga-s1", 55030, len(plan),
         f"turn-pos starts at 55030 s before sarj-stbd's turn-pos ends at 55060 s (line {sarj}) "
         "in the transition after the last configuration starts")]


def test_a_turn_of_no_length_is_no_turn(base):
    # a 0 deg turn in 0 s moves nothing: well formed, not a BGA turn before the SARJ's
    plan = _starboard(base, [track("sarj-stbd", 0, 0, 5400), turn("sarj-stbd", 6000, 180, 190),
                             track("bga-s1", 0, 0, 5400),
                             act(6030, "turn-pos", "bga-s1", "a180", "a180", d=0)])
    assert records(base, plan) == []


# ------------------------------------------------------------- in position, autotrack start

def test_in_position_record(base):
    plan = busy(base, "latch", "bga-p2", None, start=41000)
    assert records(base, plan) == [
        ("IN-POSITION", "bga-p2", 41400, 13,
         "configuration 8 (e09 Prop Purge (DC1)) starts while bga-p2 is still in latch "
         "(41000-42200 s (line 13)); only an Attitude Hold lets a transition run on")]


def _parked(events):
    return tv.make_instance(events, {}, {j: JointState("park", 0) for j in JOINTS})


def test_in_position_applies_to_a_joints_first_move():
    inst = _parked([tv.ev(1, "Attitude Hold", start=0, stop=300),
                    tv.ev(2, "Water Dump", ("Lab",), start=300, stop=600)])
    plan = numbered([lock("bga-p1", 17500, 0)] + tv.segments(inst))
    assert records(inst, plan) == [
        ("IN-POSITION", "bga-p1", 18000, 1,
         "configuration 1 (e02 Water Dump (Lab)) starts while bga-p1 is still in latch "
         "(17500-18700 s (line 1)); only an Attitude Hold lets a transition run on")]


def test_autotrack_start_record(base):
    plan = busy(base, "autotrack", "sarj-port", 23000, start=28900)
    assert records(base, plan) == [
        ("AUTOTRACK-START", "sarj-port", 28900, 6,
         "autotrack starts at 28900 s inside configuration 3 (e04 Undocking (Progress), "
         "28800-30600 s): start it when the configuration that plans it starts (line 6)")]


def test_autotrack_start_in_the_first_configuration():
    # e01 is a water dump (not an Attitude Hold): an autotrack may start at 0 or at 18000 s
    # (e02's start) or inside the Attitude Hold e02, not at 1 s or 600 s
    inst = _parked([tv.ev(1, "Water Dump", ("Lab",), start=0, stop=300),
                    tv.ev(2, "Attitude Hold", start=300, stop=600),
                    tv.ev(3, "Reboost", start=600, stop=700)])
    plan = numbered([track("bga-p2", 18000, 0, 5400), track("bga-p3", 20000, 0, 5400),
                     track("bga-p1", 1, 0, 5400), track("bga-p4", 600, 0, 5400),
                     track("bga-s1", 0, 0, 5400)] + tv.segments(inst))
    text = ("autotrack starts at {t} s inside configuration 0 (e01 Water Dump (Lab), 0-18000 s): "
            "start it when the configuration that plans it starts (line {n})")
    assert records(inst, plan) == [
        ("AUTOTRACK-START", "bga-p1", 1, 3, text.format(t=1, n=3)),
        ("AUTOTRACK-START", "bga-p4", 600, 4, text.format(t=600, n=4))]


# --------------------------------------------------------------------------------- syntax

@pytest.mark.parametrize("name,args,why", [
    ("fly", ("sarj-port",), "unknown action 'fly'"),
    ("segment", ("e01", "e02"), "segment takes one event id"),
    ("turn-pos", ("sarj-port", "a000"), "turn-pos takes a joint and 2 angle(s)"),
    ("autotrack", ("bga-s1", "a000"), "autotrack takes a joint and 2 angle(s)"),
    ("lock", ("sarj-xxx", "a000"), "lock takes a joint and 1 angle(s)"),
    ("turn-pos", ("bga-s1", "a360", "a000"), "bad angle 'a360'"),
    ("lock", ("sarj-port", "a36"), "bad angle 'a36'"),
    ("lock", ("sarj-port", "b000"), "bad angle 'b000'"),
    ("lock", ("sarj-port", "a0x0"), "bad angle 'a0x0'"),
    ("lock", ("sarj-port", "ax00"), "bad angle 'ax00'"),
    ("unlock", ("bga-s1", "a000"), "unlock applies to a SARJ; bga-s1 uses latch/unlatch"),
    ("latch", ("sarj-port", "a000"), "latch applies to a BGA; sarj-port uses lock/unlock"),
    ("unlatch", ("sarj-stbd", "a000"), "unlatch applies to a BGA; sarj-stbd uses lock/unlock"),
])
def test_syntax_records(base, name, args, why):
    bad = Action(100, name, args, 1200, line=99)
    assert well_formed(bad) == why
    assert records(base, tv.busy_plan(base) + [bad]) == [
        ("SYNTAX", None, 100, 99, f"({name} {' '.join(args)}): {why}")]


def test_negative_times_are_syntax(base):
    start = Action(-5, "turn-pos", ("bga-s1", "a000", "a010"), 34, line=7)
    duration = Action(100, "turn-pos", ("bga-s1", "a000", "a010"), -1, line=8)
    assert records(base, tv.busy_plan(base) + [start, duration]) == [
        ("SYNTAX", None, 0, 7, "(turn-pos bga-s1 a000 a010): negative start or duration"),
        ("SYNTAX", None, 100, 8, "(turn-pos bga-s1 a000 a010): negative start or duration")]
    assert well_formed(dataclasses.replace(start, start=0, duration=0)) is None


def test_unreadable_plan_text_is_one_syntax_violation(base):
    prefs = Preferences(tiers=((("mode", 1),), (("lock-cycles", 2),)))
    text = "0: (segment e01) [60]\n10: (turn-pos sarj-port a000)\n"
    for source, p in (("plan", None), ("p.pddl", prefs)):  # "plan" is the default name
        rep = (validate_plan_text(base, text) if p is None
               else validate_plan_text(base, text, source, p))
        (v,) = rep.violations
        assert (v.rule, v.joint, v.time_s, v.line) == ("SYNTAX", None, 0, 2)
        assert v.message.startswith(f"{source}: line 2: ")
        assert rep.levels == {} and rep.score == () and rep.configurations == []
        assert rep.tiers == (p or Preferences()).tier_names()
        assert rep.horizon_start_s == tv.H0 * 60
    # a readable text is validated with the preferences given
    ok = validate_plan_text(base, "".join(a.text() + "\n" for a in tv.busy_plan(base)),
                            prefs=prefs)
    assert ok.valid and ok.tiers == ["mode", "2·lock-cycles"]
    assert ok.score == (ok.levels["mode"], 2 * 3)


def test_report_carries_its_own_duration(base):
    t0 = time.perf_counter()
    rep = validate_plan(base, tv.busy_plan(base))
    elapsed = time.perf_counter() - t0
    assert 0 < rep.seconds <= elapsed


def test_two_actions_at_one_instant_on_one_joint_do_not_crash_the_score(base):
    # validate_plan never raises on a bad plan: bga-p2 turned twice from 12000 s
    plan = numbered(tv.busy_plan(base) + [turn("bga-p2", 12000, 180, 200)])
    n = len(plan)
    assert records(base, plan) == [
        ("FROM-ANGLE", "bga-p2", 12000, n,
         "turn-pos needs the joint parked at a180, it is parked at a200"),
        ("OVERLAP", "bga-p2", 12000, n,
         "turn-pos starts at 12000 s while turn-pos (line 12) runs until 12067 s")]
