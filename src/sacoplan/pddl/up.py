"""The compiled problem as a UP ``Problem`` that engines other than UP's validator accept.

UP's ``PDDLReader`` reads every PDDL function as a real-valued fluent; Aries rejects real
types ("Real types are not supported"), and it takes only constant action costs. Every
quantity of the model is an integer number of seconds or cost units (docs/pddl.md), so
``to_up_problem`` rebuilds the read problem with ``IntType`` fluents and integer constants,
optionally without the quality metric (satisficing engines), and without the actions no
problem fact can enable (in a window: ``autotrack`` and ``sc-autotrack-span``, whose
``can-autotrack`` / ``span-of`` facts only the horizon problem has), so engines that ground
eagerly see less.
"""

from __future__ import annotations

import os
from fractions import Fraction
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model

    from sacoplan.pddl.compile import CompiledProblem

__all__ = ["to_up_problem", "engine_env", "action_exprs", "rebuild_action", "written_fluents"]


def engine_env(problem: CompiledProblem) -> dict[str, str]:
    """Environment an engine process needs for ``problem``. Aries bounds plan time by its
    own planning horizon (ARIES_PLANNING_HORIZON): measured here, windows spanning more than
    about 10 000 s (easy-1 window 2: 18 000 s) were never solved while shorter ones took a few
    seconds, and with the bound raised they solve. ``to_up_problem`` sets it (unless already
    set) in its own process, so an Aries started from there inherits it."""
    return {"ARIES_PLANNING_HORIZON": str(max(100_000, 10 * (int(problem.end_s) + 10)))}


def to_up_problem(problem: CompiledProblem, *, integer: bool = True, metric: bool = True
                  ) -> unified_planning.model.Problem:
    """``problem`` read by UP's ``PDDLReader`` and rebuilt: numeric fluents ``IntType`` and
    numeric constants integers when ``integer`` (all values of the model are integral);
    the metric (action costs) kept only when ``metric``; actions whose static enabling facts
    (a static predicate in an ``at start`` condition with no true fact) never hold dropped."""
    import unified_planning.model as m
    from unified_planning.io import PDDLReader
    from unified_planning.model.walkers.identitydag import IdentityDagWalker

    src = PDDLReader().parse_problem_string(problem.domain_text, problem.problem_text)
    for k, v in engine_env(problem).items():
        os.environ.setdefault(k, v)  # read by the Aries server UP starts from this process
    env = src.environment
    tm, em = env.type_manager, env.expression_manager

    fluents: dict[str, m.Fluent] = {}
    for f in src.fluents:
        typ = f.type
        if integer and typ.is_real_type():
            typ = tm.IntType()
        fluents[f.name] = m.Fluent(f.name, typ, f.signature, env)

    class _Retype(IdentityDagWalker):
        def walk_fluent_exp(self, expression, args, **kwargs):  # type: ignore[override]
            return em.FluentExp(fluents[expression.fluent().name], args)

        def walk_real_constant(self, expression, args, **kwargs):  # type: ignore[override]
            v = Fraction(expression.constant_value())
            if integer and v.denominator == 1:
                return em.Int(int(v))
            return em.Real(v)

    walker = _Retype(env)

    def w(x):  # noqa: ANN001, ANN202 - UP expressions
        return walker.walk(x)

    written = written_fluents(src)  # the others are static
    true_facts = {k.fluent().name for k, v in src.explicit_initial_values.items()
                  if v.is_bool_constant() and v.bool_constant_value()}
    dead_static = {f.name for f in src.fluents if f.type.is_bool_type()
                   and f.name not in written and f.name not in true_facts}

    out = m.Problem(src.name, env)
    actions = []
    for a in src.actions:
        assert isinstance(a, m.DurativeAction), a  # the domain has durative actions only
        statics = {c.fluent().name for conds in a.conditions.values() for c in conds
                   if c.is_fluent_exp()}
        if not statics & dead_static:
            actions.append(a)
    # only the fluents the kept actions, the TILs and the goals mention (pytamer fails on a
    # fluent over a type without objects, e.g. span-seconds in a window)
    fve = env.free_vars_extractor
    exprs = [x for a in actions for x in action_exprs(a)]
    exprs += [e.fluent for es in src.timed_effects.values() for e in es] + list(src.goals)
    if metric:  # the reader turned the total-cost increases into action costs
        names = {a.name for a in actions}
        exprs += [c for q in src.quality_metrics
                  if isinstance(q, m.metrics.MinimizeActionCosts)
                  for a, c in q.costs.items() if c is not None and a.name in names]
    used = {fx.fluent().name for x in exprs for fx in fve.get(x)}
    for f in src.fluents:
        if f.name not in used:
            continue
        default = src.fluents_defaults.get(f)
        nf = fluents[f.name]
        if default is not None:
            out.add_fluent(nf, default_initial_value=w(default))
        else:
            out.add_fluent(nf)
    out.add_objects(src.all_objects)
    kept_actions: dict[str, m.DurativeAction] = {}
    for a in actions:
        na = rebuild_action(a, a.name, {p.name: p.type for p in a.parameters}, w)
        assert na is not None  # retyping turns no condition into a constant
        out.add_action(na)
        kept_actions[a.name] = na
    for k, v in src.explicit_initial_values.items():
        if k.fluent().name in used:
            out.set_initial_value(w(k), w(v))
    for t, effs in src.timed_effects.items():
        for e in effs:
            out.add_timed_effect(t, w(e.fluent), w(e.value))
    for g in src.goals:
        out.add_goal(w(g))
    if metric:
        for q in src.quality_metrics:
            if isinstance(q, m.metrics.MinimizeActionCosts):
                costs = {kept_actions[a.name]: w(c) for a, c in q.costs.items()
                         if a.name in kept_actions and c is not None}
                default = q.default if q.default is None else w(q.default)
                out.add_quality_metric(m.metrics.MinimizeActionCosts(costs, default, env))
            elif isinstance(q, m.metrics.MinimizeExpressionOnPlan):
                out.add_quality_metric(m.metrics.MinimizeExpressionOnPlan(w(q.expression),
                                                                          env))
            else:  # pragma: no cover - the reader makes one of the two above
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


def rebuild_action(a, name: str, parameters: dict, w, w_fluent=None):  # noqa: ANN001, ANN201
    """Durative action ``a`` rebuilt as ``name`` with ``parameters``, every expression mapped
    by ``w`` (an effect's fluent by ``w_fluent``, default ``w``). A condition ``w`` makes true
    is dropped; None when one becomes false (a grounding that never applies)."""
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
            f, v, cond = w_fluent(e.fluent), w(e.value), w(e.condition)
            if e.is_increase():
                na.add_increase_effect(timing, f, v, cond)
            elif e.is_decrease():
                na.add_decrease_effect(timing, f, v, cond)
            else:
                na.add_effect(timing, f, v, cond)
    return na
