"""External planning engines (UP engines, LPG, command-line PDDL planners) for ``sacoplan
solve --planner NAME``.

Two layers, the second built on the first:

- ``engines/``: one engine on one problem in a child process killed hard at the timeout —
  the registry (``ENGINES``, adapters by kind), ``run_engine``, ``EngineStatus``, the one
  plan-line reader.
- the planning run: ``run`` (``plan_external``: compile → engine → convert → stitch →
  validate), ``windows`` (chained windows, retries, fallback), ``chain`` (the state a window
  plan leaves), ``attempt`` (one engine on one compiled problem), ``convert`` (plan lines →
  plan actions), ``portfolio``, ``solution`` (records), ``scores``, ``progress``;
  ``engines/profiles``: what each engine's problems get (the model itself comes from
  ``sacoplan.pddl``).

The planning names are imported on first use, so that the engine worker, which imports this
package, does not load the compiler and the validator. See docs/planners.md.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from sacoplan.planners.engines import (
    ENGINES,
    EngineResult,
    EngineSpec,
    EngineStatus,
    PddlText,
    Reading,
    available_engines,
    run_engine,
)

_LAZY = {
    "plan_external": "sacoplan.planners.run",
    "DEFAULT_TIMEOUT_S": "sacoplan.planners.run",
    "plan_portfolio": "sacoplan.planners.portfolio",
    "portfolio_engines": "sacoplan.planners.portfolio",
    "ExternalPlanningError": "sacoplan.planners.solution",
    "ExternalSolution": "sacoplan.planners.solution",
    "WindowOutcome": "sacoplan.planners.solution",
    "compare_text": "sacoplan.planners.scores",
    "score_ratio": "sacoplan.planners.scores",
    "stderr_progress": "sacoplan.planners.progress",
}

__all__ = ["ENGINES", "EngineResult", "EngineSpec", "EngineStatus", "PddlText", "Reading",
           "available_engines", "run_engine", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
