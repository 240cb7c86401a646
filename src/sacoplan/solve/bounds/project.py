"""Projections of a side's optimal states onto each of its joints.

Why: each joint's sequence of planned states is drawn from the projection of the optimal side
states onto that joint (docs/optimizer.md, "Lower bounds"); the per-joint paths run over them.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from sacoplan.model.joints import K, P, Target
from sacoplan.optimize.side import SideOptimum, state_of


def side_projections(opt: SideOptimum) -> list[list[Target]]:
    """For the SARJ and each BGA of the side, the states it holds in some optimal side state,
    plus, for each parked angle, the lock at that angle (a lock held through neighbouring
    configurations where it is not required scores as Park, docs/preferences.md). In layout
    order, which is ``with_locks``'s (autotrack, park, lock, by angle): read off masks over
    the layout (``side_projections_by_lists`` is the reference)."""
    n = opt.n
    optimal = opt.side_keys == opt.key
    masks = np.concatenate([optimal[None], opt.optimal_options_all(np.flatnonzero(optimal))])
    masks[:, n + 1:] |= masks[:, 1:n + 1]  # the lock at each parked angle
    every = layout_states(n)
    return [[every[i] for i in row] for row in
            (np.flatnonzero(mask).tolist() for mask in masks)]


@lru_cache(maxsize=8)
def layout_states(n: int) -> tuple[Target, ...]:
    """``state_of`` of every layout index (cached: the projections and ``guides`` read states
    off masks over the layout)."""
    return tuple(state_of(i, n) for i in range(2 * n + 1))


def with_locks(states: list[Target]) -> list[Target]:
    """``states`` plus the lock at each parked angle, sorted in layout order: a lock held where
    it is not required scores as Park, so the bounds and ``tighten`` must offer it."""
    have = set(states)
    extra = [Target(K, a) for m, a in states if m == P and Target(K, a) not in have]
    return sorted(have | set(extra), key=lambda s: (s[0], -1 if s[1] is None else s[1]))
