"""TC syntax round trips, bad input (exit 2), the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sacoplan.cli import main
from sacoplan.energy.tc import SyntheticTC, parse_tc_line, read_synthetic_plan
from sacoplan.errors import InputError

FIG9 = Path(__file__).resolve().parents[2] / "instances" / "energy" / "figure9"

SCEN = str(FIG9 / "scenario.toml")
PLAN = str(FIG9 / "synthetic-plan.txt")


@pytest.mark.parametrize("text", ["TC_CU_ACQ+(180,3,20,5.2,10,10)", "TC_CU_DL+(900,3,0,0,10,10)",
                                  "TC_PF_PTG(160,1,-1)", "TC_CU_ON(165)", "TC_CU_RM(730,2)",
                                  "TC_CU_DL(680,2,0)", "TC_CU_ACQ(170,2,10)"])
def test_tc_round_trip(text):
    assert str(parse_tc_line(text)) == text


def test_threshold_written_as_the_trace_prints_it():
    tc = parse_tc_line("TC_CU_DL+(900,3,0,0.0,10,10)")
    assert isinstance(tc, SyntheticTC) and tc.threshold == 0.0 and not tc.mandatory
    assert str(tc) == "TC_CU_DL+(900,3,0,0,10,10)"


@pytest.mark.parametrize("line, needle", [
    ("TC_CU_ACQ+(180,3,20,5.2,10)", "6 arguments"),
    ("TC_CU_ACQ+(180,x,20,5.2,10,10)", "integer"),
    ("TC_CU_ACQ+(180,3,20,abc,10,10)", "not a number"),
    ("TC_CU_ACQ+(180,50,20,5.2,10,10)", "unknown acquisition id 50"),
    ("TC_CU_FOO(1)", "unknown TC"),
    ("hello", "not a TC"),
])
def test_malformed_tc(line, needle):
    with pytest.raises(InputError, match=needle):
        parse_tc_line(line, where="line 1")


def run(tmp_path, plan_text: str, capsys) -> tuple[int, str]:
    p = tmp_path / "plan.txt"
    p.write_text(plan_text)
    code = main(["energy", "onboard", str(p), "--scenario", SCEN, "--latency", "30"])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("plan_text, needle", [
    ("TC_CU_ACQ+(170,2,10,-1,10,10\n", "not a TC"),
    ("TC_CU_ACQ+(170,2,10,12.5,10,10)\n", "outside [Emin, Emax]"),
    ("TC_CU_ACQ+(170,2,10,-0.5,10,10)\n", "outside [Emin, Emax]"),
    ("TC_CU_ACQ+(170,77,10,-1,10,10)\n", "unknown acquisition id 77"),
    ("TC_CU_ACQ+(170,2,10,-1,10,10)\nTC_CU_DL+(680,4,0,-1,10,10)\n", "never acquired"),
    ("TC_PF_PTG(160,1,-1)\n", "synthetic plan holds"),
])
def test_bad_plan_exits_2(tmp_path, capsys, plan_text, needle):
    code, err = run(tmp_path, plan_text, capsys)
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1


def test_bad_scenario_exits_2(tmp_path, capsys):
    bad = tmp_path / "s.toml"
    bad.write_text((FIG9 / "scenario.toml").read_text().replace("emax = 10.0", "emax = oops"))
    assert main(["energy", "plan", str(bad)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    bad.write_text((FIG9 / "scenario.toml").read_text().replace("initial = 3.2", "initial = 12.0"))
    assert main(["energy", "plan", str(bad)]) == 2
    assert "energy.initial" in capsys.readouterr().err


def test_cli_onboard_text_and_json(capsys):
    assert main(["energy", "onboard", PLAN, "--scenario", SCEN, "--latency", "30"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "Plan [curTime=0, commitEndTime=40, decisionEndTime=70]"
    assert "REJECT synthetic TC: TC_CU_ACQ+(180,3,20,5.2,10,10)" in out
    assert main(["energy", "onboard", PLAN, "--scenario", SCEN, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["acquisitions_executed"] == 1 and data["downloads_executed"] == 1
    assert data["mandatory_lost"] == [] and data["actual"]["valid"]
    assert data["actual"]["min_energy"] >= 0.0


def test_cli_plan_writes_file(tmp_path, capsys):
    out = tmp_path / "plan.txt"
    assert main(["energy", "plan", SCEN, "-o", str(out)]) == 0
    got = [str(s) for s in read_synthetic_plan(out)]
    assert got == [str(s) for s in read_synthetic_plan(FIG9 / "synthetic-plan.txt")]
    # the written plan reads back and runs
    assert main(["energy", "onboard", str(out), "--scenario", SCEN]) == 0


def test_simulate_small(capsys):
    """A short Monte-Carlo on the generated day: no mandatory loss, never below Emin."""
    assert main(["energy", "simulate", "--runs", "2", "--seed", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for name in ("robust", "hybrid"):
        assert data[name]["mandatory_lost_total"] == 0
        assert data[name]["invalid_runs"] == 0
        assert data[name]["min_energy"] >= data["emin"] - 1e-9
    assert data["hybrid"]["acquisitions_mean"] >= data["robust"]["acquisitions_mean"]


def test_plan_json_robust_list_carries_the_synthetic_plans_file_ids(tmp_path, capsys):
    """Figure 9 with acquisition 3 moved before 2 and no preferred identifiers: phase 1 gives
    acquisition 2 identifier 0, phase 2 puts the optional one first and renumbers 2 to 1; the
    robust list is the synthetic plan's mandatory activities, identifiers included."""
    lines = (FIG9 / "scenario.toml").read_text().splitlines()
    text = "\n".join(ln for ln in lines if not ln.startswith("file_id")) + "\n"
    path = tmp_path / "renumbered.toml"
    path.write_text(text.replace("start = 180\nduration = 20", "start = 150\nduration = 20"))
    assert main(["energy", "plan", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    mandatory = [s for s in out["synthetic"] if ",-1," in s]
    assert out["robust"] == mandatory == ["TC_CU_ACQ+(170,1,10,-1,10,10)",
                                          "TC_CU_DL+(680,1,0,-1,10,10)"]
    # phase 1 alone (the optional candidate removed) numbers acquisition 2 as 0
    alone = tmp_path / "alone.toml"
    alone.write_text(_without_a3(text))
    assert main(["energy", "plan", str(alone), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["robust"][0] == "TC_CU_ACQ+(170,0,10,-1,10,10)"


def _without_a3(text: str) -> str:
    head, rest = text.split('[[acquisition]]\nname = "A3"')
    return head + "[[window]]" + rest.split("[[window]]", 1)[1]
