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

__all__ = ["to_up_problem", "engine_env", "ground_costs"]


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

    # static predicates: never written by an action effect or a TIL
    written = {e.fluent.fluent().name for a in src.actions for es in a.effects.values()
               for e in es}
    written |= {e.fluent.fluent().name for es in src.timed_effects.values() for e in es}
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
    exprs = [x for a in actions for x in _action_exprs(a)]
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
        na = m.DurativeAction(a.name, {p.name: p.type for p in a.parameters}, env)
        d = a.duration
        na.set_duration_constraint(m.DurationInterval(w(d.lower), w(d.upper),
                                                      d.is_left_open(), d.is_right_open()))
        for interval, conds in a.conditions.items():
            for c in conds:
                na.add_condition(interval, w(c))
        for timing, effs in a.effects.items():
            for e in effs:
                cond = w(e.condition)
                if e.is_increase():
                    na.add_increase_effect(timing, w(e.fluent), w(e.value), cond)
                elif e.is_decrease():
                    na.add_decrease_effect(timing, w(e.fluent), w(e.value), cond)
                else:
                    na.add_effect(timing, w(e.fluent), w(e.value), cond)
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


def _action_exprs(a: object) -> list:
    """Every expression of a durative action: duration bounds, conditions, effects."""
    d = a.duration  # type: ignore[attr-defined]
    out = [d.lower, d.upper]
    for conds in a.conditions.values():  # type: ignore[attr-defined]
        out += conds
    for effs in a.effects.values():  # type: ignore[attr-defined]
        for e in effs:
            out += [e.fluent, e.value, e.condition]
    return out


def ground_costs(pb: unified_planning.model.Problem):  # noqa: ANN201 - UP objects
    """``pb`` grounded, with constant action costs, which Aries needs (ours are static
    functions of the action's parameters: a turn's cost per joint and angles, a candidate's
    colour cost).

    Each action is instantiated for the parameter bindings its static conditions allow
    (a join of their true facts, e.g. ``can-turn-pos`` for a turn, ``cand-park`` and
    ``cand-in`` for a hold), with static fluents evaluated; the cost becomes a constant.
    Why not UP's grounder: it takes 7 s on easy-2 window 1 (which Aries then solves in
    1.5 s), this join a fraction of that. Why not only split the cost-bearing actions:
    Aries' search deepens per action template, and a plan needs ten holds of one lifted
    template — with the turns ground and the holds lifted it found nothing in 10 s on a
    window it solves at once either way. Returns the problem and the function mapping its
    action instances back to ``pb``'s."""
    import itertools

    import unified_planning.model as m
    from unified_planning.plans import ActionInstance

    env = pb.environment
    em = env.expression_manager
    fve, simp = env.free_vars_extractor, env.simplifier
    # explicit values only: ``initial_values`` expands every default over every object tuple
    # (19 s of a 23 s profile on medium-1 window 1)
    init = {str(k): v for k, v in pb.explicit_initial_values.items()}
    defaults = {f.name: v for f, v in pb.fluents_defaults.items()}
    costs = {}
    for q in pb.quality_metrics:
        if isinstance(q, m.metrics.MinimizeActionCosts):
            costs = q.costs
    written = {e.fluent.fluent().name for a in pb.actions for es in a.effects.values()
               for e in es} | {e.fluent.fluent().name for es in pb.timed_effects.values()
                               for e in es}
    true_facts: dict[str, list] = {}
    for k, v in pb.explicit_initial_values.items():
        if v.is_bool_constant() and v.bool_constant_value():
            true_facts.setdefault(k.fluent().name, []).append(k.args)

    def static(expr):  # noqa: ANN001, ANN202
        subs = {}
        for fx in fve.get(expr):
            name = fx.fluent().name
            if name in written:
                continue
            v = init.get(str(fx), defaults.get(name))
            if v is not None:
                subs[fx] = v
        return simp.simplify(expr.substitute(subs)) if subs else expr

    new_costs = {}
    origin: dict[str, tuple] = {}  # ground name -> (original action, its parameters)
    ground: list = []
    for a in pb.actions:
        order = [em.ParameterExp(p) for p in a.parameters]
        statics = [cnd for conds in a.conditions.values() for cnd in conds
                   if cnd.is_fluent_exp() and cnd.fluent().name not in written
                   and any(x in order for x in cnd.args)]
        bindings: list[dict] = [{}]
        for cnd in sorted(statics, key=lambda x: len(true_facts.get(x.fluent().name, []))):
            rows = true_facts.get(cnd.fluent().name, [])
            nxt = []
            for b in bindings:
                for row in rows:
                    ok = True
                    nb = dict(b)
                    for x, o in zip(cnd.args, row, strict=True):
                        if x.is_parameter_exp():
                            if nb.setdefault(x, o) is not o and nb[x] != o:
                                ok = False
                                break
                        elif x != o:
                            ok = False
                            break
                    if ok:
                        nxt.append(nb)
            bindings = nxt
        free = [x for x in order if all(x not in b for b in bindings[:1])]
        if free:  # parameters no static fact binds: every object of their type
            domains = [list(pb.objects(x.parameter().type)) for x in free]
            bindings = [{**b, **{x: em.ObjectExp(o) for x, o in zip(free, combo,
                                                                    strict=True)}}
                        for b in bindings for combo in itertools.product(*domains)]
        c = costs.get(a)
        for n, b in enumerate(bindings):
            name = f"{a.name}-g{n}" if order else a.name
            ga = _copy(a, name, env, b, static)
            if ga is None:
                continue
            ground.append(ga)
            origin[name] = (a, tuple(b[x] for x in order))
            if c is not None:
                new_costs[ga] = static(c.substitute(b))
    # only the fluents the ground actions, TILs and goals still read: the static ones are
    # evaluated away, and sending them all overflowed gRPC's 4 MB message limit (medium-1)
    exprs = [x for ga in ground for x in _action_exprs(ga)]
    exprs += [e.fluent for es in pb.timed_effects.values() for e in es] + list(pb.goals)
    used = {fx.fluent().name for x in exprs for fx in fve.get(x)}
    out = m.Problem(pb.name, env)
    for f in pb.fluents:
        if f.name in used:
            out.add_fluent(f, default_initial_value=pb.fluents_defaults.get(f))
    out.add_objects(pb.all_objects)
    for k, v in pb.explicit_initial_values.items():
        if k.fluent().name in used:
            out.set_initial_value(k, v)
    for t, effs in pb.timed_effects.items():
        for e in effs:
            out.add_timed_effect(t, e.fluent, e.value)
    for g in pb.goals:
        out.add_goal(g)
    for ga in ground:
        out.add_action(ga)
    out.add_quality_metric(m.metrics.MinimizeActionCosts(new_costs, default=em.Int(0),
                                                         environment=env))

    def back(ai):  # noqa: ANN001, ANN202
        act, params = origin[ai.action.name]
        return ActionInstance(act, params)

    return out, back


def _args(fx):  # noqa: ANN001, ANN202
    return fx.args if fx.is_fluent_exp() else ()


def _copy(a, name: str, env, binding: dict, static):  # noqa: ANN001, ANN202
    """Action ``a`` with its parameters replaced by the objects of ``binding``, static
    fluents evaluated (``static``) and conditions that became true dropped; None when one
    became false."""
    import unified_planning.model as m

    na = m.DurativeAction(name, {}, env)

    def w(x):  # noqa: ANN001, ANN202
        return static(x.substitute(binding))

    d = a.duration
    na.set_duration_constraint(m.DurationInterval(w(d.lower), w(d.upper), d.is_left_open(),
                                                  d.is_right_open()))
    for interval, conds in a.conditions.items():
        for cnd in conds:
            c = w(cnd)
            if c.is_bool_constant():
                if not c.bool_constant_value():
                    return None  # a static condition that never holds: no such action
                continue
            na.add_condition(interval, c)
    for timing, effs in a.effects.items():
        for e in effs:
            f = e.fluent.substitute(binding)
            v, cond = w(e.value), w(e.condition)
            if e.is_increase():
                na.add_increase_effect(timing, f, v, cond)
            elif e.is_decrease():
                na.add_decrease_effect(timing, f, v, cond)
            else:
                na.add_effect(timing, f, v, cond)
    return na
