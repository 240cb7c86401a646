"""``sacoplan replan``: the live state file, the horizon cut, the current state judged, the
committed plan carried on, and the new plan, on bundled instances."""

from __future__ import annotations

import json

import pytest
from support import INSTANCES, load

from sacoplan.cli import main
from sacoplan.errors import InputError
from sacoplan.model.joints import JOINTS, LiveJoint
from sacoplan.parse.initial_state import read_initial_state, read_live_state
from sacoplan.plan.actions import format_plan
from sacoplan.replan.cut import cut_instance, cut_plan, rest_instant, rest_state, running_turns
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve
from sacoplan.timefmt import format_minutes, format_seconds
from sacoplan.validate import validate_plan


@pytest.fixture(scope="module")
def medium():
    return load("medium-1")


@pytest.fixture(scope="module")
def base_plan(medium):
    return solve(medium, DEFAULT)


def state_toml(joints: dict[str, tuple[str, int]], extra: dict[str, str] | None = None) -> str:
    out = []
    for j in JOINTS:
        mode, angle = joints[j]
        if mode == "lock" and not j.startswith("sarj"):
            mode = "latch"
        out.append(f"[joints.{j}]\nmode = \"{mode}\"\nangle = {angle}\n"
                   + (extra or {}).get(j, ""))
    return "\n".join(out)


def plan_state(report, i: int) -> dict[str, tuple[str, int]]:
    """The state a plan's validation judged at configuration ``i``'s start."""
    return {j: (s.mode, s.angle) for j, s in report.configurations[i].joints.items()}


def write(tmp_path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


# --- the live state ------------------------------------------------------------------------

def test_live_state_reads_turns_and_needs_every_joint(tmp_path):
    joints = dict.fromkeys(JOINTS, ("park", 10))
    text = state_toml(joints, {"bga-p1": "to = 350\ndirection = \"neg\"\n"}).replace(
        '[joints.bga-p1]\nmode = "park"', '[joints.bga-p1]\nmode = "turn"')
    live = read_live_state(write(tmp_path, "s.toml", text))
    assert live["bga-p1"] == LiveJoint("turn", 10, to=350, positive=False)
    assert live["sarj-port"] == LiveJoint("park", 10)
    with pytest.raises(InputError, match="not given"):
        read_live_state(write(tmp_path, "short.toml", "[joints.bga-p1]\nmode = \"park\"\n"))
    # an initial state is at rest: no turn there
    with pytest.raises(InputError, match="mode 'turn'"):
        read_initial_state(write(tmp_path, "initial-state.toml",
                                 "[joints.bga-p1]\nmode = \"turn\"\nangle = 1\nto = 2\n"))


@pytest.mark.parametrize("edit, words", [
    (('[joints.bga-s4]', '[joints.bga-s9]'), "unknown joint"),
    (('angle = 10\n\n[joints.bga-p1]', 'angle = 360\n\n[joints.bga-p1]'), "0-359"),
    (('mode = "park"', 'mode = "spin"'), "mode 'spin'"),
    (('angle = 10', 'angle = 10\nto = 20'), "unexpected key"),
])
def test_live_state_bad_input(tmp_path, edit, words):
    text = state_toml(dict.fromkeys(JOINTS, ("park", 10))).replace(*edit, 1)
    with pytest.raises(InputError, match=words):
        read_live_state(write(tmp_path, "s.toml", text))


# --- the cut -------------------------------------------------------------------------------

def test_cut_at_a_configuration_start_keeps_the_rest(medium):
    i = 9  # e10 Attitude Hold, fixed 201/03:25-08:25
    cfg = medium.configurations[i]
    cut = cut_instance(medium, cfg.start_s, medium.initial_state)
    assert cut.horizon_start == cfg.start and cut.horizon_end == medium.horizon_end
    rest = medium.configurations[i:]
    assert [(c.event.id, c.start_s, c.end_s, c.context) for c in cut.configurations] == [
        (c.event.id, c.start_s - cfg.start_s, c.end_s - cfg.start_s, c.context) for c in rest]
    assert medium.horizon_start < cut.horizon_start  # the original is untouched
    assert len(medium.configurations) == 18


def test_cut_inside_a_configuration_starts_its_event_there(medium):
    cfg = medium.configurations[9]
    t0 = cfg.start_s + 3600
    cut = cut_instance(medium, t0, medium.initial_state)
    first = cut.configurations[0]
    assert first.event.id == "e10" and first.start_s == 0
    assert first.end_s == cfg.end_s - t0 and first.context == cfg.context
    assert cut.timeline.events[0].stop == medium.timeline.events[9].stop


def test_running_turn_and_autotrack_at_the_rest_instant():
    live = {j: LiveJoint("park", 0) for j in JOINTS}
    live["bga-p1"] = LiveJoint("turn", 100, to=150)  # 50 deg at 18 deg/min: 166.7 s -> 167 s
    live["sarj-port"] = LiveJoint("autotrack", 200)
    turns = running_turns(live, 1000, 9)
    assert [(t.joint, t.positive, t.end_s) for t in turns] == [("bga-p1", True, 1167)]
    t0 = rest_instant(1000, turns)
    assert t0 == 1200  # rounded up to the minute
    state = rest_state(live, t0 - 1000, 9)
    assert (state["bga-p1"].mode, state["bga-p1"].angle) == ("park", 150)
    assert (state["sarj-port"].mode, state["sarj-port"].angle) == ("autotrack", 200 + 30)
    back = running_turns({**live, "bga-p1": LiveJoint("turn", 100, to=150, positive=False)},
                         0, 9)
    assert back[0].end_s == 1034  # 310 deg the other way: 1033.3 s


# --- the command ---------------------------------------------------------------------------

def test_replan_from_the_plans_own_state_reproduces_its_score(medium, base_plan, tmp_path):
    """At every configuration start, from the state the built-in plan has there: the state is
    legal, the committed plan stays valid, and the plan written scores no worse than the
    committed plan's rest; the solver's own plan from there matches its colour and mode tiers
    (turn distance may differ: a cut forgets each joint's last turning direction)."""
    plan = write(tmp_path, "plan.pddl", format_plan(base_plan.actions))
    for i in range(0, len(medium.configurations), 3):
        cfg = medium.configurations[i]
        state = write(tmp_path, f"s{i}.toml", state_toml(plan_state(base_plan.report, i)))
        at = format_minutes(cfg.start)
        out = tmp_path / f"out{i}"
        assert main(["replan", str(INSTANCES / "medium-1"), "--at", at, "--state", state,
                     "--plan", plan, "-o", str(out), "--json"]) == 0
        cut = cut_instance(medium, cfg.start_s, read_initial_state(state))
        rest = validate_plan(cut, cut_plan(base_plan.actions, cfg.start_s,
                                           cut.initial_state)[0])
        written = json.loads((out / "plan.json").read_text())
        assert tuple(written["score_vector"]) <= rest.score
        assert written["valid"]
        assert (out / "report.html").stat().st_size > 100_000  # the page, plotly inlined
        own = solve(cut, DEFAULT)
        assert own.score[:7] <= rest.score[:7]


def test_replan_check_finds_the_first_violation_ahead(medium, base_plan, tmp_path, capsys):
    i = 2
    cfg = medium.configurations[i]
    state = plan_state(base_plan.report, i)
    mode, angle = state["bga-s2"]
    assert mode == "park"
    state["bga-s2"] = (mode, (angle + 1) % 360)  # not where the plan has it
    later = [a for a in base_plan.actions if a.joint == "bga-s2" and a.start >= cfg.start_s]
    assert later, "bga-s2 acts after the cut (else the case tests nothing)"
    plan = write(tmp_path, "plan.pddl", format_plan(base_plan.actions))
    out = tmp_path / "out"
    assert main(["replan", str(INSTANCES / "medium-1"), "--at", format_minutes(cfg.start),
                 "--state", write(tmp_path, "s.toml", state_toml(state)), "--plan", plan,
                 "--check", "-o", str(out), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert not out.exists()  # --check writes nothing
    first = data["committed_plan"]["first_violation"]
    assert first["joint"] in ("bga-s2", "sarj-stbd")
    h0 = medium.horizon_start * 60
    assert first["time"] <= format_seconds(h0 + later[0].start)
    cut = cut_instance(medium, cfg.start_s, read_initial_state(tmp_path / "s.toml"))
    report = validate_plan(cut, cut_plan(base_plan.actions, cfg.start_s, cut.initial_state)[0])
    assert any(v.rule == "FROM-ANGLE" and v.joint == "bga-s2"
               and v.time_s == later[0].start - cfg.start_s for v in report.violations)


def test_replan_turn_through_a_maneuver_is_illegal_now(medium, base_plan, tmp_path, capsys):
    e13 = medium.timeline.events[12]  # Maneuver (debris-avoidance), fixed: no turns
    assert e13.no_turn
    state = plan_state(base_plan.report, 11)
    extra = {"bga-p3": f"to = {(state['bga-p3'][1] + 180) % 360}\n"}
    text = state_toml(state, extra).replace(
        f'[joints.bga-p3]\nmode = "{state["bga-p3"][0]}"', '[joints.bga-p3]\nmode = "turn"')
    at = format_minutes(e13.start - 5)  # 180 deg at 18 deg/min: 10 min, into the maneuver
    assert main(["replan", str(INSTANCES / "medium-1"), "--at", at, "--state",
                 write(tmp_path, "s.toml", text), "--check", "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert not data["state_legal"]
    assert [(v["rule"], v["joint"]) for v in data["state_violations"]][0] == (
        "NO-TURN-MANEUVER", "bga-p3")
    assert data["replan_start"] == format_seconds((e13.start + 5) * 60)


def test_replan_illegal_state_now(medium, base_plan, tmp_path, capsys):
    # in the reboost the built-in plan locks sarj-port: parked there breaks a loads rule
    i = 10
    state = plan_state(base_plan.report, i)
    assert state["sarj-port"][0] == "lock"
    state["sarj-port"] = ("park", state["sarj-port"][1])
    at = format_minutes(medium.configurations[i].start)
    assert main(["replan", str(INSTANCES / "medium-1"), "--at", at, "--state",
                 write(tmp_path, "s.toml", state_toml(state)), "--check"]) == 1
    out = capsys.readouterr().out
    assert "current state: ILLEGAL" in out and "LOADS-LOCK" in out


@pytest.mark.parametrize("args", [
    ["--at", "199/00:00"], ["--at", "203/00:00"], ["--at", "200/25:00"], [],
])
def test_replan_bad_input_exit_2_nothing_written(tmp_path, capsys, args, base_plan,
                                                 medium):
    state = write(tmp_path, "s.toml", state_toml(plan_state(base_plan.report, 0)))
    out = tmp_path / "out"
    argv = ["replan", str(INSTANCES / "medium-1"), "--state", state, "-o", str(out), *args]
    if not args:  # no -o and no --check
        argv = ["replan", str(INSTANCES / "medium-1"), "--state", state, "--at", "200/01:00"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("sacoplan: error: ") and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_replan_insert_a_maneuver_ahead_of_a_committed_turn(tmp_path, capsys):
    """"A maneuver at 13:50, and the arrays are here now": easy-2's plan with a hand-written
    turn of bga-p1 at 120/13:53:20 (test_whatif's hand-worked case), re-planned at 13:30
    (when the hold e05 starts) from the state it has then. Without the insert the committed
    plan stays valid; with it, its first violation is the turn inside the maneuver; the
    re-plan from 13:30 is valid."""
    easy2 = load("easy-2")
    from sacoplan.plan.actions import Action
    plan_actions = solve(easy2, DEFAULT).actions + [
        Action(50000, "turn-pos", ("bga-p1", "a184", "a194"), 34)]
    plan = write(tmp_path, "plan.pddl", format_plan(plan_actions))
    state = write(tmp_path, "s.toml", state_toml(plan_state(validate_plan(easy2, plan_actions),
                                                            4)))
    argv = ["replan", str(INSTANCES / "easy-2"), "--at", "120/13:30", "--state", state,
            "--plan", plan, "--json"]
    assert main([*argv, "--check"]) == 0
    assert json.loads(capsys.readouterr().out)["committed_plan"]["stays_valid"]
    out = tmp_path / "out"
    insert = ["--insert", "Maneuver (debris-avoidance)@120/13:50+30m"]
    assert main([*argv, *insert, "-o", str(out)]) == 1
    data = json.loads(capsys.readouterr().out)
    first = data["committed_plan"]["first_violation"]
    assert (first["rule"], first["joint"], first["time"]) == (
        "NO-TURN-MANEUVER", "bga-p1", "120/13:53:20")
    assert data["state_legal"] and data["new_plan"]["valid"]
    written = json.loads((out / "plan.json").read_text())
    assert "e10" in [a["args"][0] for a in written["actions"] if a["action"] == "segment"]
    assert main([*argv, "--check", "--insert", "Maneuver (debris-avoidance)@120/19:00+30m"]) == 2
    assert "falls in e06 Reboost" in capsys.readouterr().err
