"""Command-line PDDL planners a user installed (OPTIC, POPF), through UP's ``PDDLPlanner``.

UP's ``PDDLPlanner`` writes the problem with ``PDDLWriter`` (renaming where PDDL needs it) and
runs ``_get_cmd``. OPTIC and POPF print their plans on standard output, improving ones one
after the other, so the command is wrapped to send standard output to the plan file, and the
plan is read with the shared reader: the last *complete* plan of the output
(``planlines.last_complete_plan``; a block cut off by UP's kill at the timeout does not count),
its names mapped back with the writer's ``get_item_named``.
"""

from __future__ import annotations

import shutil
from fractions import Fraction
from pathlib import Path

from sacoplan.planners.engines.adapter import DOMAIN_FILE, PROBLEM_FILE, EngineAdapter
from sacoplan.planners.engines.planlines import PlanLine, last_complete_plan
from sacoplan.planners.engines.result import EngineOutcome
from sacoplan.planners.engines.spec import EngineSpec
from sacoplan.planners.engines.status import EngineStatus

# seconds kept back from the planner's timeout for the worker to write its result
RESULT_MARGIN_S = 0.3


def find_executable(spec: EngineSpec) -> str | None:
    """The first of ``spec.executables`` on PATH."""
    for exe in spec.executables:
        path = shutil.which(exe)
        if path:
            return path
    return None


def make_engine_class(exe: str, engine_name: str):  # noqa: ANN201 - a UP engine class
    """A UP PDDLPlanner subclass running ``exe DOMAIN PROBLEM``; built on demand so that UP is
    imported only in the worker. It keeps the planner's output (``output``) and the writer's
    name map (``item_named``) for the caller to read the plan: which plan is complete depends
    on whether the planner was stopped, which ``_plan_from_file`` is not told."""
    from unified_planning.engines import PDDLPlanner, PlanGenerationResultStatus
    from unified_planning.model import ProblemKind

    class CommandLinePlanner(PDDLPlanner):
        def __init__(self) -> None:
            super().__init__(needs_requirements=True)
            self.output = ""
            self.item_named = None

        @property
        def name(self) -> str:
            return engine_name

        def _get_cmd(self, domain_filename: str, problem_filename: str,
                     plan_filename: str) -> list[str]:
            return ["sh", "-c", 'exec "$0" "$1" "$2" > "$3"', exe, domain_filename,
                    problem_filename, plan_filename]

        def _get_engine_epsilon(self) -> Fraction:
            return Fraction(1, 1000)  # UP asks every temporal PDDLPlanner for it

        def _plan_from_file(self, problem, plan_filename, get_item_named):  # noqa: ANN001,ANN202
            self.output = Path(plan_filename).read_text(errors="replace")
            self.item_named = get_item_named
            return None  # read by the caller, once the status says whether it was stopped

        def _result_status(self, problem, plan, retval=0, log_messages=None):  # noqa: ANN001,ANN202
            if retval != 0:
                return PlanGenerationResultStatus.INTERNAL_ERROR
            return PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY

        @staticmethod
        def supported_kind() -> ProblemKind:
            return ProblemKind(version=2)

        @staticmethod
        def supports(problem_kind: ProblemKind) -> bool:
            return True

        @staticmethod
        def get_credits(**kwargs):  # noqa: ANN003,ANN205
            return None

    return CommandLinePlanner


def _unmangled(line: PlanLine, item_named) -> PlanLine:  # noqa: ANN001
    """``line`` with the names PDDLWriter wrote mapped back to the problem's."""
    action = item_named(line.name).name
    args = tuple(item_named(a).name for a in line.args)
    return PlanLine(line.start, action, args, line.duration)


class CommandLineAdapter(EngineAdapter):
    """A planner binary on PATH, on the PDDL text read by UP's ``PDDLReader``."""

    def unavailable(self, spec: EngineSpec) -> str | None:
        """A command-line planner also needs its executable on PATH."""
        if find_executable(spec) is None:
            return f"none of {', '.join(spec.executables)} is on PATH"
        return super().unavailable(spec)

    def solve(self, spec: EngineSpec, workdir: Path, seconds: float, options: dict
              ) -> EngineOutcome:
        """Run the planner on the written PDDL files through UP's command-line planner support."""
        from unified_planning.engines import PlanGenerationResultStatus as UpStatus
        from unified_planning.io import PDDLReader

        exe = find_executable(spec)
        if exe is None:
            return EngineOutcome(EngineStatus.UNAVAILABLE, (), self.unavailable(spec) or "")
        pb = PDDLReader().parse_problem(str(workdir / DOMAIN_FILE), str(workdir / PROBLEM_FILE))
        planner = make_engine_class(exe, spec.name)()
        res = planner.solve(pb, timeout=max(0.5, seconds - RESULT_MARGIN_S))
        # a planner UP stopped at the timeout, or that crashed, may have been cut mid-plan
        ended = res.status not in (UpStatus.TIMEOUT, UpStatus.INTERNAL_ERROR)
        plan = last_complete_plan(planner.output, ended=ended)
        lines = tuple(_unmangled(p, planner.item_named).text() for p in plan)
        status = EngineStatus.SOLVED if lines else EngineStatus.from_up(res.status)
        return EngineOutcome(status, lines, f"{Path(exe).name}: {res.status.name}")
