"""Preferences (RULINGS §6) as a score vector, and how a preferences file reorders/reweights it.

Levels, named for files and reports:

- per array and configuration (colour, RULINGS §6.1): ``yellow-power``, ``yellow-loads``,
  ``yellow-shadow``, ``red-environment``, ``yellow-environment``, ``rank-sum``
  (rank = 1 + 12·P + 6·L + 3·S + E);
- per joint and configuration: ``mode`` (Autotrack 0, Park 1, Lock/Latch 2);
- per plan: ``direction-changes``, ``turn-distance`` (degrees), ``lock-cycles`` (lock/latch
  actions: Park–Lock–Park at one angle is replaced by Lock throughout).

A score is the vector of tiers, most important first; a tier is a weighted sum of levels (the
default: one level per tier, weight 1). Vectors compare lexicographically; since that order is
compatible with addition, the side and configuration sums can be optimised term by term.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sacoplan.errors import InputError, excerpt
from sacoplan.model.vocabulary import RED, YELLOW
from sacoplan.parse.toml_schema import AnyOf, Items, Table, check, load_toml

COLOUR_LEVELS = ("yellow-power", "yellow-loads", "yellow-shadow", "red-environment",
                 "yellow-environment", "rank-sum")
CONFIG_LEVELS = COLOUR_LEVELS + ("mode",)
PLAN_LEVELS = ("direction-changes", "turn-distance", "lock-cycles")
LEVELS = CONFIG_LEVELS + PLAN_LEVELS
MODE_COST = (0, 1, 2)  # autotrack, park, lock/latch


def array_colour_levels(p: int, l: int, s: int, e: int) -> dict[str, int]:  # noqa: E741
    """The colour levels of one array's state that the score counts."""
    return {
        "yellow-power": int(p == YELLOW), "yellow-loads": int(l == YELLOW),
        "yellow-shadow": int(s == YELLOW), "red-environment": int(e == RED),
        "yellow-environment": int(e == YELLOW), "rank-sum": 1 + 12 * p + 6 * l + 3 * s + e,
    }


@dataclass(frozen=True)
class Preferences:
    """The score's tiers and their weights: the default order of docs/preferences.md, or a
    preference file's."""

    tiers: tuple[tuple[tuple[str, int], ...], ...] = field(
        default_factory=lambda: tuple(((name, 1),) for name in LEVELS))

    def score(self, levels: dict[str, int]) -> tuple[int, ...]:
        """The lexicographic score of a plan's levels, most important tier first."""
        return tuple(sum(w * levels.get(name, 0) for name, w in tier) for tier in self.tiers)

    def tier_names(self) -> list[str]:
        """Each tier's name as the summary and reports print it."""
        return [" + ".join(n if w == 1 else f"{w}·{n}" for n, w in tier) for tier in self.tiers]

    def weights(self, level: str) -> list[int]:
        """Weight of ``level`` in each tier (0 where absent)."""
        return [dict(tier).get(level, 0) for tier in self.tiers]


DEFAULT = Preferences()
SCHEMA = Table({"order": Items(AnyOf((str, Items(str)))), "weights": Table(values=int)})
MAX_WEIGHT = 10**6


def read_preferences(path: str | Path) -> Preferences:
    """``order = ["yellow-power", ["yellow-loads", "yellow-shadow"], ...]`` and ``[weights]``.

    A level listed alone is a tier; a list of levels is one tier summing them with their
    weights. Levels left out do not count.
    """
    src = str(path)
    data = load_toml(path)
    check(data, SCHEMA, src)
    order = data.get("order", [[n] for n in LEVELS])
    weights = data.get("weights", {})
    for name, w in weights.items():
        if name not in LEVELS:
            raise InputError(f"unknown level {excerpt(name)} in [weights] (levels: "
                             f"{', '.join(LEVELS)})", file=src)
        if not 0 <= w <= MAX_WEIGHT:
            raise InputError(f"weight of {name!r} must be an integer 0-{MAX_WEIGHT}", file=src)
    tiers = []
    seen: set[str] = set()
    for i, entry in enumerate(order, start=1):
        names = [entry] if isinstance(entry, str) else list(entry)
        for n in names:
            if n not in LEVELS:
                raise InputError(f"unknown level {excerpt(n)} in order entry {i} (levels: "
                                 f"{', '.join(LEVELS)})", file=src)
            if n in seen:
                raise InputError(f"level {n!r} appears twice in order", file=src)
            seen.add(n)
        tiers.append(tuple((n, int(weights.get(n, 1))) for n in names))
    return Preferences(tiers=tuple(tiers))
