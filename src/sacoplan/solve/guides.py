"""Guide paths whose side states are optimal as a whole: the SARJ's path first, then each
BGA's path over the options that are optimal *under that SARJ state*.

Why: the bounds' per-joint paths (``bounds.joint_paths``) pick each joint's states from the
projection of all optimal side states, so a BGA may follow a state that is optimal only under
a SARJ angle its own SARJ does not take; the candidate built from them (the optimal state
nearest) then turns where the relaxed path did not (medium-2: 326° against a proven 0°).
Fixing the SARJ path and restricting each BGA to its optimal options under it gives side
states that are optimal in every configuration, with a relaxed cost that meets the bound
wherever the relaxation's choices were compatible (medium-2: 0°). A guide is a candidate
only: the DP schedules it or not, the validator judges the plan; it claims nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import K, P, Target, sarj_of, side_bgas
from sacoplan.optimize.keys import INF
from sacoplan.optimize.side import SideOptimum, state_index
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import (
    OptimumFn,
    PlanCodec,
    joint_paths,
    layout_states,
    plan_setup,
    with_locks,
)


def sarj_consistent_guides(configs: Sequence[Configuration], optimum: OptimumFn, side: str,
                           stages: dict[str, list[list[Target]]], initial: dict[str, Target],
                           rides: list[bool], codec: PlanCodec,
                           sarj_path: list[Target] | None = None,
                           ) -> dict[str, list[Target]] | None:
    """Per joint of ``side``, a state per configuration (the initial state first): the SARJ
    on ``sarj_path`` (configurations 1 on; default: its own least path over ``stages``), each
    BGA on a least path over its options optimal under the SARJ's state there (the
    projection ``stages`` where that SARJ state is not an optimal one, e.g. a coupled pair's
    SARJ). None when a joint has no path."""
    sarj = sarj_of(side)
    if sarj_path is None:
        ((key, path_of),) = joint_paths([initial[sarj]], [stages[sarj]], rides, codec)
        if key >= INF:
            return None
        sarj_path = path_of()
    bgas = side_bgas(side)
    restricted: dict[str, list[list[Target]]] = {j: [] for j in bgas}
    for ci in range(1, len(configs)):
        opt = optimum(configs[ci], side)
        per_bga = _options_under(opt, sarj_path[ci - 1])
        for i, j in enumerate(bgas):
            restricted[j].append(per_bga[i] if per_bga is not None else stages[j][ci - 1])
    out = {sarj: [initial[sarj], *sarj_path]}
    for j, (key, path_of) in zip(bgas, joint_paths([initial[j] for j in bgas],
                                                   [restricted[j] for j in bgas], rides,
                                                   codec), strict=True):
        if key >= INF:
            return None
        out[j] = [initial[j], *path_of()]
    return out


def _options_under(opt: SideOptimum, state: Target) -> list[list[Target]] | None:
    """Each BGA's optimal options (with the lock at each parked angle) under the SARJ state,
    a lock the loads rules do not need read as the park it scores as; None where that SARJ
    state is not optimal."""
    mode, angle = state
    s = state_index(mode, angle, opt.n)
    if opt.side_keys[s] != opt.key and mode == K:
        s = state_index(P, angle, opt.n)
    if opt.side_keys[s] != opt.key:
        return None
    every = layout_states(opt.n)
    return [with_locks([every[c] for c in np.flatnonzero(row).tolist()])
            for row in opt.optimal_options_all(np.array([s]))]




def side_guides(inst: Instance, prefs: Preferences, optimum: OptimumFn, side: str,
                stages: dict[str, list[list[Target]]],
                guides: dict[str, list[Target]] | None = None
                ) -> dict[str, list[Target]] | None:
    """``sarj_consistent_guides`` of one side with the instance's initial state, rides and
    plan codec; None where the preferences give no plan-tier codec or a joint no path.
    ``guides``: the bounds' per-joint paths over the same ``stages``, whose SARJ path is
    then taken as it is."""
    setup = plan_setup(inst, prefs)
    if setup.codec is None:
        return None
    sarj = sarj_of(side)
    sarj_path = guides[sarj][1:] if guides and sarj in guides else None
    return sarj_consistent_guides(inst.configurations, optimum, side, stages, setup.initial,
                                  setup.rides, setup.codec, sarj_path)


__all__ = ["sarj_consistent_guides", "side_guides"]
