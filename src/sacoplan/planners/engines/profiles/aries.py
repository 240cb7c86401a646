"""Aries' engine profile: what Aries' problems get and why (docs/planners.md, "Engine
profiles").

- Every problem grounded with constant action costs (``ground.GroundCosts``): Aries takes
  only constant action costs (ours are static functions of the parameters), and lifted its
  search deepens per action template (medium-2 window 4 from its own chained state timed out
  at 90 and 120 s, grounded 5.2 s; the lifted easy-1 horizon timed out at 100 s, grounded
  1.6 s). ``aries``: no metric ("Real types are not supported" and only constant costs; it
  plans satisficing); ``aries-anytime``: the metric, improved on in its anytime mode.
- Its planning horizon sized from the problem's end (``planning_horizon``), in the engine
  process's environment.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.ground import GroundCosts
from sacoplan.planners.engines.spec import Reading

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem

__all__ = ["SATISFICING", "METRIC", "planning_horizon"]

SATISFICING = Reading(metric=False, transforms=(GroundCosts(),))
METRIC = Reading(metric=True, transforms=(GroundCosts(),))


def planning_horizon(problem: EngineProblem) -> dict[str, str]:
    """The environment of Aries' process for ``problem``. Aries bounds plan time by its own
    planning horizon (ARIES_PLANNING_HORIZON): measured here, windows spanning more than
    about 10 000 s (easy-1 window 2: 18 000 s) were never solved while shorter ones took a
    few seconds, and with the bound raised they solve. Set in the engine process only (a
    value the user set wins): set in sacoplan's own process, the first problem's value stayed
    for every later one (a test suite that built an easy-1 window first left 100 000, and
    Aries then timed out on easy-2's horizon, which needs 1 089 100; measured: 60 s without a
    plan, against 6–7 s)."""
    return {"ARIES_PLANNING_HORIZON": str(max(100_000, 10 * (int(problem.end_s) + 10)))}
