"""The lightweight onboard planning loop of §4.3–4.4.

Each episode, called at T0 with TCs committed up to T1 = T0 + Δ, decides the TCs over
[T1, T2]: it observes the actual energy at T0, projects the state to T1 with the no-production
model, then accepts or rejects each synthetic TC whose preparation falls before T2 (optional ones
only when the projected energy at their start reaches their threshold), and finally decides what
the platform and payload do after the last accepted activity (horizon end). The next episode
starts at T0 ← T1, T1 ← T2 (the trace of Figure 10).

Horizon-end rules (docs/energy.md): decisions are taken only for TCs before T2; from a Mission or
Downlink pointing the platform returns to Standby as early as possible when the next candidate
needs another pointing or is far enough for a DuMinStandby Standby, otherwise the next candidate
is decided at once; the payload is switched off when the next candidate is at least DuMinOff
away (or none is left), and its off period is committed: T2 ≥ min(off + DuMinOff, latest
preparation of the next candidate).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sacoplan.energy.model import STANDBY, EnergyModel, SatState, Simulator, initial_state
from sacoplan.energy.rules import STANDBY_P, Activity, Cursor, Engine, Infeasible, activity, removal
from sacoplan.energy.scenario import Scenario
from sacoplan.energy.tc import BasicTC, SyntheticTC


@dataclass(frozen=True)
class Decision:
    """One ACCEPT or REJECT line, with what it was based on.

    ``projected`` is the energy the pessimistic projection gives at the activity's start (NaN when
    the rules could not place it); ``reason`` says why: ``threshold`` (the comparison with θ),
    ``mandatory`` (accepted whatever the energy), ``rules`` (the decision rules cannot place it
    after what is committed), ``state`` (the state model refuses it: energy below Emin during
    the activity, or no data to download).
    """

    syn: SyntheticTC
    accepted: bool
    projected: float
    reason: str


@dataclass
class OnboardResult:
    """What the loop did, and what the actual satellite went through."""

    trace: list[str] = field(default_factory=list)
    decisions: list[Decision] = field(default_factory=list)
    sent: list[BasicTC] = field(default_factory=list)
    accepted: list[SyntheticTC] = field(default_factory=list)
    rejected: list[SyntheticTC] = field(default_factory=list)
    mandatory_lost: list[SyntheticTC] = field(default_factory=list)
    episodes: int = 0
    world: SatState | None = None

    @property
    def acquisitions(self) -> int:
        """How many acquisitions the onboard loop sent."""
        return sum(1 for tc in self.sent if tc.name == "TC_CU_ACQ")

    @property
    def downloads(self) -> int:
        """How many downloads the onboard loop sent."""
        return sum(1 for tc in self.sent if tc.name == "TC_CU_DL")

    def to_json(self) -> dict:
        """The JSON form ``energy onboard --json`` prints."""
        w = self.world
        return {
            "trace": self.trace,
            "sent": [str(tc) for tc in self.sent],
            "accepted": [str(s) for s in self.accepted],
            "rejected": [str(s) for s in self.rejected],
            "mandatory_lost": [str(s) for s in self.mandatory_lost],
            "acquisitions_executed": self.acquisitions,
            "downloads_executed": self.downloads,
            "episodes": self.episodes,
            "actual": None if w is None else {
                "min_energy": w.min_energy, "final_energy": w.energy, "valid": w.valid,
                "error": w.error},
        }


@dataclass
class _Pending:
    syn: SyntheticTC
    act: Activity
    internal: bool = False  # a stand-alone deletion: no ACCEPT/REJECT line


class OnboardPlanner:
    """One run of the loop over a synthetic plan, against one actual energy profile."""

    def __init__(self, sc: Scenario, plan: list[SyntheticTC], latency: int | None = None,
                 actual: EnergyModel | None = None):
        self.sc = sc
        self.sysm = sc.system
        self.rules = sc.onboard_rules
        self.eng = Engine(self.rules)
        self.delta = sc.latency if latency is None else latency
        if self.delta <= 0:
            raise ValueError("latency must be > 0")
        self.world_sim = Simulator(self.sysm, actual or sc.actual)
        self.proj_sim = Simulator(self.sysm, sc.no_production)
        self.pending = [_Pending(s, activity(s, self.sysm, self.rules.delete))
                        for s in sorted(plan, key=lambda s: (s.time, 0 if s.kind == "ACQ" else 1))]
        self.result = OnboardResult()

    def prep_latest(self, p: _Pending) -> int:
        """Latest time at which ``p`` may need a TC when the satellite idles in Standby."""
        return self.rules.latest_preparation(p.act)

    def run(self) -> OnboardResult:
        """Run the onboard loop over the horizon: decide, send and simulate until the end."""
        sc, res = self.sc, self.result
        world = initial_state(self.sysm, sc.start, sc.e0)
        committed: list[BasicTC] = []
        n_applied = 0
        cur = Cursor(pt_free=sc.start, cu_free=sc.start, standby_at=sc.start)
        t0 = sc.start
        t1 = sc.initial_commit_end if sc.initial_commit_end is not None else t0 + self.delta
        t2 = t1 + self.delta
        if not self.pending:
            t2 = max(t2, sc.end)
        while True:
            res.episodes += 1
            res.trace.append(f"Plan [curTime={t0}, commitEndTime={t1}, decisionEndTime={t2}]")
            # observation: the actual satellite at T0
            while n_applied < len(committed) and committed[n_applied].time < t0:
                self.world_sim.apply(world, committed[n_applied])
                n_applied += 1
            self.world_sim.advance(world, t0)
            # state projection to T1 with the no-production model; a TC committed at T1 itself
            # (the deletion ending a download that extended the last decision horizon) is part
            # of the state the episode starts from
            proj = world.copy()
            proj.valid, proj.error = True, None
            for tc in committed[n_applied:]:
                if tc.time <= t1:
                    self.proj_sim.apply(proj, tc)
            self.proj_sim.advance(proj, t1)
            cur.not_before = t1
            batch: list[BasicTC] = []
            t2, proj, cur = self._episode(t1, t2, proj, cur, batch)
            batch.sort(key=lambda tc: tc.sort_key)
            for tc in batch:
                res.trace.append(f"SEND {tc}")
            committed.extend(batch)
            res.sent.extend(batch)
            if t2 >= sc.end:
                break
            t0, t1, t2 = t1, t2, t2 + self.delta
            if not self.pending:
                t2 = max(t2, sc.end)
        for tc in committed[n_applied:]:
            self.world_sim.apply(world, tc)
        self.world_sim.advance(world, max(sc.end, world.time))
        res.world = world
        return res

    # -- one episode --------------------------------------------------------------------------

    def _decide(self, p: _Pending, proj: SatState, cur: Cursor, batch: list[BasicTC]
                ) -> tuple[bool, SatState, Cursor]:
        """Expand ``p``, project it pessimistically, accept or reject it."""
        self.pending.remove(p)
        cur2 = cur.copy()
        ok, s2 = True, proj.copy()
        e_start, reason = float("nan"), "rules"
        try:
            tcs = self.eng.step(cur2, p.act, self.sysm)
        except Infeasible:
            ok, tcs = False, []
        if ok:
            for tc in sorted(tcs, key=lambda x: x.sort_key):
                if tc.time >= p.act.start:
                    break
                self.proj_sim.apply(s2, tc)
            self.proj_sim.advance(s2, p.act.start)
            e_start = s2.energy
            for tc in sorted(tcs, key=lambda x: x.sort_key):
                if tc.time >= p.act.start:
                    self.proj_sim.apply(s2, tc)
            self.proj_sim.advance(s2, p.act.end)
            if not p.syn.mandatory and not p.internal:
                # exact: θ is written rounded up, and the state model alone allows for noise
                ok = s2.valid and e_start >= p.syn.threshold
                reason = "threshold" if s2.valid else "state"
            elif p.syn.kind == "DL" and not p.internal:
                ok = s2.valid or "no data recorded" not in (s2.error or "")
                reason = "mandatory" if ok else "state"
            else:
                reason = "mandatory"
        if not p.internal:
            self.result.decisions.append(Decision(p.syn, ok, e_start, reason))
            verdict = "ACCEPT" if ok else "REJECT"
            self.result.trace.append(f"{verdict} synthetic TC: {p.syn}")
            (self.result.accepted if ok else self.result.rejected).append(p.syn)
            if not ok and p.syn.mandatory:
                self.result.mandatory_lost.append(p.syn)
        if ok:
            batch.extend(tcs)
            return True, s2, cur2
        if (p.syn.kind == "DL" and not p.internal and self.rules.delete
                and self._will_hold(proj, p.syn.acq_id)):
            # the file of a cancelled download is deleted anyway (§4.3), at the download's start
            rm = _Pending(p.syn, removal(p.syn, self.sysm), internal=True)
            self.pending.insert(0, rm)
        return False, proj, cur

    @staticmethod
    def _will_hold(proj: SatState, acq_id: int) -> bool:
        """The file ``acq_id`` is (or is being) recorded, and no deletion of it is under way."""
        being_removed = proj.pending_remove == acq_id
        return (proj.recorded[acq_id] and not being_removed) or proj.pending_record == acq_id

    def _apply(self, proj: SatState, tcs: list[BasicTC]) -> None:
        for tc in sorted(tcs, key=lambda x: x.sort_key):
            self.proj_sim.apply(proj, tc)

    def _episode(self, t1: int, t2: int, proj: SatState, cur: Cursor, batch: list[BasicTC]
                 ) -> tuple[int, SatState, Cursor]:
        eng = self.eng
        while True:
            p = self.pending[0] if self.pending else None
            if p is not None and (p.act.start <= t2 or self.prep_latest(p) < t2):
                ok, proj, cur = self._decide(p, proj, cur, batch)
                if ok:
                    t2 = max(t2, p.act.end)
                continue
            # management of the decision horizon end (§4.4)
            if cur.pointing != STANDBY_P and max(cur.pt_free, t1) < t2:
                if p is None or eng.needs_standby(cur, p.act):
                    off = cur.payload_on and eng.off_worth(cur, p.act if p else None)
                    if off and max(cur.cu_free, t1) >= t2:
                        # rule 4: Standby comes with the switch-off, once the last payload
                        # operation is over, in a later episode
                        return t2, proj, cur
                    tcs: list[BasicTC] = []
                    eng.go_standby(cur, off, tcs, self.sysm)
                    self._apply(proj, tcs)
                    batch.extend(tcs)
                    if off and p is not None:
                        t2 = self._commit_off(tcs, p, t2)
                else:
                    ok, proj, cur = self._decide(p, proj, cur, batch)
                    if ok:
                        t2 = max(t2, p.act.end)
                    continue
            if (cur.payload_on and cur.pointing == STANDBY_P and max(cur.cu_free, t1) < t2
                    and eng.off_worth(cur, p.act if p else None)):
                tcs = []
                eng.switch_off(cur, tcs, self.sysm)
                self._apply(proj, tcs)
                batch.extend(tcs)
                if p is not None:
                    t2 = self._commit_off(tcs, p, t2)
            return t2, proj, cur

    def _commit_off(self, tcs: list[BasicTC], p: _Pending, t2: int) -> int:
        t_off = next(tc.time for tc in tcs if tc.name == "TC_CU_OFF")
        return max(t2, min(t_off + self.rules.du_min_off, self.prep_latest(p)))


def run_onboard(sc: Scenario, plan: list[SyntheticTC], latency: int | None = None,
                actual: EnergyModel | None = None) -> OnboardResult:
    """Run the onboard loop over ``plan`` against ``actual`` (default: the scenario's profile)."""
    return OnboardPlanner(sc, plan, latency, actual).run()


__all__ = ["Decision", "OnboardResult", "run_onboard", "STANDBY"]
