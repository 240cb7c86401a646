"""The engine layer: one engine on one problem, in a child process killed hard at the timeout.

- ``spec``, ``factory``: ``EngineSpec`` records registered by name (``ENGINES``) and the
  adapter of each kind of engine (``ADAPTERS``), as UP's ``engines/factory.py``.
- ``adapter``: the one engine interface; ``up_base``, ``up_oneshot``, ``up_anytime``, ``lpg``,
  ``cmdline``: the adapters (UP one-shot and anytime engines on the pickled UP problem; the
  LPG binary and command-line planners on the PDDL text).
- ``profiles``: what each engine's problems get beyond the model, and why (transforms with a
  map-back, listed by the ``EngineSpec``'s ``Reading``).
- ``runner``: ``run_engine`` (parent side); ``worker``: the child process; ``proc``: killing
  process trees.
- ``status``, ``result``: ``EngineStatus``, ``EngineOutcome`` / ``EngineResult`` and
  ``result.json``; ``planlines``: the one plan-line reader; ``problem``: what a problem must
  offer (``PddlText`` for text-only ones).

Nothing here imports UP or the compiler at module level, so the worker starts fast.
"""

from sacoplan.planners.engines.factory import (
    ENGINES,
    PORTFOLIO_ORDER,
    available_engines,
    unavailable_reason,
)
from sacoplan.planners.engines.problem import EngineProblem, PddlText
from sacoplan.planners.engines.result import EngineResult
from sacoplan.planners.engines.runner import run_engine
from sacoplan.planners.engines.spec import EngineSpec, Reading
from sacoplan.planners.engines.status import EngineStatus

__all__ = ["ENGINES", "PORTFOLIO_ORDER", "EngineProblem", "EngineResult", "EngineSpec",
           "EngineStatus", "PddlText", "Reading", "available_engines", "run_engine",
           "unavailable_reason"]
