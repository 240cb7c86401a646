"""The two-phase ground planner of §3.4.

Phase 1 (conservative model M1) is the autonomy-free planner of §2: candidates by rank, merged
with close neighbours, downloads rebuilt "first acquired, first downloaded", the plan kept only
if file identifiers, mass memory and energy (never below Emin, at least ``final_min`` at the end,
both as the ground instantiates it and as it predicts the onboard to run it) hold. Its
activities are mandatory. Phase 2 retries the rejected candidates under the expected
model M2, never merging with mandatory acquisitions, capping merged optional acquisitions at
``DuMaxOptional``, keeping every mandatory activity at its date, and checking under M1 that from
Emax at the start of each optional activity the next mandatory one is still reached with its
threshold (§3.4), and that from E0 every mandatory activity is still carried out when the onboard
rejects every optional one (a pending optional activity shapes the onboard's decisions). The
thresholds of that check, rounded up, are the plan's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sacoplan.energy.model import DOWNLINK, MISSION, EnergyModel, timeline
from sacoplan.energy.propagation import consistent
from sacoplan.energy.rules import Infeasible, activity, instantiate
from sacoplan.energy.scenario import Candidate, Scenario
from sacoplan.energy.tc import MANDATORY, N_IDS, SyntheticTC
from sacoplan.energy.thresholds import predict, round_up, start_requirement, thresholds


@dataclass(frozen=True)
class Block:
    """An acquisition of the plan: one or several merged candidates, one file identifier."""

    members: tuple[Candidate, ...]
    mandatory: bool

    @property
    def start(self) -> int:
        """The block's first start: when its merged acquisition begins."""
        return min(c.start for c in self.members)

    @property
    def end(self) -> int:
        """The block's last end: when its merged acquisition is over."""
        return max(c.end for c in self.members)

    @property
    def preferred_id(self) -> int | None:
        """The file identifier the block keeps: the first member's that has one."""
        return next((c.file_id for c in self.members if c.file_id is not None), None)


@dataclass
class GroundPlan:
    """The ground's output: the synthetic plan, its mandatory-only robust version, and what was
    left out."""

    synthetic: list[SyntheticTC]
    # π1: the mandatory activities only, under the synthetic plan's file identifiers (phase 2
    # may reassign the ones phase 1 gave; the activities and their dates are phase 1's)
    robust: list[SyntheticTC]
    rejected: list[Candidate] = field(default_factory=list)
    thresholds: list[float] = field(default_factory=list)


class GroundPlanner:
    """The ground planner of Pralet et al.: selects and merges activities and computes their
    energy thresholds."""

    def __init__(self, sc: Scenario):
        self.sc = sc
        self.sysm = sc.system
        self.rules = sc.ground_rules

    # -- building a plan from acquisition blocks ---------------------------------------------

    def _lead(self, pointing: int) -> int:
        r = self.rules
        return (r.lead_mission if pointing == MISSION else r.lead_downlink) or 0

    def _fits(self, t: int, station: int, busy: list[tuple[int, int, int, int, int]]) -> int | None:
        """None if a download at ``t`` fits around ``busy``, else the next time worth trying.

        ``busy`` holds (start, end, payload_end, pointing mode, station) of placed activities.
        """
        du, rm = self.sysm.du_download, self.sysm.du_remove if self.rules.delete else 0
        to_sb = self.sc.max_du_to_standby
        for s, e, pe, mode, st in busy:
            same = mode == DOWNLINK and st == station
            need_before = pe if same else max(pe, e + to_sb + self._lead(DOWNLINK))
            need_after = (t + du + rm if same
                          else max(t + du + rm, t + du + to_sb + self._lead(mode)))
            if s >= need_after or t >= need_before:
                continue
            return max(need_before, t + 1)
        return None

    def _build(self, blocks: list[Block], fixed: dict[int, SyntheticTC] | None = None
               ) -> list[SyntheticTC] | None:
        """The synthetic plan of ``blocks`` with FIFO downloads; ``fixed`` keeps the dates of
        downloads decided earlier (mandatory ones in phase 2), keyed by block index."""
        sc = self.sc
        fixed = fixed or {}
        blocks_sorted = sorted(range(len(blocks)), key=lambda k: blocks[k].start)
        busy = []
        for k in blocks_sorted:
            b = blocks[k]
            busy.append((b.start, b.end, b.end, MISSION, -1))
        for i, k in enumerate(blocks_sorted[1:], start=1):
            if blocks[k].start < blocks[blocks_sorted[i - 1]].end:
                return None
        dls: dict[int, tuple[int, int]] = {}
        du = self.sysm.du_download
        rm = self.sysm.du_remove if self.rules.delete else 0
        for k, d in fixed.items():
            dls[k] = (d.time, d.station)
            busy.append((d.time, d.time + du, d.time + du + rm, DOWNLINK, d.station))
        for k in sorted(blocks_sorted, key=lambda k: blocks[k].end):
            if k in dls:
                continue
            placed = None
            for w in sc.windows:
                t = max(w.start, blocks[k].end)
                while t + du <= w.end:
                    nxt = self._fits(t, w.station, busy)
                    if nxt is None:
                        placed = (t, w.station)
                        break
                    t = nxt
                if placed:
                    break
            if placed is None:
                return None
            dls[k] = placed
            t, st = placed
            busy.append((t, t + du, t + du + rm, DOWNLINK, st))
        # file identifiers over [acquisition start, end of deletion]
        ids = self._assign_ids(blocks, dls, du + rm)
        if ids is None or not self._memory_ok(blocks, dls, du + rm):
            return None
        plan = []
        for k, b in enumerate(blocks):
            thr = MANDATORY if b.mandatory else 0.0
            plan.append(SyntheticTC("ACQ", b.start, ids[k], thr, sc.max_du_from_standby,
                                    sc.max_du_to_standby, duration=b.end - b.start))
            t, st = dls[k]
            plan.append(SyntheticTC("DL", t, ids[k], thr, sc.max_du_from_standby,
                                    sc.max_du_to_standby, station=st))
        return sorted(plan, key=lambda s: (s.time, 0 if s.kind == "ACQ" else 1))

    def _assign_ids(self, blocks: list[Block], dls: dict[int, tuple[int, int]], tail: int
                    ) -> dict[int, int] | None:
        spans = {k: (b.start, dls[k][0] + tail) for k, b in enumerate(blocks)}
        ids: dict[int, int] = {}
        for k in sorted(spans, key=lambda k: (spans[k][0], k)):
            s, e = spans[k]
            taken = {ids[o] for o in ids if spans[o][0] < e and s < spans[o][1]}
            pref = blocks[k].preferred_id
            if pref is not None and pref not in taken:
                ids[k] = pref
                continue
            free = [i for i in range(N_IDS) if i not in taken]
            if not free:
                return None
            ids[k] = free[0]
        return ids

    def _memory_ok(self, blocks: list[Block], dls: dict[int, tuple[int, int]], tail: int) -> bool:
        events = []
        for k, b in enumerate(blocks):
            v = (b.end - b.start) * self.sysm.data_rate
            events += [(b.start, v), (dls[k][0] + tail, -v)]
        level = 0
        for _, dv in sorted(events, key=lambda e: (e[0], e[1])):
            level += dv
            if level > self.sysm.memory_capacity:
                return False
        return True

    def _energy_ok(self, plan: list[SyntheticTC], model: EnergyModel,
                   predicted: bool = False) -> bool:
        """Φ from E0 never below Emin and at least ``final_min`` at the end, on the ground's
        fully instantiated plan (the autonomy-free plan) or, ``predicted``, on its prediction of
        the onboard (``thresholds.predict``)."""
        sc = self.sc
        acts = [activity(s, self.sysm, self.rules.delete) for s in plan]
        try:
            tcs = (predict(sc, acts) if predicted
                   else instantiate(acts, self.sysm, self.rules, sc.start))
        except Infeasible:
            return False
        pieces, state = timeline(self.sysm, model, tcs, sc.start, sc.end)
        if not state.valid:
            return False
        return consistent(pieces, sc.e0, self.sysm.emin, self.sysm.emax, sc.e_final)

    def _mandatory_ok(self, plan: list[SyntheticTC]) -> bool:
        """Phase 1's check under M1: the plan holds as the ground instantiates it (the robust,
        autonomy-free plan) and as the ground predicts the onboard to run it (the hybrid plan
        with every optional activity rejected)."""
        m1 = self.sc.m1
        return self._energy_ok(plan, m1) and self._energy_ok(plan, m1, predicted=True)

    # -- insertion -----------------------------------------------------------------------------

    def _insert(self, blocks: list[Block], c: Candidate, mandatory: bool) -> list[Block]:
        """``blocks`` with ``c`` added, merged with close neighbours it may merge with."""
        gap = self.sc.merge_gap
        merged = [c]
        rest = []
        for b in blocks:
            close = b.start - c.end < gap and c.start - b.end < gap
            short = self._span([*merged, *b.members]) <= self.sc.du_max_optional
            if close and b.mandatory == mandatory and (mandatory or short):
                merged.extend(b.members)
            else:
                rest.append(b)
        return [*rest, Block(tuple(sorted(merged, key=lambda m: m.start)), mandatory)]

    @staticmethod
    def _span(members: list[Candidate]) -> int:
        return max(m.end for m in members) - min(m.start for m in members)

    def _thresholds_if_safe(self, plan: list[SyntheticTC]) -> list[float] | None:
        """θ of ``plan`` under M1 if the hybrid plan is safe, else ``None``.

        Safe: every optional activity can be taken from a full battery (§3.4's check: from Emax
        at its start the next mandatory activity is reached with its θ), and from E0 every
        mandatory activity is carried out when the onboard rejects every optional one (the
        rejected ones still shape its decisions while pending, so this can fail where phase 1's
        plan held).
        """
        sc = self.sc
        theta = thresholds(sc, plan, sc.m1)
        if any(math.isinf(t) for t in theta):
            return None
        if start_requirement(sc, plan, sc.m1) > sc.e0:
            return None
        return theta

    def plan(self) -> GroundPlan:
        """The synthetic plan with thresholds, the robust plan and the rejected candidates."""
        sc = self.sc
        blocks: list[Block] = []
        rejected: list[Candidate] = []
        by_rank = sorted(sc.candidates, key=lambda c: (c.rank, c.start))
        # phase 1: conservative model, mandatory activities
        for c in by_rank:
            trial = self._insert(blocks, c, True)
            plan = self._build(trial)
            if plan is not None and self._mandatory_ok(plan):
                blocks = trial
            else:
                rejected.append(c)
        robust = (self._build(blocks) or []) if blocks else []
        fixed_dl: dict[Block, SyntheticTC] = {}
        for b in blocks:
            acq = next(s for s in robust if s.kind == "ACQ" and s.time == b.start)
            fixed_dl[b] = next(s for s in robust if s.kind == "DL" and s.acq_id == acq.acq_id
                               and s.time >= b.end)
        # phase 2: expected model, optional activities
        still_rejected = []
        current = robust
        theta = thresholds(sc, robust, sc.m1)
        for c in rejected:
            trial = self._insert(blocks, c, False)
            keep = {k: fixed_dl[b] for k, b in enumerate(trial) if b in fixed_dl}
            plan = self._build(trial, keep)
            trial_theta = (self._thresholds_if_safe(plan)
                           if plan is not None and self._energy_ok(plan, sc.m2) else None)
            if trial_theta is not None and plan is not None:
                blocks, current, theta = trial, plan, trial_theta
            else:
                still_rejected.append(c)
        final = []
        for s, t in zip(current, theta, strict=True):
            if s.mandatory:
                final.append(s)
                continue
            thr = min(sc.system.emax, max(sc.system.emin, round_up(t, sc.threshold_decimals)))
            final.append(SyntheticTC(s.kind, s.time, s.acq_id, thr, s.max_du_from_standby,
                                     s.max_du_to_standby, s.duration, s.station))
        return GroundPlan(final, [s for s in final if s.mandatory], still_rejected, theta)


def plan_ground(sc: Scenario) -> GroundPlan:
    """Run both phases on the scenario's candidates."""
    return GroundPlanner(sc).plan()
