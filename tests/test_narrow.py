"""TAMER's engine profile on the windows it used to fail (issue 9, item 3): the narrowed copy
of a window problem (``pddl.narrow``) is a sub-problem of the written one that still reaches
every target, and TAMER solves those windows with plans VAL accepts for the written problem."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from sacoplan.instance import load_instance
from sacoplan.pddl import build_model, compile_window
from sacoplan.pddl.candidates import plan_window_starts
from sacoplan.pddl.narrow import narrow_window
from sacoplan.pddl.up import to_up_problem
from sacoplan.rules.preferences import DEFAULT

INSTANCES = Path(__file__).resolve().parents[1] / "instances"
# generous: TAMER took 1.6–4.6 s of CPU on these windows (docs/planners.md); the limit only
# stops a run that has lost its way
TIMEOUT_S = 300
# (instance, window): medium-2 window 1 had no plan in TAMER's closed reading (the stop at the
# window's end did not fit), medium-1 window 7 none within 90 s of CPU (both ways round)
HARD = [("medium-2", 1), ("medium-1", 7)]
_cache: dict[tuple[str, int], object] = {}


def window(name: str, index: int):  # noqa: ANN201
    """Window ``index`` of ``name`` from the built-in plan's state, with TAMER's k."""
    from sacoplan.planners.engines.factory import ENGINES

    if (name, index) not in _cache:
        inst = load_instance(INSTANCES / name)
        k = ENGINES["tamer"].candidates
        model = build_model(inst, DEFAULT, k)
        start = plan_window_starts(model, 0)[index - 1]
        _cache[(name, index)] = compile_window(inst, index, start, DEFAULT, k, model=model)
    return _cache[(name, index)]


def facts(pb) -> set[str]:  # noqa: ANN001
    return {str(k) for k, v in pb.explicit_initial_values.items() if v.is_true()}


def timed(pb) -> set[tuple]:  # noqa: ANN001
    return {(Fraction(t.delay), str(e.fluent), str(e.value))
            for t, es in pb.timed_effects.items() for e in es}


def turns(fs: set[str]) -> dict[tuple[str, str, str], set[str]]:
    out: dict[tuple[str, str, str], set[str]] = {}
    for f in fs:
        if f.startswith("can-turn-"):
            sign, rest = f[len("can-turn-"):].split("(", 1)
            j, a, b = (x.strip() for x in rest.rstrip(")").split(","))
            out.setdefault((j, a, b), set()).add(sign)
    return out


def seconds(pb) -> dict[tuple[str, ...], int]:  # noqa: ANN001
    return {(k.fluent().name[5:8], *(str(a) for a in k.args)): v.constant_value()
            for k, v in pb.explicit_initial_values.items()
            if k.fluent().name in ("turn-pos-seconds", "turn-neg-seconds")}


def stops(pb) -> dict[str, set[str]]:  # noqa: ANN001
    out: dict[str, set[str]] = {}
    for _, f, v in timed(pb):
        if f.startswith("stop-open") and v == "true":
            j, a = (x.strip() for x in f[len("stop-open("):].rstrip(")").split(","))
            out.setdefault(j, set()).add(a)
    return out


def targets(pb) -> dict[str, set[str]]:  # noqa: ANN001
    """Joint -> the angles a candidate of the window wants it at."""
    out: dict[str, set[str]] = {}
    for k, v in pb.explicit_initial_values.items():
        if v.is_true() and k.fluent().name in ("cand-park", "cand-lock-free", "cand-lock-req"):
            out.setdefault(str(k.arg(1)), set()).add(str(k.arg(2)))
    return out


def ways(pb, j: str, b: str) -> set[str]:  # noqa: ANN001
    """The stops of ``j`` from which target ``b`` is reached (at it, or one turn away)."""
    tr = turns(facts(pb))
    return {a for a in stops(pb).get(j, ()) if a == b or (j, a, b) in tr}


@pytest.mark.parametrize("name,index", HARD)
def test_narrowed_window_is_a_sub_problem_that_reaches_every_target(name, index):
    """Only options are taken away (facts and timed literals of the narrowed copy are the
    written one's); of two turns between the same angles the longer one goes; a carried
    autotrack keeps one stop per target, and every target reachable before still is."""
    problem = window(name, index)
    before = to_up_problem(problem, metric=False, closed_end=True)
    after = to_up_problem(problem, metric=False, closed_end=True)
    took = narrow_window(after)
    assert facts(after) <= facts(before) and timed(after) <= timed(before)
    assert took.turns > 0
    secs = seconds(before)
    tb, ta = turns(facts(before)), turns(facts(after))
    assert sum(len(v) for v in tb.values()) - sum(len(v) for v in ta.values()) == took.turns
    for key, signs in ta.items():
        if len(tb[key]) == 2 and secs[("pos", *key)] != secs[("neg", *key)]:
            assert signs == {min(tb[key], key=lambda s: secs[(s, *key)])}, key
    # medium-1 window 7 offers turns both ways round, medium-2 window 1 stops both ways
    assert any(len(v) == 2 for v in tb.values()) or took.stops > 0
    sb, sa = stops(before), stops(after)
    assert sum(map(len, sb.values())) - sum(map(len, sa.values())) == took.stops
    for j in sb:
        for b in targets(before).get(j, ()):
            if ways(before, j, b):
                assert len(ways(after, j, b)) == 1, (j, b)
        assert sa.get(j), j
    # TAMER started a lock inside the stop that parks its joint: over-all conditions on facts
    # actions change are asked at the start too (a turn's parked, idle-track, may-turn)
    import unified_planning.model as m

    during, start = m.OpenTimeInterval(m.StartTiming(), m.EndTiming()), m.TimePointInterval(
        m.StartTiming())
    turn = after.action("turn-neg")
    for c in ("parked(j, from)", "idle-track(j)", "may-turn(j)"):
        assert c in map(str, turn.conditions[during]) and c in map(str, turn.conditions[start])
    assert "turn-allowed" not in map(str, turn.conditions[start])  # a timed literal's fact
    assert took.conditions > 0


@pytest.mark.parametrize("name,index", HARD)
def test_tamer_solves_the_windows_it_used_to_fail_val_accepts(name, index):
    """TAMER (its engine profile: closed, narrowed copy) solves the window; VAL accepts the
    plan, bookkeeping included, against the *written* window problem, and the plan fits the
    window (the chain's check)."""
    from sacoplan.pddl.val import val_binary, validate_plan_text
    from sacoplan.planners import available_engines
    from sacoplan.planners.attempt import solve_in_window

    if "tamer" not in available_engines() or val_binary() is None:
        pytest.skip("up-tamer or VAL is not installed")
    problem = window(name, index)
    lo = int(problem.offset_s)
    out = solve_in_window("tamer", problem, lo, lo + int(problem.end_s), TIMEOUT_S)
    assert out.solved, out.error
    r = validate_plan_text(problem.domain_text, problem.problem_text,
                           "\n".join(out.result.plan_lines) + "\n")
    assert r.ok, (r.problems(), out.result.plan_lines)
