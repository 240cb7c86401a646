"""TAMER's engine profile: what TAMER's problems get and why (docs/planners.md, "Engine
profiles").

- Windows: ``ClosedEnd`` (one timed literal closes the window: easy-2 window 3 from no plan in
  67 s of CPU to 2.4 s), then ``Narrow`` (the shorter way round, one stop per target, over-all
  conditions also at the start: medium-1 window 7 from no plan in 90 s to 4 s; a lock inside a
  stop on medium-2 window 10 that VAL rejected), and its search guided by ``WindowGuide``
  (medium-2 window 12 from no plan in 300 s to 3.2 s).
- Horizons: grounded (``GroundCosts``; TAMER finds no horizon plan either way, measured: easy-1
  k = 1 lifted no plan in 100 s, k = 0 grounded none in 90 s).
- Both: no metric (easy-1 window 1: 103 s with it, 19 s without); one candidate per side and
  greedy best-first search (``factory.ENGINES``: the compiler's k and up-tamer's weight are
  settings of the run, not changes of the problem).
"""

from __future__ import annotations

from sacoplan.planners.engines.profiles.ground import GroundCosts
from sacoplan.planners.engines.profiles.tamer.closed_end import ClosedEnd
from sacoplan.planners.engines.profiles.tamer.guide import WindowGuide
from sacoplan.planners.engines.profiles.tamer.narrow import Narrow
from sacoplan.planners.engines.spec import Reading

__all__ = ["WINDOWS", "HORIZONS"]

WINDOWS = Reading(metric=False, transforms=(ClosedEnd(), Narrow()), guide=WindowGuide())
HORIZONS = Reading(metric=False, transforms=(GroundCosts(),))
