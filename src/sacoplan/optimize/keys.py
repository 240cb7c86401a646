"""One int64 per score: the configuration-level tiers of a ``Preferences`` in mixed radix.

Why: the optimizer takes minima over hundreds of thousands of states with numpy. Scores are
compared lexicographically over tiers, and that order is compatible with addition, so if every
tier of every sum we form stays below its radix, the integer order of the keys *is* the
lexicographic order of the tier vectors and per-array minima can simply be added.

Every tier is a weighted sum of levels, hence the key is linear in the levels: the key of a
state is ``sum(coefficient[level] * value(level))``. Only configuration levels
(``CONFIG_LEVELS``) enter a key; tiers made only of plan levels get radix 1 and vanish.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product

import numpy as np

from sacoplan.errors import InputError
from sacoplan.rules.preferences import (
    COLOUR_LEVELS,
    CONFIG_LEVELS,
    MODE_COST,
    Preferences,
    array_colour_levels,
)

# Keys of illegal states. Legal keys stay below INF; up to 7 INF terms still fit in an int64,
# so sums of a side's terms never wrap round (they are clipped back to INF).
INF = 1 << 60
ARRAYS_PER_SIDE = 4
JOINTS_PER_SIDE = 5
# largest value a level takes for one *legal* array state (P, L, S never red; E may be red)
ARRAY_LEVEL_MAX = {"yellow-power": 1, "yellow-loads": 1, "yellow-shadow": 1,
                   "red-environment": 1, "yellow-environment": 1,
                   "rank-sum": 1 + 12 + 6 + 3 + 2}


@dataclass(frozen=True)
class KeyCodec:
    """Mixed-radix encoding of the configuration tiers of ``prefs``.

    ``capacity``: how many side scores may be added up and still compare exactly (1: one
    side; a whole-horizon solver summing keys over configurations passes their count × 2).
    """

    prefs: Preferences
    radices: tuple[int, ...]  # one per tier of prefs (1 for tiers without config levels)
    places: tuple[int, ...]  # place value of each tier
    coefficient: dict[str, int]  # key contribution of one unit of each config level
    colour_table: np.ndarray = field(compare=False, repr=False)  # see colour_keys
    _scored: dict = field(default_factory=dict, compare=False, repr=False)  # score_and_key

    @classmethod
    def build(cls, prefs: Preferences, capacity: int = 1) -> KeyCodec:
        """The codec of ``prefs``, with radices large enough for ``capacity`` added side scores."""
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        radices = []
        for tier in prefs.tiers:
            side_max = 0
            for name, w in tier:
                if name in COLOUR_LEVELS:
                    side_max += w * ARRAY_LEVEL_MAX[name] * ARRAYS_PER_SIDE
                elif name == "mode":
                    side_max += w * MODE_COST[-1] * JOINTS_PER_SIDE
            radices.append(side_max * capacity + 1)
        places = [1] * len(radices)
        total = 1
        for t in range(len(radices) - 1, -1, -1):
            places[t] = total
            total *= radices[t]
        if total > INF:
            raise InputError(
                f"preference weights too large for the optimizer: the configuration tiers "
                f"({', '.join(prefs.tier_names())}) need a key range of {total} "
                f"(radices {radices}), more than 2^60; lower the weights or merge tiers")
        coefficient = {name: sum(w * places[t] for t, tier in enumerate(prefs.tiers)
                                 for n, w in tier if n == name)
                       for name in CONFIG_LEVELS}
        table = np.array([sum(coefficient[n] * v for n, v in array_colour_levels(*c).items())
                          for c in product(range(3), repeat=4)], dtype=np.int64)
        return cls(prefs=prefs, radices=tuple(radices), places=tuple(places),
                   coefficient=coefficient, colour_table=table)

    @property
    def bound(self) -> int:
        """Every key this codec produces for at most ``capacity`` sides is below this."""
        return self.places[0] * self.radices[0] if self.radices else 1

    def encode(self, levels: dict[str, int]) -> int:
        """Key of a levels dict (plan levels are ignored)."""
        return sum(self.coefficient[n] * int(levels.get(n, 0)) for n in CONFIG_LEVELS)

    def score_and_key(self, levels: dict[str, int]) -> tuple[tuple[int, ...], int]:
        """``(prefs.score(levels), encode(levels))``, memoised by the levels: the optimizer
        materialises thousands of side states with a few dozen distinct levels."""
        at = tuple(levels.items())
        hit = self._scored.get(at)
        if hit is None:
            if len(self._scored) >= 4096:
                self._scored.clear()
            hit = self._scored[at] = (self.prefs.score(levels), self.encode(levels))
        return hit

    def decode(self, key: int) -> tuple[int, ...]:
        """The tier vector (as ``Preferences.score`` gives it, plan tiers 0) of a key."""
        if key >= INF:
            raise ValueError("key of an illegal state")
        return tuple((int(key) // p) % r for p, r in zip(self.places, self.radices,
                                                         strict=True))

    def colour_keys(self, c: np.ndarray) -> np.ndarray:
        """Colour part of the key of an array state, for colour arrays shaped (4, ...) = P, L,
        S, E (any further shape): a lookup in the keys of the 81 colour combinations, built
        from the rule book's ``array_colour_levels`` so that the levels have one definition."""
        c = np.asarray(c).astype(np.int16)
        return self.colour_table[((c[0] * 3 + c[1]) * 3 + c[2]) * 3 + c[3]]

    def mode_key(self, mode: int) -> int:
        """Key of one joint's mode (A, P, K = 0, 1, 2)."""
        return self.coefficient["mode"] * MODE_COST[mode]

