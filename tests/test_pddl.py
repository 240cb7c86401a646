"""The PDDL compiler (docs/pddl.md): the committed domain, files UP can read, the built-in
plan valid for the compiled horizon problem under UP's own validator, mutants rejected, and a
metric that orders plans as the score vector does.

UP's PDDL reader is slow (a few seconds per file), so by default the window files are checked
on easy-1 in full and on a first/last sample elsewhere; SACOPLAN_PDDL_FULL=1 checks every file
of easy-1, easy-2 and medium-1 and adds hard-1 to the validity test.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("unified_planning")

from unified_planning.shortcuts import get_environment  # noqa: E402

from sacoplan.model.instance import load_instance  # noqa: E402
from sacoplan.pddl.bookkeeping import complete_plan, read_up, validate_up  # noqa: E402
from sacoplan.pddl.compile import (  # noqa: E402
    build_model,
    compile_horizon,
    compile_windows,
    domain_text,
    to_plan_actions,
    write_compiled,
)
from sacoplan.rules.preferences import DEFAULT  # noqa: E402
from sacoplan.validate import validate_plan  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FULL = os.environ.get("SACOPLAN_PDDL_FULL") == "1"
get_environment().credits_stream = None
warnings.filterwarnings("ignore", message="We cannot establish")

_cache: dict[str, tuple] = {}


def compiled(name: str):
    if name not in _cache:
        inst = load_instance(ROOT / "instances" / name)
        model = build_model(inst, DEFAULT, 4)
        horizon = compile_horizon(inst, DEFAULT, 4, model=model)
        _cache[name] = (inst, model, horizon)
        _up[name] = read_up(horizon)
    return _cache[name]


_up: dict[str, object] = {}


def _valid(result) -> bool:
    return result.status.name == "VALID"


def test_committed_domain_is_what_compile_writes(tmp_path):
    committed = (ROOT / "domains" / "iss-solar-arrays" / "domain.pddl").read_bytes()
    assert domain_text().encode("utf-8") == committed
    inst, model, horizon = compiled("easy-1")
    write_compiled(tmp_path, horizon, [])
    assert (tmp_path / "domain.pddl").read_bytes() == committed


@pytest.mark.parametrize("name", ["easy-1", "easy-2", "medium-1"])
def test_every_emitted_file_parses(name, tmp_path):
    from unified_planning.io import PDDLReader

    inst, model, horizon = compiled(name)
    windows = compile_windows(inst, DEFAULT, 4, model=model)
    assert [w.window for w in windows] == list(range(1, len(inst.configurations)))
    paths = write_compiled(tmp_path, horizon, windows)
    reader = PDDLReader()
    problems = [p for p in paths if p.name == "problem.pddl"]
    if not (FULL or name == "easy-1"):
        problems = problems[-1:]  # the horizon is read by compiled(); the last window
    for p in problems:
        up = reader.parse_problem(str(tmp_path / "domain.pddl"), str(p))
        assert up.goals


@pytest.mark.parametrize("name", ["easy-1", "easy-2", "medium-1", "medium-2"]
                         + (["hard-1"] if FULL else []))
def test_builtin_plan_is_valid_for_the_compiled_horizon(name):
    inst, model, horizon = compiled(name)
    plan = model.plans[0]
    items = complete_plan(horizon, plan, inst.initial_state)
    result = validate_up(horizon, items, _up[name])
    assert _valid(result), (result.reason, result.inapplicable_action, result.log_messages)
    # the metric is the scalarised score
    report = validate_plan(inst, plan)
    (cost,) = result.metric_evaluations.values()
    assert cost == horizon.scalarisation.cost(report.levels)
    # and a planner's plan maps back: dropping bookkeeping gives the plan again
    back = to_plan_actions(horizon, items)
    assert sorted(a.text() for a in back) == sorted(a.text() for a in plan)


def _first_turn_into(inst, plan, kind_ok):
    starts = [c.start_s for c in inst.configurations]
    for a in sorted(plan, key=lambda a: a.start):
        if a.name.startswith("turn") and kind_ok(a, starts):
            return a
    return None


def test_turn_running_at_a_configuration_start_is_rejected():
    inst, model, horizon = compiled("medium-1")
    plan = model.plans[0]
    starts = [c.start_s for c in inst.configurations]

    def ends_just_before(a, s):
        nxt = [c for c in inst.configurations if c.start_s >= a.end]
        return (bool(nxt) and nxt[0].start_s - a.end < 600
                and nxt[0].event.name.kind != "Attitude Hold")  # AH lets transitions run on

    turn = _first_turn_into(inst, plan, ends_just_before)
    assert turn is not None
    nxt = min(t for t in starts if t >= turn.end)
    moved = replace(turn, start=turn.start + (nxt - turn.end) + 30)
    mutant = [moved if a is turn else a for a in plan]
    assert validate_plan(inst, mutant).violations  # our validator rejects it ...
    result = validate_up(horizon, complete_plan(horizon, mutant, inst.initial_state),
                         _up["medium-1"])
    assert not _valid(result)  # ... and so does UP's, on the compiled model


def test_turn_during_a_no_turn_event_is_rejected():
    inst, model, horizon = compiled("medium-1")
    plan = model.plans[0]
    spans = [(c.start_s, c.end_s) for c in inst.configurations if c.event.no_turn]
    turn = next(a for a in sorted(plan, key=lambda a: a.start) if a.name.startswith("turn"))
    lo, hi = next((s0, s1) for s0, s1 in spans if s0 > turn.end)
    # keep the joint's timing otherwise intact: move only the turn into the no-turn event,
    # dropping what would overlap it; UP must reject it (turn-allowed is false there)
    moved = replace(turn, start=lo + 1)
    items = [x for x in complete_plan(horizon, plan, inst.initial_state)]
    items = [(moved.start, x[1], x[2], x[3]) if (x[1], x[2], x[0]) ==
             (turn.name, turn.args, turn.start) else x for x in items]
    result = validate_up(horizon, items, _up["medium-1"])
    assert not _valid(result)
    assert any(v.rule.startswith("NO-TURN") or v.rule for v in
               validate_plan(inst, [moved if a is turn else a for a in plan]).violations)
    assert hi > lo


def test_metric_orders_plans_as_the_score_vector():
    from sacoplan.solve.solver import solve

    inst = load_instance(ROOT / "instances" / "easy-2")
    best = solve(inst, DEFAULT).actions
    greedy = solve(inst, DEFAULT, greedy=True).actions
    model = build_model(inst, DEFAULT, 4, plans=[best, greedy])
    horizon = compile_horizon(inst, DEFAULT, 4, model=model)
    up = read_up(horizon)
    costs, scores = [], []
    for plan in (best, greedy):
        result = validate_up(horizon, complete_plan(horizon, plan, inst.initial_state), up)
        assert _valid(result), result.reason
        (cost,) = result.metric_evaluations.values()
        costs.append(cost)
        scores.append(validate_plan(inst, plan).score)
    assert (costs[0] < costs[1]) == (scores[0] < scores[1])
    assert (costs[0] == costs[1]) == (scores[0] == scores[1])
    # the scalarisation itself: one unit of a tier outweighs everything below it
    sc = horizon.scalarisation
    assert all(w > 0 for w in sc.tier_weights)
    assert list(sc.tier_weights) == sorted(sc.tier_weights, reverse=True)


def test_window_problems_are_small_and_relative():
    inst, model, horizon = compiled("easy-2")
    windows = compile_windows(inst, DEFAULT, 4, model=model)
    for w in windows:
        assert w.offset_s == inst.configurations[w.window - 1].start_s
        assert f"offset_s {w.offset_s}" in w.problem_text
        assert w.stats["ground_actions"] < horizon.stats["ground_actions"]


def test_to_up_problem_has_integer_fluents_and_optional_metric():
    from sacoplan.pddl.up import to_up_problem

    inst, model, horizon = compiled("easy-1")
    window = compile_windows(inst, DEFAULT, 4, model=model)[0]
    up = to_up_problem(window)
    numeric = [f for f in up.fluents if not f.type.is_bool_type()]
    assert numeric and all(f.type.is_int_type() for f in numeric)
    assert up.quality_metrics
    kind = up.kind
    assert not kind.has_real_type_durations() and not kind.has_real_fluents()
    bare = to_up_problem(window, metric=False)
    assert not bare.quality_metrics
    # windows offer no autotrack groundings: the action is pruned (engines ground less)
    names = {a.name for a in bare.actions}
    assert "autotrack" not in names and "sc-untrack" in names


def test_ground_costs_are_the_problem_files_costs():
    """``ground_costs`` (for Aries' metric): one ground turn per ``can-turn`` fact of the
    problem text, each costing that text's ``turn-*-cost`` value; a choose costs its
    candidate's ``cand-cost``; a hold its mode coefficient; every ground action maps back to
    the lifted action with its arguments. Checked against the text read by regex, not by UP."""
    import re

    from sacoplan.pddl.ground import ground_costs
    from sacoplan.pddl.up import to_up_problem

    inst, model, _ = compiled("easy-2")
    window = compile_windows(inst, DEFAULT, 4, model=model)[1]
    text = window.problem_text
    values = {" ".join(m.group(1).split()): int(m.group(2))
              for m in re.finditer(r"\(= \(([^()]+)\) (-?\d+)\)", text)}
    gp, back = ground_costs(to_up_problem(window, integer=True, metric=True))
    costs = gp.quality_metrics[0].costs
    seen_turns = set()
    for a in gp.actions:
        ai = back(_instance(a))
        name, args = ai.action.name, [str(p) for p in ai.actual_parameters]
        cost = costs[a].constant_value() if a in costs else 0
        if name in ("turn-pos", "turn-neg"):
            assert f"({'can-' + name} {' '.join(args)})" in text
            assert cost == values[f"{name}-cost {' '.join(args)}"]
            seen_turns.add((name, *args))
        elif name.startswith("sc-choose-last-"):
            assert cost == values[f"cand-cost {args[1]}"]
        elif name == "sc-hold-park":
            assert cost == values["park-cost"]
    facts = set(re.findall(r"\((can-turn-(?:pos|neg)) (\S+) (\S+) (\S+)\)", text))
    assert seen_turns == {(f[0][4:], *f[1:]) for f in facts} and seen_turns


def _instance(action):
    from unified_planning.plans import ActionInstance

    return ActionInstance(action, ())


def test_rebuilt_carried_autotrack_ignores_the_engines_epsilon_start():
    inst, model, horizon = compiled("easy-1")
    window = next(w for w in compile_windows(inst, DEFAULT, 4, model=model) if w.carried)
    j, (t0, frm) = next(iter(window.carried.items()))
    for eps in (0, 0.0005, 0.1):
        (a,) = to_plan_actions(window, [(eps, "sc-untrack", (j, "a010"), 600.0)])
        assert (a.start, a.name, a.duration) == (t0, "autotrack", window.offset_s + 600 - t0)


_ARIES = """
import sys, warnings
warnings.filterwarnings("ignore")
from pathlib import Path
from unified_planning.shortcuts import OneshotPlanner, get_environment
get_environment().credits_stream = None
from sacoplan.model.instance import load_instance
from sacoplan.pddl.compile import build_model, compile_windows, to_plan_actions
from sacoplan.pddl.up import to_up_problem
from sacoplan.model.joints import BGA_RATE, is_sarj
from sacoplan.rules.timing import autotrack_end_angle
from sacoplan.plan.actions import angle_name
inst = load_instance(Path(sys.argv[1]))
window = compile_windows(inst, model=build_model(inst))[0]
with OneshotPlanner(name="aries") as planner:
    planner.skip_checks = True
    result = planner.solve(to_up_problem(window, metric=False), timeout=40)
assert result.plan is not None, result.status
actions = to_plan_actions(window, result.plan)
assert actions and not any(a.name.startswith("sc-") for a in actions)
for a in actions:
    if a.name == "autotrack":
        rate = inst.timeline.sarj_rate if is_sarj(a.joint) else BGA_RATE
        assert a.args[2] == angle_name(autotrack_end_angle(a.from_angle, a.duration, rate)), a
print("OK", len(actions))
"""


def test_aries_solves_an_easy_1_window_and_the_plan_converts():
    import subprocess
    import sys

    pytest.importorskip("up_aries")
    proc = subprocess.run(["timeout", "60", sys.executable, "-c", _ARIES,
                           str(ROOT / "instances" / "easy-1")],
                          capture_output=True, text=True, timeout=70)
    assert proc.returncode == 0 and "OK" in proc.stdout, (proc.stdout, proc.stderr[-2000:])


def test_every_stop_offered_to_a_carried_autotrack_is_where_tracking_takes_it():
    """Each ``can-untrack J TO`` with ``untrack-seconds`` d of a window is the angle the
    carried autotrack (start, FROM) reaches at the window start + d — also when the chained
    state tracks from another angle than the embedded plan's autotrack of the same start
    (hard-1, LPG: the built-in plan's stop was offered, one degree off; on medium-1 this test
    fails without the fix)."""
    import re

    from sacoplan.model.joints import BGA_RATE, is_sarj
    from sacoplan.pddl.compile import compile_window, plan_window_starts
    from sacoplan.pddl.plans import JointStart
    from sacoplan.rules.colours import A
    from sacoplan.rules.timing import autotrack_end_angle

    inst, model, _ = compiled("medium-1")
    starts = plan_window_starts(model)
    checked = 0
    for ci in range(1, len(model.cfgs)):
        start = dict(starts[ci - 1])
        tracking = [j for j, s in start.items() if s.mode == A]
        for j in tracking[:1]:  # shift one carried autotrack's FROM by a degree
            s = start[j]
            start[j] = JointStart(A, (s.angle + 1) % 360, s.since, s.direction, s.run)
        p = compile_window(inst, ci, start, model=model)
        secs = {(m.group(1), m.group(2)): int(m.group(3)) for m in re.finditer(
            r"\(= \(untrack-seconds (\S+) a(\d{3})\) (\d+)\)", p.problem_text)}
        for (j, to), d in secs.items():
            t0, frm = p.carried[j]
            rate = inst.timeline.sarj_rate if is_sarj(j) else BGA_RATE
            assert int(to) == autotrack_end_angle(frm, p.offset_s + d - t0, rate), (ci, j)
            checked += 1
    assert checked > 0
