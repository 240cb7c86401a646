"""Command-line PDDL planners a user installed (OPTIC, POPF), through UP's ``PDDLPlanner``.

UP's ``PDDLPlanner`` writes the problem with ``PDDLWriter`` (renaming where PDDL needs it),
runs ``_get_cmd`` and reads the plan file back, mapping names with ``get_item_named``. OPTIC and
POPF print their plans on standard output, improving ones one after the other, so the command
is wrapped to send standard output to the plan file, and the reader keeps only the last plan.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

_PLAN_LINE = re.compile(r"^\s*\d+(?:\.\d*)?\s*:\s*\([^()]*\)\s*(?:\[\s*\d+(?:\.\d*)?\s*\])?\s*$")


def last_plan(stdout: str) -> list[str]:
    """The last block of plan lines in a planner's output (OPTIC and POPF print each better
    plan after a '; Plan found' / ';;;; Solution Found' header)."""
    blocks: list[list[str]] = []
    current: list[str] | None = None
    for raw in stdout.splitlines():
        line = raw.strip()
        if _PLAN_LINE.match(line):
            if current is None:
                current = []
                blocks.append(current)
            current.append(line)
        elif line and not line.startswith(";"):
            current = None
        elif "plan found" in line.lower() or "solution found" in line.lower():
            current = None
    return blocks[-1] if blocks else []


def make_engine_class(exe: str, engine_name: str):
    """A UP PDDLPlanner subclass running ``exe DOMAIN PROBLEM``; built on demand so that UP is
    imported only in the worker."""
    from unified_planning.engines import PDDLPlanner, PlanGenerationResultStatus
    from unified_planning.model import ProblemKind

    class CommandLinePlanner(PDDLPlanner):
        def __init__(self) -> None:
            super().__init__(needs_requirements=True)

        @property
        def name(self) -> str:
            return engine_name

        def _get_cmd(self, domain_filename: str, problem_filename: str,
                     plan_filename: str) -> list[str]:
            return ["sh", "-c", 'exec "$0" "$1" "$2" > "$3"', exe, domain_filename,
                    problem_filename, plan_filename]

        def _get_engine_epsilon(self) -> Fraction | None:
            return Fraction(1, 1000)

        def _plan_from_file(self, problem, plan_filename, get_item_named):
            lines = last_plan(Path(plan_filename).read_text(errors="replace"))
            if not lines:
                return None
            return self._plan_from_str(problem, "\n".join(lines) + "\n", get_item_named)

        def _result_status(self, problem, plan, retval=0, log_messages=None):
            if plan is not None:
                return PlanGenerationResultStatus.SOLVED_SATISFICING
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
        def get_credits(**kwargs):
            return None

    return CommandLinePlanner


def run_command_planner(spec, domain: Path, problem: Path, seconds: float) -> dict:
    from unified_planning.io import PDDLReader

    from sacoplan.planners.worker import _status_of, up_plan_lines

    exe = spec.executable()
    if exe is None:
        return {"status": "unavailable", "plan_lines": [],
                "message": f"none of {', '.join(spec.executables)} is on PATH"}
    pb = PDDLReader().parse_problem(str(domain), str(problem))
    planner = make_engine_class(exe, spec.name)()
    res = planner.solve(pb, timeout=max(0.5, seconds - 0.3))
    lines = up_plan_lines(res.plan) if res.plan is not None else []
    return {"status": "solved" if lines else _status_of(res.status), "plan_lines": lines,
            "message": f"{Path(exe).name}: {res.status.name}"}
