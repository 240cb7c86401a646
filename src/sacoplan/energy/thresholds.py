"""Energy activation thresholds θ of eq. 5.

θ(a_i) is the least energy at start(a_i) that lets the satellite perform a_i and reach the next
mandatory activity a_j with at least θ(a_j), every optional activity in between cancelled and
the pointing and payload strategy rebuilt accordingly (π[a_i → a_j]). The fictitious last
activity sits at the horizon end with θ = ``energy.final_min``.

A cancelled download still deletes its file onboard (§4.3) when the data was recorded: the
ground cannot know, so π[a_i → a_j] keeps that deletion (the conservative side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sacoplan.energy.model import EnergyModel, Piece, timeline
from sacoplan.energy.propagation import INFEASIBLE, psi_bisection, psi_recursion, restrict
from sacoplan.energy.rules import Activity, Infeasible, activity, instantiate, removal
from sacoplan.energy.scenario import Scenario
from sacoplan.energy.tc import SyntheticTC


@dataclass(frozen=True)
class Segment:
    """π[a_i → a_j]: its pieces, where it ends and the energy required there."""

    pieces: list[Piece]
    end: int
    required: float


def _acts(sc: Scenario, plan: list[SyntheticTC]) -> list[Activity]:
    return [activity(s, sc.system, sc.ground_rules.delete) for s in plan]


def segment(sc: Scenario, plan: list[SyntheticTC], i: int, required_next: float,
            model: EnergyModel, keep: set[int] | None = None) -> Segment | None:
    """π[a_i → a_j] of the (time-ordered) ``plan`` under ``model``; ``None`` if the rules cannot
    chain a_i with the mandatory activities. ``keep`` adds activities that stay in (default: the
    mandatory ones and a_i)."""
    acts = _acts(sc, plan)
    j = next((k for k in range(i + 1, len(plan)) if plan[k].mandatory), None)
    end = sc.end if j is None else plan[j].time
    t_i = plan[i].time

    def source(k: int) -> int | None:
        """The acquisition whose file the download ``k`` sends."""
        return next((m for m in range(k - 1, -1, -1)
                     if plan[m].kind == "ACQ" and plan[m].acq_id == plan[k].acq_id), None)

    chosen = {k for k, s in enumerate(plan) if k == i or s.mandatory or (keep and k in keep)}
    removals: list[Activity] = []
    for k, s in enumerate(plan):
        if k in chosen or s.kind != "DL":
            continue
        src = source(k)
        # a cancelled download whose file may be on board (acquired by a_i itself or before it)
        # is deleted anyway (§4.3)
        if (sc.ground_rules.delete and t_i < s.time < end and src is not None
                and plan[src].time <= t_i):
            removals.append(removal(s, sc.system))
            chosen.add(src)
    # a download (or deletion) needs its file: keep the acquisition that made it, so that the
    # model performs it (it lies before a_i, outside the segment)
    for k in list(chosen):
        if plan[k].kind == "DL":
            src = source(k)
            if src is not None:
                chosen.add(src)
    kept: list[Activity] = [acts[k] for k in sorted(chosen)] + removals
    try:
        tcs = instantiate(kept, sc.system, sc.ground_rules, sc.start)
    except Infeasible:
        return None
    pieces, _ = timeline(sc.system, model, tcs, sc.start, sc.end)
    return Segment(restrict(pieces, plan[i].time, end), end, required_next)


def thresholds(sc: Scenario, plan: list[SyntheticTC], model: EnergyModel | None = None,
               method: str = "recursion") -> list[float]:
    """θ of every activity of ``plan`` (time order), by backward propagation from the end.

    ``INFEASIBLE`` (inf) marks an activity that not even a full battery makes safe.
    """
    model = model or sc.m1
    plan = sorted(plan, key=lambda s: (s.time, 0 if s.kind == "ACQ" else 1))
    psi = psi_recursion if method == "recursion" else psi_bisection
    theta = [INFEASIBLE] * len(plan)
    required = sc.e_final  # θ(a_{n+1})
    for i in range(len(plan) - 1, -1, -1):
        j = next((k for k in range(i + 1, len(plan)) if plan[k].mandatory), None)
        req = sc.e_final if j is None else theta[j]
        if math.isinf(req):
            continue
        seg = segment(sc, plan, i, req, model)
        if seg is not None:
            theta[i] = psi(seg.pieces, req, sc.system.emin, sc.system.emax)
    del required
    return theta


def round_up(x: float, decimals: int) -> float:
    """Thresholds are sent rounded up: a rounded threshold is never less safe."""
    f = 10**decimals
    return math.ceil(x * f - 1e-9) / f
