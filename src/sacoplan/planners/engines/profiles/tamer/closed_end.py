"""TAMER's window problems closed by one timed literal instead of one per joint.

The ten timed literals that take every joint's ``(released j)`` away at the window's end (its
configuration start + 0.1) become one, which ends ``(window-open)``, a fact every action that
needs ``released`` also needs, with the same timing. A stricter problem: no joint acts after
the window's end, not even after its check (which the written problem allows and the window
chain rejects, ``outside_window``), so each of its plans is a plan of the written one.

Why, measured (docs/planners.md, "TAMER's engine profile"): TAMER's forward search on easy-2
window 3 from the built-in plan's state (k = 1: 70 ground actions, a 19-action plan) found no
plan in 67 s of CPU with the ten deletes at one instant after which the checks must come, and
one in 2.4 s with the one fact (``weight`` 1.0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.transform import Transform, require, same_actions

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult

# the one fact that closes the window (TAMER's guide reads it too)
WINDOW_OPEN = "window-open"


@dataclass(frozen=True)
class ClosedEnd(Transform):
    """``(window-open)``, true until the window's end, where one timed literal ends it in
    place of the per-joint ``released`` deletes; every action that needs ``released`` needs
    it too, wherever it needs ``released``. Not over all for every such action:
    ``sc-untrack`` needs ``released`` only at its start, and the stop at the window's end (a
    carried autotrack that reaches its target there, its ``stop-open`` window from end − 0.1
    to end + 0.1) then fits only with an at-start condition (medium-2 window 1 had no plan in
    TAMER's reading: 100 s of CPU without one, 5.5 s with it)."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """The closed copy; ``TransformError`` when ``problem`` has no timed delete of
        ``released`` (not a window of the model)."""
        import unified_planning.model as m

        from sacoplan.pddl.domain import RELEASED

        require(RELEASED.in_problem(problem), self, "the problem has no fluent 'released'")
        deletes = [e for effs in problem.timed_effects.values() for e in effs
                   if RELEASED.names(e.fluent) and e.value.is_false()]
        require(deletes, self, "no timed literal deletes 'released' (not a window problem)")
        out = problem.clone()
        env = out.environment
        window_open = m.Fluent(WINDOW_OPEN, env.type_manager.BoolType(), environment=env)
        out.add_fluent(window_open, default_initial_value=False)
        out.set_initial_value(window_open(), True)
        fve = env.free_vars_extractor
        for a in out.actions:
            for when in [w for w, cs in a.conditions.items()
                         if any(RELEASED.names(fx) for c in cs for fx in fve.get(c))]:
                a.add_condition(when, window_open())
        timed = [(t, e) for t, effs in out.timed_effects.items() for e in effs]
        out.clear_timed_effects()
        closed_at = set()
        for t, e in timed:
            if RELEASED.names(e.fluent) and e.value.is_false():
                if t not in closed_at:
                    closed_at.add(t)
                    out.add_timed_effect(t, window_open(), False)
                continue
            out.add_timed_effect(t, e.fluent, e.value)
        return same_actions(problem, out, self)
