"""Complete a RULINGS §8 plan with the ``sc-`` bookkeeping of the horizon problem, as a PDDL
plan file VAL can check (``sacoplan compile --plan``'s ``plan.pddl``).

The inverse of ``mapping.to_plan_actions``: the validator's plans (the built-in solver's,
hand-written ones) carry no bookkeeping. Plan actions stay on their whole seconds; each
bookkeeping action goes where the model needs it and no timed literal sits (docs/pddl.md,
"Time"): after configuration start T, the chooses and the checks from T + 0.11 on, a
hundredth of a second apart (after the timed literals at T + 0.1, before any joint acts at
T + 1), then the settling of lone locks; a direction change half a second into the turn that
makes it (turns need their direction at their end); the SARJ/BGA phase switch at the first BGA
turn of a transition.
"""

from __future__ import annotations

import bisect
from collections.abc import Mapping
from fractions import Fraction

from sacoplan.model.joints import (
    JOINTS,
    SIDE_JOINTS,
    TURN_ACTIONS,
    TURN_POS,
    A,
    JointState,
    K,
    is_sarj,
    side_of,
)
from sacoplan.pddl.domain import SETTLE
from sacoplan.pddl.plans import JointHistory, histories, lock_runs
from sacoplan.pddl.problem import CompiledProblem
from sacoplan.pddl.writer import number
from sacoplan.plan.actions import Action, angle_name

Item = tuple[Fraction, str, tuple[str, ...], Fraction]
ONE = Fraction(1)
# bookkeeping after a configuration start T goes to T + SETTLE + n * STEP, one action per
# step: VAL adds up only one of several simultaneous increases of plan-cost
STEP = Fraction(1, 100)

__all__ = ["complete_plan", "plan_text", "Item"]


def complete_plan(problem: CompiledProblem, actions: list[Action],
                  initial: Mapping[str, JointState]) -> list[Item]:
    """The horizon problem's plan: ``actions`` plus bookkeeping. A configuration whose state
    is not one of the problem's candidates gets no choose/checks, so VAL rejects the plan
    (its goals are not reached) — as it should."""
    if problem.is_window:
        raise ValueError("complete_plan handles the horizon problem")
    items = _carried(problem, actions)
    hist = histories(actions, initial)
    cfgs = sorted(problem.config_starts)
    starts = [problem.config_starts[c] for c in cfgs]
    items += _checks(problem, hist, cfgs, starts)
    items += _directions(hist)
    items += _spans(problem, actions)
    items += _phases(actions, starts)
    items.sort(key=lambda x: (x[0], x[1], x[2]))
    return items


def _carried(problem: CompiledProblem, actions: list[Action]) -> list[Item]:
    """The plan's actions; the autotrack a joint is in at the horizon start is carried in,
    so it becomes its stop (``sc-untrack`` at its end), or nothing if it runs to the end."""
    out: list[Item] = []
    for a in actions:
        if a.name == "autotrack" and problem.carried.get(a.args[0]) == (a.start, a.from_angle):
            if a.end < problem.end_s:
                out.append((Fraction(a.end), "sc-untrack", (a.args[0], a.args[2]), ONE))
            continue
        out.append((Fraction(a.start), a.name, a.args, Fraction(a.duration)))
    return out


def _checks(problem: CompiledProblem, hist: Mapping[str, JointHistory], cfgs: list[int],
            starts: list[int]) -> list[Item]:
    states, required, chosen = [], [], []
    for ci, t in zip(cfgs, starts, strict=True):
        row = {j: hist[j].state_at(t).target for j in JOINTS}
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
    out: list[Item] = []
    for i, (ci, t) in enumerate(zip(cfgs, starts, strict=True)):
        cname = f"c{ci:03d}"
        steps = (t + SETTLE + n * STEP for n in range(1, 40))
        lone: list[str] = []
        for side, joints in SIDE_JOINTS.items():
            cand = chosen[i][side]
            if cand is None:
                continue
            out.append((next(steps), f"sc-choose-{side}", (cname, cand.name), ONE))
            for j, (m, a) in zip(joints, cand.targets, strict=True):
                if m == A:
                    out.append((next(steps), "sc-check-track", (j, cname, cand.name), ONE))
                    continue
                if m != K:
                    out.append((next(steps), "sc-check-park",
                                (j, cname, cand.name, angle_name(a)), ONE))  # type: ignore
                    continue
                run = runs[i][j]
                kind = "req" if cand.required[j] else "free"
                out.append((next(steps), f"sc-check-lock-{kind}-{run}",
                            (j, cname, cand.name, angle_name(a)), ONE))  # type: ignore
                continued = i + 1 < len(cfgs) and runs[i + 1].get(j) not in (None, "new")
                if run == "new" and kind == "free" and not continued:
                    lone.append(j)
        out += [(next(steps), "sc-lone-lock", (j,), ONE) for j in lone]
    return out


def _directions(hist: Mapping[str, JointHistory]) -> list[Item]:
    """sc-first/sc-reverse half a second into each turn whose direction is new."""
    out: list[Item] = []
    for j in JOINTS:
        h = hist[j]
        d = 1 if h.init_mode == A else 0
        for a in h.actions:
            if a.name == "autotrack":
                d = 1
            elif a.name in TURN_ACTIONS:
                want = 1 if a.name == TURN_POS else -1
                sign = "pos" if want == 1 else "neg"
                if d != want:
                    kind = "first" if d == 0 else "reverse"
                    out.append((a.start + Fraction(1, 2), f"sc-{kind}-{sign}", (j,), ONE))
                d = want
    return out


def _spans(problem: CompiledProblem, actions: list[Action]) -> list[Item]:
    """An autotrack grounding used again with another duration (whole revolutions apart) is
    switched half a second before its start. A carried autotrack is no use of one (it was
    once switched at -0.5 s, before the plan starts, when its duration differed)."""
    out: list[Item] = []
    current = dict(problem.autotrack_initial)
    for a in sorted((x for x in actions if x.name == "autotrack"), key=lambda x: x.start):
        if problem.carried.get(a.args[0]) == (a.start, a.from_angle):
            continue  # carried in: no autotrack action of the problem (its stop is sc-untrack)
        key = (a.args[0], a.args[1], a.args[2])
        span = problem.autotrack_spans.get(key, {}).get(a.duration)
        if current.get(key) != a.duration and span is not None:
            out.append((a.start - Fraction(1, 2), "sc-autotrack-span", (span, *key), ONE))
            current[key] = a.duration
    return out


def _phases(actions: list[Action], starts: list[int]) -> list[Item]:
    """The SARJ-to-BGA switch of each side and transition, at its first BGA turn."""
    first_bga: dict[tuple[str, int], int] = {}
    for a in actions:
        if a.name in TURN_ACTIONS and a.duration > 0 and not is_sarj(a.args[0]):
            side = side_of(a.args[0])
            key = (side, bisect.bisect_right(starts, a.start))
            first_bga[key] = min(first_bga.get(key, a.start), a.start)
    return [(Fraction(s), f"sc-bga-turns-{side}", (), ONE)
            for (side, _), s in first_bga.items()]


def plan_text(items: list[Item], header: list[str] | None = None) -> str:
    """``START: (ACTION ARGS) [DURATION]`` lines, as VAL and every PDDL planner write them."""
    lines = [f"; {h}" for h in header or []]
    for start, name, args, dur in items:
        body = " ".join((name, *args))
        lines.append(f"{number(start)}: ({body}) [{number(dur)}]")
    return "\n".join(lines) + "\n"
