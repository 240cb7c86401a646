"""Energy activation thresholds θ of eq. 5.

θ(a_i) is the least energy at start(a_i) that lets the satellite perform a_i and reach the next
mandatory activity a_j with at least θ(a_j), every optional activity in between cancelled and
the pointing and payload strategy rebuilt accordingly (π[a_i → a_j], built with
``Scenario.prediction_rules``). The fictitious last activity sits at the horizon end with
θ = ``energy.final_min``.

π[a_i → a_j] is what the onboard does when it takes a_i and rejects every optional activity up to
a_j. So a cancelled download still deletes its file (§4.3) when the file may be on board (its
acquisition is a_i itself or lies before a_i), and a cancelled activity still shapes the
onboard's decisions while it is pending (``rules.cancelled``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sacoplan.energy.model import EnergyModel, Piece, timeline
from sacoplan.energy.propagation import INFEASIBLE, psi_bisection, psi_recursion, restrict
from sacoplan.energy.rules import Activity, Infeasible, activity, cancelled, instantiate, removal
from sacoplan.energy.scenario import Scenario
from sacoplan.energy.tc import BasicTC, SyntheticTC

START = -1  # index of the fictitious first activity, at the horizon start


@dataclass(frozen=True)
class Segment:
    """π[a_i → a_j]: its pieces, where it ends and the energy required there."""

    pieces: list[Piece]
    end: int
    required: float


def _next_mandatory(plan: list[SyntheticTC], i: int) -> int | None:
    return next((k for k in range(i + 1, len(plan)) if plan[k].mandatory), None)


def _source(plan: list[SyntheticTC], k: int) -> int | None:
    """The acquisition whose file the download ``k`` sends."""
    return next((m for m in range(k - 1, -1, -1)
                 if plan[m].kind == "ACQ" and plan[m].acq_id == plan[k].acq_id), None)


def segment_activities(sc: Scenario, plan: list[SyntheticTC], i: int, files: bool = True
                       ) -> tuple[list[Activity], int]:
    """The activities of π[a_i → a_j] over the whole horizon, and where the segment ends.

    Kept: a_i, every mandatory activity, the acquisition each kept download (or deletion) needs
    (it lies before a_i: the model needs the file). Between a_i and a_j, each cancelled optional
    activity is either the deletion of its file (a download whose file may be on board) or a
    pending-only activity. ``i = START``: from the horizon start, every optional one cancelled.
    ``files = False``: no optional acquisition was performed before a_i, no file to delete.
    """
    j = _next_mandatory(plan, i)
    end = sc.end if j is None else plan[j].time
    t_i = sc.start if i == START else plan[i].time
    chosen = {k for k, s in enumerate(plan) if k == i or s.mandatory}
    extra: list[Activity] = []
    for k, s in enumerate(plan):
        if k in chosen or not t_i < s.time < end:
            continue
        src = _source(plan, k) if s.kind == "DL" else None
        if (files and sc.ground_rules.delete and src is not None and i != START
                and plan[src].time <= t_i):
            extra.append(removal(s, sc.system))
            chosen.add(src)
        else:
            extra.append(cancelled(s))
    for k in list(chosen):
        if plan[k].kind == "DL":
            src = _source(plan, k)
            if src is not None:
                chosen.add(src)
    acts = [activity(plan[k], sc.system, sc.ground_rules.delete) for k in sorted(chosen)]
    return acts + extra, end


def predict(sc: Scenario, activities: list[Activity]) -> list[BasicTC]:
    """The ground's prediction of what the onboard sends for ``activities``: the onboard's own
    decision rules (``Scenario.prediction_rules``), nothing before its first commit end.
    Raises ``Infeasible`` when the onboard could not chain them."""
    return instantiate(activities, sc.system, sc.prediction_rules, sc.start,
                       not_before=sc.first_commit_end)


def segment(sc: Scenario, plan: list[SyntheticTC], i: int, required_next: float,
            model: EnergyModel, files: bool = True) -> Segment | None:
    """π[a_i → a_j] of the (time-ordered) ``plan`` under ``model``; ``None`` if the rules cannot
    chain a_i with the mandatory activities."""
    acts, end = segment_activities(sc, plan, i, files)
    try:
        tcs = predict(sc, acts)
    except Infeasible:
        return None
    pieces, _ = timeline(sc.system, model, tcs, sc.start, sc.end)
    t_i = sc.start if i == START else plan[i].time
    return Segment(restrict(pieces, t_i, end), end, required_next)


def _ordered(plan: list[SyntheticTC]) -> list[SyntheticTC]:
    return sorted(plan, key=lambda s: (s.time, 0 if s.kind == "ACQ" else 1))


def thresholds(sc: Scenario, plan: list[SyntheticTC], model: EnergyModel | None = None,
               method: str = "recursion") -> list[float]:
    """θ of every activity of ``plan`` (time order), by backward propagation from the end.

    ``INFEASIBLE`` (inf) marks an activity that not even a full battery makes safe.
    """
    model = model or sc.m1
    plan = _ordered(plan)
    psi = psi_recursion if method == "recursion" else psi_bisection
    theta = [INFEASIBLE] * len(plan)
    for i in range(len(plan) - 1, -1, -1):
        theta[i] = _theta(sc, plan, i, theta, model, psi)
    return theta


def _theta(sc: Scenario, plan: list[SyntheticTC], i: int, theta: list[float],
           model: EnergyModel, psi=psi_recursion, files: bool = True) -> float:
    j = _next_mandatory(plan, i)
    req = sc.e_final if j is None else theta[j]
    if math.isinf(req):
        return INFEASIBLE
    seg = segment(sc, plan, i, req, model, files)
    return INFEASIBLE if seg is None else psi(seg.pieces, req, sc.system.emin, sc.system.emax)


def start_requirement(sc: Scenario, plan: list[SyntheticTC],
                      model: EnergyModel | None = None) -> float:
    """The least energy at the horizon start from which every mandatory activity is carried out
    when the onboard rejects every optional one.

    Its chain of mandatory thresholds is not θ's: with every optional activity rejected no
    optional file is on board, so none is deleted. (Once the onboard takes an optional activity,
    its θ covers what follows, deletions included.)
    """
    model = model or sc.m1
    plan = _ordered(plan)
    theta = [INFEASIBLE] * len(plan)
    for i in range(len(plan) - 1, -1, -1):
        if plan[i].mandatory:
            theta[i] = _theta(sc, plan, i, theta, model, files=False)
    return _theta(sc, plan, START, theta, model)


def round_up(x: float, decimals: int) -> float:
    """Thresholds are sent rounded up: the written value is never below ``x`` (no slack: the
    floating-point error of ``x * 10**decimals`` is corrected in ``x``'s own terms)."""
    f = 10**decimals
    k = math.ceil(x * f)
    if (k - 1) / f >= x:  # x * f rounded up past an integer
        k -= 1
    elif k / f < x:  # x * f rounded down onto one
        k += 1
    return k / f
