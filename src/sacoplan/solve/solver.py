"""The built-in solver end to end: candidates → horizon DP per side → segments → validation.

The plan is validated by the same validator users run before anyone sees it; an invalid plan is
a bug in the solver and is reported as violations, never written.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from sacoplan.errors import PlanningError
from sacoplan.model.instance import Instance
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.candidates import make_candidate_fn
from sacoplan.solve.horizon import SideSolution, solve_side
from sacoplan.solve.segments import nominal_event_starts, segment_actions


@dataclass
class Solution:
    actions: list[Action]
    sides: list[SideSolution]
    report: object  # sacoplan.validate ValidationReport
    seconds: float
    greedy: bool

    @property
    def score(self) -> tuple[int, ...]:
        return self.report.score  # type: ignore[attr-defined]


def solve(inst: Instance, prefs: Preferences, *, greedy: bool = False, k: int = 6) -> Solution:
    from sacoplan.validate import validate_plan

    t0 = time.perf_counter()
    configs = inst.configurations
    cand_fn = make_candidate_fn(inst, prefs, k)
    sides = [solve_side(inst, side, configs, prefs, cand_fn, greedy=greedy)
             for side in ("port", "stbd")]
    actions = segment_actions(inst, nominal_event_starts(inst))
    for s in sides:
        actions.extend(s.actions)
    actions.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    report = validate_plan(inst, actions, prefs)
    seconds = time.perf_counter() - t0
    if report.violations:
        lines = "\n".join(f"  {v}" for v in report.violations[:20])
        raise PlanningError(f"the built-in solver's plan breaks {len(report.violations)} "
                            f"rule(s); nothing written:\n{lines}")
    return Solution(actions=actions, sides=sides, report=report, seconds=seconds, greedy=greedy)
