"""How the per-joint paths encode plan keys and joint states for numpy: the plan tiers as
one int64 (``PlanCodec``), a state as a mode code and an angle, a direction as an index.

Why: the relaxation (``relax``) and the paths (``paths``) work on int64 arrays, and both read
the same encoding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sacoplan.model.joints import A, K, P, Target
from sacoplan.rules.preferences import PLAN_LEVELS, Preferences

NO_ANGLE = -1  # the angle of a state that has none (autotrack)


@dataclass(frozen=True)
class PlanCodec:
    """Plan tiers of a Preferences as one int64 (mixed radix), like ``optimize.keys``."""

    tiers: tuple[int, ...]  # indices into prefs.tiers
    radices: tuple[int, ...]
    places: tuple[int, ...]
    coef: dict[str, int]

    @classmethod
    def build(cls, prefs: Preferences, tiers: list[int], configs: int) -> PlanCodec | None:
        """None when the keys would not fit an int64 (then no plan-tier bound is given)."""
        top = {"direction-changes": 2 * configs, "turn-distance": 360 * configs,
               "lock-cycles": configs}
        radices = [sum(w * top[name] for name, w in prefs.tiers[t]) + 1 for t in tiers]
        places = [1] * len(tiers)
        total = 1
        for i in range(len(tiers) - 1, -1, -1):
            places[i] = total
            total *= radices[i]
        if total >= 1 << 61:
            return None
        coef = {name: sum(w * places[i] for i, t in enumerate(tiers)
                          for nm, w in prefs.tiers[t] if nm == name) for name in PLAN_LEVELS}
        return cls(tuple(tiers), tuple(radices), tuple(places), coef)

    def decode(self, key: int) -> list[int]:
        """The tier values a key stands for."""
        return [(int(key) // p) % r for p, r in zip(self.places, self.radices, strict=True)]


DIRS = (0, 1, -1)  # index 0: no motion yet, 1: last motion positive, 2: negative
# the modes as plain ints for numpy: comparing arrays with the IntEnum members made numpy
# look attributes up on them, call after call (a sixth of the per-joint paths' time)
A_INT, P_INT, K_INT = int(A), int(P), int(K)
K3 = np.arange(3)  # the direction indices k


def state_arrays(states: list[Target]) -> tuple[np.ndarray, np.ndarray]:
    """States as (mode codes, angles) int64 arrays: the form the relaxation and the paths read."""
    mode = np.array([m for m, _ in states], dtype=np.int64)
    ang = np.array([NO_ANGLE if a is None else a for _, a in states], dtype=np.int64)
    return mode, ang
