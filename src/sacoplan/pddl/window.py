"""One problem per transition: window ``ci`` runs from configuration ci-1's start (plan time
0, ``offset_s``) to configuration ci's start, from given joint states to a candidate of ci.

Chained engines compile window i only after window i-1 is solved, from the state the engine's
own plan leaves (``planners/chain.py``); ``compile_windows`` chains the built-in plan's states.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from types import MappingProxyType

from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS, SIDE_JOINTS, A, K, Target
from sacoplan.model.vocabulary import SIDES
from sacoplan.pddl.candidates import CandidateObject, PlanningModel, build_model, plan_window_starts
from sacoplan.pddl.domain import SETTLE, build_domain
from sacoplan.pddl.facts import (
    ProblemBuilder,
    configuration_starts,
    write_configuration,
    write_costs,
    write_options,
    write_statics,
    write_turn_allowed,
)
from sacoplan.pddl.lookahead import DEFAULT_DEPTH, filter_goals
from sacoplan.pddl.metric import problem_scalarisation
from sacoplan.pddl.options import Options, window_options
from sacoplan.pddl.plans import JointStart
from sacoplan.pddl.problem import CompiledProblem, header, problem_stats
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import DEFAULT, Preferences

__all__ = ["compile_window", "compile_windows"]


def compile_window(inst: Instance, index: int, start: dict[str, JointStart],
                   prefs: Preferences = DEFAULT, k: int = 4, *,
                   plans: Sequence[list[Action]] | None = None,
                   model: PlanningModel | None = None,
                   lookahead: int = DEFAULT_DEPTH) -> CompiledProblem:
    """Window ``index`` (1 .. C-1) from the joint states ``start`` (configuration index-1's
    start, its check done) to a candidate of configuration ``index``. The goal offers only the
    candidates from which the next ``lookahead`` configurations can still be planned
    (``pddl.lookahead``; 0 offers every reachable one)."""
    model = model or build_model(inst, prefs, k, plans)
    t0 = time.perf_counter()
    ci = index
    lo, dl = model.starts[ci - 1], model.starts[ci]
    span = dl - lo
    sc = problem_scalarisation(model, [ci], 1)
    opts, carried = window_options(model, ci, start)
    name = f"{inst.name}-w{ci:03d}"
    b = ProblemBuilder(name, build_domain())
    write_statics(b)
    write_costs(b, sc)
    _start_state(b, start)
    write_turn_allowed(b, model.no_turn, lo, dl)
    kept, dropped = _prune(model, ci, start, opts, lookahead)
    cname = write_configuration(b, ci, kept, sc)
    configuration_starts(b, span, cname, None, transition_follows=False)
    if ci == len(model.cfgs) - 1:
        for j in JOINTS:
            b.goal("lk-unowed", j)
    write_options(b, opts, sc)
    cfg = model.cfgs[ci]
    stats = problem_stats(b, opts, {(s, ci): kept[s] for s in SIDES})
    stats["seconds"] = round(time.perf_counter() - t0, 3)
    stats["candidates_pruned"] = sum(len(model.cands[(s, ci)]) - len(kept[s]) for s in SIDES)
    stats["candidates_dead_ends"] = sum(dropped.values())
    return CompiledProblem(
        name=name, up_problem=b.problem,
        header=header(inst, f"window {ci}: into configuration {ci} ({cfg.event.id} "
                      f"{cfg.event.name}), {span} s", lo, sc),
        offset_s=lo, window=ci, configuration=ci, end_s=span, scalarisation=sc,
        stats=MappingProxyType(stats),
        candidates=MappingProxyType({(s, ci): tuple(kept[s]) for s in SIDES}),
        config_starts=MappingProxyType({ci: span}), carried=MappingProxyType(carried),
        start=MappingProxyType(dict(start)),
        autotrack_initial=MappingProxyType(b.autotrack_initial),
        autotrack_spans=MappingProxyType(b.autotrack_spans))


def _start_state(b: ProblemBuilder, start: dict[str, JointStart]) -> None:
    """The joints at plan time 0, already checked against configuration ci-1 (in the
    previous window): they may act from ``SETTLE`` on, the SARJs turning first."""
    for side in ("sarj-port", "sarj-stbd"):
        b.fact("may-turn", side)
    for j in JOINTS:
        st = start[j]
        ang = b.angle(st.angle)
        b.fact("idle-turn", j)
        b.fact("idle-lock", j)
        b.til(SETTLE, "released", j)
        b.fact({1: "dir-pos", -1: "dir-neg"}.get(st.direction, "dir-free"), j)
        if st.mode == A:
            b.fact("tracking", j)
            b.fact("carry", j)
        else:
            b.fact("idle-track", j)
            b.fact("locked" if st.mode == K else "parked", j, ang)
        if st.run is not None:
            b.fact(f"lk-{st.run}", j)
        if st.run != "lone":
            b.fact("lk-unowed", j)


def _prune(model: PlanningModel, ci: int, start: dict[str, JointStart], opts: Options,
           lookahead: int = DEFAULT_DEPTH
           ) -> tuple[dict[str, list[CandidateObject]], dict[str, int]]:
    """What window ``ci`` needs: the candidates every joint of which can reach its state from
    ``start`` with the window's options and from which the next ``lookahead`` configurations
    can be planned (``lookahead.filter_goals``), then only the turns, stops and lock angles
    that lead to a kept candidate's state (``opts`` is narrowed in place). Nothing a plan of
    the window could use is lost by the first step."""
    turns_to: dict[tuple[str, int], set[int]] = {}
    for _, j, a, c in opts.turn:
        turns_to.setdefault((j, a), set()).add(c)
    stops: dict[str, set[int]] = {}
    for j, a in opts.untrack:
        stops.setdefault(j, set()).add(a)

    def reachable(j: str, tgt: Target) -> bool:
        st = start[j]
        m, c = tgt
        if st.mode == A:
            if m == A:
                return True
            froms = stops.get(j, set())
        else:
            if m == A:
                return (j, st.angle) in opts.track
            froms = {st.angle}
        if m == K and (j, c) not in opts.lock:
            return False
        return any(c == a or c in turns_to.get((j, a), ()) for a in froms)

    kept = {side: [c for c in model.cands[(side, ci)]
                   if all(reachable(j, t) for j, t in zip(SIDE_JOINTS[side], c.targets,
                                                           strict=True))]
            for side in SIDES}
    kept, dropped = filter_goals(model, ci, start, kept, lookahead)
    want: dict[str, set[int]] = {}
    for side in SIDES:
        for cand in kept[side]:
            for j, (m, ang) in zip(SIDE_JOINTS[side], cand.targets, strict=True):
                if m != A and ang is not None:
                    want.setdefault(j, set()).add(ang)
    opts.turn = {key: d for key, d in opts.turn.items() if key[3] in want.get(key[1], ())}
    via = {(j, a) for _, j, a, _ in opts.turn}
    opts.untrack = {key: d for key, d in opts.untrack.items()
                    if key[1] in want.get(key[0], ()) or key in via}
    opts.lock = {(j, a) for j, a in opts.lock
                 if a in want.get(j, ()) or (start[j].mode == K and a == start[j].angle)}
    return kept, dropped


def compile_windows(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4, *,
                    plans: Sequence[list[Action]] | None = None,
                    model: PlanningModel | None = None) -> list[CompiledProblem]:
    """One problem per transition, each from the states the first embedded plan (default:
    the built-in solver's) holds at the previous configuration's start."""
    model = model or build_model(inst, prefs, k, plans)
    starts = plan_window_starts(model, 0)
    return [compile_window(inst, ci, starts[ci - 1], prefs, k, model=model)
            for ci in range(1, len(model.cfgs))]
