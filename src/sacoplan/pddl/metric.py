"""The metric's coefficients for one problem (``weights.scalarise`` over this problem's
ranges): colour levels and mode from the spread of the candidate states of its
configurations, plan levels from how many turns and locks it lets a plan make."""

from __future__ import annotations

from collections.abc import Sequence

from sacoplan.model.joints import JOINTS, K
from sacoplan.model.vocabulary import SIDES
from sacoplan.pddl.candidates import PlanningModel
from sacoplan.pddl.weights import Scalarisation, scalarise
from sacoplan.rules.preferences import COLOUR_LEVELS, LEVELS

TURNS_PER_TRANSITION = 2  # plan-level bound used for the metric weights (docs/pddl.md)

__all__ = ["problem_scalarisation", "TURNS_PER_TRANSITION"]


def problem_scalarisation(model: PlanningModel, configs: Sequence[int], transitions: int
                          ) -> Scalarisation:
    """The metric's weights for a problem over ``configs``, tiers kept strictly apart."""
    ranges = dict.fromkeys(LEVELS, 0)
    maxima = dict.fromkeys(LEVELS, 0)
    for ci in configs:
        for side in SIDES:
            cs = model.cands[(side, ci)]
            if not cs:
                continue
            for n in COLOUR_LEVELS:
                vals = [c.levels[n] for c in cs]
                ranges[n] += max(vals) - min(vals)
                maxima[n] += max(vals)
            hi = max(c.levels["mode"] for c in cs)
            lo = min(c.levels["mode"] - sum(1 for m, _ in c.targets if m == K) for c in cs)
            ranges["mode"] += hi - lo
            maxima["mode"] += hi
    per = TURNS_PER_TRANSITION * transitions * len(JOINTS)
    ranges["direction-changes"] = maxima["direction-changes"] = per
    ranges["turn-distance"] = maxima["turn-distance"] = per * 359
    ranges["lock-cycles"] = maxima["lock-cycles"] = per
    return scalarise(model.prefs, ranges, maxima)
