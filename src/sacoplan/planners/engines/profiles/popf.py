"""POPF's engine profile: a copy of the domain in which every fact that something deletes is
one POPF's grounder knows (``KnownDeletes``).

**Why, measured** (POPF fmrico/popf @ 34fbafe; docs/planners.md, "POPF's crash"; the cut-down
case in ``docs/examples/popf-crash/``): on the first window of easy-1 and of easy-2 POPF dies
with SIGSEGV. A ground durative action that deletes a fact POPF never sees true (not initially,
added by no action and no timed literal) together with another delete at the same time point
puts a null literal into a ``std::set<Literal*, LiteralLT>`` (``RPGBuilder.cpp:1455``,
``TimedPrecEffCollector::visit_simple_effect``), whose comparison reads through it. In those
windows it is ``(sc-track sarj-port a000)``'s ``(at start (not (dir-free ?j)))``: every joint
starts tracking, so ``dir-free`` is never true. OPTIC skips such deletes.

**The copy.** A 0-ary fact ``popf-never``, true nowhere, and for each predicate P that an
action or a timed literal deletes, an action ``popf-known-P`` (P's parameters, duration 1)
that needs ``popf-never`` at its start and adds P at its end. It can never start, so the plans
are the problem's own (a plan naming one is refused as VAL refuses it: it is no action of the
problem as written), but POPF's grounder now makes every atom of P. Measured with it: POPF
solves all 13 windows of easy-1 and easy-2 (0.06–1.5 s each), VAL accepting every plan on the
files as written.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.transform import Transform, require
from sacoplan.planners.engines.spec import Reading

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult

    from sacoplan.pddl.domain import Domain

__all__ = ["KnownDeletes", "NEVER", "KNOWN_PREFIX", "PROFILE"]

NEVER = "popf-never"
KNOWN_PREFIX = "popf-known-"


def deleted_fluents(problem: unified_planning.model.Problem
                    ) -> list[unified_planning.model.Fluent]:
    """The boolean fluents some action or timed literal of ``problem`` sets false, in the
    problem's fluent order."""
    names: set[str] = set()
    for a in problem.actions:
        for effs in a.effects.values():
            names.update(e.fluent.fluent().name for e in effs if e.value.is_false())
    for effs in problem.timed_effects.values():
        names.update(e.fluent.fluent().name for e in effs if e.value.is_false())
    return [f for f in problem.fluents if f.name in names and f.type.is_bool_type()]


@dataclass(frozen=True)
class KnownDeletes(Transform):
    """The copy of the module docstring: ``popf-never`` and one never-startable
    ``popf-known-P`` per deleted predicate P. The problem's own actions are unchanged, so a
    plan maps back by name."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """``problem`` with the extra fact and actions; ``TransformError`` when nothing is
        deleted (not a problem of the model: every configuration start deletes ``released``)."""
        from collections import OrderedDict

        import unified_planning.model as m

        deleted = deleted_fluents(problem)
        require(deleted, self, "no action or timed literal deletes a fact")
        out = problem.clone()
        env = out.environment
        never = m.Fluent(NEVER, env.type_manager.BoolType(), environment=env)
        out.add_fluent(never, default_initial_value=False)
        for f in deleted:
            params = OrderedDict((p.name, p.type) for p in f.signature)
            act = m.DurativeAction(f"{KNOWN_PREFIX}{f.name}", _parameters=params, _env=env)
            act.set_fixed_duration(1)
            act.add_condition(m.StartTiming(), never)
            act.add_effect(m.StartTiming(), never, True)
            act.add_effect(m.EndTiming(), f(*act.parameters), True)
            out.add_action(act)
        from functools import partial

        from unified_planning.engines.compilers.utils import replace_action
        from unified_planning.engines.results import CompilerResult

        back = {a: problem.action(a.name) for a in out.actions if problem.has_action(a.name)}
        return CompilerResult(out, partial(replace_action, map=back), self.name)


def domain_of(problem: unified_planning.model.Problem) -> Domain:
    """The written domain of a ``KnownDeletes`` copy: the model's domain with the copy's
    extra fact and actions (``pddl.writer.domain_text`` writes it)."""
    from sacoplan.pddl.domain import Domain, build_domain

    base = build_domain()
    extra = [a for a in problem.actions if a.name.startswith(KNOWN_PREFIX)]
    fluents = {**base.fluents, NEVER: problem.fluent(NEVER)}
    comments = {**base.comments, **{a.name: "POPF's copy only (profiles/popf.py): never "
                                    "starts; makes POPF's grounder know every atom of the "
                                    "fact it adds" for a in extra}}
    return Domain(types=base.types, fluents=fluents, actions=(*base.actions, *extra),
                  joints=base.joints, comments=comments)


PROFILE = Reading(transforms=(KnownDeletes(),))
