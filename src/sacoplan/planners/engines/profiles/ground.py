"""An engine's reading grounded with constant action costs (in the worker, as every UP
transform). Only the fluents the ground actions, timed literals and goals still read are kept:
sending them all overflowed gRPC's 4 MB message limit on medium-1 (Aries).

Why, measured: Aries takes only constant action costs, and ours are static functions of the
actions' parameters (a turn's cost per joint and angles, a candidate's colour cost), so
``aries-anytime`` needs it for the metric. Lifted, Aries' search deepens per action template
(a window has ten checks of one template): medium-2 window 4 from its own chained state timed
out at 90 and 120 s, grounded 5.2 s; the lifted easy-1 horizon timed out at 100 s (60 checks
of one template), grounded 1.6 s. So every Aries reading is grounded. TAMER's horizons are
grounded too (``tamer``; measured there: no plan either way, lifted k = 1 in 100 s, grounded
k = 0 in 90 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.transform import Transform, require

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult
    from unified_planning.plans import ActionInstance

__all__ = ["GroundCosts", "ground_costs"]


@dataclass(frozen=True)
class GroundCosts(Transform):
    """The problem grounded with constant action costs (``ground_costs``); an action
    instance of the ground problem maps back to its lifted action with the objects bound."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """The ground problem; ``TransformError`` for a problem without actions."""
        from functools import partial

        from unified_planning.engines.results import CompilerResult

        require(problem.actions, self, "the problem has no actions to ground")
        ground, origin = ground_costs(problem)
        return CompilerResult(ground, partial(lift, origin=origin), self.name)


def lift(ai: ActionInstance, origin: dict[str, tuple]) -> ActionInstance:
    """A ground action instance as its lifted action with the parameters it was ground for
    (``origin``: ground action name -> (lifted action, parameter values))."""
    from unified_planning.plans import ActionInstance

    act, params = origin[ai.action.name]
    return ActionInstance(act, params)


def ground_costs(pb: unified_planning.model.Problem
                 ) -> tuple[unified_planning.model.Problem, dict[str, tuple]]:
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
    window it solves at once either way. Returns the problem and, per ground action name,
    the lifted action of ``pb`` and the objects it was ground for."""
    import itertools

    import unified_planning.model as m

    from sacoplan.planners.engines.profiles.reading import (
        problem_over,
        rebuild_action,
        written_fluents,
    )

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
    written = written_fluents(pb)
    true_facts: dict[str, list] = {}
    for k, v in pb.explicit_initial_values.items():
        if v.is_bool_constant() and v.bool_constant_value():
            true_facts.setdefault(k.fluent().name, []).append(k.args)

    def static(expr):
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
            bindings = [nb for b in bindings for row in rows
                        if (nb := _extend(b, cnd.args, row)) is not None]
        bound = bindings[0].keys() if bindings else set()
        free = [x for x in order if x not in bound]
        if free:  # parameters no static fact binds: every object of their type
            domains = [list(pb.objects(x.parameter().type)) for x in free]
            bindings = [{**b, **{x: em.ObjectExp(o) for x, o in zip(free, combo,
                                                                    strict=True)}}
                        for b in bindings for combo in itertools.product(*domains)]
        c = costs.get(a)
        for n, b in enumerate(bindings):
            name = f"{a.name}-g{n}" if order else a.name
            ga = rebuild_action(a, name, {}, lambda x, b=b: static(x.substitute(b)),
                                lambda x, b=b: x.substitute(b))
            if ga is None:
                continue
            ground.append(ga)
            origin[name] = (a, tuple(b[x] for x in order))
            if c is not None:
                new_costs[ga] = static(c.substitute(b))
    # only the fluents the ground actions, TILs and goals still read: the static ones are
    # evaluated away (``reading.problem_over``)
    out = problem_over(pb, ground, [])
    out.add_quality_metric(m.metrics.MinimizeActionCosts(new_costs, default=em.Int(0),
                                                         environment=env))
    return out, origin


def _extend(binding: dict, args, row) -> dict | None:
    """``binding`` extended so that the static fact's ``args`` (parameters or objects) match
    the true fact ``row``; None when they cannot."""
    out = dict(binding)
    for x, o in zip(args, row, strict=True):
        if x.is_parameter_exp():
            if out.setdefault(x, o) != o:
                return None
        elif x != o:
            return None
    return out
