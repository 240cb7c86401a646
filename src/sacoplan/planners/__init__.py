"""External planning engines (UP engines and command-line PDDL planners) for ``sacoplan
solve --planner NAME``.

- ``engines``: the registry and ``run_engine`` — one engine, one PDDL problem, in a child
  process killed hard at the timeout.
- ``worker``: that child process.
- ``lpg``: LPG run directly, with a reader for its temporal plan lines (up-lpg 0.1.3's fails).
- ``cmdline``: OPTIC/POPF on PATH through UP's PDDLPlanner.
- ``plans``: engine lines → plan actions, score comparison.
- ``run``: compile → engines → convert → stitch windows → validate; the portfolio.

See docs/planners.md.
"""

from sacoplan.planners.engines import (
    ENGINES,
    EngineResult,
    EngineSpec,
    available_engines,
    run_engine,
)

__all__ = ["ENGINES", "EngineResult", "EngineSpec", "available_engines", "run_engine"]
