"""TAMER's engine profile on the windows it used to fail (issue 9, item 3): the narrowed copy
of a window problem (``profiles.tamer.narrow``) is a sub-problem of the written one that still
reaches every target, its search guide (``profiles.tamer.guide``) counts a turn as progress
only toward the chosen candidate, and TAMER solves those windows with plans VAL accepts for the
written problem."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from sacoplan.instance import load_instance
from sacoplan.pddl import build_model, compile_window
from sacoplan.pddl.candidates import plan_window_starts
from sacoplan.planners.engines.profiles.reading import to_up_problem
from sacoplan.planners.engines.profiles.tamer.closed_end import ClosedEnd
from sacoplan.planners.engines.profiles.tamer.narrow import narrow_window
from sacoplan.rules.preferences import DEFAULT

INSTANCES = Path(__file__).resolve().parents[2] / "instances"


def closed(problem):
    """TAMER's reading of a window before the narrowing: no metric, ``ClosedEnd``."""
    return ClosedEnd().compile(to_up_problem(problem, metric=False)).problem


# generous: TAMER took 1.6–6 s of CPU on these windows (docs/planners.md); the limit only
# stops a run that has lost its way
TIMEOUT_S = 300
# (instance, window): medium-2 window 1 had no plan in TAMER's closed reading (the stop at the
# window's end did not fit), medium-1 window 7 none within 90 s of CPU (both ways round),
# medium-2 window 12 none in 300 s without the guide (turns toward the other candidate)
HARD = [("medium-2", 1), ("medium-1", 7), ("medium-2", 12)]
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
    before = closed(problem)
    after = closed(problem)
    took = narrow_window(after)
    # the guide's markers are the only additions, and no condition reads them
    from sacoplan.planners.engines.profiles.tamer.narrow import HEADING, PAST

    marks = {(t, f, v) for t, f, v in timed(after) if f.startswith(PAST)}
    assert facts(after) <= facts(before) and timed(after) - marks <= timed(before)
    assert {f for _, f, _ in marks} == {f.replace("stop-open", PAST) for _, f, v in
                                        timed(after) if f.startswith("stop-open")}
    read = {fx.fluent().name for a in after.actions for cs in a.conditions.values()
            for c in cs for fx in after.environment.free_vars_extractor.get(c)}
    assert after.has_fluent(HEADING) and not read & {HEADING, PAST}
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


def test_guide_counts_a_turn_toward_the_chosen_candidate_and_ends_at_the_closed_window():
    """medium-2 window 12 (the port side chooses between BGA angles a248 and a188 for bga-p1):
    a turn heading to the chosen candidate's angle is progress, one heading to the other's is
    not; choosing a candidate and its joint's arrival are progress too; once the window is
    closed a joint that is not where its candidate wants it is a dead end (None), and a state
    where every goal is held is 0."""
    from unified_planning.model import UPState

    from sacoplan.planners.engines.profiles.tamer.guide import window_guide
    from sacoplan.planners.engines.profiles.tamer.narrow import HEADING

    pb = closed(window("medium-2", 12))
    narrow_window(pb)
    em = pb.environment.expression_manager
    fl, ob = pb.fluent, pb.object
    guide = window_guide(pb)
    init = dict(pb.initial_values)
    fp0 = {str(k.arg(1)): str(k.arg(2)) for k, v in init.items()
           if v.is_true() and k.fluent().name == "cand-park" and str(k.arg(0)) == "k012p0"}
    fp1 = {str(k.arg(1)): str(k.arg(2)) for k, v in init.items()
           if v.is_true() and k.fluent().name == "cand-park" and str(k.arg(0)) == "k012p1"}
    assert fp0["bga-p1"] != fp1["bga-p1"]

    def h(**changes) -> int | None:  # noqa: ANN003
        vals = dict(init)
        for key, v in changes.items():
            name, *args = key.split("__")
            vals[fl(name.replace("_", "-"))(*(ob(a.replace("_", "-")) for a in args))] = (
                em.TRUE() if v else em.FALSE())
        return guide(UPState(vals, pb))

    start = h()
    chosen = h(chosen__k012p0=True)
    assert start is not None and chosen is not None and chosen < start
    p1 = "bga_p1"
    turning = {"chosen__k012p0": True, f"turning_neg__{p1}": True,
               f"idle_turn__{p1}": False}
    toward = h(**turning, **{f"{HEADING.replace('-', '_')}__{p1}__{fp0['bga-p1']}": True})
    away = h(**turning, **{f"{HEADING.replace('-', '_')}__{p1}__{fp1['bga-p1']}": True})
    assert toward is not None and away is not None and toward < chosen < away
    arrived = h(chosen__k012p0=True, **{f"parked__{p1}__a290": False,
                                         f"parked__{p1}__{fp0['bga-p1']}": True})
    assert arrived is not None and arrived < toward
    assert h(chosen__k012p0=True, window_open=False) is None
    every = {f"held__{str(g.arg(0)).replace('-', '_')}__c012": True for g in pb.goals}
    assert h(window_open=False, **every) == 0


def test_guide_calls_a_carried_autotrack_whose_stops_have_passed_a_dead_end():
    """medium-1 window 1: every joint carries an autotrack and stops at a timed instant. A
    joint whose stop toward its candidate's angle has passed (``sc-stop-past``, made by the
    timed literal that closes the stop) can never stop there: None; before that it is a step
    from its target."""
    from unified_planning.model import UPState

    from sacoplan.planners.engines.profiles.tamer.guide import window_guide
    from sacoplan.planners.engines.profiles.tamer.narrow import PAST

    pb = closed(window("medium-1", 1))
    narrow_window(pb)
    em = pb.environment.expression_manager
    guide = window_guide(pb)
    init = dict(pb.initial_values)
    carried = [str(k.arg(0)) for k, v in init.items()
               if v.is_true() and k.fluent().name == "carry"]
    wants = {(str(k.arg(0)), str(k.arg(1))): str(k.arg(2)) for k, v in init.items()
             if v.is_true() and k.fluent().name == "cand-park"}
    (k, j), a = next(((k, j), a) for (k, j), a in sorted(wants.items())
                     if j in carried and a in stops(pb).get(j, ()))
    chosen = pb.fluent("chosen")(pb.object(k))
    live = guide(UPState({**init, chosen: em.TRUE()}, pb))
    gone = guide(UPState({**init, chosen: em.TRUE(),
                          pb.fluent(PAST)(pb.object(j), pb.object(a)): em.TRUE()}, pb))
    assert live is not None and gone is None


def test_chain_from_a_late_window_takes_the_windows_before_it_from_the_built_in_plan():
    """``plan_external(first_window=N)`` (the benchmark's ``--from-window``): windows before N
    are the built-in plan's (fallbacks, not counted as solved), TAMER chains from the state
    they leave, and the stitched plan is valid; without a built-in plan it is refused."""
    from sacoplan.errors import PlanningError
    from sacoplan.planners import available_engines, plan_external
    from sacoplan.solve.solver import solve

    if "tamer" not in available_engines():
        pytest.skip("up-tamer is not installed")
    inst = load_instance(INSTANCES / "easy-1")
    last = len(inst.configurations) - 1
    builtin = solve(inst, DEFAULT)
    sol = plan_external(inst, "tamer", DEFAULT, windows=True, timeout=TIMEOUT_S,
                        builtin_actions=builtin.actions, first_window=last)
    assert sol.fallbacks == list(range(1, last))
    assert sol.windows_solved == 1 and not sol.report.violations
    with pytest.raises(PlanningError, match="built-in plan"):
        plan_external(inst, "tamer", DEFAULT, windows=True, timeout=TIMEOUT_S,
                      first_window=last)


def test_guide_counts_a_turn_toward_a_lock_target_as_progress():
    """medium-2 window 10: the port SARJ's candidate locks it at an angle it is not at. A turn
    heading there is closer than one heading elsewhere, and being parked there (the lock still
    to come) closer again (hard-1 window 42: TAMER found no plan in 60 s while every way
    to a lock target looked alike; 1.2 s since)."""
    from unified_planning.model import UPState

    from sacoplan.planners.engines.profiles.tamer.guide import window_guide
    from sacoplan.planners.engines.profiles.tamer.narrow import HEADING

    pb = closed(window("medium-2", 10))
    narrow_window(pb)
    em = pb.environment.expression_manager
    guide = window_guide(pb)
    init = dict(pb.initial_values)
    k, j, a = next(tuple(map(str, f.args)) for f, v in init.items()
                   if v.is_true() and f.fluent().name == "cand-lock-req"
                   and str(f.arg(1)) == "sarj-port")
    other = next(str(o) for o in pb.all_objects if o.type.name == "angle" and str(o) != a)
    fl, ob = pb.fluent, pb.object
    base = {**init, fl("chosen")(ob(k)): em.TRUE(), fl("tracking")(ob(j)): em.FALSE(),
            fl("carry")(ob(j)): em.FALSE(), fl("parked")(ob(j), ob(other)): em.TRUE(),
            fl("may-turn")(ob(j)): em.TRUE()}
    turning = {**base, fl("turning-neg")(ob(j)): em.TRUE(), fl("idle-turn")(ob(j)): em.FALSE(),
               fl("dir-neg")(ob(j)): em.TRUE()}
    toward = guide(UPState({**turning, fl(HEADING)(ob(j), ob(a)): em.TRUE()}, pb))
    away = guide(UPState({**turning, fl(HEADING)(ob(j), ob(other)): em.TRUE()}, pb))
    there = guide(UPState({**base, fl("parked")(ob(j), ob(other)): em.FALSE(),
                           fl("parked")(ob(j), ob(a)): em.TRUE()}, pb))
    assert None not in (toward, away, there) and there < toward < away
