"""``sacoplan whatif``: change records, ``apply_changes``, the solver and validator around a
failed joint, and the command's outputs and exit codes, on bundled instances."""

from __future__ import annotations

import json
import pickle

import pytest
from support import INSTANCES, load

from sacoplan.cli import main
from sacoplan.errors import InputError
from sacoplan.model.vocabulary import ATTITUDE_HOLD
from sacoplan.rules.preferences import DEFAULT, read_preferences
from sacoplan.solve.solver import solve
from sacoplan.timefmt import parse_mission_time
from sacoplan.validate import validate_plan
from sacoplan.whatif import (
    CancelEvent,
    InsertEvent,
    MoveEvent,
    StuckJoint,
    apply_changes,
    changed_preferences,
    changes_from_table,
    parse_cancel,
    parse_insert,
    parse_move,
    parse_stuck,
)
from sacoplan.whatif.apply import plan_under_change
from sacoplan.whatif.compare import compare_scores, state_changes


@pytest.fixture(scope="module")
def medium():
    return load("medium-1")


@pytest.fixture(scope="module")
def base_plan(medium):
    return solve(medium, DEFAULT)


# --- records ------------------------------------------------------------------------------

def test_cli_strings_and_toml_table_give_the_same_records(tmp_path):
    prefs = tmp_path / "p.toml"
    prefs.write_text('order = ["mode", "yellow-power"]\n')
    cli = [parse_move("e09=201/03:10"), parse_cancel("E5"), parse_stuck("SARJ-PORT=120@201/00:00"),
           parse_stuck("bga-s3=7")]
    table = changes_from_table({"name": "x", "move": "e09=201/03:10", "cancel": ["e05"],
                                "stuck": ["sarj-port=120@201/00:00", "bga-s3=7"],
                                "preferences": "p.toml"}, base=tmp_path)
    assert table[:4] == cli
    assert cli[1] == CancelEvent("e05")
    assert cli[2] == StuckJoint("sarj-port", 120, parse_mission_time("201/00:00"))
    assert cli[3].at is None
    assert changed_preferences(table, DEFAULT) == read_preferences(prefs)
    assert changed_preferences(cli, DEFAULT) is DEFAULT
    for ch in table:  # a sweep ships them to workers
        assert pickle.loads(pickle.dumps(ch)) == ch
        assert ch.text().startswith("--")


@pytest.mark.parametrize("parse, text", [
    (parse_move, "e09"), (parse_move, "x9=201/03:10"), (parse_move, "e09=201/25:00"),
    (parse_cancel, "9"), (parse_stuck, "sarj-x=10"), (parse_stuck, "bga-p1=360"),
    (parse_stuck, "bga-p1=-1"), (parse_stuck, "bga-p1=ten"), (parse_stuck, "bga-p1=10@tomorrow"),
])
def test_malformed_changes_are_input_errors(parse, text):
    with pytest.raises(InputError):
        parse(text)


def test_unknown_key_in_a_variant_table():
    with pytest.raises(InputError, match="unknown key"):
        changes_from_table({"mvoe": "e01=1/00:00"}, source="v.toml")


# --- apply_changes ------------------------------------------------------------------------

def test_move_shifts_the_event_and_its_hold_by_exactly_the_shift(medium):
    before = [(c.event.id, c.start_s, c.end_s, c.context) for c in medium.configurations]
    ev = medium.timeline.events[8]  # e09 Docking (Progress, DC1), fixed 201/02:40-03:25
    assert ev.id == "e09" and ev.fixed
    changed = apply_changes(medium, [MoveEvent("e09", ev.start + 30)])
    # the input is untouched
    assert [(c.event.id, c.start_s, c.end_s, c.context) for c in medium.configurations] == before
    assert medium.timeline.events[8].start == ev.start
    shift = {c.index: c.start_s - b[1] for c, b in zip(changed.configurations, before,
                                                       strict=True)}
    assert shift[8] == shift[9] == 1800  # the docking and the Attitude Hold after it
    assert all(d == 0 for i, d in shift.items() if i not in (8, 9))
    new = changed.timeline.events
    assert new[8].stop - new[8].start == ev.stop - ev.start  # keeps its length
    assert new[7].latest_start == medium.timeline.events[7].latest_start  # flexible: window
    assert new[9].stop == medium.timeline.events[9].stop  # the hold gives the time
    # the docked Progress's thrusters start when the docking ends, as before
    assert changed.configurations[9].context == medium.configurations[9].context


def test_move_of_a_flexible_event_pins_it(medium):
    e = medium.timeline.events[7]  # e08 Approach, flexible
    t = parse_mission_time("201/00:00")
    changed = apply_changes(medium, [MoveEvent("e08", t)])
    assert changed.timeline.events[7].start == t
    assert changed.timeline.windows[7] == (t, t)
    assert changed.configurations[7].start_s == (t - medium.horizon_start) * 60
    assert not e.fixed and medium.timeline.windows[7] != (t, t)


def test_cancel_turns_the_event_into_an_attitude_hold(medium):
    e = medium.timeline.events[10]  # e11 Reboost: no turns
    assert e.no_turn
    changed = apply_changes(medium, [CancelEvent("e11")])
    c = changed.timeline.events[10]
    assert c.name.kind == ATTITUDE_HOLD and not c.no_turn
    assert (c.attitude, c.frame, c.yaw, c.pitch, c.roll, c.start, c.stop) == (
        e.attitude, e.frame, e.yaw, e.pitch, e.roll, e.start, e.stop)
    assert medium.timeline.events[10].name.kind == "Reboost"


@pytest.mark.parametrize("change, words", [
    (MoveEvent("e30", parse_mission_time("201/00:00")), "unknown event e30"),
    (MoveEvent("e09", parse_mission_time("199/00:00")), "outside the horizon"),
    (MoveEvent("e01", parse_mission_time("200/01:00")), "starts the horizon"),
    (MoveEvent("e10", parse_mission_time("201/04:00")), "gap after fixed event e09"),
    (MoveEvent("e09", parse_mission_time("201/08:00")), "overlaps"),
    (CancelEvent("e10"), "already an Attitude Hold"),
    (StuckJoint("bga-p1", 10, parse_mission_time("203/00:00")), "outside the horizon"),
])
def test_changes_that_do_not_fit_the_instance(medium, change, words):
    with pytest.raises(InputError, match=words):
        apply_changes(medium, [change])


# --- a failed joint: the solver plans around it, the validator flags the old plan ------

def _motions(actions, joint):
    return [a for a in actions if a.joint == joint and a.name in ("turn-pos", "turn-neg",
                                                                  "autotrack")]


def test_stuck_joint_new_plan_never_moves_it_and_old_plan_is_flagged(medium, base_plan):
    cfg = medium.configurations[8]  # e09 Docking
    angle = base_plan.report.configurations[8].joints["sarj-port"].angle
    at = medium.horizon_start + cfg.start_s // 60
    changed = apply_changes(medium, [StuckJoint("sarj-port", angle, at)])
    new = solve(changed, DEFAULT)  # validated inside: raises on any violation
    assert new.report.valid
    assert all(a.end <= cfg.start_s for a in _motions(new.actions, "sarj-port"))
    for jc in new.report.configurations[8:]:
        s = jc.joints["sarj-port"]
        assert s.mode != "autotrack" and s.angle == angle
    # the old plan: every motion of the joint still running at the failure, or after it
    old = validate_plan(changed, base_plan.actions, DEFAULT)
    stuck = [v for v in old.violations if v.rule == "JOINT-STUCK"]
    late = [a for a in _motions(base_plan.actions, "sarj-port") if a.end > cfg.start_s]
    assert late, "the base plan moves sarj-port after e09 (else the case tests nothing)"
    assert [v.time_s for v in stuck] == [max(a.start, cfg.start_s) for a in late]
    assert validate_plan(medium, base_plan.actions, DEFAULT).valid


def test_stuck_from_the_horizon_start_starts_parked_there(medium):
    changed = apply_changes(medium, [StuckJoint("bga-p2", 140)])
    assert changed.initial_state["bga-p2"].mode == "park"
    assert medium.initial_state["bga-p2"].mode == "autotrack"
    new = solve(changed, DEFAULT)
    assert not [a for a in new.actions if a.joint == "bga-p2" and a.name != "latch"
                and a.name != "unlatch"]
    assert {jc.joints["bga-p2"].angle for jc in new.report.configurations} == {140}


def test_stuck_at_another_angle_flags_the_state_at_the_failure(medium, base_plan):
    cfg = medium.configurations[5]
    angle = base_plan.report.configurations[5].joints["bga-p2"].angle
    assert base_plan.report.configurations[5].joints["bga-p2"].mode == "park"
    at = medium.horizon_start + cfg.start_s // 60
    changed = apply_changes(medium, [StuckJoint("bga-p2", (angle + 1) % 360, at)])
    old = validate_plan(changed, base_plan.actions, DEFAULT)
    first = [v for v in old.violations if v.rule == "JOINT-STUCK"][0]
    assert first.joint == "bga-p2" and first.time_s == cfg.start_s
    assert f"a{angle:03d}" in first.message


def test_state_changes_and_scores(medium, base_plan):
    same = compare_scores(base_plan.report, base_plan.report)
    assert same.verdict == "equal" and not any(same.delta)
    assert state_changes(base_plan.report, base_plan.report) == []
    angle = base_plan.report.configurations[8].joints["sarj-port"].angle
    at = medium.horizon_start + medium.configurations[8].start_s // 60
    changed = apply_changes(medium, [StuckJoint("sarj-port", angle, at)])
    new = solve(changed, DEFAULT)
    moved = state_changes(base_plan.report, new.report)
    # sarj-port autotracked in every configuration from e09 on except the reboost (locked)
    expect = [jc.index for jc in base_plan.report.configurations[8:]
              if jc.joints["sarj-port"].mode == "autotrack"]
    assert [m.configuration for m in moved if m.joint == "sarj-port"] == expect
    cmp = compare_scores(base_plan.report, new.report)
    assert cmp.new == new.score and cmp.original == base_plan.score
    assert cmp.new >= cmp.original  # the failure can only cost (the solver is exact per side)


# --- the command --------------------------------------------------------------------------

def test_whatif_json_writes_the_new_plan(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["whatif", str(INSTANCES / "easy-1"), "--move", "e05=171/01:00", "--json",
                 "-o", str(out)])
    data = json.loads(capsys.readouterr().out)
    assert data["feasible"] and data["changes"] == ["--move e05=171/01:00"]
    # all green: the plan's joints do not care where the water dump is
    assert code == 0 and data["given_plan"]["valid"]
    assert {"tiers", "original", "new", "delta", "verdict"} <= set(data["score"])
    inst = load("easy-1")
    changed = apply_changes(inst, [parse_move("e05=171/01:00")])
    plan = json.loads((out / "plan.json").read_text())
    seg = [a for a in plan["actions"] if a["action"] == "segment" and a["args"] == ["e05"]]
    assert seg[0]["start"] == (parse_mission_time("171/01:00") - inst.horizon_start) * 60
    from sacoplan.commands.validate_cmd import read_plan_file
    assert validate_plan(changed, read_plan_file(str(out / "plan.pddl"))).valid
    # the new plan's report, one of the set: the moved water dump's bar at its new start
    page = (out / "report.html").read_text()
    assert str(out / "report.html") in data["written"] and "Water Dump" in page


def test_given_plan_runs_on_the_moved_timeline(medium, base_plan):
    """The plan's segments follow the move, so its joints are judged at the new times: the
    reboost 30 minutes early finds the plan still autotracking (the loads forbid it)."""
    t = medium.timeline.events[10].start - 30
    changed = apply_changes(medium, [MoveEvent("e11", t)])
    moved = plan_under_change(medium, changed, base_plan.actions)
    segs = {a.args[0]: a.start for a in moved if a.name == "segment"}
    h0 = medium.horizon_start
    assert segs["e11"] == (t - h0) * 60
    assert [a for a in moved if a.name != "segment"] == [
        a for a in base_plan.actions if a.name != "segment"]
    report = validate_plan(changed, moved)
    assert "SEGMENTS" not in report.rules()
    assert report.violations[0].time_s == (t - h0) * 60
    assert validate_plan(changed, base_plan.actions).rules() >= {"SEGMENTS"}  # unretimed
    assert plan_under_change(medium, apply_changes(medium, [StuckJoint("bga-p1", 3)]),
                             base_plan.actions) == base_plan.actions


def test_whatif_given_plan_still_valid_exits_0(tmp_path, capsys):
    assert main(["whatif", str(INSTANCES / "easy-1"), "--cancel", "e03"]) == 0
    out = capsys.readouterr().out
    assert "still valid" in out and "(2)" in out and "(3)" in out


def test_whatif_infeasible_says_where_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["whatif", str(INSTANCES / "medium-1"), "--stuck", "bga-p2=40", "-o", str(out)])
    text = capsys.readouterr().out
    assert code == 1 and not out.exists()
    line = next(x for x in text.splitlines() if x.startswith("(2)"))
    assert "configuration 7" in line and "side port" in line and "P2" in line


@pytest.mark.parametrize("args", [
    ["--move", "e30=170/10:00"], ["--cancel", "e99"], ["--stuck", "bga-x1=10"],
    ["--stuck", "bga-p1=360"], ["--stuck", "bga-p1=10@172/00:00"],
    ["--move", "e03=170/14:00"], ["--move", "e02=170/13:00"], ["--move", "e03=169/10:00"],
    [],
])
def test_whatif_bad_input_exit_2_nothing_written(tmp_path, capsys, args):
    out = tmp_path / "out"
    assert main(["whatif", str(INSTANCES / "easy-1"), *args, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sacoplan: error: ") and len(err.strip().splitlines()) == 1
    assert not out.exists()


# --- an inserted event (issue 26) ---------------------------------------------------------

DEBRIS = "Maneuver (debris-avoidance)"


@pytest.fixture(scope="module")
def easy2():
    return load("easy-2")


@pytest.fixture(scope="module")
def turn_plan(easy2):
    """easy-2's built-in plan (every joint autotracking, then parked) and one hand-written
    10-degree turn of bga-p1 at 120/13:53:20, inside the Attitude Hold e05 (13:30-18:30):
    easy-2 has no red cell, so the plan stays valid."""
    base = solve(easy2, DEFAULT).actions
    from sacoplan.plan.actions import Action
    turn = Action(50000, "turn-pos", ("bga-p1", "a184", "a194"), 34)
    assert validate_plan(easy2, base).configurations[4].joints["bga-p1"].angle == 184
    return base + [turn]


def _rows(inst):
    b = inst.timeline.nominal_boundaries()
    return [(e.id, str(e.name), b[i], b[i + 1]) for i, e in enumerate(inst.timeline.events)]


def test_insert_text_round_trips_and_pickles(tmp_path):
    spec = (f"{DEBRIS}@201/05:00+1h30m,ypr=10/2.5/0,attitude=xph/lvlh,beta=-20,"
            "thrusters=R:ISS-SM/Y:Docked Progress DC1,contingency=y")
    ch = parse_insert(spec)
    assert (ch.kind.kind, ch.kind.params, ch.minutes) == ("Maneuver", ("debris-avoidance",), 90)
    assert ch.start == parse_mission_time("201/05:00") and ch.stop == ch.start + 90
    assert (ch.ypr, ch.attitude, ch.frame, ch.beta, ch.contingency) == (
        (10.0, 2.5, 0.0), "XPH", "LVLH", -20, True)
    assert ch.thrusters == (("R", "ISS-SM"), ("Y", "Docked Progress DC1"))
    assert parse_insert(ch.spec()) == ch
    assert ch.text().startswith("--insert '") and pickle.loads(pickle.dumps(ch)) == ch
    assert [parse_insert(f"Reboost@201/05:00+{d}").minutes for d in
            ("30m", "2h", "1:15", "45")] == [30, 120, 75, 45]
    table = changes_from_table({"insert": f"{DEBRIS}@201/05:00+30m"})
    assert table == [InsertEvent(ch.kind, ch.start, 30)]


@pytest.mark.parametrize("text, words", [
    ("Maneuver@201/05:00+30m", "lacks its parameters"),
    ("Spacewalk@201/05:00+30m", "unknown event name"),
    (f"{DEBRIS}@201/05:00", "duration is missing"),
    (f"{DEBRIS}+30m", "expected KIND@"),
    (f"{DEBRIS}@201/05:00+0m", "at least 1 minute"),
    (f"{DEBRIS}@201/05:00+soon", "duration 'soon'"),
    (f"{DEBRIS}@201/25:00+30m", "out of range"),
    (f"{DEBRIS}@201/05:00+30m,ypr=1/2", "three angles"),
    (f"{DEBRIS}@201/05:00+30m,attitude=ZZZ", "attitude="),
    (f"{DEBRIS}@201/05:00+30m,beta=61", "-60 to 60"),
    (f"{DEBRIS}@201/05:00+30m,thrusters=Q:ISS-SM", "AXIS:VALUE"),
    (f"{DEBRIS}@201/05:00+30m,thrusters=R:warp", "unknown thruster"),
    (f"{DEBRIS}@201/05:00+30m,colour=red", "expected key=value"),
    (f"{DEBRIS}@201/05:00+30m,beta=1,beta=2", "given twice"),
])
def test_malformed_inserts(text, words):
    with pytest.raises(InputError, match=words) as err:
        parse_insert(text)
    assert "--insert" in str(err.value)


def test_insert_splits_a_fixed_hold(easy2):
    """e05 Attitude Hold 120/13:30-18:30; a 30-minute maneuver from 13:50: e05 until 13:50,
    the maneuver as e10 (the next free row), the hold's rest from 14:20 as e11; every other
    row as it was, the input untouched."""
    before = _rows(easy2)
    t = parse_mission_time("120/13:50")
    changed = apply_changes(easy2, [parse_insert(f"{DEBRIS}@120/13:50+30m")])
    assert _rows(easy2) == before
    rows = _rows(changed)
    assert rows[:4] == before[:4] and rows[7:] == before[5:]
    assert rows[4:7] == [("e05", "Attitude Hold", before[4][2], t),
                         ("e10", DEBRIS, t, t + 30),
                         ("e11", "Attitude Hold", t + 30, before[4][3])]
    hold, new, rest = changed.timeline.events[4:7]
    assert new.fixed and (new.start, new.stop) == (t, t + 30) and new.no_turn
    for field in ("solar_beta", "yaw", "pitch", "roll", "attitude", "frame", "contingency"):
        assert getattr(new, field) == getattr(hold, field) == getattr(rest, field)
    cfg = next(c for c in changed.configurations if c.event.id == "e10")
    old = next(c for c in easy2.configurations if c.event.id == "e05")
    assert cfg.context.event == new.name and cfg.tables  # the header file chose its tables
    assert (cfg.context.roll_thruster, cfg.context.yaw_thruster) == (
        old.context.roll_thruster, old.context.yaw_thruster)
    assert (cfg.start_s, cfg.end_s) == ((t - easy2.horizon_start) * 60,
                                        (t + 30 - easy2.horizon_start) * 60)


def test_insert_at_either_end_shortens_the_hold_and_over_all_of_it_replaces_it(easy2):
    start, end = (parse_mission_time(x) for x in ("120/13:30", "120/18:30"))
    front = _rows(apply_changes(easy2, [parse_insert("Reboost@120/13:30+1h")]))
    assert front[4:6] == [("e10", "Reboost", start, start + 60),
                          ("e05", "Attitude Hold", start + 60, end)]
    back = _rows(apply_changes(easy2, [parse_insert("Reboost@120/17:30+1h")]))
    assert back[4:6] == [("e05", "Attitude Hold", start, end - 60),
                         ("e10", "Reboost", end - 60, end)]
    whole = _rows(apply_changes(easy2, [parse_insert("Reboost@120/13:30+5h")]))
    assert whole[4] == ("e10", "Reboost", start, end) and len(whole) == len(_rows(easy2))
    assert "e05" not in [r[0] for r in whole]


def test_insert_into_a_flexible_hold_keeps_its_window(easy2):
    """e03 Attitude Hold: flexible (latest start 120/05:55, window 03:01-05:55), before the
    fixed purge e04 at 11:00. An hour from 08:00: e03 keeps its window, the rest of it is
    pinned at 09:00."""
    i = 2
    assert not easy2.timeline.events[i].fixed
    changed = apply_changes(easy2, [parse_insert(f"{DEBRIS}@120/08:00+1h")])
    t = parse_mission_time("120/08:00")
    assert changed.timeline.windows[i] == easy2.timeline.windows[i]
    assert [e.id for e in changed.timeline.events[i:i + 4]] == ["e03", "e10", "e11", "e04"]
    assert changed.timeline.windows[i + 1] == (t, t) and changed.timeline.windows[i + 2] == (
        t + 60, t + 60)


def test_insert_with_its_own_attitude_and_thrusters(easy2):
    changed = apply_changes(easy2, [parse_insert(
        f"{DEBRIS}@120/13:50+30m,ypr=355/357.3/358,thrusters=R:ISS-SM/P:ISS-SM")])
    at = [c.context for c in changed.configurations if c.event.id in ("e10", "e11")]
    assert (at[0].roll_thruster, at[0].pitch_thruster, at[0].yaw_thruster) == (
        "ISS-SM", "ISS-SM", "ISS-CMG")
    assert (at[1].roll_thruster, at[1].pitch_thruster) == ("ISS-CMG", "ISS-CMG")  # after it
    assert len(changed.timeline.thrusters) == len(easy2.timeline.thrusters) + 2


@pytest.mark.parametrize("text, words", [
    (f"{DEBRIS}@120/03:50+30m", "falls in e02 Water Dump"),
    (f"{DEBRIS}@120/18:10+30m", "overlaps e06 Reboost"),
    (f"{DEBRIS}@121/06:00+30m", "after the horizon end"),
    (f"{DEBRIS}@119/23:00+30m", "outside the horizon"),
    (f"{DEBRIS}@120/13:50+30m,beta=40", "array P1 has no power .P. table .* solar beta 40"),
    (f"{DEBRIS}@120/13:50+30m,attitude=XPH", "array P1 has no power .P. table .* XPH/LVLH"),
])
def test_inserts_that_do_not_fit_the_instance(easy2, text, words):
    with pytest.raises(InputError, match=words):
        apply_changes(easy2, [parse_insert(text)])


def test_maneuver_inserted_over_a_turn_breaks_the_plan_and_the_replan_is_valid(easy2, turn_plan):
    """The hand-worked case: the plan turns bga-p1 at 120/13:53:20 (50000 s) for 34 s; a
    debris-avoidance maneuver 13:50-14:20 (49800-51600 s) forbids turns, so the plan breaks
    NO-TURN-MANEUVER there and nowhere else; the re-plan is valid and turns nothing then. A
    maneuver at 15:00, after the turn, leaves the plan valid."""
    assert validate_plan(easy2, turn_plan).valid
    changed = apply_changes(easy2, [parse_insert(f"{DEBRIS}@120/13:50+30m")])
    report = validate_plan(changed, plan_under_change(easy2, changed, turn_plan))
    assert [(v.rule, v.joint, v.time_s) for v in report.violations] == [
        ("NO-TURN-MANEUVER", "bga-p1", 50000)]
    new = solve(changed, DEFAULT)
    assert new.report.valid and validate_plan(changed, new.actions).valid
    assert not [a for a in new.actions if a.name.startswith("turn")
                and a.start < 51600 and a.end > 49800]
    later = apply_changes(easy2, [parse_insert(f"{DEBRIS}@120/15:00+30m")])
    assert validate_plan(later, plan_under_change(easy2, later, turn_plan)).valid
    moved = state_changes(validate_plan(easy2, turn_plan), new.report)
    assert {m.event for m in moved} <= {"e06", "e07", "e08", "e09", "e10", "e11"}
    assert all(m.before != "-" for m in moved)  # the new rows compared by time


def test_whatif_insert_command(tmp_path, capsys, turn_plan):
    from sacoplan.plan.actions import format_plan
    plan = tmp_path / "turn.pddl"
    plan.write_text(format_plan(turn_plan))
    out = tmp_path / "out"
    code = main(["whatif", str(INSTANCES / "easy-2"), "--plan", str(plan), "--insert",
                 f"{DEBRIS}@120/13:50+30m", "--json", "-o", str(out)])
    data = json.loads(capsys.readouterr().out)
    assert code == 1 and data["feasible"] and not data["given_plan"]["valid"]
    assert [v["rule"] for v in data["given_plan"]["violations"]] == ["NO-TURN-MANEUVER"]
    assert [(e["event"], e["name"]) for e in data["new_events"]] == [
        ("e10", DEBRIS), ("e11", "Attitude Hold")]
    written = json.loads((out / "plan.json").read_text())
    segs = [a["args"][0] for a in written["actions"] if a["action"] == "segment"]
    assert segs[3:8] == ["e04", "e05", "e10", "e11", "e06"]


@pytest.mark.parametrize("insert", [f"{DEBRIS}@120/03:50+30m", f"{DEBRIS}@120/13:50+30m,beta=40",
                                    "Maneuver@120/13:50+30m", f"{DEBRIS}@120/13:50"])
def test_whatif_insert_bad_input_exit_2_nothing_written(tmp_path, capsys, insert):
    out = tmp_path / "out"
    assert main(["whatif", str(INSTANCES / "easy-2"), "--insert", insert, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sacoplan: error: --insert") and len(err.strip().splitlines()) == 1
    assert not out.exists()
