"""A UP anytime engine (``AnytimePlanner``): Aries optimising the metric.

Each better plan is written to ``result.json`` as it comes, so the plan found so far survives
the parent's hard kill at the timeout (``runner.run_engine`` reads it back as solved). The run
stops by itself when the engine has not improved its plan for ``QUIET_S`` seconds: Aries
improves within a second or two of its first plan, then searches on until the timeout without
proving optimality.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from sacoplan.planners.engines.result import EngineOutcome, write_result
from sacoplan.planners.engines.spec import EngineSpec
from sacoplan.planners.engines.status import EngineStatus
from sacoplan.planners.engines.up_base import UpAdapter, up_message, up_plan_lines
from sacoplan.planners.engines.up_oneshot import RESULT_MARGIN_S

QUIET_S = 5.0  # an anytime engine that has not improved its plan for this long is stopped


class UpAnytimeAdapter(UpAdapter):
    """A UP engine run in anytime mode, improving its plan until the time is up."""

    def solve(self, spec: EngineSpec, workdir: Path, seconds: float, options: dict
              ) -> EngineOutcome:
        """Run the engine in anytime mode until the deadline."""
        t_end = time.monotonic() + seconds
        given, left = self.input_and_time(spec, workdir, seconds, RESULT_MARGIN_S)
        pb = given.problem
        state: dict = {"best": None, "last": None, "at": time.monotonic()}
        done = threading.Event()

        def consume() -> None:
            factory = pb.environment.factory  # type: ignore[attr-defined]
            try:
                with factory.AnytimePlanner(name=spec.up_name, params=options or None) as p:
                    p.skip_checks = True  # engines under-declare TILs (UP #670); we validate
                    for res in p.get_solutions(pb, timeout=left):
                        state["last"] = res
                        if res.plan is not None:
                            plan = given.plan_back(res.plan)
                            lines = tuple(up_plan_lines(plan))
                            write_result(workdir, EngineOutcome(
                                EngineStatus.SOLVED, lines, "anytime: best plan so far"))
                            state["best"], state["at"] = (res, lines), time.monotonic()
            finally:
                done.set()

        threading.Thread(target=consume, daemon=True).start()
        while not done.wait(0.1):
            now = time.monotonic()
            if now > t_end or (state["best"] is not None and now - state["at"] > QUIET_S):
                break
        if state["best"] is not None:
            res, lines = state["best"]
            return EngineOutcome(EngineStatus.SOLVED, lines, res.status.name)
        if state["last"] is not None:
            return EngineOutcome(EngineStatus.from_up(state["last"].status), (),
                                 up_message(state["last"], False))
        return EngineOutcome(EngineStatus.TIMEOUT, (), "TIMEOUT")
