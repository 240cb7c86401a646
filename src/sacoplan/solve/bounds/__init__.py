"""Lower bounds on every score tier of a whole-horizon plan, and the gap of a plan to them.

Why: the solver's optimality is exact per configuration, but a horizon plan chains states
through schedules; a bound says how far from the optimum a plan can be, and where it meets
the plan's value, that tier is proven optimal. The argument is in docs/optimizer.md
("Lower bounds"); in short:

- configuration tiers: every side of every configuration scores at least its exact optimum
  (``optimize_side``), and lexicographic order is compatible with addition, so the sum of the
  optima bounds the configuration tiers lexicographically; when a plan meets it on every
  configuration tier, each of its side states is one of the optimal ones;
- plan tiers (direction changes, turn distance, lock cycles), given that: each joint's own
  sequence of planned states is drawn from the projection of the optimal side states onto that
  joint, so a shortest path per joint over those projections, with a relaxed transition cost
  (no schedule, no other joint, turns at least as cheap as any real way of moving), is a lower
  bound on that joint's part; the joints' parts add up.

The per-joint shortest paths are also what the solver uses to propose candidate states that
are aware of turn distance and direction (``guides``).

The modules, one concept each: ``codec`` (plan keys and joint states as int64), ``project``
(the optimal side states projected onto each joint), ``relax`` (the relaxed transition costs),
``paths`` (per-joint shortest paths), ``assemble`` (the bounds of an instance assembled, and a
plan's score against them). Reference forms of the kernels, which only tests call, are in
tests/solve/bounds_reference.py.
"""

from sacoplan.solve.bounds.assemble import (
    HorizonBounds,
    OptimumFn,
    PlanSetup,
    SideBounds,
    TierBound,
    bounds_text,
    combine_bounds,
    horizon_bounds,
    initial_levels,
    plan_setup,
    side_bounds,
    side_stages,
)
from sacoplan.solve.bounds.codec import PlanCodec, state_arrays
from sacoplan.solve.bounds.paths import joint_paths
from sacoplan.solve.bounds.project import layout_states, side_projections, with_locks
from sacoplan.solve.bounds.relax import edge_column, ride_possible, stage_costs_many

__all__ = [
    "HorizonBounds", "OptimumFn", "PlanCodec", "PlanSetup", "SideBounds", "TierBound",
    "bounds_text", "combine_bounds", "edge_column", "horizon_bounds", "initial_levels",
    "joint_paths", "layout_states", "plan_setup", "ride_possible", "side_bounds",
    "side_projections", "side_stages", "stage_costs_many", "state_arrays", "with_locks",
]
