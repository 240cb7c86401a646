"""One number for the PDDL metric that orders plans exactly as the score vector does.

The score is a vector of tiers, compared lexicographically (RULINGS §6, docs/preferences.md);
tier i is a weighted sum of levels. With R_i an upper bound on how much tier i can differ
between two plans of the problem, the weights

    W_last = 1,   W_i = 1 + Σ_{j>i} W_j · R_j

make Σ W_i · tier_i order plans exactly as the vector: a difference of one unit in tier i
outweighs any difference in all the tiers after it. Each level then costs
coeff(level) = Σ_i W_i · weight_i(level) per unit. Ranges are computed per problem (so a small
window problem gets small numbers): colour and mode from the spread of the candidate states,
plan levels from how many turns and locks the problem lets a plan make (docs/pddl.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.rules.preferences import LEVELS, Preferences

FLOAT_EXACT = 2**53


@dataclass(frozen=True)
class Scalarisation:
    """The metric: a weight per level that keeps the tiers apart, and the bounds it was built
    from."""

    tier_weights: tuple[int, ...]
    coefficients: dict[str, int]  # per level unit
    ranges: dict[str, int]  # per level: bound on its difference between two plans
    exact_below_2_53: bool

    def cost(self, levels: dict[str, int]) -> int:
        """The metric's value for ``levels``."""
        return sum(self.coefficients[n] * levels.get(n, 0) for n in LEVELS)

    def describe(self) -> list[str]:
        """The metric in words, for the problem file's header."""
        lines = ["metric = sum over levels of coefficient x level:"]
        for n in LEVELS:
            if self.coefficients[n]:
                lines.append(f"  {n:<20} x {self.coefficients[n]}  (range {self.ranges[n]})")
        return lines


def scalarise(prefs: Preferences, ranges: dict[str, int],
              maxima: dict[str, int] | None = None) -> Scalarisation:
    """``ranges``: bound on each level's difference between two plans; ``maxima``: bound on
    its value (default: the range), to check that plan-cost stays exact in doubles."""
    tiers = prefs.tiers
    tier_range = [sum(w * ranges.get(n, 0) for n, w in tier) for tier in tiers]
    weights = [0] * len(tiers)
    acc = 0  # Σ_{j>i} W_j R_j
    for i in range(len(tiers) - 1, -1, -1):
        weights[i] = 1 + acc
        acc += weights[i] * tier_range[i]
    coeff = dict.fromkeys(LEVELS, 0)
    for W, tier in zip(weights, tiers, strict=True):
        for n, w in tier:
            coeff[n] += W * w
    maxima = maxima or ranges
    top = sum(coeff[n] * maxima.get(n, 0) for n in LEVELS)
    return Scalarisation(tuple(weights), coeff, dict(ranges), top < FLOAT_EXACT)
