"""External planners: the engine child process, LPG's plan lines, the hard kill, window
stitching and the ``solve --planner`` paths.

Engines run on tiny hand-made temporal problems (a durative domain with a timed initial literal
and an integer total-cost metric; an unsolvable pigeonhole for the timeout), so these tests do
not need the PDDL compiler. The tests of the real compiled instances are in
tests/test_planners_cli.py and skip until the compiler is there. Nothing here needs OPTIC or
POPF: a stand-in ``popf`` script exercises the command-line path.
"""

from __future__ import annotations

import os
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from sacoplan.planners import proc
from sacoplan.planners.engines import (
    ENGINES,
    SOLVED,
    TIMEOUT,
    UNAVAILABLE,
    available_engines,
    run_engine,
)
from sacoplan.planners.lpg import parse_lpg_plan
from sacoplan.planners.plans import compare_text, lines_to_actions, score_ratio

TOY_DOMAIN = """(define (domain toy)
  (:requirements :typing :durative-actions :timed-initial-literals :action-costs)
  (:types place)
  (:predicates (at ?p - place) (link ?a ?b - place) (open))
  (:functions (total-cost))
  (:durative-action go
    :parameters (?a ?b - place)
    :duration (= ?duration 10)
    :condition (and (at start (at ?a)) (at start (link ?a ?b)) (over all (open)))
    :effect (and (at start (not (at ?a))) (at end (at ?b))
                 (at end (increase (total-cost) 3)))))
"""
TOY_PROBLEM = """(define (problem toy1) (:domain toy)
  (:objects p0 p1 p2 - place)
  (:init (at p0) (link p0 p1) (link p1 p2) (open) (at 35 (not (open))) (= (total-cost) 0))
  (:goal (at p2))
  (:metric minimize (total-cost)))
"""
# the TIL closes the world at 35: the goal needs two 10 s moves before then
TOY_UNSOLVABLE = TOY_PROBLEM.replace("(at 35 (not (open)))", "(at 5 (not (open)))")


def pigeonhole(n: int = 10) -> tuple[str, str]:
    """n pigeons, n-1 holes: unsolvable, but only an exhaustive search can tell, so every
    engine runs until it is stopped."""
    domain = """(define (domain holes)
  (:requirements :typing :durative-actions)
  (:types pigeon hole)
  (:predicates (free ?h - hole) (out ?p - pigeon) (placed ?p - pigeon))
  (:durative-action put
    :parameters (?p - pigeon ?h - hole)
    :duration (= ?duration 1)
    :condition (and (at start (out ?p)) (at start (free ?h)))
    :effect (and (at start (not (free ?h))) (at start (not (out ?p)))
                 (at end (placed ?p)))))
"""
    pigeons = " ".join(f"p{i}" for i in range(n))
    holes = " ".join(f"h{i}" for i in range(n - 1))
    init = " ".join([f"(out p{i})" for i in range(n)] + [f"(free h{i})" for i in range(n - 1)])
    goal = " ".join(f"(placed p{i})" for i in range(n))
    problem = (f"(define (problem holes{n}) (:domain holes)\n"
               f"  (:objects {pigeons} - pigeon {holes} - hole)\n  (:init {init})\n"
               f"  (:goal (and {goal})))\n")
    return domain, problem


INSTALLED = available_engines()
UP_ENGINES = [e for e in ("tamer", "aries", "lpg", "kairos") if e in INSTALLED]


def test_registry_names_the_issue_engines():
    assert {"tamer", "aries", "lpg", "kairos", "optic", "popf"} <= set(ENGINES)
    assert "tamer" in INSTALLED  # a dependency of sacoplan


@pytest.mark.parametrize("engine", UP_ENGINES)
def test_engine_solves_toy_and_lines_convert(engine):
    res = run_engine(engine, TOY_DOMAIN, TOY_PROBLEM, timeout=20)
    assert res.status == SOLVED, res.describe()
    actions = lines_to_actions(res.plan_lines)
    assert [(a.name, a.args) for a in actions] == [("go", ("p0", "p1")), ("go", ("p1", "p2"))]
    first, second = actions
    assert all(isinstance(a.start, int) and isinstance(a.duration, int) for a in actions)
    assert first.duration == second.duration == 10
    assert first.end <= second.start  # rounding up keeps the order of the engine's plan
    assert not proc.alive(res.pid)


def test_engine_reports_unsolvable_or_no_plan():
    res = run_engine("tamer", TOY_DOMAIN, TOY_UNSOLVABLE, timeout=20)
    assert res.status != SOLVED and not res.plan_lines


# literally what LPG-td 1.4 (up-lpg 0.1.3) writes: .SOL file and standard output
LPG_SOL = """
; Version LPG-td-1.4
; Seed 85773251
; Command line: lpg -o domain.pddl -f problem.pddl -n 1 -out plan.lpg
; Problem problem.pddl
; Time 0.02
; MetricValue 6.00

0.0002:   (GO P0 P1) [10.0000])
10.0005:   (GO P1 P2) [10.0000])
"""
LPG_STDOUT = """Plan computed:
   Time: (ACTION) [action Duration; action Cost]
 0.0000: (TURN-POS SARJ-PORT A000 A010) [D:120.00; C:10.00]
 120.0003: (LOCK SARJ-PORT A010) [D:1200.00; C:1.00]

METRIC_VALUE = 11.00
"""


def test_lpg_lines_with_stray_paren_are_read():
    assert parse_lpg_plan(LPG_SOL) == ["0.0002: (go p0 p1) [10.0000]",
                                       "10.0005: (go p1 p2) [10.0000]"]
    acts = lines_to_actions(parse_lpg_plan(LPG_SOL), offset_s=100)
    assert [(a.start, a.duration) for a in acts] == [(100, 10), (110, 10)]  # epsilons snapped


def test_lpg_stdout_block_is_read():
    assert parse_lpg_plan(LPG_STDOUT) == [
        "0.0000: (turn-pos sarj-port a000 a010) [120.00]",
        "120.0003: (lock sarj-port a010) [1200.00]"]


def test_up_lpg_pattern_rejects_the_sample():
    """The bug we work around: up-lpg 0.1.3's own line pattern fails on LPG's lines."""
    import re

    pattern = r"^[\d.]+:\s*\(\s*([\w?-]+)((\s+[\w?-]+)*)\s*\)\s*\[([\d.]+)\]$"
    line = "0.0002:   (GO P0 P1) [10.0000])"
    assert re.match(pattern, line) is None
    assert parse_lpg_plan(line)


@pytest.mark.parametrize("engine", [e for e in ("tamer", "aries") if e in INSTALLED])
def test_timeout_kills_the_whole_tree(engine):
    """TAMER ignores timeouts; Aries runs a server binary of its own. Both are stopped at the
    deadline and leave no process behind."""
    domain, problem = pigeonhole(10)
    res = run_engine(engine, domain, problem, timeout=1.5)
    assert res.status == TIMEOUT, res.describe()
    assert res.seconds < 30  # not a timing test: only that it did come back
    assert res.pid is not None and not proc.alive(res.pid)
    assert proc.descendants(os.getpid()) == []


def test_unknown_and_unavailable_engines(monkeypatch, tmp_path):
    assert run_engine("nope", TOY_DOMAIN, TOY_PROBLEM, 5).status == "error"
    monkeypatch.setenv("PATH", str(tmp_path))  # no optic-clp here
    res = run_engine("optic", TOY_DOMAIN, TOY_PROBLEM, 5)
    assert res.status == UNAVAILABLE and "PATH" in res.message


def test_broken_pddl_is_an_error_not_a_crash():
    res = run_engine("tamer", TOY_DOMAIN, "(define (problem broken", timeout=20)
    assert res.status == "error" and res.message


def test_command_line_planner_through_up(monkeypatch, tmp_path):
    """A stand-in ``popf`` that prints a POPF-style output: the PDDLPlanner path reads the last
    plan of it."""
    fake = tmp_path / "popf"
    fake.write_text("#!/bin/sh\n"
                    "echo '; Plan found with metric 9.000'\n"
                    "echo '0.000: (go p0 p1)  [10.000]'\n"
                    "echo '; Plan found with metric 6.000'\n"
                    "echo '0.000: (go p0 p1)  [10.000]'\n"
                    "echo '10.001: (go p1 p2)  [10.000]'\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}{os.pathsep}{os.environ['PATH']}")
    res = run_engine("popf", TOY_DOMAIN, TOY_PROBLEM, timeout=20)
    assert res.status == SOLVED, res.describe()
    assert [a.args for a in lines_to_actions(res.plan_lines)] == [("p0", "p1"), ("p1", "p2")]


def test_lines_to_actions_drops_bookkeeping_and_rounds_up():
    lines = ["0: (sc-start w1) [1]", "10.01: (turn-pos bga-p1 a000 a010) [34]",
             "44.02: (segment e02) [100.5]"]
    acts = lines_to_actions(lines, offset_s=1000)
    assert [(a.start, a.name, a.duration) for a in acts] == [
        (1011, "turn-pos", 34), (1045, "segment", 101)]
    with pytest.raises(ValueError):
        lines_to_actions(["garbage"])


def test_score_comparison_text():
    tiers = ["a", "b"]
    assert score_ratio((0, 5), (0, 5), tiers) is None
    assert score_ratio((0, 4), (0, 5), tiers) is None
    assert score_ratio((0, 10), (0, 5), tiers) == ("b", 2.0)
    assert score_ratio((1, 0), (0, 5), tiers) == ("a", None)
    assert "equal" in compare_text((0, 5), (0, 5), tiers)
    assert "better" in compare_text((0, 4), (0, 5), tiers)
    assert "2.00x" in compare_text((0, 10), (0, 5), tiers)


# ---- window stitching and the CLI, with a stand-in compiler ----------------------------------


@dataclass
class FakeProblem:
    name: str
    domain_text: str
    problem_text: str
    offset_s: int
    window: int | None
    configuration: int | None
    carried: dict = field(default_factory=dict)
    start: dict = field(default_factory=dict)


def fake_compiler(inst, builtin_actions, problem_text: str = TOY_PROBLEM):
    """A ``sacoplan.pddl.compile`` stand-in: every window is the toy problem; its
    ``to_plan_actions`` returns the built-in plan's actions of the window (the autotracks it
    starts and that run on are open tracks, as an engine's ``sc-track``), so the stitched plan
    is valid exactly when every engine run succeeds. ``calls`` records the windows compiled,
    in order, with the start states they were given."""
    from sacoplan.pddl.compile import JointStart

    from sacoplan.planners.run import fallback_window
    from sacoplan.rules.colours import A

    mod = types.ModuleType("sacoplan.pddl.compile")
    starts = [c.start_s for c in inst.configurations]
    horizon_s = (inst.horizon_end - inst.horizon_start) * 60
    mod.calls = []
    mod.JointStart = JointStart

    def bounds(problem):
        i = problem.window
        return (0, horizon_s) if i is None else (starts[i - 1], starts[i])

    def build_model(inst, prefs=None, k=4, plans=None):
        return types.SimpleNamespace()  # no ``find``: no required locks

    def compile_window(inst, index, start, prefs=None, k=4, *, plans=None, model=None):
        mod.calls.append((index, dict(start)))
        carried = {j: (s.since, s.angle) for j, s in start.items() if s.mode == A}
        return FakeProblem(f"w{index}", TOY_DOMAIN, problem_text, starts[index - 1], index,
                           index, carried, dict(start))

    def compile_horizon(inst, prefs=None, k=4, plans=None):
        return FakeProblem("horizon", TOY_DOMAIN, problem_text, 0, None, None)

    def to_plan_actions(problem, actions):
        assert [x[1] for x in actions] == ["go", "go"]  # (start, name, args, dur) tuples
        assert all(isinstance(x[0], int) for x in actions)  # snapped to whole seconds
        if problem.window is None:
            return [a for a in builtin_actions if a.name != "segment"]
        lo, hi = bounds(problem)
        return fallback_window(builtin_actions, lo, hi, problem.carried)[0]

    def open_after(problem, lines):
        lo, hi = bounds(problem)
        return fallback_window(builtin_actions, lo, hi, problem.carried)[1]

    mod.build_model = build_model
    mod.compile_window = compile_window
    mod.compile_horizon = compile_horizon
    mod.to_plan_actions = to_plan_actions
    mod.open_after = open_after
    return mod


@pytest.fixture(scope="module")
def easy1():
    from support import INSTANCES

    from sacoplan.model.instance import load_instance
    from sacoplan.rules.preferences import DEFAULT
    from sacoplan.solve.solver import solve

    inst = load_instance(INSTANCES / "easy-1")
    return inst, solve(inst, DEFAULT)


def _install_fake(monkeypatch, easy1, problem_text=TOY_PROBLEM):
    inst, builtin = easy1
    mod = fake_compiler(inst, builtin.actions, problem_text)
    monkeypatch.setitem(sys.modules, "sacoplan.pddl.compile", mod)
    monkeypatch.setattr("sacoplan.planners.run.open_after", mod.open_after)
    return mod


def test_windows_are_stitched_and_validated(monkeypatch, easy1):
    from sacoplan.planners.run import plan_external

    _install_fake(monkeypatch, easy1)
    inst, builtin = easy1
    messages: list[str] = []
    sol = plan_external(inst, "tamer", windows=True, timeout=20, progress=messages.append)
    assert sol.report.valid and sol.windows_solved == len(inst.configurations) - 1
    assert sol.score == builtin.score
    assert any("window 1" in m and "tamer" in m for m in messages)  # progress names both


def test_windows_are_chained_in_order_from_the_engine_states(monkeypatch, easy1):
    """Window i is compiled after window i-1 is solved, from the state the engine's plan of
    windows 1..i-1 leaves (here the stand-in's plan, read back through ``chained_start``)."""
    from sacoplan.planners.chain import chained_start
    from sacoplan.planners.run import plan_external

    mod = _install_fake(monkeypatch, easy1)
    inst, builtin = easy1
    plan_external(inst, "lpg" if "lpg" in INSTALLED else "tamer", windows=True, timeout=20)
    assert [i for i, _ in mod.calls] == list(range(1, len(inst.configurations)))
    for i, start in mod.calls:
        assert start == chained_start(inst, None, builtin.actions, {}, i - 1)


def test_chained_start_reads_the_given_plan_not_the_builtin_one(easy1):
    """easy-1's built-in plan autotracks every joint all day; a plan that stops the port SARJ
    at 600 s leaves it parked at configuration 1, and open tracks read as autotracking."""
    from sacoplan.model.joints import JOINTS
    from sacoplan.plan.actions import Action
    from sacoplan.planners.chain import chained_start, close_open_tracks
    from sacoplan.rules.colours import A, P
    from sacoplan.rules.timing import autotrack_end_angle

    inst, _ = easy1
    to = autotrack_end_angle(0, 600, inst.timeline.sarj_rate)
    stop = Action(0, "autotrack", ("sarj-port", "a000", f"a{to:03d}"), 600)
    others = {j: (0, 0) for j in JOINTS if j != "sarj-port"}
    st = chained_start(inst, None, [stop], others, 1)
    assert (st["sarj-port"].mode, st["sarj-port"].angle) == (P, to)
    assert all(st[j].mode == A and st[j].since == 0 for j in others)
    closed = close_open_tracks(inst, others)
    assert {a.joint for a in closed} == set(others)
    assert all(a.end == (inst.horizon_end - inst.horizon_start) * 60 for a in closed)


def test_snap_seconds_rounds_epsilons_and_ceils_fractions():
    from fractions import Fraction

    from sacoplan.planners.plans import snap_seconds

    assert snap_seconds(Fraction("0.0005")) == 0  # LPG's epsilon: not a second late
    assert snap_seconds(Fraction("8099.9998")) == 8100
    assert snap_seconds(Fraction("12.5")) == 13  # a real fraction: never faster
    assert snap_seconds(Fraction("10.01")) == 11


def test_window_plan_past_the_window_end_is_rejected():
    from sacoplan.plan.actions import Action
    from sacoplan.planners.run import outside_window

    ok = [Action(0, "autotrack", ("sarj-port", "a000", "a010"), 500),  # carried in
          Action(1000, "turn-pos", ("sarj-port", "a010", "a020"), 67)]
    assert outside_window(ok, 100, 2000) == ""
    late = ok + [Action(1990, "turn-pos", ("bga-p1", "a000", "a090"), 300)]
    assert "runs past the window's end at 2000 s" in outside_window(late, 100, 2000)


def test_window_failure_names_the_window_and_fallback_fills_it(monkeypatch, easy1):
    from sacoplan.errors import PlanningError
    from sacoplan.planners.run import plan_external

    _install_fake(monkeypatch, easy1, TOY_UNSOLVABLE)
    inst, builtin = easy1
    with pytest.raises(PlanningError, match="window 1 .*not tried"):
        plan_external(inst, "tamer", windows=True, timeout=20)
    sol = plan_external(inst, "tamer", windows=True, timeout=20, fallback=True,
                        builtin_actions=builtin.actions)
    assert sol.fallbacks == list(range(1, len(inst.configurations)))
    assert sol.report.valid and "built-in" in sol.label()


@pytest.mark.skipif("lpg" not in available_engines(), reason="up-lpg is not installed")
def test_a_window_the_engine_misses_goes_to_its_second_engine(monkeypatch, easy1):
    """aries-anytime's ``second`` is aries: a window the first finds no plan for is given to
    the second, and the solution says which windows it solved. (Stand-in: the first always
    times out; the second is LPG on the toy problem, relabelled.)"""
    from sacoplan.planners import run as run_mod
    from sacoplan.planners.engines import EngineResult

    assert ENGINES["aries-anytime"].second == "aries"
    _install_fake(monkeypatch, easy1)
    real = run_mod.run_engine
    calls = []

    def fake(name, domain, problem, timeout, **kw):
        calls.append(name)
        if name == "aries-anytime":
            return EngineResult(name, TIMEOUT, seconds=timeout, message="killed")
        res = real("lpg", domain, problem, timeout)
        res.engine = name
        return res

    monkeypatch.setattr("sacoplan.planners.run.run_engine", fake)
    monkeypatch.setattr("sacoplan.planners.run.available_engines",
                        lambda: ["aries", "aries-anytime", "lpg"])
    inst, _ = easy1
    sol = run_mod.plan_external(inst, "aries-anytime", windows=True, timeout=20)
    n = len(inst.configurations) - 1
    assert calls == ["aries-anytime", "aries"] * n
    assert sol.report.valid and sol.seconded == {"aries": list(range(1, n + 1))}
    assert "aries for window(s) 1" in sol.label()


def test_cli_writes_a_plan_validate_accepts(monkeypatch, easy1, tmp_path, capsys):
    from support import INSTANCES

    from sacoplan.cli import main

    _install_fake(monkeypatch, easy1)
    out = tmp_path / "out"
    assert main(["solve", str(INSTANCES / "easy-1"), "--planner", "tamer", "--windows",
                 "--timeout", "20", "-o", str(out), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "equal to the built-in plan's score" in err
    assert "(tamer (windows))" in (out / "plan.pddl").read_text()
    assert main(["validate", str(INSTANCES / "easy-1"), str(out / "plan.pddl")]) == 0


def test_cli_planner_failure_writes_nothing(monkeypatch, easy1, tmp_path, capsys):
    from support import INSTANCES

    from sacoplan.cli import main

    _install_fake(monkeypatch, easy1, TOY_UNSOLVABLE)
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "tamer", "--windows",
                 "--timeout", "20", "-o", str(out), "--quiet"])
    assert code == 1
    err = capsys.readouterr().err
    assert "window 1" in err and "nothing written" in err
    assert not out.exists() or not any(out.iterdir())


def test_cli_rejects_engine_options_for_builtin(tmp_path, capsys):
    from support import INSTANCES

    from sacoplan.cli import main

    assert main(["solve", str(INSTANCES / "easy-1"), "--windows", "-o",
                 str(tmp_path / "o")]) == 2
    assert not Path(tmp_path / "o").exists()


def test_portfolio_takes_a_valid_plan_and_reports_failures(monkeypatch, easy1):
    from sacoplan.errors import PlanningError
    from sacoplan.planners.run import plan_portfolio

    _install_fake(monkeypatch, easy1)
    inst, builtin = easy1
    engines = [e for e in ("tamer", "lpg") if e in INSTALLED]
    sol = plan_portfolio(inst, engines=engines, windows=True, timeout=20)
    assert sol.engine.startswith("portfolio:") and sol.report.valid
    _install_fake(monkeypatch, easy1, TOY_UNSOLVABLE)
    with pytest.raises(PlanningError, match="no engine found a valid plan"):
        plan_portfolio(inst, engines=engines, windows=True, timeout=3)
