"""The whole horizon as one problem (``sacoplan compile``'s ``problem.pddl``)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from fractions import Fraction
from types import MappingProxyType

from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS, MODE_CODE, A, K
from sacoplan.model.vocabulary import ATTITUDE_HOLD, SIDES
from sacoplan.pddl.candidates import PlanningModel, build_model
from sacoplan.pddl.domain import SETTLE, build_domain
from sacoplan.pddl.facts import (
    ProblemBuilder,
    configuration_starts,
    write_configuration,
    write_costs,
    write_options,
    write_spans,
    write_statics,
    write_turn_allowed,
)
from sacoplan.pddl.metric import problem_scalarisation
from sacoplan.pddl.options import horizon_options, initially_tracking
from sacoplan.pddl.problem import CompiledProblem, header, problem_stats
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules.preferences import DEFAULT, Preferences
from sacoplan.rules.timing import autotrack_end_angle

__all__ = ["compile_horizon"]


def compile_horizon(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4, *,
                    plans: Sequence[list[Action]] | None = None,
                    model: PlanningModel | None = None) -> CompiledProblem:
    """The whole horizon as one problem. ``plans`` (default: the built-in solver's plan) are
    embedded: their states become candidates and their actions options, so each is a plan of
    the compiled problem once completed with bookkeeping (``complete.complete_plan``)."""
    t0 = time.perf_counter()
    model = model or build_model(inst, prefs, k, plans)
    C = len(model.cfgs)
    configs = list(range(C))
    sc = problem_scalarisation(model, configs, max(C - 1, 1))
    opts = horizon_options(model)
    carried = initially_tracking(model)
    name = f"{inst.name}-horizon"
    b = ProblemBuilder(name, build_domain())
    write_statics(b)
    write_costs(b, sc)
    _initial_joints(b, inst)
    write_turn_allowed(b, model.no_turn, 0, model.end)
    write_spans(b, "track-allowed", _track_spans(model))
    _segments(b, inst, model)
    previous = None
    for ci in configs:
        cname = write_configuration(b, ci, {s: model.cands[(s, ci)] for s in SIDES}, sc)
        configuration_starts(b, model.starts[ci], cname, previous)
        previous = cname
    for j in JOINTS:
        b.goal("lk-unowed", j)
    write_options(b, opts, sc)
    stats = problem_stats(b, opts, {key: model.cands[key] for key in model.cands})
    stats["seconds"] = round(time.perf_counter() - t0, 3)
    return CompiledProblem(
        name=name, up_problem=b.problem,
        header=header(inst, f"whole horizon, {C} configurations", 0, sc), offset_s=0,
        window=None, configuration=None, end_s=model.end, scalarisation=sc,
        stats=MappingProxyType(stats),
        candidates=MappingProxyType({key: tuple(v) for key, v in model.cands.items()}),
        config_starts=MappingProxyType({ci: model.starts[ci] for ci in configs}),
        carried=MappingProxyType(carried),
        tracks_to_end=MappingProxyType({
            j: angle_name(autotrack_end_angle(frm, model.end - t0, model.rate(j)))
            for j, (t0, frm) in carried.items()}),
        autotrack_initial=MappingProxyType(b.autotrack_initial),
        autotrack_spans=MappingProxyType(b.autotrack_spans))


def _initial_joints(b: ProblemBuilder, inst: Instance) -> None:
    """Every joint's state at time 0. A joint that starts in Autotrack is tracking, its first
    autotrack carried in as in a window (``sc-untrack`` stops it): not an action that ten
    joints would have to start in the first tenth of a second (TAMER gave up at once)."""
    for side in ("sarj-port", "sarj-stbd"):
        b.fact("may-turn", side)
    for j in JOINTS:
        st = inst.initial_state[j]
        mode = MODE_CODE[st.mode]
        ang = b.angle(st.angle)
        for fact in ("lk-unowed", "idle-turn", "idle-lock", "released"):
            b.fact(fact, j)
        if mode == A:
            b.fact("tracking", j)
            b.fact("carry", j)
            b.fact("dir-pos", j)
            continue
        b.fact("idle-track", j)
        if mode == K:
            b.fact("locked", j, ang)
            b.fact("lk-new", j)
            b.fact("dir-free", j)
        else:
            b.fact("parked", j, ang)
            b.fact("dir-free", j)


def _track_spans(model: PlanningModel) -> list[tuple[Fraction, Fraction]]:
    """Around every configuration start, and through each Attitude Hold configuration
    (rule AUTOTRACK-START)."""
    out: list[tuple[Fraction, Fraction]] = []
    for c in model.cfgs:
        t = c.start_s
        end = c.end_s if c.event.name.kind == ATTITUDE_HOLD else t
        out.append((t - SETTLE, end + SETTLE))
    return out


def _segments(b: ProblemBuilder, inst: Instance, model: PlanningModel) -> None:
    """One ``segment`` per event, at its nominal start (flexible events stay there)."""
    ev_starts: dict[str, int] = {}
    for c in model.cfgs:
        ev_starts.setdefault(c.event.id, c.start_s)
    ids = [e.id for e in inst.timeline.events]
    starts = [ev_starts[e] for e in ids]
    for i, e in enumerate(ids):
        s = starts[i]
        d = (starts[i + 1] if i + 1 < len(ids) else model.end) - s
        b.obj("event", e)
        b.fact("unsegmented", e)
        b.value("segment-seconds", e, v=d)
        b.goal("segmented", e)
    for e, s in zip(ids, starts, strict=True):
        if s <= 0:
            b.fact("seg-open", e)
        else:
            b.til(s - SETTLE, "seg-open", e)
        b.til(s + SETTLE, "seg-open", e, value=False)
