"""The compiled problem in the reading an engine takes: a copy of the object model with the
cost carried as UP action costs (or not at all), and without what the engine need not see.

Why a copy: the written model keeps ``plan-cost`` as an ordinary fluent that actions
increase (PDDL 2.1 has no action costs), but Aries takes only constant action costs and
rejects numeric effects it cannot handle, and TAMER optimises ``MinimizeActionCosts``. Actions
no problem fact enables (in a window ``autotrack`` and ``sc-autotrack-span``) and fluents no
kept action mentions are dropped: engines that ground eagerly see less, and pytamer fails on a
fluent over a type without objects.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model

    from sacoplan.pddl.problem import CompiledProblem

__all__ = ["to_up_problem", "engine_env", "action_exprs", "rebuild_action", "written_fluents",
           "WINDOW_OPEN"]

COST = "plan-cost"
# sc-autotrack-span makes an autotrack's duration a fluent that actions change, which TAMER
# rejects ("InternalError: (duration == autotrack-seconds(...))"); without it each autotrack
# grounding keeps one duration (its first use in the embedded plan), which is static
ENGINE_DROPS = frozenset({"sc-autotrack-span"})
# the one fact that closes a window in the ``closed_end`` reading
WINDOW_OPEN = "window-open"
RELEASED = "released"


def engine_env(problem: CompiledProblem) -> dict[str, str]:
    """Environment an engine process needs for ``problem``. Aries bounds plan time by its
    own planning horizon (ARIES_PLANNING_HORIZON): measured here, windows spanning more than
    about 10 000 s (easy-1 window 2: 18 000 s) were never solved while shorter ones took a few
    seconds, and with the bound raised they solve. The engine runner puts it in the engine
    process's environment (a value the user set wins). ``to_up_problem`` no longer sets it in
    its own process: the first problem's value stayed for every later one (a test suite that
    built an easy-1 window first left 100 000, and Aries then timed out on easy-2's horizon,
    which needs 1 089 100; measured: 60 s without a plan, against 6–7 s)."""
    return {"ARIES_PLANNING_HORIZON": str(max(100_000, 10 * (int(problem.end_s) + 10)))}


def to_up_problem(problem: CompiledProblem, *, integer: bool = True, metric: bool = True,
                  closed_end: bool = False) -> unified_planning.model.Problem:
    """``problem.up_problem`` for an engine: every numeric fluent is already an integer
    (``integer`` is accepted for callers; the model has no real values); with ``metric``
    the ``plan-cost`` increases become the actions' costs (``MinimizeActionCosts``), without
    it they are dropped; dead actions, ``ENGINE_DROPS`` and unused fluents are left out.

    ``closed_end`` (window problems only; a horizon is left as it is): the timed literals
    that take every joint's ``released`` away at the window's end become one, which ends
    ``window-open``, a fact every action also needs where it needs ``released``. A
    stricter problem: no joint acts after the window's end, not even after its check (which
    the original allows and the window chain rejects, ``outside_window``), so each of its plans
    is a plan of the original. Why: TAMER's forward search, measured on easy-2 window 3 (70
    ground actions, a 19-action plan), found no plan in 67 s of CPU with the ten deletes and
    one in 2.4 s with the one fact (``weight`` 1.0; docs/planners.md)."""
    import unified_planning.model as m

    del integer  # every quantity of the model is an integer (docs/pddl.md)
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
                            keep=lambda e: e.fluent.fluent().name != COST)
        assert na is not None  # the identity turns no condition into a constant
        cost = [e.value for es in a.effects.values() for e in es
                if e.fluent.fluent().name == COST]
        if cost:
            costs[na] = cost[0]
        actions.append(na)
    fve = env.free_vars_extractor
    exprs = [x for a in actions for x in action_exprs(a)]
    exprs += [e.fluent for es in src.timed_effects.values() for e in es] + list(src.goals)
    if metric:
        exprs += list(costs.values())
    used = {fx.fluent().name for x in exprs for fx in fve.get(x)}
    out = m.Problem(src.name, env)
    for f in src.fluents:
        if f.name in used:
            out.add_fluent(f, default_initial_value=src.fluents_defaults.get(f))
    out.add_objects(src.all_objects)
    for k, v in src.explicit_initial_values.items():
        if k.fluent().name in used:
            out.set_initial_value(k, v)
    closing = closed_end and getattr(problem, "window", None) is not None
    if closing:
        actions = _closed_end(out, actions)
    for a in actions:
        out.add_action(a)
    closed_at = set()
    for t, effs in src.timed_effects.items():
        for e in effs:
            if closing and e.fluent.fluent().name == RELEASED and e.value.is_false():
                if t not in closed_at:
                    closed_at.add(t)
                    out.add_timed_effect(t, out.fluent(WINDOW_OPEN)(), False)
                continue
            out.add_timed_effect(t, e.fluent, e.value)
    for g in src.goals:
        out.add_goal(g)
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


def _closed_end(out, actions: list) -> list:  # noqa: ANN001
    """``window-open`` (true until the window's end) added to ``out``, and to every action
    that needs ``released``, wherever it needs it (``to_up_problem``'s ``closed_end``). Not
    over all for every such action: ``sc-untrack`` needs ``released`` only at its start, and
    the stop at the window's end (a carried autotrack that reaches its target there, its
    ``stop-open`` window from end − 0.1 to end + 0.1) then fits only with an at-start
    condition (medium-2 window 1 had no plan in TAMER's reading: 100 s of CPU without one,
    5.5 s with it)."""
    import unified_planning.model as m

    env = out.environment
    wo = m.Fluent(WINDOW_OPEN, env.type_manager.BoolType(), environment=env)
    out.add_fluent(wo, default_initial_value=False)
    out.set_initial_value(wo(), True)
    fve = env.free_vars_extractor
    for a in actions:
        for when in [w for w, cs in a.conditions.items()
                     if any(fx.fluent().name == RELEASED for c in cs for fx in fve.get(c))]:
            a.add_condition(when, wo())
    return actions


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


def rebuild_action(a, name: str, parameters: dict, w, w_fluent=None, keep=None):  # noqa: ANN001, ANN201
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
