"""External planners: the engine child process, the plan-line reader, the hard kill, window
stitching and the ``solve --planner`` paths.

Engines run on tiny hand-made temporal problems (a durative domain with a timed initial literal
and an integer total-cost metric; an unsolvable pigeonhole for the timeout), so these tests do
not need the PDDL compiler. The tests of the real compiled instances are in
tests/planners/test_planners_cli.py. Nothing here needs OPTIC or POPF: stand-in ``popf`` scripts
exercise the command-line path, and the plan-line reader is tested on outputs in the formats
OPTIC, POPF and LPG print.

No test depends on the machine's speed: an engine's timeout is a ceiling
(``ENGINE_TIMEOUT_S``, generous) for engines that stop by themselves, and the timeout test
needs only that an unsolvable problem is not finished at the deadline.
"""

from __future__ import annotations

import ast
import dataclasses
import os
import sys
import types
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import pytest

from sacoplan.planners.convert import lines_to_actions
from sacoplan.planners.engines import (
    ENGINES,
    EngineStatus,
    PddlText,
    Reading,
    available_engines,
    proc,
    run_engine,
)
from sacoplan.planners.engines.lpg import read_lpg_plan
from sacoplan.planners.engines.planlines import (
    PlanLine,
    complete_plans,
    last_complete_plan,
    read_plan_lines,
)
from sacoplan.planners.scores import compare_text, score_ratio

# a ceiling for engines that stop by themselves (each solves the toy in seconds on an idle
# machine): generous, so that a slow, loaded machine passes too
ENGINE_TIMEOUT_S = 300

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
TOY = PddlText(TOY_DOMAIN, TOY_PROBLEM)


def pigeonhole(n: int = 10) -> PddlText:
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
    return PddlText(domain, problem)


INSTALLED = available_engines()
UP_ENGINES = [e for e in ("tamer", "aries", "lpg", "kairos") if e in INSTALLED]


def test_registry_names_the_issue_engines():
    from sacoplan.planners.engines.factory import ADAPTERS, adapter_for

    assert {"tamer", "aries", "lpg", "kairos", "optic", "popf"} <= set(ENGINES)
    assert "tamer" in INSTALLED  # a dependency of sacoplan
    assert {spec.kind for spec in ENGINES.values()} == set(ADAPTERS)  # every kind in use
    assert all(adapter_for(kind) is adapter_for(kind) for kind in ADAPTERS)
    from sacoplan.planners.engines.profiles.ground import GroundCosts

    assert ENGINES["aries"].reading == Reading(metric=False, transforms=(GroundCosts(),))
    assert dataclasses.is_dataclass(ENGINES["aries"])
    with pytest.raises(dataclasses.FrozenInstanceError):
        ENGINES["aries"].kind = "lpg"  # type: ignore[misc]


def _planner_imports() -> dict[str, set[str]]:
    """Module → the sacoplan.planners modules it imports (anywhere in the file, function
    bodies included)."""
    import sacoplan.planners as pkg

    root = Path(pkg.__file__).parent
    names = {}
    for path in root.rglob("*.py"):
        rel = path.relative_to(root.parent).with_suffix("")
        mod = ".".join(("sacoplan", *rel.parts))
        names[mod.removesuffix(".__init__")] = path
    graph: dict[str, set[str]] = {}
    for mod, path in names.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    deps.add(full if full in names else node.module)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
        graph[mod] = {d for d in deps if d in names and d != mod}
    return graph


def test_no_import_cycle_in_planners():
    """No module of planners/ imports itself back through others (worker ↔ cmdline was one).
    A package's ``__init__`` importing its own submodules is not a cycle of modules, and no
    submodule imports its package for a name."""
    graph = _planner_imports()
    for pkg in ("sacoplan.planners", "sacoplan.planners.engines"):
        users = [m for m, deps in graph.items() if pkg in deps and m.startswith(pkg + ".")]
        assert users == [], f"{users} import their package {pkg}"
    graph = {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in graph.items()}

    def visit(mod: str, path: list[str]) -> None:
        for dep in graph[mod]:
            assert dep not in path, " -> ".join([*path, dep])
            visit(dep, [*path, dep])

    for mod in graph:
        visit(mod, [mod])


@pytest.mark.parametrize("engine", UP_ENGINES)
def test_engine_solves_toy_and_lines_convert(engine):
    res = run_engine(engine, TOY, timeout=ENGINE_TIMEOUT_S)
    assert res.status == EngineStatus.SOLVED, res.describe()
    actions = lines_to_actions(res.plan_lines)
    assert [(a.name, a.args) for a in actions] == [("go", ("p0", "p1")), ("go", ("p1", "p2"))]
    first, second = actions
    assert all(isinstance(a.start, int) and isinstance(a.duration, int) for a in actions)
    assert first.duration == second.duration == 10
    assert first.end <= second.start  # rounding up keeps the order of the engine's plan
    assert not proc.alive(res.pid)


@pytest.mark.skipif("aries-anytime" not in INSTALLED, reason="up-aries is not installed")
def test_anytime_engine_is_killed_at_its_first_plan_and_keeps_it():
    """``until_first_plan``: the parent kills the anytime engine as soon as its result.json
    holds a plan, reads that plan back as solved, and nothing of the engine is left."""
    res = run_engine("aries-anytime", TOY, timeout=ENGINE_TIMEOUT_S, until_first_plan=True)
    assert res.solved and "at its first plan" in res.message, res.describe()
    assert [a.args for a in lines_to_actions(res.plan_lines)] == [("p0", "p1"), ("p1", "p2")]
    assert res.pid is not None and not proc.alive(res.pid)
    assert proc.descendants(os.getpid()) == []


def test_engine_reports_unsolvable_or_no_plan():
    res = run_engine("tamer", PddlText(TOY_DOMAIN, TOY_UNSOLVABLE), timeout=ENGINE_TIMEOUT_S)
    assert res.status != EngineStatus.SOLVED and not res.plan_lines


# What LPG-td 1.4 (up-lpg 0.1.3) writes: a .SOL file and its standard output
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

# OPTIC (optic-clp) optimising a metric: each better plan after a "; Plan found with metric"
# header and its chatter, each block followed by a blank line; killed while printing a third
OPTIC_HEAD = """Number of literals: 14
Constructing lookup tables: [10%] [20%] [30%] [40%] [50%] [60%] [70%] [80%] [90%] [100%]
Post filtering unreachable actions:  [10%] [20%] [30%] [40%] [50%] [60%] [70%] [80%] [90%] [100%]
No analytic limits found, not considering limit effects of goal-only operators
Initial heuristic = 4.000, admissible cost estimate 0.000
b (3.000 | 120.000)b (2.000 | 1320.001)b (1.000 | 1320.001)(G)
; LP calculated the cost

; Plan found with metric 12.300
; Theoretical reachable cost 12.301
; States evaluated so far: 41
; States pruned based on pre-heuristic cost lower bound: 0
; Time 0.06
0.000: (turn-pos sarj-port a000 a010)  [120.000]
120.001: (lock sarj-port a010)  [1200.000]
1320.002: (turn-pos bga-1a a000 a090)  [300.000]

 * All goal deadlines now no later than 1620.002

Resorting to best-first search
Running WA* with W = 5.000, not restarting with goal states
b (3.000 | 60.000)b (2.000 | 60.001)(G)

; Plan found with metric 9.000
; Theoretical reachable cost 9.001
; States evaluated so far: 187
; States pruned based on pre-heuristic cost lower bound: 12
; Time 0.31
0.000: (turn-neg sarj-port a000 a350)  [60.000]
60.001: (lock sarj-port a350)  [1200.000]

 * All goal deadlines now no later than 1260.001
b (1.000 | 12.000)(G)

; Plan found with metric 7.500
; States evaluated so far: 402
; Time 0.88
"""
OPTIC_CUT_BETWEEN_LINES = OPTIC_HEAD + "0.000: (autotrack sarj-port a000 a010)  [600.000]\n"
OPTIC_CUT_INSIDE_A_LINE = OPTIC_CUT_BETWEEN_LINES + "600.001: (lock sarj-port a0"
# POPF: no anytime search, one ";;;; Solution Found" block, then it exits
POPF_OUTPUT = """Number of literals: 7
Constructing lookup tables: [10%] [20%] [30%] [40%] [50%] [60%] [70%] [80%] [90%] [100%]
Post filtering unreachable actions:  [10%] [20%] [30%] [40%] [50%] [60%] [70%] [80%] [90%] [100%]
Initial heuristic = 2.000
b (1.000 | 10.000)b (0.000 | 20.001)(G)
;;;; Solution Found
; States evaluated: 6
; Cost: 20.002
; Time 0.00
0.000: (go p0 p1)  [10.000]
10.001: (go p1 p2)  [10.000]
"""


def _texts(plan: list[PlanLine]) -> list[str]:
    return [p.text() for p in plan]


def test_one_reader_for_every_engines_plan_lines():
    go = PlanLine(Fraction("0.0002"), "go", ("p0", "p1"), Fraction(10))
    assert read_plan_lines(["0.0002:   (GO P0 P1) [10.0000])"]) == [go]  # LPG .SOL
    assert read_plan_lines(["0.0002: (go p0 p1)  [10.000]"]) == [go]  # OPTIC / POPF
    assert read_plan_lines([" 0.0002: (GO P0 P1) [D:10.00; C:3.00]"]) == [go]  # LPG stdout
    assert read_plan_lines([go.text(), "; a comment", ""]) == [go]  # the worker's lines
    assert read_plan_lines(["0.0002: (go p0 p1) [10] ; trailing note"]) == [go]
    assert read_plan_lines(["3: (sc-start)"]) == [PlanLine(Fraction(3), "sc-start", ())]
    for chatter in ("b (3.000 | 120.000)(G)", "   Time: (ACTION) [action Duration; action Cost]",
                    " * All goal deadlines now no later than 1620.002", "0: ()"):
        with pytest.raises(ValueError, match="not a plan line"):
            read_plan_lines([chatter])


def test_optic_keeps_the_last_complete_plan_when_killed():
    """OPTIC was killed while printing its third plan: the second is the last complete one,
    whether the kill came between two lines or inside one."""
    second = ["0: (turn-neg sarj-port a000 a350) [60]", "60.001: (lock sarj-port a350) [1200]"]
    for output in (OPTIC_CUT_BETWEEN_LINES, OPTIC_CUT_INSIDE_A_LINE):
        assert len(complete_plans(output, ended=False)) == 2
        assert _texts(last_complete_plan(output, ended=False)) == second
    # had OPTIC exited by itself after that line, the third block would be its last plan
    assert _texts(last_complete_plan(OPTIC_CUT_BETWEEN_LINES, ended=True)) == [
        "0: (autotrack sarj-port a000 a010) [600]"]
    assert len(last_complete_plan(OPTIC_HEAD, ended=False)) == 2  # header only: no third


def test_popf_final_block_counts_when_popf_exited():
    plan = ["0: (go p0 p1) [10]", "10.001: (go p1 p2) [10]"]
    assert _texts(last_complete_plan(POPF_OUTPUT, ended=True)) == plan
    assert last_complete_plan(POPF_OUTPUT, ended=False) == []  # could have been cut
    assert last_complete_plan("Problem Unsolvable\n", ended=True) == []


def test_lpg_lines_with_stray_paren_are_read():
    assert _texts(read_lpg_plan(LPG_SOL)) == ["0.0002: (go p0 p1) [10]",
                                              "10.0005: (go p1 p2) [10]"]
    lines = [p.text() for p in read_lpg_plan(LPG_SOL)]
    acts = lines_to_actions(lines, offset_s=100)
    assert [(a.start, a.duration) for a in acts] == [(100, 10), (110, 10)]  # epsilons snapped


def test_lpg_stdout_block_is_read():
    assert _texts(read_lpg_plan(LPG_STDOUT)) == [
        "0: (turn-pos sarj-port a000 a010) [120]",
        "120.0003: (lock sarj-port a010) [1200]"]


def test_up_lpg_pattern_rejects_the_sample():
    """The bug we work around: up-lpg 0.1.3's own line pattern fails on LPG's lines."""
    import re

    pattern = r"^[\d.]+:\s*\(\s*([\w?-]+)((\s+[\w?-]+)*)\s*\)\s*\[([\d.]+)\]$"
    line = "0.0002:   (GO P0 P1) [10.0000])"
    assert re.match(pattern, line) is None
    assert read_lpg_plan(line)


@pytest.mark.parametrize("engine", [e for e in ("tamer", "aries") if e in INSTALLED])
def test_timeout_kills_the_whole_tree(engine):
    """TAMER ignores timeouts; Aries runs a server binary of its own. Both are stopped at the
    deadline and leave no process behind. (The pigeonhole is not solved at any speed: only
    an exhaustive search can tell it has no plan.)"""
    res = run_engine(engine, pigeonhole(10), timeout=1.5)
    assert res.status == EngineStatus.TIMEOUT, res.describe()
    assert res.seconds < 60  # not a timing test: only that it did come back
    assert res.pid is not None and not proc.alive(res.pid)
    assert proc.descendants(os.getpid()) == []


def test_unknown_and_unavailable_engines(monkeypatch, tmp_path):
    assert run_engine("nope", TOY, 5).status == EngineStatus.ERROR
    monkeypatch.setenv("PATH", str(tmp_path))  # no optic-clp here
    res = run_engine("optic", TOY, 5)
    assert res.status == EngineStatus.UNAVAILABLE and "PATH" in res.message


def test_pickled_up_problem_is_well_formed_in_a_fresh_process(tmp_path):
    """The parent builds and pickles the UP problem; a new process (as the worker) unpickles
    it and builds new expressions on it: ``problem.kind`` runs the simplifier, which failed on
    a plainly pickled problem ("(not placed(p0))" is not well-formed: UP's BOOL singleton)."""
    import subprocess

    from sacoplan.planners.engines.up_base import PICKLE_FILE, UpAdapter

    class Writer(UpAdapter):
        def solve(self, spec, workdir, seconds, options):  # not used here
            raise NotImplementedError

    for engine in ("tamer", "aries"):
        folder = tmp_path / engine
        folder.mkdir()
        env = Writer().write_inputs(ENGINES[engine], pigeonhole(4), folder)
        assert ("ARIES_PLANNING_HORIZON" in env) == (engine == "aries")  # Aries' profile
        code = ("import pickle, sys; pb, reading = pickle.load(open(sys.argv[1], 'rb')); "
                "print(pb.kind.has_continuous_time(), len(pb.actions))")
        out = subprocess.run([sys.executable, "-c", code, str(folder / PICKLE_FILE)],
                             capture_output=True, text=True, timeout=ENGINE_TIMEOUT_S)
        assert out.returncode == 0, out.stderr
        assert out.stdout.split() == ["True", "1"]


def test_broken_pddl_is_an_error_not_a_crash():
    """The UP problem is built in the parent: PDDL it cannot read is an error before any
    engine process starts."""
    res = run_engine("tamer", PddlText(TOY_DOMAIN, "(define (problem broken"),
                     timeout=ENGINE_TIMEOUT_S)
    assert res.status == EngineStatus.ERROR and res.message and res.pid is None


def _stand_in(folder: Path, name: str, body: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    exe = folder / name
    exe.write_text("#!/bin/sh\n" + body)
    exe.chmod(0o755)
    return exe


def test_command_line_planner_through_up(monkeypatch, tmp_path):
    """A stand-in ``popf`` that prints OPTIC-style output (two improving plans) and exits: the
    PDDLPlanner path reads the last plan of it."""
    _stand_in(tmp_path, "popf", "cat <<'OUT'\n"
              "; Plan found with metric 9.000\n; Time 0.01\n0.000: (go p0 p1)  [10.000]\n\n"
              "; Plan found with metric 6.000\n; Time 0.02\n0.000: (go p0 p1)  [10.000]\n"
              "10.001: (go p1 p2)  [10.000]\nOUT\n")
    monkeypatch.setenv("PATH", f"{tmp_path}{os.pathsep}{os.environ['PATH']}")
    res = run_engine("popf", TOY, timeout=ENGINE_TIMEOUT_S)
    assert res.status == EngineStatus.SOLVED, res.describe()
    assert [a.args for a in lines_to_actions(res.plan_lines)] == [("p0", "p1"), ("p1", "p2")]


def test_command_line_planner_stopped_mid_plan_keeps_its_last_complete_plan(monkeypatch,
                                                                           tmp_path):
    """A stand-in that prints one plan, starts a second and hangs: the adapter stops it at
    its time and the plan cut in the middle does not count (the adapter in this process, so
    that the only clock is its own stop of a process that has printed all it will print)."""
    from sacoplan.planners.engines.cmdline import CommandLineAdapter

    _stand_in(tmp_path / "bin", "popf", "cat <<'OUT'\n"
              "; Plan found with metric 6.000\n0.000: (go p0 p1)  [10.000]\n"
              "10.001: (go p1 p2)  [10.000]\n\n; Plan found with metric 3.000\n"
              "0.000: (go p0 p1)  [10.000]\nOUT\nprintf '10.001: (go p1'\nexec sleep 600\n")
    monkeypatch.setenv("PATH", f"{tmp_path / 'bin'}{os.pathsep}{os.environ['PATH']}")
    adapter, spec = CommandLineAdapter(), ENGINES["popf"]
    adapter.write_inputs(spec, TOY, tmp_path)
    out = adapter.solve(spec, tmp_path, seconds=8, options={})
    assert out.status == EngineStatus.SOLVED, out
    assert out.plan_lines == ("0: (go p0 p1) [10]", "10.001: (go p1 p2) [10]")
    assert "stopped after" in out.message


def test_lines_to_actions_drops_bookkeeping_and_rounds_to_whole_seconds():
    lines = ["0: (sc-start w1) [1]", "10.01: (turn-pos bga-p1 a000 a010) [34]",
             "44.62: (segment e02) [100.5]"]
    acts = lines_to_actions(lines, offset_s=1000)
    assert [(a.start, a.name, a.duration) for a in acts] == [
        (1010, "turn-pos", 34), (1045, "segment", 100)]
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
    end_s: int = 0


def fake_compiler(inst, builtin_actions, problem_text: str = TOY_PROBLEM):
    """A stand-in for the compiler (its functions the planning run imports from
    ``sacoplan.pddl``, patched where they are used: ``_install_fake``): every window is the toy
    problem; its ``to_plan_actions`` returns the built-in plan's actions of the window (the
    autotracks it starts and that run on are open tracks, as an engine's ``sc-track``), so
    the stitched plan
    is valid exactly when every engine run succeeds. ``calls`` records the windows compiled,
    in order, with the start states they were given."""
    from sacoplan.model.joints import A
    from sacoplan.pddl import JointStart
    from sacoplan.planners.windows import fallback_window

    mod = types.ModuleType("fake_pddl_compiler")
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
        assert all(x[0] >= 0 for x in actions)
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

    from sacoplan.instance import load_instance
    from sacoplan.rules.preferences import DEFAULT
    from sacoplan.solve.solver import solve

    inst = load_instance(INSTANCES / "easy-1")
    return inst, solve(inst, DEFAULT)


def _install_fake(monkeypatch, easy1, problem_text=TOY_PROBLEM):
    inst, builtin = easy1
    mod = fake_compiler(inst, builtin.actions, problem_text)
    monkeypatch.setattr("sacoplan.planners.windows.build_model", mod.build_model)
    monkeypatch.setattr("sacoplan.planners.windows.compile_window", mod.compile_window)
    monkeypatch.setattr("sacoplan.planners.run.compile_horizon", mod.compile_horizon)
    monkeypatch.setattr("sacoplan.planners.convert.to_plan_actions", mod.to_plan_actions)
    monkeypatch.setattr("sacoplan.planners.windows.open_after", mod.open_after)
    return mod


def test_windows_are_stitched_and_validated(monkeypatch, easy1):
    from sacoplan.planners.run import plan_external

    _install_fake(monkeypatch, easy1)
    inst, builtin = easy1
    messages: list[str] = []
    sol = plan_external(inst, "tamer", windows=True, timeout=ENGINE_TIMEOUT_S,
                        progress=messages.append)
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
    plan_external(inst, "lpg" if "lpg" in INSTALLED else "tamer", windows=True,
                  timeout=ENGINE_TIMEOUT_S)
    assert [i for i, _ in mod.calls] == list(range(1, len(inst.configurations)))
    for i, start in mod.calls:
        assert start == chained_start(inst, None, builtin.actions, {}, i - 1)


def test_chained_start_reads_the_given_plan_not_the_builtin_one(easy1):
    """easy-1's built-in plan autotracks every joint all day; a plan that stops the port SARJ
    at 600 s leaves it parked at configuration 1, and open tracks read as autotracking."""
    from sacoplan.model.joints import JOINTS, A, P
    from sacoplan.plan.actions import Action
    from sacoplan.planners.chain import chained_start, close_open_tracks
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


def test_snap_seconds_rounds_to_the_nearest_second():
    """Engines' fractions are epsilons or the model's tenth-of-a-second offsets (docs/pddl.md,
    Time): every bound an action may touch is a whole second, so the nearest second it is."""
    from fractions import Fraction

    from sacoplan.planners.convert import snap_seconds

    assert snap_seconds(Fraction("0.0005")) == 0  # LPG's epsilon: not a second late
    assert snap_seconds(Fraction("8099.9998")) == 8100
    assert snap_seconds(Fraction("9000.2")) == 9000  # Aries, a tenth after a timed literal
    assert snap_seconds(Fraction("12.5")) == 12 and snap_seconds(Fraction("12.51")) == 13

def test_window_plan_past_the_window_end_is_rejected():
    from sacoplan.plan.actions import Action
    from sacoplan.planners.convert import outside_window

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
        plan_external(inst, "tamer", windows=True, timeout=ENGINE_TIMEOUT_S)
    sol = plan_external(inst, "tamer", windows=True, timeout=ENGINE_TIMEOUT_S, fallback=True,
                        builtin_actions=builtin.actions)
    assert sol.fallbacks == list(range(1, len(inst.configurations)))
    assert sol.report.valid and "built-in" in sol.label()


@pytest.mark.skipif("lpg" not in available_engines(), reason="up-lpg is not installed")
def test_a_window_the_engine_misses_goes_to_its_second_engine(monkeypatch, easy1):
    """aries-anytime's ``second`` is aries: a window the first finds no plan for is given to
    the second, and the solution says which windows it solved. (Stand-in: the first always
    times out; the second is LPG on the toy problem, relabelled.)"""
    from sacoplan.planners.engines import EngineResult
    from sacoplan.planners.run import plan_external

    assert ENGINES["aries-anytime"].second == "aries"
    _install_fake(monkeypatch, easy1)
    calls = []

    def fake(name, problem, timeout, **kw):
        calls.append(name)
        if name == "aries-anytime":
            return EngineResult(name, EngineStatus.TIMEOUT, seconds=timeout, message="killed")
        return dataclasses.replace(run_engine("lpg", problem, timeout), engine=name)

    monkeypatch.setattr("sacoplan.planners.attempt.run_engine", fake)
    monkeypatch.setattr("sacoplan.planners.windows.available_engines",
                        lambda: ["aries", "aries-anytime", "lpg"])
    inst, _ = easy1
    sol = plan_external(inst, "aries-anytime", windows=True, timeout=ENGINE_TIMEOUT_S)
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
                 "--timeout", str(ENGINE_TIMEOUT_S), "-o", str(out), "--quiet"]) == 0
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
                 "--timeout", str(ENGINE_TIMEOUT_S), "-o", str(out), "--quiet"])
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
    from sacoplan.planners.portfolio import plan_portfolio

    _install_fake(monkeypatch, easy1)
    inst, builtin = easy1
    engines = [e for e in ("tamer", "lpg") if e in INSTALLED]
    sol = plan_portfolio(inst, engines=engines, windows=True, timeout=ENGINE_TIMEOUT_S)
    assert sol.engine.startswith("portfolio:") and sol.report.valid
    _install_fake(monkeypatch, easy1, TOY_UNSOLVABLE)
    with pytest.raises(PlanningError, match="no engine found a valid plan"):
        plan_portfolio(inst, engines=engines, windows=True, timeout=3)


def test_the_worker_does_not_load_up_for_lpg():
    """The engine worker imports the registry, and with it every engine profile; for LPG
    (the binary on our text, its plan read back with ``profiles.lpg``) nothing of that may
    load UP or the compiler, so the worker starts fast (the profiles import them inside the
    transforms, which run in the parent or in a UP engine's worker)."""
    import subprocess

    code = ("import sys; import sacoplan.planners.engines.worker; "
            "from sacoplan.planners.engines.factory import ENGINES, adapter_for; "
            "adapter_for(ENGINES['lpg'].kind); "
            "from sacoplan.planners.engines.profiles.lpg import after_timed_literals; "
            "print(sorted(m for m in sys.modules if m.startswith('unified_planning') "
            "or m.startswith('sacoplan.pddl')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=ENGINE_TIMEOUT_S)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
