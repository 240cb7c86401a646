"""TemPEST's engine profile (``up-tempest``: an SMT-based temporal planner on z3).

- **Registered by us**: up-tempest 0.1.0 registers no engine name with unified-planning 1.3,
  so ``OneshotPlanner(name="tempest")`` finds nothing; ``register`` adds it to the problem's
  UP environment in the engine process (``EngineSpec.up_register``).
- **Grounded, no metric** (``READING``, as Aries' satisficing reading): on UP's
  ``PDDLReader`` reading of our files TemPEST fails with ``'NoneType' object has no attribute
  'is_object_exp'`` — the reader leaves the numeric fluents that are set only where they
  apply (``turn-pos-seconds`` where ``can-turn-pos`` holds) undefined elsewhere, and TemPEST's
  encoder asks ``initial_value`` of every grounding of a static fluent. Grounded
  (``ground.GroundCosts``) no such fluent is left. Measured so (docs/planners.md): easy-2's
  window 1 (k = 1, 201 ground actions) has no plan after 100 s of TemPEST's search.
"""

from __future__ import annotations

from sacoplan.planners.engines.profiles.ground import GroundCosts
from sacoplan.planners.engines.spec import Reading

__all__ = ["READING", "register"]

READING = Reading(metric=False, transforms=(GroundCosts(),))


def register(environment: object) -> None:
    """Add TemPEST to ``environment``'s engine factory under the name ``tempest``."""
    factory = environment.factory  # type: ignore[attr-defined]
    if "tempest" not in factory.engines:
        factory.add_engine("tempest", "tempest.engine", "TempestEngine")
