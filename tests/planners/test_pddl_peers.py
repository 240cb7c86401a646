"""The real command-line PDDL 2.1 planners (OPTIC, POPF) on what ``sacoplan compile`` writes,
end to end: by sacoplan (``solve --planner optic``, ``--planner-cmd``) and by hand (the binary
run on the files, its output given to ``validate --compiled``). They skip where the binaries are
not on PATH: ``bash ../shared/peers/build.sh`` builds them into /opt/pddl-peers/bin (about ten
minutes), then ``PATH=/opt/pddl-peers/bin:$PATH make test``. No test here depends on how fast
the planner is: OPTIC stops by itself on a window (its search space is exhausted or its plan
is final), the timeouts are ceilings."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from support import INSTANCES

from sacoplan.cli import main
from sacoplan.pddl.val import val_binary

PEERS = Path("/opt/pddl-peers/bin")
BUILD = "bash ../shared/peers/build.sh, then put /opt/pddl-peers/bin on PATH"


def _which(exe: str) -> str | None:
    return shutil.which(exe) or shutil.which(exe, path=str(PEERS))


OPTIC = _which("optic-clp")
needs_optic = pytest.mark.skipif(OPTIC is None or val_binary() is None,
                                 reason=f"optic-clp is not on PATH ({BUILD})")
CEILING_S = 600  # per window: OPTIC -N solves each of easy-1's and easy-2's in under a second


@pytest.fixture()
def peers_on_path(monkeypatch):
    monkeypatch.setenv("PATH", f"{PEERS}{os.pathsep}{os.environ['PATH']}")


@needs_optic
@pytest.mark.parametrize("name", ["easy-1", "easy-2"])
def test_optic_window_chain_is_valid(name, tmp_path, capsys, peers_on_path):
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / name), "--planner", "optic", "--windows",
                 "--timeout", str(CEILING_S), "-o", str(out), "--quiet", "--no-report"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "running optic" in err  # progress names the engine per window
    assert main(["validate", str(INSTANCES / name), str(out / "plan.pddl")]) == 0


@needs_optic
def test_planner_cmd_with_plan_file_and_numbered_plans(tmp_path, capsys, peers_on_path):
    """``--planner-cmd`` with ``{plan}``: a wrapper that runs OPTIC and writes its output as
    numbered plan files ``{plan}.1`` (the first plan alone, cut to its first line: not a plan
    of the window) and ``{plan}.2`` (the whole output): the last numbered file is read."""
    script = tmp_path / "wrap.sh"
    script.write_text('#!/bin/sh\n"$1" -N "$2" "$3" > "$4.2"\n'
                      'grep -m1 "^0" "$4.2" > "$4.1"\n')
    script.chmod(0o755)
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner-cmd",
                 f"{script} {OPTIC} {{domain}} {{problem}} {{plan}}", "--windows",
                 "--timeout", str(CEILING_S), "-o", str(out), "--quiet", "--no-report"])
    assert code == 0, capsys.readouterr().err
    assert main(["validate", str(INSTANCES / "easy-1"), str(out / "plan.pddl")]) == 0


def _optic_by_hand(folder: Path, domain: Path, out: Path) -> Path:
    proc = subprocess.run([OPTIC, "-N", str(domain), str(folder / "problem.pddl")],
                          capture_output=True, text=True, timeout=CEILING_S, check=False)
    out.write_text(proc.stdout)
    assert "Plan found" in proc.stdout or re.search(r"^\d[\d.]*: \(", proc.stdout, re.M)
    return out


@pytest.fixture(scope="module")
def easy2_windows(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("easy-2-compiled")
    assert main(["compile", str(INSTANCES / "easy-2"), "-o", str(out), "--windows"]) == 0
    return out


@needs_optic
def test_optic_plan_run_by_hand_validates_and_its_mutant_is_rejected(easy2_windows, tmp_path,
                                                                   capsys):
    """OPTIC run by hand on easy-2's window 5 (into the reboost): ``validate --compiled``
    accepts its plan and VAL agrees; the same plan with one turn moved into the reboost (a
    no-turn event, right after the window's end) is rejected by both."""
    folder = easy2_windows / "windows" / "005"
    assert "(e06 Reboost)" in (folder / "problem.pddl").read_text().splitlines()[0]
    plan = _optic_by_hand(folder, easy2_windows / "domain.pddl", tmp_path / "optic.txt")
    capsys.readouterr()
    code = main(["validate", str(INSTANCES / "easy-2"), str(plan), "--compiled", str(folder),
                 "--val", "--json"])
    good = json.loads(capsys.readouterr().out)
    assert code == 0, good["violations"][:3]
    assert good["valid"] and good["val"]["valid"] and good["compiled"]["window"] == 5
    end = json.loads((folder / "mapback.json").read_text())["end_s"]
    text = plan.read_text()
    turn = next(ln for ln in text.splitlines() if re.match(r"^[\d.]+: \(turn-(pos|neg) ", ln))
    mutant = tmp_path / "mutant.txt"
    mutant.write_text(text.replace(turn, re.sub(r"^[\d.]+:", f"{end + 1}.000:", turn)))
    code = main(["validate", str(INSTANCES / "easy-2"), str(mutant), "--compiled",
                 str(folder), "--val", "--json"])
    bad = json.loads(capsys.readouterr().out)
    assert code == 1
    assert not bad["valid"] and not bad["val"]["valid"] and bad["val"]["agrees"]
    assert any(v["rule"].startswith("NO-TURN") for v in bad["violations"])


POPF = _which("popf")


@pytest.mark.skipif(POPF is None or val_binary() is None,
                    reason=f"popf is not on PATH ({BUILD})")
@pytest.mark.parametrize("name", ["easy-1", "easy-2"])
def test_popf_window_chain_on_its_profile_copy_is_valid(name, tmp_path, capsys, peers_on_path):
    """As written POPF segfaults on the first window of both; on its profile's copy
    (profiles/popf.py) it solves every window, and VAL accepts each plan on the files as
    written (solve checks it before anything is written)."""
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / name), "--planner", "popf", "--windows",
                 "--timeout", str(CEILING_S), "-o", str(out), "--quiet", "--no-report"])
    assert code == 0, capsys.readouterr().err
    assert main(["validate", str(INSTANCES / name), str(out / "plan.pddl")]) == 0
