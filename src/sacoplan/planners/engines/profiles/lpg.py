"""LPG's engine profile: its horizon problems padded so that LPG-td 1.4 can count their timed
literals (``PadRepeatedDeletes``, in the parent, on the UP timed effects before the writer),
and its plans read back in PDDL 2.1's time (``after_timed_literals``, in the worker).

**The padding.** LPG builds one interval per stretch of time a timed fact holds
(``make_timed_fct_vector``). It sizes that table as "every timed add, plus one for each fact
whose first timed literal is a delete", but makes one interval per delete that follows no
timed add. A fact that the timed literals delete at every configuration start and only actions
add back (``released``, the BGAs' ``may-turn``) overflows the table: on the easy-1 horizon,
``malloc(): corrupted top size`` and exit -6 (easy-2 and medium-1: -6, -11). A window has one
configuration start, so each fact is deleted once there and LPG runs: windows are not padded.

So LPG's copy adds such a fact back ``PAD`` before each repeated delete. That adds nothing a
valid plan can use: the delete comes ``PAD`` later, and the configuration ending there stops
being ``current`` before the added stretch begins (its delete is moved ``PAD + CURRENT_LEAD``
earlier), so the check of that configuration, which needs ``(released j)`` given back by the
check itself, cannot follow anything done in the stretch. A joint that was not checked in time
stays unchecked: the goal ``(held j c)`` is still out of reach, as in our problem.

**Its time.** LPG keeps times in single precision and starts an action at the very instant of
the timed literal that enables it (a check at 9000.1 printed as 9000.0996); see
``after_timed_literals``.

Nothing here imports UP at module level: the worker reads LPG's plan with this module.
"""

from __future__ import annotations

import bisect
import math
import re
from collections import defaultdict
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import TYPE_CHECKING

from sacoplan.planners.engines.planlines import PlanLine
from sacoplan.planners.engines.profiles.transform import Transform, require, same_actions
from sacoplan.planners.engines.spec import Reading

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult

__all__ = ["HORIZONS", "PAD", "CURRENT_LEAD", "PadRepeatedDeletes", "after_timed_literals"]

PAD = Fraction(1, 20)
CURRENT_LEAD = Fraction(1, 100)


@dataclass(frozen=True)
class PadRepeatedDeletes(Transform):
    """Each repeated timed delete of ``released`` or ``may-turn`` (one that follows another
    timed delete of the fact with no timed add between) preceded by a timed add ``PAD``
    earlier, and the ``current`` deletes at those instants moved ``PAD + CURRENT_LEAD``
    earlier (module docstring). Only these two facts may be added back: nothing needs them at
    the start alone but moves that must last past the delete (turns, over all), or checks
    (which need the configuration current). Facts of other fluents are left as they are
    (none in our model)."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """The padded copy (``problem`` itself unchanged when it has no repeated delete: a
        horizon of one configuration); ``TransformError`` when it has no timed delete of
        ``released`` at all (not a horizon of the model)."""
        import unified_planning.model as m

        from sacoplan.pddl.domain import CURRENT, MAY_TURN, RELEASED

        paddable = (RELEASED, MAY_TURN)
        timed = [(Fraction(t.delay), e) for t, effs in problem.timed_effects.items()
                 for e in effs]
        require(any(RELEASED.names(e.fluent) and e.value.is_false() for _, e in timed), self,
                "no timed literal deletes 'released' (not a horizon problem)")
        events: dict[object, list[tuple[Fraction, bool]]] = defaultdict(list)
        for t, e in timed:
            if any(h.names(e.fluent) for h in paddable):
                events[e.fluent].append((t, e.value.is_true()))
        repeated: dict[object, set[Fraction]] = {}
        for fact, seq in events.items():
            seq.sort(key=lambda ev: ev[0])
            times = {t for i, (t, add) in enumerate(seq)
                     if not add and i > 0 and not seq[i - 1][1]}
            if times:
                repeated[fact] = times
        out = problem.clone()
        if not repeated:
            return same_actions(problem, out, self)
        padded_at = {t for ts in repeated.values() for t in ts}
        out.clear_timed_effects()
        em = out.environment.expression_manager
        for t, e in timed:
            if CURRENT.names(e.fluent) and e.value.is_false() and t in padded_at:
                out.add_timed_effect(m.GlobalStartTiming(t - PAD - CURRENT_LEAD), e.fluent,
                                     e.value)
                continue
            if e.value.is_false() and t in repeated.get(e.fluent, ()):
                out.add_timed_effect(m.GlobalStartTiming(t - PAD), e.fluent, em.TRUE())
            out.add_timed_effect(m.GlobalStartTiming(t), e.fluent, e.value)
        return same_actions(problem, out, self)


_TIL = re.compile(r"\(at ([0-9.]+) ")
AFTER_TIL = Fraction(1, 1000)  # how far after a timed literal an action is put back
FOLLOWS = Fraction(3, 1000)  # an action starting this close after another's end follows it


def after_timed_literals(plan: list[PlanLine], problem_text: str) -> list[PlanLine]:
    """LPG's plan in PDDL 2.1's reading of time. LPG keeps times in single precision and
    starts an action at the very instant of the timed literal that enables it (at 9000.1,
    which it holds and prints as 9000.0996): in PDDL 2.1 (VAL) the two are mutex, and at
    9000.0996 the literal has not happened yet. Such an action is put back a millisecond after
    the literal (``AFTER_TIL``), and so is every action LPG started right after the end of a
    moved one (within ``FOLLOWS``: medium-1 window 8, the BGA phase switch after a SARJ turn),
    so LPG's order stays; every other time is LPG's."""
    tils = sorted({Fraction(t) for t in _TIL.findall(problem_text)})
    start = [p.start for p in plan]
    moved = [False] * len(plan)
    for i, p in enumerate(plan):
        t = _literal_at(tils, p.start)
        if t is not None:
            start[i], moved[i] = t + AFTER_TIL, True
    queue = [i for i, m in enumerate(moved) if m]
    while queue:
        i = queue.pop()
        end_before = plan[i].start + plan[i].duration
        for k, q in enumerate(plan):
            if not moved[k] and end_before - FOLLOWS / 3 <= q.start <= end_before + FOLLOWS:
                start[k], moved[k] = q.start + (start[i] - plan[i].start), True
                queue.append(k)
    return [replace(p, start=s) if m else p for p, s, m in zip(plan, start, moved, strict=True)]


def _literal_at(tils: list[Fraction], x: Fraction) -> Fraction | None:
    """The timed literal LPG meant by a start printed as ``x``, if any: LPG's single-precision
    times land within a few units in the last place of the literal's (30599.9 came back as
    30599.8984, one unit below the nearest single, 30599.9004)."""
    i = bisect.bisect_left(tils, x)
    near = tils[max(0, i - 1):i + 1]
    if not near:
        return None
    t = min(near, key=lambda t: abs(t - x))
    ulp = 2.0 ** (math.frexp(float(t) or 1.0)[1] - 24)
    return t if abs(float(x - t)) <= max(5e-4, 3 * ulp) else None


# horizons padded; windows as written (one configuration start: nothing to pad)
HORIZONS = Reading(transforms=(PadRepeatedDeletes(),))
