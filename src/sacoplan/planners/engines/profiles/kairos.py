"""Kairos' horizon problems made quiet: a stricter copy in which no fact the checks need is
changed both by actions and by timed literals.

The horizon's checks use two facts that both the checks and the timed literals change:
``(released j)`` (taken away at every configuration start, given back by j's check; every move
needs it) and ``(due j)`` (given at every configuration start, taken away by the check).

Why, measured (docs/planners.md, "A quiet copy of the horizon"; Kairos, ``anytime: False``,
CPU seconds): easy-2's horizon as written, k = 0, no metric: no plan in 60 s; the quiet copy
19.9 s, and with Kairos' ``search: goals`` (``EngineSpec.horizon_params``) 1.5 s at k = 0 and
3.0 s at k = 1 (as written, k = 1: no plan in 40 s). Windows keep UP's plain reading of the
written text: Kairos re-writes the UP problem as PDDL for its own parser, which rejected the
rebuilt one (``domain.pddl:244: error in durative action``; first model).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.transform import Transform, TransformError, same_actions
from sacoplan.planners.engines.spec import Reading

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult

__all__ = ["HORIZONS", "QuietHorizon", "quiet_horizon", "QUIET", "CHECK_SLOT", "UNHELD",
           "QUIET_SLOT"]

QUIET = "quiet"
CHECK_SLOT = "check-slot"
UNHELD = "unheld"
# how long after a configuration start its checks may happen and no joint may act: plan
# actions happen on whole seconds, a configuration starts SETTLE (0.1 s) after one, so the
# first whole second after it is 0.9 s away
QUIET_SLOT = Fraction(2, 5)


@dataclass(frozen=True)
class QuietHorizon(Transform):
    """The quiet copy of a whole-horizon problem (``quiet_horizon``); the actions keep their
    names and parameters, so an action instance maps back by name."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """The quiet copy; ``TransformError`` when ``problem`` is not a horizon of the model
        (``released``, ``due``, ``current`` or ``held`` missing, or a joint not released
        initially)."""
        from unified_planning.engines.results import LogLevel, LogMessage

        out = problem.clone()
        try:
            dropped = quiet_horizon(out)
        except KeyError as exc:  # a handle's fluent not in the problem
            raise TransformError(f"{self.name}: {exc.args[0]}") from exc
        res = same_actions(problem, out, self)
        res.log_messages = [LogMessage(LogLevel.INFO,
                                       f"{self.name}: {dropped} timed literals taken away")]
        return res


def quiet_horizon(pb: unified_planning.model.Problem) -> int:
    """A stricter copy of a whole-horizon problem, in place: no fact is changed both by
    actions and by timed literals for the checks (docs/planners.md, "A quiet copy of the
    horizon"). How many timed literals it took away; ``KeyError`` when a fluent it changes is
    not in ``pb``, ``TransformError`` when a joint is not released at the start (not a
    horizon of the model).

    - Where an action needs ``(released j)`` it needs ``(quiet)`` instead: true except for
      ``QUIET_SLOT`` after each configuration start (only timed literals change it).
    - A check of ``c`` needs ``(check-slot c)`` (those ``QUIET_SLOT`` seconds) and
      ``(unheld j c)`` (true initially, taken away by the check) instead of ``(due j)``, and
      gives no ``released``.

    Every plan of the copy is a plan of the written horizon: every joint is checked once in
    each configuration (the goals), within its slot, and no joint acts during a slot or
    across one, so ``released`` holds wherever the copy has ``quiet``, and each check finds
    ``due`` as the configuration start left it.
    """
    import unified_planning.model as m

    from sacoplan.pddl.domain import CURRENT, DUE, HELD, RELEASED

    env = pb.environment
    em, tm = env.expression_manager, env.type_manager
    HELD.of(pb)
    released, due, current = RELEASED.of(pb), DUE.of(pb), CURRENT.of(pb)
    joint_t, config_t = released.signature[0].type, current.signature[0].type
    initially = {k for k, v in pb.explicit_initial_values.items() if v.is_true()}
    joints = list(pb.objects(joint_t))
    unreleased = [str(j) for j in joints if released(j) not in initially]
    if unreleased:
        raise TransformError(f"QuietHorizon: joints not released at the start: {unreleased}")
    starts: dict[object, Fraction] = {}
    for t, effs in pb.timed_effects.items():
        for e in effs:
            if e.fluent.fluent() == current and e.value.is_true():
                starts[e.fluent.args[0].object()] = Fraction(t.delay)
    quiet = m.Fluent(QUIET, tm.BoolType(), environment=env)
    slot = m.Fluent(CHECK_SLOT, tm.BoolType(), c=config_t, environment=env)
    unheld = m.Fluent(UNHELD, tm.BoolType(), j=joint_t, c=config_t, environment=env)
    for f in (quiet, slot, unheld):
        pb.add_fluent(f, default_initial_value=False)
    pb.set_initial_value(quiet(), True)
    for j in joints:
        for c in starts:
            pb.set_initial_value(unheld(j, c), True)
    old = list(pb.actions)
    actions = [_quiet_action(a, released, due, quiet, slot, unheld) for a in old]
    pb.clear_actions()
    for a in actions:
        pb.add_action(a)
    metrics = list(pb.quality_metrics)  # action costs name the actions: the new ones
    pb.clear_quality_metrics()
    for q in metrics:
        if isinstance(q, m.metrics.MinimizeActionCosts):
            q = m.metrics.MinimizeActionCosts(
                {na: q.get_action_cost(a) for a, na in zip(old, actions, strict=True)},
                default=q.default, environment=env)
        pb.add_quality_metric(q)
    kept = [(t, e) for t, effs in pb.timed_effects.items() for e in effs
            if e.fluent.fluent() not in (released, due)]
    dropped = sum(len(effs) for effs in pb.timed_effects.values()) - len(kept)
    pb.clear_timed_effects()
    for t, e in kept:
        pb.add_timed_effect(t, e.fluent, e.value)
    for c, t in starts.items():
        pb.add_timed_effect(m.GlobalStartTiming(t), quiet(), em.FALSE())
        pb.add_timed_effect(m.GlobalStartTiming(t + QUIET_SLOT), quiet(), em.TRUE())
        pb.add_timed_effect(m.GlobalStartTiming(t), slot(c), em.TRUE())
        pb.add_timed_effect(m.GlobalStartTiming(t + QUIET_SLOT), slot(c), em.FALSE())
    return dropped


def _quiet_action(a, released, due, quiet, slot, unheld):
    """``a`` as ``quiet_horizon`` reads it (a new action of the same name and parameters)."""
    import unified_planning.model as m

    check = next((p for p in a.parameters if p.type == slot.signature[0].type), None)
    na = m.DurativeAction(a.name, {p.name: p.type for p in a.parameters}, a.environment)
    na.set_duration_constraint(a.duration)
    for interval, conds in a.conditions.items():
        for c in conds:
            if c.is_fluent_exp() and c.fluent() == released:
                na.add_condition(interval, quiet())
            elif c.is_fluent_exp() and c.fluent() == due and check is not None:
                na.add_condition(interval, unheld(c.args[0], check))
                na.add_condition(interval, slot(check))
            else:
                na.add_condition(interval, c)
    for timing, effs in a.effects.items():
        for e in effs:
            f = e.fluent.fluent()
            if f == released:
                continue
            if f == due and check is not None:
                na.add_effect(timing, unheld(e.fluent.args[0], check), e.value, e.condition)
            elif e.is_increase():
                na.add_increase_effect(timing, e.fluent, e.value, e.condition)
            elif e.is_decrease():
                na.add_decrease_effect(timing, e.fluent, e.value, e.condition)
            else:
                na.add_effect(timing, e.fluent, e.value, e.condition)
    return na


# horizons: the quiet copy, no metric (satisficing, as TAMER and Aries); windows as written
HORIZONS = Reading(metric=False, transforms=(QuietHorizon(),))
