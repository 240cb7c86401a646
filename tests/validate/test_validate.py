"""Validator: valid plans built by hand, and one mutant per rule id rejected naming that rule.

Instances are built in memory (tiny timelines, tables with chosen cells) so each rule can be
broken on its own; ``instances/easy-1`` is used when it is there.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from examples import (  # the shared in-memory instances (tests/examples.py)
    COVERED,
    EVENTS,
    RATE,
    _coloured,
    act,
    all_autotrack,
    busy_plan,
    cells,
    ev,
    is_,
    lock,
    make_instance,
    place,
    rejects,
    replace,
    segments,
    track,
    turn,
    unlock,
    valid,
)

from sacoplan.instance import Instance
from sacoplan.model.configurations import build_configurations, resolve_tables
from sacoplan.model.joints import BGAS, JOINTS, SARJS, JointState
from sacoplan.model.vocabulary import RED
from sacoplan.plan.actions import Action, angle_name, format_plan
from sacoplan.rules import timing
from sacoplan.rules.ids import RULES
from sacoplan.rules.preferences import LEVELS, Preferences
from sacoplan.validate import validate_plan, validate_plan_text


@pytest.fixture(scope="module")
def base() -> Instance:
    return make_instance(EVENTS)


def test_busy_plan_is_valid(base):
    plan = busy_plan(base)
    rep = validate_plan(base, plan)
    assert rep.valid, rep.text()
    assert rep.levels["lock-cycles"] == 3
    assert rep.levels["turn-distance"] == 90 + 70 + 30 + 90 + 20


def test_all_autotrack_is_valid_and_scores_zero_mode(base):
    rep = validate_plan(base, all_autotrack(base))
    assert rep.valid, rep.text()
    n = len(base.configurations)
    assert rep.levels["mode"] == 0
    assert rep.levels["rank-sum"] == 8 * n
    assert len(rep.configurations) == n
    assert all(j.mode == "autotrack" for c in rep.configurations for j in c.joints.values())


def test_plan_text_with_floats_upper_case_and_comments(base):
    text = format_plan(all_autotrack(base), ["written by hand"]).replace("autotrack", "AUTOTRACK")
    text = text.replace("0: (segment e01) [14400]", "0.0: (SEGMENT E01) [14399.5] ; first")
    rep = validate_plan_text(base, text + "; trailing comment\n")
    assert rep.valid, rep.text()


# ------------------------------------------------------------------------- timing mutants

def test_turn_rate(base):
    plan = busy_plan(base)
    mutant = replace(plan, is_("turn-pos", "sarj-port", 6000), duration=539)
    assert rejects(base, mutant, "TURN-RATE") == {"TURN-RATE"}
    mutant = replace(plan, is_("turn-pos", "bga-p2"), duration=66)  # 20 deg at 18 deg/min
    assert rejects(base, mutant, "TURN-RATE") == {"TURN-RATE"}


def test_lock_duration(base):
    mutant = replace(busy_plan(base), is_("lock", "sarj-port"), duration=1199)
    assert rejects(base, mutant, "LOCK-DURATION") == {"LOCK-DURATION"}
    mutant = replace(busy_plan(base), is_("unlock", "sarj-port"), duration=1300)
    assert rejects(base, mutant, "LOCK-DURATION") == {"LOCK-DURATION"}


def test_autotrack_min(base):
    short = track("sarj-port", 23000, 200, 5000)  # TO kept consistent: only the length breaks
    mutant = replace(busy_plan(base), is_("autotrack", "sarj-port", 23000),
                     duration=5000, args=short.args)
    assert short.args[2] != "a120"
    fixed = replace(mutant, is_("turn-pos", "sarj-port", 53900),
                    args=("sarj-port", short.args[2], "a150"), duration=timing.turn_seconds(
                        timing.distance(int(short.args[2][1:]), 150, True), RATE))
    assert rejects(base, fixed, "AUTOTRACK-MIN") == {"AUTOTRACK-MIN"}


def test_autotrack_angle(base):
    mutant = replace(busy_plan(base), is_("autotrack", "bga-p1", 0),
                     args=("bga-p1", "a000", "a179"))
    assert rejects(base, mutant, "AUTOTRACK-ANGLE") == {"AUTOTRACK-ANGLE"}


def test_joint_stuck(base):
    """A failed joint (whatif --stuck): no turn or autotrack on it from the failure on, and it
    is at its angle then; latching it there stays allowed."""
    from sacoplan.model.restrictions import FailedJoint

    plan = busy_plan(base)  # bga-p2: autotrack 0-5400 (a180), turn 12000-12067 to a200, latch
    ok = dataclasses.replace(base, restrictions=(FailedJoint("bga-p2", 200, 13000),))
    assert validate_plan(ok, plan).valid
    during = dataclasses.replace(base, restrictions=(FailedJoint("bga-p2", 200, 12030),))
    assert rejects(during, plan, "JOINT-STUCK") == {"JOINT-STUCK"}
    (v,) = validate_plan(during, plan).violations
    assert (v.joint, v.time_s) == ("bga-p2", 12030)
    elsewhere = dataclasses.replace(base, restrictions=(FailedJoint("bga-p2", 180, 30000),))
    (v,) = validate_plan(elsewhere, plan).violations
    assert (v.rule, v.time_s) == ("JOINT-STUCK", 30000) and "a200" in v.message


def test_autotrack_advances_at_the_joint_rate(base):
    a = track("sarj-port", 0, 0, 5400)
    assert a.args[2] == angle_name(RATE * 90 % 360)
    b = track("bga-s1", 0, 0, 5401)  # 18 deg/min * 5401 s = 1620.3 deg -> a180
    assert b.args[2] == "a180"


@pytest.mark.parametrize("start,rule", [(15000, "NO-TURN-DOCKING"),
                                        (29000, "NO-TURN-UNDOCKING"),
                                        (37000, "NO-TURN-MANEUVER"),
                                        (40000, "NO-TURN-REBOOST")])
def test_no_turn_events(base, start, rule):
    mutant = replace(busy_plan(base), is_("turn-pos", "bga-p2"), start=start)
    assert rejects(base, mutant, rule) == {rule}


def test_no_turn_follows_the_segments(base):
    # the plan places the maneuver e06 at 31000-32000 s instead of its nominal 36000-38400 s
    starts = [0, 14400, 16200, 28800, 30600, 31000, 32000, 39600, 41400, 54000]
    moved = [a for a in busy_plan(base) if a.name != "segment"] + segments(base, starts)
    late = replace(moved, is_("turn-pos", "bga-p2"), start=37000)
    valid(base, late)  # nominally inside the maneuver, but the plan moved it
    early = replace(moved, is_("turn-pos", "bga-p2"), start=31500)
    assert rejects(base, early, "NO-TURN-MANEUVER") == {"NO-TURN-MANEUVER"}


def test_sarj_before_bga(base):
    mutant = replace(busy_plan(base), is_("turn-neg", "bga-p1"), start=6500)  # SARJ ends 6540
    assert rejects(base, mutant, "SARJ-BEFORE-BGA") == {"SARJ-BEFORE-BGA"}
    # a BGA turn entirely before the SARJ turn of the same transition is as wrong
    mutant = replace(busy_plan(base), is_("turn-neg", "bga-p1"), start=5500)
    mutant = replace(mutant, is_("latch", "bga-p1"), start=6000)
    assert rejects(base, mutant, "SARJ-BEFORE-BGA") == {"SARJ-BEFORE-BGA"}
    # the other side's SARJ does not constrain a port BGA
    other = [a for a in busy_plan(base) if a.args[0] != "sarj-stbd"]
    other += [track("sarj-stbd", 0, 0, 5400), turn("sarj-stbd", 6900, 180, 200)]
    valid(base, other)


def test_in_position(base):
    mutant = replace(busy_plan(base), is_("latch", "bga-p2"), start=41000)  # across e09 start
    assert rejects(base, mutant, "IN-POSITION") == {"IN-POSITION"}


def test_attitude_hold_lets_a_transition_run_on(base):
    # the busy plan's last SARJ turn (53900-54080 s) runs into the Attitude Hold e10 at 54000
    rep = validate_plan(base, busy_plan(base))
    e10 = [c for c in rep.configurations if c.event == "e10"][0]
    assert e10.joints["sarj-port"].angle == 150 and e10.joints["sarj-port"].at_s == 54080


def test_autotrack_start(base):
    # the busy plan's SARJ autotrack starts inside an Attitude Hold (allowed); move it into
    # the undocking e04 (28800-30600 s), where the SARJ was planned parked
    plan = busy_plan(base)
    mutant = replace(plan, is_("autotrack", "sarj-port", 23000), start=28900)
    assert rejects(base, mutant, "AUTOTRACK-START") == {"AUTOTRACK-START"}


def test_overlap(base):
    mutant = replace(busy_plan(base), is_("latch", "bga-p1"), start=7200)  # turn ends 7300
    assert rejects(base, mutant, "OVERLAP") == {"OVERLAP"}


def test_from_angle(base):
    mutant = replace(busy_plan(base), is_("latch", "bga-p1"), args=("bga-p1", "a091"))
    assert rejects(base, mutant, "FROM-ANGLE") == {"FROM-ANGLE"}
    # a turn of a locked joint: the mode precondition
    mutant = replace(busy_plan(base), is_("unlock", "sarj-port"), start=30000)
    mutant = replace(mutant, is_("turn-neg", "sarj-port"), start=21000)
    assert "FROM-ANGLE" in rejects(base, mutant, "FROM-ANGLE")


def test_initial_autotrack_needs_an_autotrack_at_zero(base):
    plan = [a for a in all_autotrack(base) if a.args[0] != "bga-s4"]
    assert rejects(base, plan, "FROM-ANGLE") == {"FROM-ANGLE"}
    plan = replace(all_autotrack(base), is_("autotrack", "bga-s4"), start=60)
    assert "FROM-ANGLE" in rejects(base, plan, "FROM-ANGLE")


# ----------------------------------------------------------------------- segment mutants

def test_segments_flexible_events_may_move(base):
    starts = [0, 14400, 16200, 28800, 30600, 33000, 35000, 39600, 41400, 54000]
    valid(base, [a for a in busy_plan(base) if a.name != "segment"] + segments(base, starts))


@pytest.mark.parametrize("starts", [
    [0, 14400, 16200, 28800, 30600, 36000, 38400, 39000, 41400, 54000],  # fixed e08 moved
    [0, 14400, 16200, 28800, 30600, 36060, 38400, 39600, 41400, 54000],  # e06 after latest
    [0, 14400, 16200, 28800, 30600, 36000, 36030, 39600, 41400, 54000],  # e06 under 60 s
    [0, 14400, 16200, 28800, 30660, 36000, 38400, 39600, 41400, 54000],  # e05 pinned at 30600
])
def test_segments_rejected(base, starts):
    plan = [a for a in busy_plan(base) if a.name != "segment"] + segments(base, starts)
    assert rejects(base, plan, "SEGMENTS") == {"SEGMENTS"}


def test_segments_missing_duplicated_or_gapped(base):
    plan = busy_plan(base)
    assert rejects(base, [a for a in plan if a.args != ("e03",)], "SEGMENTS") == {"SEGMENTS"}
    assert rejects(base, plan + [act(0, "segment", "e03", d=60)], "SEGMENTS") == {"SEGMENTS"}
    gap = replace(plan, lambda a: a.args == ("e03",), duration=12000)
    assert rejects(base, gap, "SEGMENTS") == {"SEGMENTS"}
    assert rejects(base, plan + [act(0, "segment", "e11", d=60)], "SEGMENTS") == {"SEGMENTS"}


def test_syntax(base):
    rep = validate_plan_text(base, "0: (segment e01) [60]\n10: (turn-pos sarj-port a000)\n")
    assert [(v.rule, v.line) for v in rep.violations] == [("SYNTAX", 2)]
    COVERED.add("SYNTAX")
    bad = busy_plan(base) + [act(100, "lock", "bga-s1", "a000", d=1200)]  # built in memory
    assert rejects(base, bad, "SYNTAX") == {"SYNTAX"}


# --------------------------------------------------- colour and lock/latch: chosen tables

# e01 Attitude Hold 0-300 min, e02 Water Dump 300-600 min; every joint starts parked at a000.
# Array P1: power red at (10, 20), shadowing red at (11, 20) everywhere; during the water dump
# loads red at (30, 40), yellow at (30, 60) and (70, 80), environment red at (90, 100).
@pytest.fixture(scope="module")
def coloured() -> Instance:
    events = [ev(1, "Attitude Hold", start=0, stop=300),
              ev(2, "Water Dump", ("Lab",), start=300, stop=600)]
    return _coloured(events)


def test_parked_everywhere_is_valid(coloured):
    valid(coloured, segments(coloured))


@pytest.mark.parametrize("bad,good,rule", [
    (dict(alpha=10, beta=20), dict(alpha=10, beta=21), "COLOUR-POWER"),
    (dict(alpha=11, beta=20), dict(alpha=12, beta=20), "COLOUR-SHADOW"),
    (dict(alpha=30, beta=40, lock_sarj=True, latch_bga=True),
     dict(alpha=30, beta=41, lock_sarj=True, latch_bga=True), "COLOUR-LOADS"),
    (dict(alpha=50, beta=40), dict(alpha=50, beta=40, lock_sarj=True), "LOADS-LOCK"),
    (dict(alpha=30, beta=50), dict(alpha=30, beta=50, latch_bga=True), "LOADS-LATCH"),
    (dict(alpha=30, beta=60, latch_bga=True),
     dict(alpha=30, beta=60, latch_bga=True, lock_sarj=True), "LOADS-LOCK-LATCH"),
    (dict(alpha=70, beta=0, track_bga=True), dict(alpha=71, beta=0, track_bga=True),
     "AUTOTRACK-LOADS"),
    (dict(alpha=90, beta=0, track_bga=True), dict(alpha=91, beta=0, track_bga=True),
     "AUTOTRACK-ENV"),
])
def test_colour_and_lock_rules(coloured, bad, good, rule):
    valid(coloured, place(coloured, **good))
    assert rejects(coloured, place(coloured, **bad), rule) == {rule}


def test_violation_names_joint_and_time(coloured):
    rep = validate_plan(coloured, place(coloured, alpha=50, beta=40))
    (v,) = rep.violations
    assert (v.rule, v.joint, v.time_s) == ("LOADS-LOCK", "sarj-port", 18000)
    assert v.as_dict(rep.horizon_start_s)["time"] == "170/11:00:00"


def test_autotrack_env_is_lifted_in_contingency():
    events = [ev(1, "Attitude Hold", start=0, stop=300),
              ev(2, "Water Dump", ("Lab",), start=300, stop=600, contingency=True)]
    inst = _coloured(events)
    valid(inst, place(inst, alpha=90, beta=0, track_bga=True))
    # ... and loads may then hold yellow, not red
    valid(inst, place(inst, alpha=70, beta=0, track_bga=True))
    assert rejects(inst, place(inst, alpha=30, beta=0, track_bga=True),
                   "AUTOTRACK-LOADS") >= {"AUTOTRACK-LOADS"}


def test_transition_states_are_not_judged(coloured):
    # bga-p1 passes over the red power cell (10, 20) and waits there within e01, then leaves
    # before e02 starts: a transition, not a planned state (docs/rules.md)
    plan = place(coloured, alpha=10, beta=20)
    plan = [a for a in plan if a.name != "segment"]
    plan += [turn("bga-p1", 5000, 20, 0, positive=False)] + segments(coloured)
    valid(coloured, plan)
    # a joint parked before it latches, on a row whose loads have red, is not judged either
    plan = place(coloured, alpha=30, beta=50)
    plan = [a for a in plan if a.name != "segment"]
    plan += [lock("bga-p1", 9000, 50)] + segments(coloured)
    valid(coloured, plan)


def test_the_sarj_answers_to_all_four_arrays():
    events = [ev(1, "Attitude Hold", start=0, stop=300),
              ev(2, "Water Dump", ("Lab",), start=300, stop=600)]
    # P3's loads column 0 has red: the SARJ must lock even though P1 only asks for Park
    inst = make_instance(events, {("P3", "L", "Water Dump"): cells((200, 0, RED))},
                         {j: JointState("park", 0) for j in JOINTS})
    rep = validate_plan(inst, segments(inst))
    assert {(v.rule, v.joint) for v in rep.violations} == {("LOADS-LOCK", "sarj-port")}
    valid(inst, [lock("sarj-port", 600, 0)] + segments(inst))


# --------------------------------------------------------------------------------- score

def test_park_lock_park_replaced_by_lock_throughout():
    events = [ev(1, "Attitude Hold", start=0, stop=300),
              ev(2, "Water Dump", ("Lab",), start=300, stop=600),
              ev(3, "Attitude Hold", start=600, stop=900)]
    loads = {("P1", "L", "Water Dump"): cells((100, 40, RED))}  # column 40: lock the SARJ
    start = {j: JointState("park", 0) for j in JOINTS} | {"bga-p1": JointState("park", 40)}
    inst = make_instance(events, loads, start)
    plk = [lock("sarj-port", 16000, 0), unlock("sarj-port", 36000, 0)] + segments(inst)
    rep_plk = validate_plan(inst, plk)
    assert rep_plk.valid, rep_plk.text()
    locked = make_instance(events, loads, start | {"sarj-port": JointState("lock", 0)})
    rep_lock = validate_plan(locked, segments(locked))
    assert rep_lock.valid, rep_lock.text()
    modes = [c.joints["sarj-port"].mode_cost for c in rep_lock.configurations]
    assert modes == [1, 2, 1]  # the unrequired locks next to the required one count as Park
    assert rep_plk.levels["mode"] == rep_lock.levels["mode"]
    assert rep_lock.levels["lock-cycles"] < rep_plk.levels["lock-cycles"]
    assert rep_lock.score < rep_plk.score
    # a lone unrequired lock is not discounted
    lone = make_instance(events[:1], {}, start | {"sarj-port": JointState("lock", 0)})
    assert [c.joints["sarj-port"].mode_cost
            for c in validate_plan(lone, segments(lone)).configurations] == [2]


def test_direction_changes_and_turn_distance(base):
    plan = [a for a in all_autotrack(base) if a.args[0] != "bga-s1"]
    plan += [track("bga-s1", 0, 0, 5400),  # positive motion, ends a180
             turn("bga-s1", 6000, 180, 100, positive=False),  # change 1
             turn("bga-s1", 7000, 100, 90, positive=False),
             turn("bga-s1", 8000, 90, 120),  # change 2
             track("bga-s1", 9000, 120, 5400)]  # positive, no turn: not counted
    rep = validate_plan(base, plan)
    assert rep.valid, rep.text()
    assert rep.levels["direction-changes"] == 2
    assert rep.levels["turn-distance"] == 80 + 10 + 30


def test_colour_levels(coloured):
    # in e02 bga-p1 autotracks under the SARJ at a070: row 70 of P1's loads has yellow
    rep = validate_plan(coloured, place(coloured, alpha=71, beta=0, track_bga=True))
    assert rep.valid
    rep = validate_plan(coloured, place(coloured, alpha=75, beta=80))  # fixed on a green cell
    assert rep.levels["yellow-loads"] == 0 and rep.levels["rank-sum"] == 16
    assert rep.levels["mode"] == 20  # ten joints parked in two configurations


def test_preferences_reorder_and_weight(base, tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('order = [["mode", "lock-cycles"], "turn-distance"]\n'
                 '[weights]\nlock-cycles = 10\n')
    from sacoplan.rules.preferences import read_preferences
    prefs = read_preferences(f)
    rep = validate_plan(base, busy_plan(base), prefs)
    assert rep.tiers == ["mode + 10·lock-cycles", "turn-distance"]
    assert rep.score == (rep.levels["mode"] + 30, rep.levels["turn-distance"])
    assert set(rep.levels) == set(LEVELS)
    assert Preferences().tier_names()[0] == "yellow-power"


# -------------------------------------------------------------------- bundled instances

EASY1 = Path(__file__).resolve().parents[2] / "instances" / "easy-1"


@pytest.mark.skipif(not (EASY1 / "timeline.pdf").exists(), reason="instances not generated")
def test_easy1_all_autotrack_is_valid():
    from sacoplan.instance import load_instance
    inst = load_instance(EASY1)
    rep = validate_plan(inst, all_autotrack(inst))
    assert rep.valid, rep.text()
    assert rep.levels["mode"] == 0


# ------------------------------------------------------------------------------ coverage

def test_zz_every_rule_id_has_a_mutant():
    """Runs last (pytest keeps file order): every rule id was named by some mutant above."""
    if len(COVERED) < 5:
        pytest.skip("run the whole module to check coverage")
    assert set(RULES) - COVERED == set()


def test_joint_names():
    assert len(SARJS) == 2 and len(BGAS) == 8


def test_moved_events_reuse_the_instances_tables_as_matching_would_choose():
    """A plan that moves flexible events is judged with tables re-resolved for the moved
    configurations; reusing the instance's resolutions (``resolved=``, for speed) must choose
    exactly what matching every header row again chooses."""
    from support import load

    inst = load("medium-2")
    h0 = inst.horizon_start
    nominal = [c.start_s for c in inst.configurations if c.index == 0 or
               inst.configurations[c.index - 1].event is not c.event]
    starts, last = [], -60
    for (lo, hi), nom in zip(inst.timeline.windows, nominal, strict=True):
        mid = ((lo + hi) // 2 - h0) * 60 if lo < hi else nom
        t = mid if mid >= last + 60 and mid <= nom else nom
        starts.append(t)
        last = t
    assert starts != nominal
    fresh, missing = resolve_tables(build_configurations(inst.timeline, event_starts_s=starts),
                                    inst.headers)
    reused, missing_reused = resolve_tables(
        build_configurations(inst.timeline, event_starts_s=starts), inst.headers,
        resolved=inst.configurations[::2])
    assert missing == missing_reused == []
    assert [c.context for c in fresh] == [c.context for c in reused]
    assert [c.tables for c in fresh] == [c.tables for c in reused]


def test_plan_files_name_events_past_e999():
    """A year's timeline has thousands of events: ``e1000`` must read back as written."""
    from sacoplan.errors import InputError
    from sacoplan.plan.actions import parse_plan

    acts = [Action(0, "segment", ("e999",), 60), Action(60, "segment", ("e1000",), 60),
            Action(120, "segment", ("e2563",), 60)]
    assert [(a.start, a.name, a.args, a.duration) for a in parse_plan(format_plan(acts))] == [
        (a.start, a.name, a.args, a.duration) for a in acts]
    for bad in ("e1", "e", "ex100", "e10a"):
        with pytest.raises(InputError, match="segment takes one event id"):
            parse_plan(f"0: (segment {bad}) [60]\n")
