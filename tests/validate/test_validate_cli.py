"""``sacoplan validate``: exit codes 0/1/2, the text report and the --json shape.

The instance is the in-memory one of test_validate (``load_instance`` is patched), so these
tests need no generated instance folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import examples as helpers  # the shared in-memory instances (tests/examples.py)
import pytest

from sacoplan.cli import main
from sacoplan.plan.actions import format_plan
from sacoplan.rules.preferences import LEVELS


@pytest.fixture()
def inst(monkeypatch):
    instance = helpers.make_instance(helpers.EVENTS)
    monkeypatch.setattr("sacoplan.commands.validate_cmd.load_for_command", lambda path: instance)
    return instance


def write(tmp_path: Path, actions, name: str = "plan.pddl") -> str:
    p = tmp_path / name
    p.write_text(format_plan(actions, ["test plan"]))
    return str(p)


def test_valid_plan_exits_0(inst, tmp_path, capsys):
    plan = write(tmp_path, helpers.busy_plan(inst))
    assert main(["validate", "memory", plan]) == 0
    out = capsys.readouterr().out
    assert "plan is valid" in out and "mode:" in out and "1. yellow-power" in out


def test_violations_exit_1_with_rule_joint_and_time(inst, tmp_path, capsys):
    bad = helpers.replace(helpers.busy_plan(inst), helpers.is_("lock", "sarj-port"),
                          duration=1000)
    assert main(["validate", "memory", write(tmp_path, bad)]) == 1
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("LOCK-DURATION"))
    assert "sarj-port" in line and "170/07:50:00" in line and "1200" in line
    assert "INVALID" in out


def test_json_shape(inst, tmp_path, capsys):
    bad = helpers.replace(helpers.busy_plan(inst), helpers.is_("turn-pos", "bga-p2"),
                          start=15000)
    assert main(["validate", "memory", write(tmp_path, bad), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"valid", "violations", "score", "score_vector", "tiers"}
    assert data["valid"] is False
    (v,) = data["violations"]
    assert {"rule", "joint", "time", "time_s", "message"} <= set(v)
    assert (v["rule"], v["joint"], v["time_s"], v["time"]) == (
        "NO-TURN-DOCKING", "bga-p2", 15000, "170/10:10:00")
    assert set(data["score"]) == set(LEVELS)
    assert len(data["score_vector"]) == len(data["tiers"]) == len(LEVELS)


def test_json_with_configurations(inst, tmp_path, capsys):
    plan = write(tmp_path, helpers.busy_plan(inst))
    assert main(["validate", "memory", plan, "--json", "--configurations"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["valid"] is True
    assert len(data["configurations"]) == len(inst.configurations)
    assert data["configurations"][1]["joints"]["sarj-port"] == {
        "mode": "lock", "angle": 270, "at_s": 14400, "mode_cost": 1}  # unrequired, held on


def test_preferences_file(inst, tmp_path, capsys):
    prefs = tmp_path / "prefs.toml"
    prefs.write_text('order = ["mode", ["turn-distance", "direction-changes"]]\n'
                     "[weights]\ndirection-changes = 100\n")
    plan = write(tmp_path, helpers.busy_plan(inst))
    assert main(["validate", "memory", plan, "--json", "--preferences", str(prefs)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["tiers"] == ["mode", "turn-distance + 100·direction-changes"]
    assert data["score_vector"][1] == (data["score"]["turn-distance"]
                                       + 100 * data["score"]["direction-changes"])


def test_unreadable_plan_exits_2_naming_the_line(inst, tmp_path, capsys):
    p = tmp_path / "bad.pddl"
    p.write_text("; header\n0: (segment e01) [14400]\n14400: segment e02 [1800]\n")
    assert main(["validate", "memory", str(p)]) == 2
    err = capsys.readouterr().err
    assert "line 3" in err and "bad.pddl" in err


def test_missing_files_exit_2(inst, tmp_path, capsys):
    assert main(["validate", "memory", str(tmp_path / "none.pddl")]) == 2
    assert "not found" in capsys.readouterr().err
    plan = write(tmp_path, helpers.busy_plan(inst))
    assert main(["validate", "memory", plan, "--preferences", str(tmp_path / "x.toml")]) == 2
    bad = tmp_path / "bad.toml"
    bad.write_text('order = ["colour"]\n')
    assert main(["validate", "memory", plan, "--preferences", str(bad)]) == 2
    assert "unknown level" in capsys.readouterr().err


def test_missing_instance_exits_2(tmp_path, capsys):
    plan = tmp_path / "p.pddl"
    plan.write_text("0: (segment e01) [60]\n")
    assert main(["validate", str(tmp_path / "no-such-instance"), str(plan)]) == 2
    assert "instance folder not found" in capsys.readouterr().err


EASY1 = Path(__file__).resolve().parents[2] / "instances" / "easy-1"


@pytest.mark.skipif(not (EASY1 / "timeline.pdf").exists(), reason="instances not generated")
def test_easy1_from_disk(tmp_path, capsys):
    from sacoplan.instance import load_instance
    inst = load_instance(EASY1)
    plan = write(tmp_path, helpers.all_autotrack(inst))
    assert main(["validate", str(EASY1), plan]) == 0
