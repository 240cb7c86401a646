"""``sacoplan solve --planner NAME`` on a bundled instance with the real PDDL compiler
(``sacoplan.pddl``). tests/planners/test_planners.py
covers the same paths with a stand-in compiler.

Engines that stop by themselves get a generous per-window timeout (``WINDOW_TIMEOUT_S``, a
ceiling), and the anytime engine is stopped after its first plan, not after some seconds, so
that a slow, loaded machine passes too."""

from __future__ import annotations

import pytest
from support import INSTANCES

from sacoplan.cli import main
from sacoplan.planners.engines import EngineResult, EngineStatus, available_engines

# a ceiling per window (LPG solves one in about 0.3 s, Aries in a few seconds, when idle)
WINDOW_TIMEOUT_S = 300


@pytest.mark.skipif("tamer" not in available_engines(), reason="up-tamer is not installed")
def test_tamer_windows_plan_is_valid(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "tamer", "--windows",
                 "--timeout", str(WINDOW_TIMEOUT_S), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "window" in err and "tamer" in err  # progress says which window/engine runs
    assert main(["validate", str(INSTANCES / "easy-1"), str(out / "plan.pddl")]) == 0


@pytest.mark.parametrize("engine", ["tamer", "aries", "lpg"])
def test_val_accepts_every_window_plan_of_a_chained_engine(engine):
    """Each window plan, as the engine gave it (bookkeeping included), is a valid plan of the
    problem it was given under PDDL 2.1's semantics (VAL), and the stitched plan is valid
    under our validator (plan_external checks it)."""
    from sacoplan.instance import load_instance
    from sacoplan.pddl.val import val_binary, validate_plan_text
    from sacoplan.planners import plan_external

    if engine not in available_engines() or val_binary() is None:
        pytest.skip(f"{engine} or VAL is not installed")
    inst = load_instance(INSTANCES / "easy-1")
    sol = plan_external(inst, engine, windows=True, timeout=WINDOW_TIMEOUT_S)
    assert len(sol.windows) == len(inst.configurations) - 1
    for w in sol.windows:
        r = validate_plan_text(w.problem.domain_text, w.problem.problem_text,
                               "\n".join(w.result.plan_lines) + "\n")
        assert r.ok, (w.name, r.problems(), w.result.plan_lines)


def test_engine_failure_exits_1_and_writes_nothing(tmp_path, monkeypatch, capsys):
    def timed_out(name, problem, timeout, **kw):
        return EngineResult(name, EngineStatus.TIMEOUT, seconds=timeout,
                            message="killed at the timeout")

    monkeypatch.setattr("sacoplan.planners.attempt.run_engine", timed_out)
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "aries", "--windows",
                 "--timeout", "5", "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert "timeout" in err and "nothing written" in err
    assert not (out / "plan.pddl").exists()


@pytest.mark.skipif("lpg" not in available_engines(), reason="up-lpg is not installed")
def test_lpg_windows_are_chained_and_the_plan_is_valid(tmp_path, capsys):
    """LPG on easy-1 window by window: each window from LPG's own previous state (LPG picks
    other candidates than the built-in solver), epsilon times snapped, the stitched plan
    valid."""
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / "easy-1"), "--planner", "lpg", "--windows",
                 "--timeout", str(WINDOW_TIMEOUT_S), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "solved in order, each from the engine's own state" in err
    assert main(["validate", str(INSTANCES / "easy-1"), str(out / "plan.pddl")]) == 0


@pytest.mark.skipif("lpg" not in available_engines(), reason="up-lpg is not installed")
@pytest.mark.parametrize("name", ["medium-1", "medium-2"])
def test_lpg_chains_through_no_turn_events_on_medium(name, tmp_path, capsys):
    """Before the look-ahead goals, LPG's chain stopped at medium-1 window 9 (its docking
    state forced a turn during the Docking) and medium-2 window 8 or 14; before track-allowed
    its stitched medium-1 plan broke AUTOTRACK-START; before sc-choose-last LPG's medium-2
    BGA turns overran window 14. Now every window is solved and the stitched plan is valid
    under our validator."""
    out = tmp_path / "out"
    code = main(["solve", str(INSTANCES / name), "--planner", "lpg", "--windows",
                 "--timeout", str(WINDOW_TIMEOUT_S), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert main(["validate", str(INSTANCES / name), str(out / "plan.pddl")]) == 0


# Aries' search on the grounded window is not deterministic: measured on a loaded 2-core
# machine, 1 run in 5 found no plan for easy-1 window 1 within 60 s (the others in 3-8 s),
# before this refactor and after it alike. So: a few tries, each stopped at its first plan.
ANYTIME_TRIES = 3
ANYTIME_TRY_S = 120


@pytest.mark.skipif("aries" not in available_engines(), reason="up-aries is not installed")
def test_aries_anytime_keeps_its_best_plan_at_the_hard_kill():
    """aries-anytime (grounded problem, constant action costs) writes each plan as it comes,
    so the hard kill leaves the best one so far, read back as solved; it converts to actions
    inside the window. The kill comes when the first plan is written (``until_first_plan``),
    not after a number of seconds: a busy machine once found no plan in 12 s."""
    from sacoplan.planners.convert import convert, outside_window
    from sacoplan.planners.engines import run_engine

    inst, problem = _easy1_window1()
    tries = []
    for _ in range(ANYTIME_TRIES):
        res = run_engine("aries-anytime", problem, timeout=ANYTIME_TRY_S, until_first_plan=True)
        tries.append(res.describe())
        if res.solved:
            break
    assert res.solved, tries
    assert "best plan at its first plan" in res.message  # killed, the plan read back
    actions = convert(problem, res.plan_lines)
    assert outside_window(actions, 0, inst.configurations[1].start_s) == ""


def _easy1_window1():
    """easy-1 and its window 1, compiled from the initial state (as a chain starts)."""
    from sacoplan.instance import load_instance
    from sacoplan.pddl import build_model, compile_window
    from sacoplan.planners.chain import chained_start

    inst = load_instance(INSTANCES / "easy-1")
    model = build_model(inst)
    return inst, compile_window(inst, 1, chained_start(inst, model, [], {}, 0), model=model)


@pytest.mark.skipif("aries" not in available_engines(), reason="up-aries is not installed")
def test_aries_solves_a_compiled_window_through_the_integer_problem():
    """Aries reads the engines' reading without the metric (the plain reading has real
    fluents and fluent action costs, both rejected), grounded in the worker; window 1 of
    easy-1 is solved and its plan, mapped back to the lifted actions, converts to actions
    inside the window."""
    from sacoplan.planners.attempt import solve_problem
    from sacoplan.planners.convert import outside_window
    from sacoplan.planners.engines import ENGINES, Reading
    from sacoplan.planners.engines.profiles.ground import GroundCosts

    assert ENGINES["aries"].reading == Reading(metric=False, transforms=(GroundCosts(),))
    inst, problem = _easy1_window1()
    out = solve_problem("aries", problem, timeout=WINDOW_TIMEOUT_S)
    assert out.solved, out.error
    assert outside_window(out.actions, 0, inst.configurations[1].start_s) == ""


@pytest.mark.parametrize("engine,name", [("lpg", "easy-1"), ("aries", "easy-1"),
                                         ("aries", "easy-2"), ("kairos", "easy-1"),
                                         ("kairos", "easy-2")])
def test_engines_solve_a_horizon_as_one_problem_val_accepts(engine, name):
    """The whole horizon as one problem (no windows): the plan as the engine gave it is valid
    under PDDL 2.1's semantics (VAL) for the problem text we write, and the stitched plan under
    our validator. LPG crashed here until its copy of the problem added back the timed
    literals it cannot count (``profiles.lpg``) and spans lost their arity-4 fact; it finds no
    plan for easy-2's horizon (docs/planners.md, open issue 3). Kairos plans the quiet copy
    (``profiles.kairos``); VAL judges its plan against the written problem."""
    from sacoplan.instance import load_instance
    from sacoplan.pddl.val import val_binary, validate_plan_text
    from sacoplan.planners import plan_external

    if engine not in available_engines() or val_binary() is None:
        pytest.skip(f"{engine} or VAL is not installed")
    inst = load_instance(INSTANCES / name)
    sol = plan_external(inst, engine, windows=False, timeout=WINDOW_TIMEOUT_S)
    assert sol.report.valid, sol.report.violations[:3]
    (w,) = sol.windows
    r = validate_plan_text(w.problem.domain_text, w.problem.problem_text,
                           "\n".join(w.result.plan_lines) + "\n")
    assert r.ok, (r.problems(), w.result.plan_lines)


@pytest.mark.skipif("tempest" not in available_engines(), reason="up-tempest is not installed")
def test_tempest_by_name_solves_a_small_window_and_val_accepts_it():
    """TemPEST, registered by its profile (up-tempest names no engine), on the grounded
    reading of easy-1's window 2 (the reboost: 24 ground actions); a ceiling, not a speed
    test (3 s when idle)."""
    from sacoplan.instance import load_instance
    from sacoplan.pddl import build_model, compile_windows
    from sacoplan.pddl.val import validate_plan_text
    from sacoplan.planners.engines import run_engine
    from sacoplan.rules.preferences import DEFAULT

    inst = load_instance(INSTANCES / "easy-1")
    window = compile_windows(inst, DEFAULT, 1, model=build_model(inst, DEFAULT, 1))[1]
    res = run_engine("tempest", window, WINDOW_TIMEOUT_S)
    assert res.solved, res.describe()
    r = validate_plan_text(window.domain_text, window.problem_text,
                           "\n".join(res.plan_lines) + "\n")
    assert r.ok, r.problems()
