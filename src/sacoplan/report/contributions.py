"""Who pays for the score: each tier's value split over configurations, arrays and joints.

The validator sums levels over (configuration, array) for colours, (configuration, joint) for
modes and joints for the plan levels; this redoes the split item by item from the same judged
states, and ``TierShare.total`` equals the tier's score (a test holds it to that).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from sacoplan.model.joints import JOINTS
from sacoplan.report.planview import PlanView
from sacoplan.rules.preferences import Preferences, array_colour_levels
from sacoplan.validate.report import ValidationReport
from sacoplan.validate.score import joint_plan_levels


@dataclass(frozen=True)
class Item:
    """What one configuration's array or joint adds to a tier: a cell of the score section."""

    configuration: int | None  # None for the plan levels (a joint over the whole plan)
    label: str  # the configuration's event, or "whole plan"
    unit: str  # an array (colour levels) or a joint (mode, plan levels)
    levels: tuple[tuple[str, int], ...]


@dataclass(frozen=True)
class TierShare:
    """One tier's score and who contributes to it, for the report's score section."""

    rank: int
    name: str
    value: int  # the validator's score for this tier
    total: int  # the sum of the shares below (equals value)
    by_unit: tuple[tuple[str, int], ...]  # array or joint -> share, largest first
    by_configuration: tuple[tuple[str, int], ...]  # configuration label -> share, largest first


def items(view: PlanView, report: ValidationReport) -> list[Item]:
    """Every contribution to the levels, configuration by configuration and for the whole plan."""
    events = {c.index: c.event for c in view.placement.configurations}
    out = []
    for jc in report.configurations:
        e = events[jc.index]
        label = f"{jc.index}: {e.id} {e.name}"
        for array, cols in jc.colours.items():
            lv = array_colour_levels(cols["P"], cols["L"], cols["S"], cols["E"])
            out.append(Item(jc.index, label, array, tuple(lv.items())))
        for joint, s in jc.joints.items():
            out.append(Item(jc.index, label, joint, (("mode", s.mode_cost),)))
    for joint in JOINTS:
        lv = joint_plan_levels(view.timelines[joint])
        out.append(Item(None, "whole plan", joint, tuple(lv.items())))
    return out


def tier_shares(view: PlanView, report: ValidationReport, prefs: Preferences
                ) -> list[TierShare]:
    """Each tier's value split by array or joint, so a controller sees where a score comes from."""
    all_items = items(view, report)
    out = []
    for rank, (tier, name, value) in enumerate(
            zip(prefs.tiers, report.tiers, report.score, strict=True), start=1):
        weights = dict(tier)
        by_unit: dict[str, int] = defaultdict(int)
        by_cfg: dict[str, int] = defaultdict(int)
        for it in all_items:
            share = sum(weights.get(n, 0) * v for n, v in it.levels)
            if share:
                by_unit[it.unit] += share
                by_cfg[it.label] += share
        out.append(TierShare(rank, name, value, sum(by_unit.values()),
                             _largest(by_unit), _largest(by_cfg)))
    return out


def _largest(d: dict[str, int]) -> tuple[tuple[str, int], ...]:
    return tuple(sorted(d.items(), key=lambda kv: -kv[1]))  # ties: configuration order
