"""The built-in solver: valid plans on every bundled instance, never worse than the greedy
(SACE-like) baseline, strictly better somewhere, and a clear report when no plan exists."""

from __future__ import annotations

import shutil

import numpy as np
import openpyxl
import pytest
from sacogen.png import write_table_png
from support import BUNDLED, INSTANCES, load

from sacoplan.atomic import MANIFEST
from sacoplan.cli import main
from sacoplan.plan.actions import Action, format_plan, parse_plan
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve
from sacoplan.validate import validate_plan

_solutions: dict[tuple[str, bool], object] = {}


def solution(name: str, greedy: bool = False):
    key = (name, greedy)
    if key not in _solutions:
        _solutions[key] = solve(load(name), DEFAULT, greedy=greedy)
    return _solutions[key]


@pytest.mark.parametrize("name", BUNDLED)
def test_plan_is_valid_and_whole_horizon_never_worse_than_greedy(name: str) -> None:
    inst = load(name)
    best, greedy = solution(name), solution(name, greedy=True)
    for sol in (best, greedy):
        # re-read from the plan-file text, as any user or tool would
        text = format_plan(sol.actions)
        report = validate_plan(inst, parse_plan(text), DEFAULT)
        assert report.valid, report.text(limit=5)
        assert report.score == sol.score
    assert best.score <= greedy.score, (best.score, greedy.score)


def test_whole_horizon_strictly_better_than_greedy_somewhere() -> None:
    better = [n for n in BUNDLED if solution(n).score < solution(n, greedy=True).score]
    assert better, "the whole-horizon search never beat the greedy baseline"


def test_every_event_has_one_segment_and_joints_start_from_the_initial_state() -> None:
    inst = load("medium-1")
    acts = solution("medium-1").actions
    segs = [a for a in acts if a.name == "segment"]
    assert [a.args[0] for a in segs] == [e.id for e in inst.timeline.events]
    for joint, state in inst.initial_state.items():
        first = min((a for a in acts if a.joint == joint), key=lambda a: a.start, default=None)
        if state.mode == "autotrack":
            assert first is not None and first.name == "autotrack" and first.start == 0


def _mutate(actions: list[Action], pick, change) -> list[Action]:
    i = next(i for i, a in enumerate(actions) if pick(a))
    out = list(actions)
    out[i] = change(actions[i])
    return out


def _replace(a: Action, **kw) -> Action:
    d = {"start": a.start, "name": a.name, "args": a.args, "duration": a.duration}
    d.update(kw)
    return Action(**d)


@pytest.mark.parametrize("rule,pick,change", [
    ("TURN-RATE", lambda a: a.name.startswith("turn") and a.duration > 60,
     lambda a: _replace(a, duration=a.duration // 2)),
    ("LOCK-DURATION", lambda a: a.name in ("lock", "latch"),
     lambda a: _replace(a, duration=600)),
    ("FROM-ANGLE", lambda a: a.name.startswith("turn"),
     lambda a: _replace(a, args=(a.args[0], f"a{(int(a.args[1][1:]) + 7) % 360:03d}",
                                 a.args[2]))),
    ("SEGMENTS", lambda a: a.name == "segment" and a.args[0] == "e02",
     lambda a: _replace(a, start=a.start + 300, duration=a.duration - 300)),
])
def test_validator_rejects_broken_solver_plans(rule, pick, change) -> None:
    """Mutations of the solver's plans; the default plan of medium-1 turns no joint (its
    proven optimum has turn distance 0), so the turns to break are the greedy plan's."""
    inst = load("medium-1")
    acts = solution("medium-1").actions
    if not any(pick(a) for a in acts):
        acts = solution("medium-1", greedy=True).actions
    report = validate_plan(inst, _mutate(acts, pick, change), DEFAULT)
    assert rule in report.rules(), report.text(limit=5)


def test_validator_rejects_a_solver_plan_without_its_locks() -> None:
    inst = load("medium-1")
    acts = solution("medium-1").actions
    locks = [a for a in acts if a.name == "lock"]
    assert locks, "medium-1's plan locks a SARJ (its loads columns have red)"
    drop = locks[0]
    kept = [a for a in acts if a is not drop
            and not (a.name == "unlock" and a.joint == drop.joint and a.start >= drop.end)]
    report = validate_plan(inst, kept, DEFAULT)
    assert report.rules() & {"LOADS-LOCK", "LOADS-LOCK-LATCH", "FROM-ANGLE"}


def test_solve_cli_writes_a_plan_validate_accepts(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["solve", str(INSTANCES / "easy-2"), "-o", str(out), "--quiet"]) == 0
    assert {p.name for p in out.iterdir() if p.name != MANIFEST} == {
        "plan.pddl", "plan.json", "summary.txt", "report.html"}
    capsys.readouterr()
    assert main(["validate", str(INSTANCES / "easy-2"), str(out / "plan.pddl")]) == 0
    assert "plan is valid" in capsys.readouterr().out


def test_infeasible_instance_is_reported_and_nothing_written(tmp_path, capsys) -> None:
    inst_dir = tmp_path / "inst"
    shutil.copytree(INSTANCES / "easy-2", inst_dir)
    wb = openpyxl.load_workbook(inst_dir / "headers.xlsx", read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    wb.close()
    cols = list(rows[0])
    power_p3 = [r[cols.index("File")] for r in rows[1:]
                if r[cols.index("Array")] == "P3" and r[cols.index("Type")] == "P"]
    for name in power_p3:  # every power table of P3 red everywhere
        write_table_png(inst_dir / "tables" / name, np.full((360, 360), 2, dtype=np.uint8))
    out = tmp_path / "out"
    code = main(["solve", str(inst_dir), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1
    assert "P3" in err and "no legal orientation" in err and "power" in err
    assert not out.exists()


def test_preferences_file_reorders_what_the_solver_optimises(tmp_path) -> None:
    """With mode first, the plan autotracks at least as much as the default plan (which puts
    colour first), and the default plan's colours are at least as good."""
    from sacoplan.rules.preferences import LEVELS, read_preferences

    f = tmp_path / "mode-first.toml"
    order = ["mode"] + [lvl for lvl in LEVELS if lvl != "mode"]
    f.write_text("order = [" + ", ".join(f'"{lvl}"' for lvl in order) + "]\n")
    prefs = read_preferences(f)
    inst = load("medium-1")
    mode_first = solve(inst, prefs)
    default = solution("medium-1")
    assert validate_plan(inst, mode_first.actions, prefs).valid
    assert mode_first.report.levels["mode"] <= default.report.levels["mode"]
    colour = ("yellow-power", "yellow-loads", "yellow-shadow", "red-environment",
              "yellow-environment", "rank-sum")
    assert (tuple(default.report.levels[c] for c in colour)
            <= tuple(mode_first.report.levels[c] for c in colour))


def test_solve_imports_only_its_own_command_and_no_file_readers_on_a_warm_load(tmp_path
                                                                               ) -> None:
    """Start-up (issue 24): ``sacoplan solve`` on a warm cache imports neither the other
    commands' modules (planners, energy, sweep, reports) nor openpyxl or pdfplumber, whose
    imports were most of a warm run's start-up. Counted in a fresh interpreter, no clock."""
    import json
    import subprocess
    import sys

    cache = tmp_path / "cache"
    code = ("import json, sys\n"
            "from sacoplan.cli import main\n"
            f"code = main(['solve', {str(INSTANCES / 'easy-1')!r}, '-o', sys.argv[1], "
            "'--quiet', '--no-report'])\n"
            "print(json.dumps([code, sorted(sys.modules)]))\n")
    env = {**__import__("os").environ, "SACOPLAN_CACHE_DIR": str(cache)}
    first = subprocess.run([sys.executable, "-c", code, str(tmp_path / "a")], env=env,
                           capture_output=True, text=True, check=True)
    assert json.loads(first.stdout.splitlines()[-1])[0] == 0  # cold: fills the caches
    warm = subprocess.run([sys.executable, "-c", code, str(tmp_path / "b")], env=env,
                          capture_output=True, text=True, check=True)
    status, modules = json.loads(warm.stdout.splitlines()[-1])
    assert status == 0
    loaded = set(modules)
    for name in ("openpyxl", "pdfplumber", "sacoplan.planners", "sacoplan.energy",
                 "sacoplan.sweep", "sacoplan.report", "sacoplan.commands.compile_cmd",
                 "sacoplan.commands.inspect_cmd", "unified_planning"):
        assert name not in loaded, f"{name} imported by a warm solve"
