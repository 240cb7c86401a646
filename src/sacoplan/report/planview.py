"""The plan as the validator sees it: where it places the events and what each joint does.

The report draws exactly what was judged, so it asks the validator's own stages
(``place_events``, ``simulate``) rather than reading the actions again; their violations are
already in the ``ValidationReport`` and are dropped here.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from sacoplan.instance import Instance
from sacoplan.model.joints import TURN_POS
from sacoplan.plan.actions import Action
from sacoplan.rules import timing
from sacoplan.validate.segments import Placement, place_events
from sacoplan.validate.simulate import JointTimeline, Move, simulate, well_formed


@dataclass(frozen=True)
class PlanView:
    """The plan as the validator sees it (event placement, joint timelines), shared by every
    panel."""

    placement: Placement
    timelines: Mapping[str, JointTimeline]
    horizon_s: int  # plan seconds from the horizon start to its end
    h0: int  # absolute seconds of plan time 0


def plan_view(instance: Instance, actions: list[Action]) -> PlanView:
    """The placement and simulation of a plan's well-formed actions, for drawing even an invalid
    plan."""
    kept = [a for a in actions if well_formed(a) is None]
    scratch: list = []  # the violations: the ValidationReport has them
    placement = place_events(instance, kept, scratch)
    timelines = simulate(kept, instance.initial_state, instance.timeline.sarj_rate, scratch)
    h0 = instance.horizon_start * 60
    return PlanView(placement=placement, timelines=MappingProxyType(timelines),
                    horizon_s=instance.horizon_end * 60 - h0, h0=h0)


def turns(tl: JointTimeline) -> Iterator[tuple[Move, int, int]]:
    """Each turn of the joint with the angle it starts from and its degrees (the Gantt and the
    angle panels draw the same turns)."""
    turn_from = iter(tl.turn_from)
    for m in tl.moves:
        a = m.action
        if a.name.startswith("turn"):
            frm = next(turn_from)
            yield m, frm, timing.distance(frm, a.to_angle, a.name == TURN_POS)
