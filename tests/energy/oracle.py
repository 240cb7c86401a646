"""An independent oracle of the energy thresholds, for the tests.

It recomputes eq. 5 from docs/energy.md alone: it builds π[a_i → a_j] with its own reading of
the decision rules, plays the resulting telecommands with its own forward simulator of the
energy model, and finds θ(a_i) by bisection on the energy at start(a_i). It shares nothing with
``propagation.py``, ``thresholds.py``, ``rules.py`` or ``model.py``: it reads the ``Scenario``
built by the scenario reader (plain numbers) and the fields of the synthetic TCs, and works on
tuples of its own. Where it and the package disagree, one of them misreads the documentation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# pointing codes of TC_PF_PTG, and the transient mode of an ongoing maneuver
SB, MIS, DLK, MAN = 0, 1, 2, 3
STANDBY = (SB, -1)
# the order of TCs sharing one time tag (docs/energy.md, "Synthetic plan files")
TIE = {"OFF": 0, "RM": 1, "PTG": 2, "ON": 3, "ACQ": 4, "DL": 4}


class Unplaceable(Exception):
    """The rules cannot chain the activities (a TC would be needed in the past)."""


@dataclass(frozen=True)
class Act:
    """One synthetic TC of the plan, as the oracle sees it."""

    kind: str  # "ACQ" or "DL"
    time: int
    file: int
    mandatory: bool
    threshold: float
    duration: int
    station: int
    from_sb: int
    to_sb: int


def acts_of(plan) -> list[Act]:
    """The plan's synthetic TCs in time order (an acquisition before a download at one time)."""
    out = [Act(s.kind, s.time, s.acq_id, s.threshold < 0, s.threshold, s.duration, s.station,
               s.max_du_from_standby, s.max_du_to_standby) for s in plan]
    return sorted(out, key=lambda a: (a.time, a.kind != "ACQ"))


@dataclass(frozen=True)
class Job:
    """What π asks of the satellite for one kept activity or one deletion."""

    start: int
    busy_until: int  # end of the stretch that needs the pointing
    payload_until: int  # end of the last payload operation
    needs: tuple[int, int] | None  # pointing needed from start to busy_until
    decided_as: tuple[int, int]  # pointing the Standby decision considers
    to_sb: int
    tcs: tuple[tuple[int, str, tuple], ...]
    pending_only: bool = False  # an optional activity the onboard will reject
    from_sb: int = 0  # its maxDuFromStandby (the onboard's lead)


def _job(a: Act, sc, delete: bool) -> Job:
    sysm = sc.system
    if a.kind == "ACQ":
        end = a.time + a.duration
        return Job(a.time, end, end, (MIS, -1), (MIS, -1), a.to_sb,
                   ((a.time, "ACQ", (a.file, a.duration)),), from_sb=a.from_sb)
    end = a.time + sysm.du_download
    tcs = [(a.time, "DL", (a.file, a.station))]
    last = end
    if delete:
        tcs.append((end, "RM", (a.file,)))
        last = end + sysm.du_remove
    return Job(a.time, end, last, (DLK, a.station), (DLK, a.station), a.to_sb, tuple(tcs),
               from_sb=a.from_sb)


def _deletion(a: Act, sc) -> Job:
    """§4.3: a cancelled download whose file is on board still deletes it, at its time. The
    onboard decides about the platform while that download is still pending, so the Standby
    decision considers the download's pointing."""
    return Job(a.time, a.time, a.time + sc.system.du_remove, None, (DLK, a.station), a.to_sb,
               ((a.time, "RM", (a.file,)),), from_sb=a.from_sb)


def _rejected(a: Act) -> Job:
    """An optional activity the onboard rejects: no TC, but it is the next activity its
    decisions consider until it is decided."""
    need = (MIS, -1) if a.kind == "ACQ" else (DLK, a.station)
    return Job(a.time, a.time, a.time, None, need, a.to_sb, (), True, a.from_sb)


def instantiate_jobs(jobs: list[Job], sc) -> list[tuple[int, str, tuple]]:
    """The ground's prediction of the onboard for ``jobs`` (docs/energy.md, decision rules 1-6):
    the onboard's own durations throughout, for the pointing (leave Standby maxDuFromStandby
    before) and for the payload (switch on ``payload_on`` before, off when DuMinOff fits)."""
    onb = sc.onboard_rules
    sysm = sc.system
    t0 = sc.start
    pointing, pt_free, to_sb, standby_reached = STANDBY, t0, 0, t0
    powered, cu_free = False, t0
    out: list[tuple[int, str, tuple]] = []

    def lead(job: Job) -> int:
        return job.from_sb  # leaving Standby is the onboard's decision: its own lead

    # the onboard sends nothing before the end of its first commit period
    first = sc.initial_commit_end if sc.initial_commit_end is not None else t0 + sc.latency

    def at(t: int, what: str) -> int:
        if t < first:
            raise Unplaceable(f"{what} at {t} before the onboard's first commit end {first}")
        return t

    for job in sorted(jobs, key=lambda j: (j.start, j.busy_until)):
        target = job.decided_as
        if job.pending_only:
            onboard_back = pointing != STANDBY and (
                target != pointing
                or job.start - job.from_sb - (pt_free + to_sb) >= onb.du_min_standby)
            if pointing != STANDBY and not onboard_back:
                continue  # decided (rejected) at once, nothing happens
            go_back = pointing != STANDBY
        else:
            if job.start < cu_free:
                raise Unplaceable(f"payload busy at {job.start}")
            go_back = pointing != STANDBY and (
                target != pointing
                or job.start - lead(job) - (pt_free + to_sb) >= onb.du_min_standby)
        switch_off = powered and job.start - onb.lead_on - cu_free >= onb.du_min_off
        t_off = cu_free
        if switch_off:
            out.append((t_off, "OFF", ()))
            powered, cu_free = False, t_off + sysm.du_off
        if go_back:
            # rule 4: with a switch-off, Standby waits for the last payload operation
            t_sb = max(pt_free, t_off) if switch_off else pt_free
            out.append((t_sb, "PTG", STANDBY))
            pointing, standby_reached = STANDBY, t_sb + to_sb
        if job.pending_only:
            if powered and not switch_off:  # kept on until the onboard decides
                cu_free = max(cu_free, job.start - max(job.from_sb, onb.lead_on))
            continue
        if job.needs is not None and job.needs != pointing:
            t = at(job.start - lead(job), "maneuver")
            if t < standby_reached:
                raise Unplaceable(f"maneuver at {t} before Standby is reached")
            out.append((t, "PTG", job.needs))
            pointing = job.needs
        elif job.needs is not None and job.start < pt_free:
            raise Unplaceable("pointing busy")
        if not powered:
            t = at(job.start - onb.lead_on, "switch-on")
            if t < cu_free:
                raise Unplaceable("payload still switching off")
            out.append((t, "ON", ()))
            powered = True
        out.extend(job.tcs)
        if job.needs is not None:
            pt_free, to_sb = job.busy_until, job.to_sb
        cu_free = job.payload_until
    t_sb = pt_free
    if powered:
        out.append((cu_free, "OFF", ()))
        t_sb = max(pt_free, cu_free)
    if pointing != STANDBY:
        out.append((t_sb, "PTG", STANDBY))
    return sorted(out, key=lambda tc: (tc[0], TIE[tc[1]]))


def segment_jobs(sc, acts: list[Act], i: int | None, files: bool = True
                 ) -> tuple[list[Job], int]:
    """The activities of π[a_i → a_j] and where it ends (start of a_j, or the horizon end);
    ``i = None``: from the horizon start.

    Kept: a_i, every mandatory activity, the acquisition of each kept download, and the deletion
    of each cancelled download between a_i and a_j whose file may be on board: its acquisition
    is a_i itself or lies before a_i (that acquisition is kept too, to hold the file). Every
    other optional activity between a_i and a_j is rejected, but pending until then.
    ``files = False``: every optional activity before a_i was rejected, no optional file exists.
    """
    delete = sc.ground_rules.delete
    first = 0 if i is None else i + 1
    j = next((k for k in range(first, len(acts)) if acts[k].mandatory), None)
    end = sc.end if j is None else acts[j].time
    t_i = sc.start if i is None else acts[i].time

    def source(k: int) -> int | None:
        for m in range(k - 1, -1, -1):
            if acts[m].kind == "ACQ" and acts[m].file == acts[k].file:
                return m
        return None

    kept = {k for k, a in enumerate(acts) if k == i or a.mandatory}
    deletions: list[Job] = []
    for k, a in enumerate(acts):
        if k in kept or not t_i < a.time < end:
            continue
        src = source(k) if a.kind == "DL" else None
        if files and delete and src is not None and i is not None and acts[src].time <= t_i:
            deletions.append(_deletion(a, sc))
            kept.add(src)
        else:
            deletions.append(_rejected(a))
    for k in list(kept):
        if acts[k].kind == "DL" and source(k) is not None:
            kept.add(source(k))
    jobs = [_job(acts[k], sc, delete) for k in sorted(kept)] + deletions
    return jobs, end


# -- the forward simulator -----------------------------------------------------------------


# what each payload TC starts: transient mode, its duration (a System field), the mode after
_PAYLOAD_OPS = {"ON": ("OFF_ON", "du_on", "ON"), "OFF": ("ON_OFF", "du_off", "OFF"),
                "ACQ": ("ACQUISITION", None, "ON"), "DL": ("DOWNLOAD", "du_download", "ON"),
                "RM": ("REMOVE", "du_remove", "ON")}


def _factor(model, t: int) -> float:
    f = 1.0
    for time, value in model.production_factor:
        if time <= t:
            f = value
    return f


def rate_pieces(sc, model, tcs: list[tuple[int, str, tuple]], t_from: int, t_to: int
                ) -> list[tuple[int, int, float]]:
    """(t0, t1, net power) over [t_from, t_to] when ``tcs`` run from the horizon start under
    ``model``; production follows the pointing (a maneuver has its own), consumption the payload
    mode, nothing is produced at night or under a no-production model."""
    sysm = sc.system
    power = sysm.power
    point, maneuver_end, target, station = SB, None, SB, -1
    payload, switch_end, after = "OFF", None, "OFF"
    cuts = {t_from, t_to, *(tc[0] for tc in tcs)}
    for a, b in sysm.nights:
        cuts |= {a, b}
    if not model.no_production:
        cuts |= {t for t, _ in model.production_factor}
    pending = sorted(tcs, key=lambda tc: (tc[0], TIE[tc[1]]))
    out: list[tuple[int, int, float]] = []
    t = sc.start
    k = 0
    while t < t_to:
        # clocks that end now, then the TCs of this instant
        if maneuver_end is not None and maneuver_end <= t:
            point, maneuver_end = target, None
        if switch_end is not None and switch_end <= t:
            payload, switch_end = after, None
        while k < len(pending) and pending[k][0] <= t:
            _, name, args = pending[k]
            k += 1
            if name == "PTG":
                if maneuver_end is None and point == args[0] and (
                        args[0] != DLK or station == args[1]):
                    continue
                point, target, station = MAN, args[0], args[1]
                maneuver_end = t + sysm.maneuver[args[0]]
                cuts.add(maneuver_end)
            else:
                mode, du, nxt = _PAYLOAD_OPS[name]
                du = args[1] if name == "ACQ" else getattr(sysm, du)
                payload, after, switch_end = mode, nxt, t + du
                cuts.add(switch_end)
        nxt_t = min(c for c in cuts if c > t)
        if nxt_t > t_to:
            nxt_t = t_to
        dark = model.no_production or any(a <= t < b for a, b in sysm.nights)
        prod = 0.0 if dark else _factor(model, t) * power.production[point]
        cons = model.consumption_factor * (power.platform + power.payload.get(payload, 0.0))
        if t >= t_from:
            out.append((t, nxt_t, prod - cons))
        t = nxt_t
    return out


def propagate(pieces: list[tuple[int, int, float]], e: float, emax: float) -> tuple[float, float]:
    """(lowest level, final level) from ``e``, the battery saturating at ``emax``."""
    low = e
    for t0, t1, net in pieces:
        e = min(emax, e + net * (t1 - t0))
        low = min(low, e)
    return low, e


def reaches(pieces, e: float, sc, required: float, tol: float = 1e-7) -> bool:
    """From ``e`` at the segment start: never below Emin, at least ``required`` at its end."""
    low, final = propagate(pieces, e, sc.system.emax)
    return low >= sc.system.emin - tol and final >= required - tol


@dataclass(frozen=True)
class Segment:
    pieces: list[tuple[int, int, float]]
    end: int


def segment(sc, acts: list[Act], i: int | None, files: bool = True) -> Segment | None:
    try:
        jobs, end = segment_jobs(sc, acts, i, files)
        tcs = instantiate_jobs(jobs, sc)
    except Unplaceable:
        return None
    t_i = sc.start if i is None else acts[i].time
    return Segment(rate_pieces(sc, sc.m1, tcs, t_i, end), end)


def minimum_energy(sc, seg: Segment, required: float) -> float:
    """θ by bisection: the least start level from which ``seg`` is carried out (inf if none)."""
    emin, emax = sc.system.emin, sc.system.emax
    if not reaches(seg.pieces, emax, sc, required, tol=1e-9):
        return math.inf
    if reaches(seg.pieces, emin, sc, required, tol=1e-12):
        return emin
    lo, hi = emin, emax
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if reaches(seg.pieces, mid, sc, required, tol=1e-12):
            hi = mid
        else:
            lo = mid
    return hi


def thresholds(sc, acts: list[Act], files: bool = True, only_mandatory: bool = False
               ) -> list[float]:
    """θ of every activity of ``acts`` (eq. 5), backwards from θ(a_{n+1}) = final_min."""
    theta = [math.inf] * len(acts)
    for i in range(len(acts) - 1, -1, -1):
        if only_mandatory and not acts[i].mandatory:
            continue
        j = next((k for k in range(i + 1, len(acts)) if acts[k].mandatory), None)
        required = sc.e_final if j is None else theta[j]
        seg = segment(sc, acts, i, files) if not math.isinf(required) else None
        if seg is not None:
            theta[i] = minimum_energy(sc, seg, required)
    return theta


def required_after(acts: list[Act], theta: list[float], i: int | None, sc) -> float:
    first = 0 if i is None else i + 1
    j = next((k for k in range(first, len(acts)) if acts[k].mandatory), None)
    return sc.e_final if j is None else theta[j]


def start_requirement(sc, acts: list[Act]) -> float:
    """Least energy at the horizon start from which every mandatory activity is carried out,
    every optional one rejected (so no optional file is ever deleted)."""
    theta = thresholds(sc, acts, files=False, only_mandatory=True)
    required = required_after(acts, theta, None, sc)
    seg = segment(sc, acts, None) if not math.isinf(required) else None
    return math.inf if seg is None else minimum_energy(sc, seg, required)


def executed_range(sc, model, sent, e0: float) -> tuple[float, float]:
    """Lowest and highest energy over the horizon when the basic TCs ``sent`` run from ``e0``
    under ``model`` (the onboard's executed trace, replayed by the oracle)."""
    names = {"TC_PF_PTG": "PTG", "TC_CU_ON": "ON", "TC_CU_OFF": "OFF", "TC_CU_ACQ": "ACQ",
             "TC_CU_DL": "DL", "TC_CU_RM": "RM"}
    tcs = [(tc.time, names[tc.name], tuple(tc.args)) for tc in sent]
    end = max([sc.end, *(tc[0] for tc in tcs)])
    e, low, high = e0, e0, e0
    for t0, t1, net in rate_pieces(sc, model, tcs, sc.start, end):
        e = min(sc.system.emax, e + net * (t1 - t0))
        low, high = min(low, e), max(high, e)
    return low, high
