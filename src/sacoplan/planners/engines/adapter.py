"""The one engine interface: an adapter per kind of engine (``factory.ADAPTERS``), as UP has
one ``Engine`` base for its engines.

An adapter works on both sides of the process boundary: in the parent, ``write_inputs`` puts
what the engine reads into the run's folder (PDDL text, or a pickled UP problem); in the
worker, ``solve`` runs the engine and returns an ``EngineOutcome``. Adapters import their
engine's packages only inside these methods, so that the registry stays cheap to import.
"""

from __future__ import annotations

import importlib.util
from abc import ABC, abstractmethod
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem
    from sacoplan.planners.engines.result import EngineOutcome
    from sacoplan.planners.engines.spec import EngineSpec

# the files of a run's folder that the parent writes (the worker writes ``result.json``)
JOB_FILE = "job.json"  # engine, seconds left, options
DOMAIN_FILE = "domain.pddl"
PROBLEM_FILE = "problem.pddl"


class EngineAdapter(ABC):
    """How one kind of engine is run in the worker: what it needs installed, its inputs, its
    solve call."""

    def unavailable(self, spec: EngineSpec) -> str | None:
        """Why ``spec``'s engine cannot run here, None when it can."""
        if spec.module and importlib.util.find_spec(spec.module) is None:
            return f"Python package {spec.module} is not installed"
        return None

    def write_inputs(self, spec: EngineSpec, problem: EngineProblem, workdir: Path
                     ) -> dict[str, str]:
        """Parent side: the engine's input in ``workdir`` — here the PDDL text, as
        ``domain.pddl`` and ``problem.pddl``. Returns environment variables the engine
        process needs. May raise: the run is then an error, no process is started."""
        (workdir / DOMAIN_FILE).write_text(problem.domain_text, encoding="utf-8")
        (workdir / PROBLEM_FILE).write_text(problem.problem_text, encoding="utf-8")
        return {}

    @abstractmethod
    def solve(self, spec: EngineSpec, workdir: Path, seconds: float, options: dict
              ) -> EngineOutcome:
        """Worker side: run the engine on the input in ``workdir`` for about ``seconds``
        (the parent's hard kill is the real limit). An engine's failure is a status; an
        exception is reported as an error by the worker."""
