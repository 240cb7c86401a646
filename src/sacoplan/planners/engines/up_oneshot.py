"""A UP one-shot engine (``OneshotPlanner``): TAMER, Aries, Kairos."""

from __future__ import annotations

from pathlib import Path

from sacoplan.planners.engines.result import EngineOutcome
from sacoplan.planners.engines.spec import EngineSpec
from sacoplan.planners.engines.status import EngineStatus
from sacoplan.planners.engines.up_base import UpAdapter, up_message, up_plan_lines

# seconds kept back from the engine's own timeout for the worker to write its result
RESULT_MARGIN_S = 0.3


class UpOneshotAdapter(UpAdapter):
    """A UP engine asked for one plan."""

    def solve(self, spec: EngineSpec, workdir: Path, seconds: float, options: dict
              ) -> EngineOutcome:
        """Run the one-shot engine within the time left."""
        given, left = self.input_and_time(spec, workdir, seconds, RESULT_MARGIN_S)
        pb = given.problem
        factory = pb.environment.factory  # type: ignore[attr-defined]
        params = {**dict(spec.params), **options}
        with factory.OneshotPlanner(name=spec.up_name, params=params or None) as planner:
            planner.skip_checks = True  # engines under-declare TILs (UP #670); we validate
            if given.heuristic is None:
                res = planner.solve(pb, timeout=left)
            else:
                res = planner.solve(pb, heuristic=given.heuristic, timeout=left)
        plan = given.plan_back(res.plan) if res.plan is not None else None
        lines = up_plan_lines(plan) if plan is not None else []
        status = EngineStatus.SOLVED if lines else EngineStatus.from_up(res.status)
        return EngineOutcome(status, tuple(lines), up_message(res, bool(lines)))
