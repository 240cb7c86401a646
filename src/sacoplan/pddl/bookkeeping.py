"""Complete a RULINGS §8 plan with the ``sc-`` bookkeeping actions of the compiled model, and
turn it into a UP ``TimeTriggeredPlan``.

This is the inverse of ``to_plan_actions`` for the horizon problem: the validator's plans
(the built-in solver's, hand-written ones) carry no bookkeeping, and UP's validator needs the
whole plan. Each bookkeeping action is placed where the model needs it (docs/pddl.md): the
choose and the holds at every configuration start, a direction change at the start of the turn
that makes it, the SARJ/BGA phase switch at the first BGA turn of a transition, the settling
of a lone lock just after the configuration that judged it.
"""

from __future__ import annotations

import bisect
from fractions import Fraction

from sacoplan.model.joints import JOINTS, is_sarj
from sacoplan.pddl.compile import CompiledProblem
from sacoplan.pddl.domain import SIDE_JOINTS
from sacoplan.pddl.plans import histories, lock_runs
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules.colours import A, K
from sacoplan.rules.timing import distance

Item = tuple[Fraction, str, tuple[str, ...], Fraction]


def complete_plan(problem: CompiledProblem, actions: list[Action], initial: dict
                  ) -> list[Item]:
    """The horizon problem's plan: ``actions`` plus bookkeeping. A configuration whose state
    is not one of the problem's candidates gets no choose/holds, so UP rejects the plan (its
    goals are not reached) — as it should."""
    if problem.is_window:
        raise ValueError("complete_plan handles the horizon problem")
    items: list[Item] = [(Fraction(a.start), a.name, a.args, Fraction(a.duration))
                         for a in actions]
    hist = histories(actions, initial)
    cfgs = sorted(problem.config_starts)
    starts = [problem.config_starts[c] for c in cfgs]
    states = []
    required = []
    chosen = []
    for ci, t in zip(cfgs, starts, strict=True):
        row = {j: hist[j].rest_at(t).target for j in JOINTS}
        states.append(row)
        req: dict[str, bool] = {}
        picks = {}
        for side, joints in SIDE_JOINTS.items():
            tg = tuple(row[j] for j in joints)
            match = next((c for c in problem.candidates[(side, ci)] if c.targets == tg), None)
            picks[side] = match
            if match is not None:
                req.update(match.required)
        required.append(req)
        chosen.append(picks)
    runs = lock_runs(states, required, hist, starts)
    for i, (ci, t) in enumerate(zip(cfgs, starts, strict=True)):
        cname = f"c{ci:03d}"
        for side, joints in SIDE_JOINTS.items():
            cand = chosen[i][side]
            if cand is None:
                continue
            items.append((Fraction(t), f"sc-choose-{side}", (cname, cand.name), Fraction(1)))
            for j, (m, a) in zip(joints, cand.targets, strict=True):
                if m == A:
                    items.append((Fraction(t), "sc-hold-track", (j, cname, cand.name),
                                  Fraction(1)))
                elif m == K:
                    run = runs[i][j]
                    req = "-req" if cand.required[j] else ""
                    items.append((Fraction(t), f"sc-hold-lock{req}-{run}",
                                  (j, cname, cand.name, angle_name(a)), Fraction(1)))  # type: ignore
                    becomes_lone = run == "new" and not cand.required[j]
                    continued = i + 1 < len(cfgs) and runs[i + 1].get(j) not in (None, "new")
                    if becomes_lone and not continued:
                        nxt = [x.start for x in hist[j].actions if x.start >= t + 1]
                        at = Fraction(2 * t + 3, 2)
                        if nxt and nxt[0] <= at:
                            at = (Fraction(t + 1) + nxt[0]) / 2
                        items.append((at, "sc-lone-lock", (j,), Fraction(1)))
                else:
                    items.append((Fraction(t), "sc-hold-park",
                                  (j, cname, cand.name, angle_name(a)), Fraction(1)))  # type: ignore
    # directions
    for j in JOINTS:
        h = hist[j]
        d = 1 if h.init_mode == A else 0
        cur = h.init_angle
        for a in h.actions:
            if a.name == "autotrack":
                d, cur = 1, a.to_angle
            elif a.name in ("turn-pos", "turn-neg"):
                want = 1 if a.name == "turn-pos" else -1
                sign = "pos" if want == 1 else "neg"
                if distance(cur, a.to_angle, want == 1) or True:
                    if d == 0:
                        items.append((Fraction(a.start), f"sc-first-{sign}", (j,), Fraction(1)))
                    elif d != want:
                        items.append((Fraction(a.start), f"sc-reverse-{sign}", (j,),
                                      Fraction(1)))
                    d = want
                cur = a.to_angle
    # autotrack durations: a grounding used again with another duration (whole revolutions
    # apart) is switched just before, 1 s ahead of its start
    current = dict(problem.autotrack_initial)
    for a in sorted((x for x in actions if x.name == "autotrack"), key=lambda x: x.start):
        key = (a.args[0], a.args[1], a.args[2])
        span = problem.autotrack_spans.get(key, {}).get(a.duration)
        if current.get(key) != a.duration and span is not None:
            items.append((Fraction(a.start - 1), "sc-autotrack-span", (span, *key),
                          Fraction(1)))
            current[key] = a.duration
    # SARJ-before-BGA phase switches
    first_bga: dict[tuple[str, int], int] = {}
    for a in actions:
        if a.name in ("turn-pos", "turn-neg") and a.duration > 0 and not is_sarj(a.args[0]):
            side = "port" if a.args[0] in SIDE_JOINTS["port"] else "stbd"
            key = (side, bisect.bisect_right(starts, a.start))
            first_bga[key] = min(first_bga.get(key, a.start), a.start)
    for (side, _), s in first_bga.items():
        items.append((Fraction(s), f"sc-bga-turns-{side}", (), Fraction(1)))
    items.sort(key=lambda x: (x[0], x[1]))
    return items


def to_up_plan(up_problem: object, items: list[Item]) -> object:
    """A UP ``TimeTriggeredPlan`` of ``items`` for a problem read by UP's ``PDDLReader``."""
    from unified_planning.plans import ActionInstance, TimeTriggeredPlan

    timed = []
    for start, name, args, dur in items:
        act = up_problem.action(name)  # type: ignore[attr-defined]
        objs = [up_problem.object(x) for x in args]  # type: ignore[attr-defined]
        timed.append((start, ActionInstance(act, objs), dur))
    return TimeTriggeredPlan(timed)


def read_up(problem: CompiledProblem) -> object:
    """The compiled problem read by UP's ``PDDLReader``."""
    from unified_planning.io import PDDLReader

    return PDDLReader().parse_problem_string(problem.domain_text, problem.problem_text)


def validate_up(problem: CompiledProblem, items: list[Item], up_problem: object | None = None
                ) -> object:
    """UP's ``up_time_triggered_validator`` on ``items``; returns its ValidationResult."""
    from unified_planning.shortcuts import PlanValidator

    up_problem = up_problem or read_up(problem)
    plan = to_up_plan(up_problem, items)
    with PlanValidator(name="up_time_triggered_validator") as v:
        return v.validate(up_problem, plan)
