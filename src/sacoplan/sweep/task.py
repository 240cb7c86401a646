"""One variant, as a worker runs it: apply the changes, check the baseline plan under them,
re-plan with the built-in solver (which validates its plan), score against the baseline.

``run_variant`` is top level and takes only picklable values, so a process pool or a Dask
worker can run it; the ``SweepContext`` (the instance and the baseline plan) is shipped to
each worker once by ``sacoplan.execute``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from sacoplan.errors import InputError, PlanningError
from sacoplan.instance import Instance
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import DEFAULT
from sacoplan.sweep.rows import FEASIBLE, INFEASIBLE, REJECTED, VariantRow, failure_place
from sacoplan.sweep.variants import Variant
from sacoplan.whatif import apply_changes, changed_preferences
from sacoplan.whatif.apply import plan_under_change
from sacoplan.whatif.compare import compare_scores


@dataclass(frozen=True)
class SweepContext:
    """What every worker needs for every variant, shipped once: the instance, the baseline plan
    and the optimizer's ``k``."""

    instance: Instance
    plan: tuple[Action, ...]  # the baseline plan
    k: int = 6


def run_variant(ctx: SweepContext, v: Variant) -> VariantRow:
    """Re-plan one variant and judge the baseline plan under it: the work of one task."""
    from sacoplan.solve.solver import solve
    from sacoplan.validate import validate_plan
    from sacoplan.validate.report import ValidationReport

    t0 = time.perf_counter()
    inst = ctx.instance
    plan = list(ctx.plan)
    prefs = changed_preferences(v.changes, DEFAULT)
    original = validate_plan(inst, plan, prefs)
    tiers, baseline = tuple(original.tiers), tuple(original.score)
    try:
        changed = apply_changes(inst, v.changes)
    except InputError as exc:
        return VariantRow(id=v.id, name=v.name, changes=v.text, tiers=tiers, baseline=baseline,
                          status=REJECTED, plan_valid=None, plan_violations=None,
                          failure=str(exc), fail_configuration=None, fail_side="",
                          fail_arrays="", score=(), delta=(), verdict="",
                          seconds=time.perf_counter() - t0)
    under = validate_plan(changed, plan_under_change(inst, changed, plan), prefs)
    plan_valid, plan_violations = under.valid, len(under.violations)
    try:
        new = solve(changed, prefs, k=ctx.k)
    except PlanningError as exc:
        config, side, arrays = failure_place(str(exc))
        return VariantRow(id=v.id, name=v.name, changes=v.text, tiers=tiers, baseline=baseline,
                          plan_valid=plan_valid, plan_violations=plan_violations,
                          status=INFEASIBLE, failure=str(exc),
                          fail_configuration=config, fail_side=side, fail_arrays=arrays,
                          score=(), delta=(), verdict="", seconds=time.perf_counter() - t0)
    solved = new.report
    if not isinstance(solved, ValidationReport):  # Solution.report is declared ``object``
        raise TypeError(f"the solver's report is not a ValidationReport: {solved!r}")
    cmp = compare_scores(original, solved)
    return VariantRow(id=v.id, name=v.name, changes=v.text, tiers=tiers, baseline=baseline,
                      plan_valid=plan_valid, plan_violations=plan_violations,
                      status=FEASIBLE, failure="",
                      fail_configuration=None, fail_side="", fail_arrays="", score=cmp.new,
                      delta=cmp.delta, verdict=cmp.verdict, seconds=time.perf_counter() - t0)
