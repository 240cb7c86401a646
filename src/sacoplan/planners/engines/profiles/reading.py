"""The engines' reading of a compiled problem, which every UP engine's transforms start from:
a copy of the object model with the cost carried as UP action costs (or not at all), and
without what the engine need not see.

Why a copy: the written model keeps ``plan-cost`` as an ordinary fluent that actions
increase (PDDL 2.1 has no action costs), but Aries takes only constant action costs and
rejects numeric effects it cannot handle, and TAMER optimises ``MinimizeActionCosts``. Actions
no problem fact enables (in a window ``autotrack`` and ``sc-autotrack-span``) and fluents no
kept action mentions are dropped: engines that ground eagerly see less, and pytamer fails on a
fluent over a type without objects. Built in the parent (``up_base``), pickled to the worker.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sacoplan.pddl.domain import AUTOTRACK_SPAN, PLAN_COST

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model

    from sacoplan.pddl.problem import CompiledProblem

__all__ = ["to_up_problem", "action_exprs", "rebuild_action", "written_fluents", "ENGINE_DROPS",
           "problem_over"]

# sc-autotrack-span makes an autotrack's duration a fluent that actions change, which TAMER
# rejects ("InternalError: (duration == autotrack-seconds(...))"); without it each autotrack
# grounding keeps one duration (its first use in the embedded plan), which is static. Every
# UP engine's reading leaves it out (TAMER's reason; Aries and Kairos were never measured
# with it, and their plans are what they were)
ENGINE_DROPS = frozenset({AUTOTRACK_SPAN.name})


def to_up_problem(problem: CompiledProblem, *, metric: bool = True
                  ) -> unified_planning.model.Problem:
    """``problem.up_problem`` for an engine: every numeric fluent is already an integer (the
    model has no real values, docs/pddl.md); with ``metric`` the ``plan-cost`` increases
    become the actions' costs (``MinimizeActionCosts``), without it they are dropped; dead
    actions, ``ENGINE_DROPS`` and unused fluents are left out. A problem that is only text
    (a user's or a test's) is read with UP's ``PDDLReader`` first."""
    import unified_planning.model as m

    src = getattr(problem, "up_problem", None)
    if src is None:  # PDDL text we did not compile (a user's or a test's): UP's reader
        from unified_planning.io import PDDLReader

        src = PDDLReader().parse_problem_string(problem.domain_text, problem.problem_text)
    env = src.environment
    written = written_fluents(src)
    true_facts = {k.fluent().name for k, v in src.explicit_initial_values.items()
                  if v.is_bool_constant() and v.bool_constant_value()}
    dead_static = {f.name for f in src.fluents if f.type.is_bool_type()
                   and f.name not in written and f.name not in true_facts}
    actions, costs = [], {}
    for a in src.actions:
        statics = {c.fluent().name for conds in a.conditions.values() for c in conds
                   if c.is_fluent_exp()}
        if statics & dead_static or a.name in ENGINE_DROPS:
            continue
        na = rebuild_action(a, a.name, {p.name: p.type for p in a.parameters}, lambda x: x,
                            keep=lambda e: not PLAN_COST.names(e.fluent))
        assert na is not None  # the identity turns no condition into a constant
        cost = [e.value for es in a.effects.values() for e in es
                if PLAN_COST.names(e.fluent)]
        if cost:
            costs[na] = cost[0]
        actions.append(na)
    out = problem_over(src, actions, list(costs.values()) if metric else [])
    if metric and costs:
        out.add_quality_metric(m.metrics.MinimizeActionCosts(
            costs, default=env.expression_manager.Int(0), environment=env))
    elif metric:  # a problem read from text keeps the metric the reader made
        for q in src.quality_metrics:
            if isinstance(q, m.metrics.MinimizeActionCosts):
                q = m.metrics.MinimizeActionCosts(
                    {a: q.get_action_cost(src.action(a.name)) for a in actions},
                    default=q.default, environment=env)
            out.add_quality_metric(q)
    return out


def action_exprs(a: object) -> list:
    """Every expression of a durative action: duration bounds, conditions, effects."""
    d = a.duration  # type: ignore[attr-defined]
    out = [d.lower, d.upper]
    for conds in a.conditions.values():  # type: ignore[attr-defined]
        out += conds
    for effs in a.effects.values():  # type: ignore[attr-defined]
        for e in effs:
            out += [e.fluent, e.value, e.condition]
    return out


def written_fluents(problem: object) -> set[str]:
    """Names of the fluents an action effect or a TIL writes; every other fluent is static."""
    names = {e.fluent.fluent().name for a in problem.actions  # type: ignore[attr-defined]
             for es in a.effects.values() for e in es}
    return names | {e.fluent.fluent().name
                    for es in problem.timed_effects.values()  # type: ignore[attr-defined]
                    for e in es}


def problem_over(src: unified_planning.model.Problem, actions: list[object],
                 extra: list[object]) -> unified_planning.model.Problem:
    """A new problem of ``src``'s name, objects, timed literals and goals with ``actions``,
    declaring only the fluents these, and the expressions ``extra`` (action costs), read:
    fluents left unread (static ones evaluated away by a grounding, those of dropped actions)
    are not sent to an engine (all of them overflowed gRPC's 4 MB message limit on medium-1)."""
    import unified_planning.model as m

    env = src.environment
    fve = env.free_vars_extractor
    exprs = [x for a in actions for x in action_exprs(a)] + list(extra)
    exprs += [e.fluent for es in src.timed_effects.values() for e in es] + list(src.goals)
    used = {fx.fluent().name for x in exprs for fx in fve.get(x)}
    out = m.Problem(src.name, env)
    for f in src.fluents:
        if f.name in used:
            out.add_fluent(f, default_initial_value=src.fluents_defaults.get(f))
    out.add_objects(src.all_objects)
    for k, v in src.explicit_initial_values.items():
        if k.fluent().name in used:
            out.set_initial_value(k, v)
    for a in actions:
        out.add_action(a)
    for t, effs in src.timed_effects.items():
        for e in effs:
            out.add_timed_effect(t, e.fluent, e.value)
    for g in src.goals:
        out.add_goal(g)
    return out


def rebuild_action(a, name: str, parameters: dict, w, w_fluent=None, keep=None):
    """Durative action ``a`` rebuilt as ``name`` with ``parameters``, every expression mapped
    by ``w`` (an effect's fluent by ``w_fluent``, default ``w``); effects for which ``keep``
    says False left out. A condition ``w`` makes true is dropped; None when one becomes false
    (a grounding that never applies)."""
    import unified_planning.model as m

    w_fluent = w_fluent or w
    na = m.DurativeAction(name, parameters, a.environment)
    d = a.duration
    na.set_duration_constraint(m.DurationInterval(w(d.lower), w(d.upper), d.is_left_open(),
                                                  d.is_right_open()))
    for interval, conds in a.conditions.items():
        for cnd in conds:
            c = w(cnd)
            if c.is_bool_constant():
                if not c.bool_constant_value():
                    return None
                continue
            na.add_condition(interval, c)
    for timing, effs in a.effects.items():
        for e in effs:
            if keep is not None and not keep(e):
                continue
            f, v, cond = w_fluent(e.fluent), w(e.value), w(e.condition)
            if e.is_increase():
                na.add_increase_effect(timing, f, v, cond)
            elif e.is_decrease():
                na.add_decrease_effect(timing, f, v, cond)
            else:
                na.add_effect(timing, f, v, cond)
    return na
