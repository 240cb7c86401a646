"""Look-ahead for window goals: keep only the candidates from which the next windows can be
planned.

Why: a window problem asks for *some* candidate of its configuration; an engine picks one
without knowing what comes next. Before a no-turn event (Docking, Undocking, Reboost,
Maneuver) that is a trap: the transition during the event cannot turn, so the state chosen for
the event must be one from which a legal state of the configuration after it is reachable
without turning (medium-1 window 9: the engines' docking states left window 10 unsolvable).
The built-in solver avoids the trap with its whole-horizon DP; a chained engine needs the
compiler to say which goals are safe.

How: from each goal candidate's joint states at the configuration start, a forward search over
the model's candidates of the next ``depth`` configurations, with the built-in solver's
transition scheduler (``solve.transition.plan_side``: the same timing rules — rates, no-turn
events, SARJ before BGA, lock times, autotrack minimum). A candidate is kept when the search
reaches the last of those configurations (and, at the horizon end, every autotrack still
running is long enough). The candidates the next windows offer as goals are the model's, so
the search uses those, not the solver's larger sets.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from sacoplan.model.joints import SIDE_JOINTS, A, Target
from sacoplan.pddl.plans import JointStart
from sacoplan.solve.transition import JointLabel, close_autotracks, plan_side

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.pddl.candidates import CandidateObject, PlanningModel

DEFAULT_DEPTH = 3  # configurations looked ahead (a no-turn event and the two after it)
MAX_FRONTIER = 24  # search states kept per configuration (one per candidate anyway)


def arrival_labels(joints: Sequence[str], start: dict[str, JointStart],
                   targets: Sequence[tuple[int, int | None]], t: int) -> list[JointLabel]:
    """The joints' labels at instant ``t`` (the configuration start) after a window from
    ``start`` has brought them into ``targets``. A joint that keeps tracking keeps its
    autotrack; one that starts tracking in the window starts at ``t`` from where it rests
    (the latest start, so its angle at later configurations is the least advanced)."""
    out = []
    for j, (m, a) in zip(joints, targets, strict=True):
        st = start[j]
        if m == A:
            if st.mode == A:
                out.append(JointLabel(A, st.angle, st.since, st.since, +1))
            else:
                out.append(JointLabel(A, st.angle, t, t, +1))
        else:
            out.append(JointLabel(m, int(a), t, t, st.direction))  # type: ignore[arg-type]
    return out


def viable(model: PlanningModel, side: str, ci: int, labels: list[JointLabel], depth: int) -> bool:
    """Whether from ``labels`` at configuration ``ci``'s start some chain of the model's
    candidates of configurations ci+1 .. ci+depth can be planned."""
    joints = SIDE_JOINTS[side]
    rates = [model.rate(j) for j in joints]
    starts = model.starts
    last = min(len(starts) - 1, ci + depth)
    frontier = [labels]
    for cj in range(ci + 1, last + 1):
        nxt: list[list[JointLabel]] = []
        lo, t = starts[cj - 1], starts[cj]
        for cand in model.cands[(side, cj)]:
            tg = [Target(m, a) for m, a in cand.targets]
            for labs in frontier:
                plan = plan_side(list(joints), labs, tg, rates, lo, t, model.no_turn, t)
                if plan is not None:
                    nxt.append(plan.labels)
                    break
            if len(nxt) >= MAX_FRONTIER:
                break
        if not nxt:
            return False
        frontier = nxt
    if last == len(starts) - 1:
        return any(close_autotracks(list(joints), labs, model.end, rates) is not None
                   for labs in frontier)
    return True


def filter_goals(model: PlanningModel, ci: int, start: dict[str, JointStart],
                 kept: dict[str, list[CandidateObject]], depth: int = DEFAULT_DEPTH
                 ) -> tuple[dict[str, list[CandidateObject]], dict[str, int]]:
    """``kept`` (per side, the window's reachable candidates) without those from which the
    next ``depth`` configurations cannot be planned. A side whose every candidate fails keeps
    them all: the window is still solvable, and the next window's failure then names the
    problem. Returns the filtered candidates and how many were dropped per side."""
    if depth <= 0:
        return kept, dict.fromkeys(kept, 0)
    t = model.starts[ci]
    out, dropped = {}, {}
    for side, cands in kept.items():
        joints = SIDE_JOINTS[side]
        good = [c for c in cands
                if viable(model, side, ci, arrival_labels(joints, start, c.targets, t), depth)]
        out[side] = good or cands
        dropped[side] = len(cands) - len(good) if good else 0
    return out, dropped


__all__ = ["DEFAULT_DEPTH", "arrival_labels", "viable", "filter_goals"]
