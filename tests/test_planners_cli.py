"""``sacoplan solve --planner NAME`` on a bundled instance with the real PDDL compiler
(``sacoplan.pddl.compile``); skipped while the compiler is not there. tests/test_planners.py
covers the same paths with a stand-in compiler."""

from __future__ import annotations

import pytest
from support import INSTANCES

from sacoplan.cli import main
from sacoplan.planners.engines import TIMEOUT, EngineResult

pytest.importorskip("sacoplan.pddl.compile", reason="the PDDL compiler has not landed")


@pytest.mark.xfail(reason="pytamer rejects the compiled domain's typed constants (sarj-port - "
                   "sarj used where a joint is expected); and window plans are stitched from "
                   "windows built on the built-in plan's states (docs/planners.md, open "
                   "issues)", strict=False)
def test_tamer_windows_plan_is_valid(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "tamer", "--windows",
                 "--timeout", "60", "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "window" in err and "tamer" in err  # progress says which window/engine runs
    assert main(["validate", str(INSTANCES / "easy-1"), str(out / "plan.pddl")]) == 0


def test_engine_failure_exits_1_and_writes_nothing(tmp_path, monkeypatch, capsys):
    def timed_out(name, domain, problem, timeout, **kw):
        return EngineResult(name, TIMEOUT, seconds=timeout, message="killed at the timeout")

    monkeypatch.setattr("sacoplan.planners.run.run_engine", timed_out)
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "aries", "--windows",
                 "--timeout", "5", "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert "timeout" in err and "nothing written" in err
    assert not (out / "plan.pddl").exists()
