"""Segment actions: the event times a plan chose (RULINGS §8)."""

from __future__ import annotations

from sacoplan.instance import Instance
from sacoplan.plan.actions import Action


def nominal_event_starts(inst: Instance) -> list[int]:
    """Each event's start in seconds from the horizon start, flexible ones at their latest."""
    h0 = inst.horizon_start
    return [(b - h0) * 60 for b in inst.timeline.nominal_boundaries()[:-1]]


def segment_actions(inst: Instance, starts: list[int]) -> list[Action]:
    """The ``segment`` actions that place the events at ``starts``."""
    end = (inst.horizon_end - inst.horizon_start) * 60
    bounds = list(starts) + [end]
    return [Action(bounds[i], "segment", (e.id,), bounds[i + 1] - bounds[i])
            for i, e in enumerate(inst.timeline.events)]
