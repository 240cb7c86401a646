"""Fixed decision rules that expand acquisition/download activities into basic TCs (§2, §4.3).

The ground (fully instantiated plans, Figure 9b) and the onboard planner (Figure 10) apply the
same rules; they differ only in the durations they assume (``Rules``). Where a rule decides what
the platform does next (the return to Standby, what happens while an optional TC is pending),
the ground's autonomy-free plan follows the onboard's durations, carried in ``Rules.onboard``.
(The ground's prediction of the onboard, ``thresholds.predict``, uses the onboard's rules
outright: a margin is not conservative for every power table.)

- an activity needs its pointing (Mission, or Downlink to its station) from its start to its end;
  the platform leaves Standby ``lead(a)`` before the start (as late as possible, rule 3);
- between a Mission and a Downlink pointing, or two Downlink pointings to different stations,
  the platform goes through Standby (no onboard estimate of a direct maneuver exists);
- between two activities with the same pointing, Standby is inserted iff it would last at least
  ``du_min_standby`` (rule 2), counted from ``end + maxDuToStandby`` to ``next start − lead``;
- the payload is switched on ``lead_on`` before an activity when it is off, and switched off
  after an activity iff the off period (end of the last payload operation → next switch-on)
  lasts at least ``du_min_off``;
- when the payload is switched off and the platform returns to Standby at the same gap, both
  happen once the last payload operation (the deletion of a downloaded file) is over; on the
  ground the platform waits whenever the onboard would switch off there;
- a download is followed by the deletion ``TC_CU_RM`` of its file (when ``delete`` is set);
- in a threshold's plan π[a_i → a_j], an optional activity the onboard will reject still shapes
  its decisions while it is pending (``cancelled``): the Standby decision considers it, and a
  payload it keeps on stays on until its latest preparation time; the deletion of a cancelled
  download's file is decided as that download (``decided_as``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

from sacoplan.energy.model import DOWNLINK, MISSION, STANDBY, System
from sacoplan.energy.tc import BasicTC, SyntheticTC, ptg

Pointing = tuple[int, int]  # (mode, station)
STANDBY_P: Pointing = (STANDBY, -1)


class Infeasible(Exception):
    """The decision rules cannot place an activity after what is already decided."""


@dataclass(frozen=True)
class Rules:
    """Durations the decision rules assume.

    ``lead_mission`` / ``lead_downlink``: time between leaving Standby and the start of an
    acquisition / download; ``None`` means the activity's own ``maxDuFromStandby`` (onboard).
    ``onboard``: set on the ground's rules, the onboard's, whose decisions the ground follows.
    """

    lead_on: int
    du_min_off: int
    du_min_standby: int
    lead_mission: int | None = None
    lead_downlink: int | None = None
    delete: bool = True
    onboard: Rules | None = None  # the ground's: the onboard rules it anticipates

    def latest_preparation(self, a: Activity) -> int:
        """Latest time at which ``a`` may need a TC when the satellite idles in Standby: the
        onboard decides a pending TC at the latest then."""
        return a.start - max(self.lead(a), self.lead_on)

    def lead(self, a: Activity) -> int:
        """Time between leaving Standby and the start of ``a`` (of the activity a stand-alone
        deletion or a cancelled activity stands for)."""
        if a.decided_as is None:
            return 0
        fixed = self.lead_mission if a.decided_as[0] == MISSION else self.lead_downlink
        return a.syn.max_du_from_standby if fixed is None else fixed


@dataclass(frozen=True)
class Activity:
    """One acquisition, download, stand-alone deletion (of a cancelled download's file), or
    cancelled activity (``cancelled``)."""

    syn: SyntheticTC
    start: int
    end: int  # end of the part that needs the pointing
    payload_end: int  # end of the last payload operation (deletion included)
    pointing: Pointing | None
    tcs: tuple[BasicTC, ...]
    decided_as: Pointing | None = None  # pointing the Standby decision considers
    cancelled: bool = False  # an optional activity the onboard rejects: no TC of its own

    def __post_init__(self) -> None:
        if self.decided_as is None and self.pointing is not None:
            object.__setattr__(self, "decided_as", self.pointing)

    @property
    def to_standby(self) -> int:
        """The time the activity allows to return to Standby (maxDuToStandby)."""
        return self.syn.max_du_to_standby


def activity(syn: SyntheticTC, system: System, delete: bool = True) -> Activity:
    """The activity a synthetic TC stands for: its interval, pointing and basic TCs."""
    if syn.kind == "ACQ":
        end = syn.time + syn.duration
        return Activity(syn, syn.time, end, end, (MISSION, -1),
                        (BasicTC("TC_CU_ACQ", syn.time, (syn.acq_id, syn.duration)),))
    if syn.kind == "DL":
        end = syn.time + system.du_download
        tcs = [BasicTC("TC_CU_DL", syn.time, (syn.acq_id, syn.station))]
        payload_end = end
        if delete:
            tcs.append(BasicTC("TC_CU_RM", end, (syn.acq_id,)))
            payload_end = end + system.du_remove
        return Activity(syn, syn.time, end, payload_end, (DOWNLINK, syn.station), tuple(tcs))
    raise ValueError(syn.kind)


def removal(syn: SyntheticTC, system: System) -> Activity:
    """Deletion of the file of a download that is not performed, at the download's start.

    It needs no pointing, but it is decided as the download it replaces: the onboard chooses
    whether to return to Standby (and to switch off with it, rule 4) while that download is
    still pending, so the ground's model must take the same decision at the same point.
    """
    t = syn.time
    return Activity(syn, t, t, t + system.du_remove, None,
                    (BasicTC("TC_CU_RM", t, (syn.acq_id,)),), decided_as=(DOWNLINK, syn.station))


def cancelled(syn: SyntheticTC) -> Activity:
    """An optional activity of π[a_i → a_j] that the onboard will reject.

    It sends no TC, but until it is decided the onboard treats it as the next activity: it may
    return to Standby for it, and keeps the payload on for it when an off period would be too
    short (Figure 10 keeps the payload on from 740 to 880 for a download it then rejects).
    """
    pointing = (MISSION, -1) if syn.kind == "ACQ" else (DOWNLINK, syn.station)
    return Activity(syn, syn.time, syn.time, syn.time, None, (), decided_as=pointing,
                    cancelled=True)


@dataclass
class Cursor:
    """What is decided so far: the pointing and payload after the last decided TC."""

    pointing: Pointing = STANDBY_P
    pt_free: int = 0  # the current pointing is no longer needed from then on
    to_standby: int = 0  # maxDuToStandby of the activity that last needed the pointing
    standby_at: int = 0  # Standby reached (when pointing is Standby)
    payload_on: bool = False
    cu_free: int = 0  # payload idle from then on
    not_before: int = 0  # no TC may be placed earlier (commit end onboard)

    def copy(self) -> Cursor:
        """A copy to try a decision on without changing what is decided."""
        return copy.copy(self)


class Engine:
    """Apply the decision rules activity after activity."""

    def __init__(self, rules: Rules):
        self.rules = rules
        # the engine whose decisions the platform follows: the onboard's
        self.onboard = Engine(rules.onboard) if rules.onboard is not None else self

    def _check(self, t: int, cur: Cursor, what: str) -> int:
        if t < cur.not_before:
            raise Infeasible(f"{what} needed at {t}, before {cur.not_before}")
        return t

    def far_enough(self, cur: Cursor, a: Activity) -> bool:
        """Rule 2: a Standby of at least DuMinStandby fits between the current pointing and a."""
        sb_start = max(cur.pt_free, cur.not_before) + cur.to_standby
        return a.start - self.rules.lead(a) - sb_start >= self.rules.du_min_standby

    def needs_standby(self, cur: Cursor, a: Activity) -> bool:
        """The platform must (or may, by rule 2) return to Standby before ``a``."""
        if cur.pointing == STANDBY_P or a.decided_as is None:
            return False
        return a.decided_as != cur.pointing or self.far_enough(cur, a)

    def off_worth(self, cur: Cursor, a: Activity | None) -> bool:
        """The payload may be switched off after the last payload operation before ``a``."""
        if not cur.payload_on:
            return False
        if a is None:
            return True
        off = max(cur.cu_free, cur.not_before)
        return a.start - self.rules.lead_on - off >= self.rules.du_min_off

    def onboard_off(self, cur: Cursor, a: Activity | None) -> bool:
        """The onboard would switch the payload off before ``a`` (then it returns to Standby
        only with the switch-off, rule 4)."""
        return self.onboard.off_worth(cur, a)

    def go_standby(self, cur: Cursor, with_off: bool, tcs: list[BasicTC], system: System,
                   wait: bool = False) -> None:
        """Switch off (if asked) and return to Standby, as early as possible; with the switch-off,
        or when ``wait`` (the onboard switches off there), once the last payload operation is
        over."""
        t_pt = max(cur.pt_free, cur.not_before)
        t_last = max(cur.cu_free, cur.not_before)
        if with_off:
            t_off = self._check(t_last, cur, "payload off")
            tcs.append(BasicTC("TC_CU_OFF", t_off))
            cur.payload_on = False
            cur.cu_free = t_off + system.du_off
        if with_off or wait:
            t_pt = max(t_pt, t_last)
        if cur.pointing != STANDBY_P:
            tcs.append(ptg(t_pt, STANDBY))
            cur.pointing = STANDBY_P
            cur.standby_at = t_pt + cur.to_standby

    def switch_off(self, cur: Cursor, tcs: list[BasicTC], system: System) -> None:
        """Switch the payload off at the earliest time allowed, as a basic TC."""
        t_off = self._check(max(cur.cu_free, cur.not_before), cur, "payload off")
        tcs.append(BasicTC("TC_CU_OFF", t_off))
        cur.payload_on = False
        cur.cu_free = t_off + system.du_off

    def step(self, cur: Cursor, a: Activity, system: System) -> list[BasicTC]:
        """The basic TCs that bring the satellite to ``a`` and perform it; updates ``cur``.

        Raises ``Infeasible`` when the rules would need a TC before ``cur.not_before``, or when
        ``a`` overlaps what is decided.
        """
        if a.cancelled:
            return self.pass_over(cur, a, system)
        tcs: list[BasicTC] = []
        if a.start < cur.cu_free:
            raise Infeasible(f"payload busy until {cur.cu_free}")
        standby = self.needs_standby(cur, a)
        off = self.off_worth(cur, a)
        if standby:
            self.go_standby(cur, off, tcs, system, wait=self.onboard_off(cur, a))
        elif off:
            self.switch_off(cur, tcs, system)
        if a.pointing is not None and a.pointing != cur.pointing:
            # leaving Standby as late as possible
            t = self._check(a.start - self.rules.lead(a), cur, "maneuver")
            if t < cur.standby_at:
                raise Infeasible(f"Standby reached only at {cur.standby_at}")
            tcs.append(ptg(t, a.pointing[0], a.pointing[1]))
            cur.pointing = a.pointing
        elif a.pointing is not None and a.start < cur.pt_free:
            raise Infeasible(f"pointing busy until {cur.pt_free}")
        if not cur.payload_on:
            t = self._check(a.start - self.rules.lead_on, cur, "payload on")
            if t < cur.cu_free:
                raise Infeasible(f"payload switched off until {cur.cu_free}")
            tcs.append(BasicTC("TC_CU_ON", t))
            cur.payload_on = True
        for tc in a.tcs:
            self._check(tc.time, cur, str(tc))
        tcs.extend(a.tcs)
        if a.pointing is not None:
            cur.pt_free = a.end
            cur.to_standby = a.to_standby
        cur.cu_free = a.payload_end
        return tcs

    def pass_over(self, cur: Cursor, x: Activity, system: System) -> list[BasicTC]:
        """What the onboard does while the optional ``x``, which it will reject, is pending.

        From Mission or Downlink, when ``x`` would not take the platform back to Standby, the
        onboard decides ``x`` at once (§4.4): nothing happens. Otherwise it returns to Standby
        (switching off if ``x`` is far enough) and decides ``x`` at its latest preparation time
        at the latest; a payload it kept on for ``x`` stays on until then.
        """
        tcs: list[BasicTC] = []
        if cur.pointing != STANDBY_P and not self.onboard.needs_standby(cur, x):
            return tcs
        off = self.off_worth(cur, x)
        if cur.pointing != STANDBY_P:
            self.go_standby(cur, off, tcs, system, wait=self.onboard_off(cur, x))
        elif off:
            self.switch_off(cur, tcs, system)
        if cur.payload_on and not self.onboard_off(cur, x):
            cur.cu_free = max(cur.cu_free, self.onboard.rules.latest_preparation(x))
        return tcs

    def close(self, cur: Cursor, system: System) -> list[BasicTC]:
        """After the last activity: payload off, platform back to Standby."""
        tcs: list[BasicTC] = []
        self.go_standby(cur, cur.payload_on, tcs, system)
        return tcs


def instantiate(activities: list[Activity], system: System, rules: Rules,
                start: int = 0, not_before: int | None = None) -> list[BasicTC]:
    """Fully instantiated plan (Figure 9b) of chronologically ordered activities.

    ``not_before``: no TC earlier (default ``start``; the onboard's first commit end when the
    ground predicts the onboard). Raises ``Infeasible`` when the activities cannot be chained
    under the rules.
    """
    eng = Engine(rules)
    first = start if not_before is None else max(start, not_before)
    cur = Cursor(not_before=first, pt_free=start, cu_free=start, standby_at=start)
    out: list[BasicTC] = []
    for a in sorted(activities, key=lambda x: (x.start, x.end)):
        out.extend(eng.step(cur, a, system))
    out.extend(eng.close(cur, system))
    return sorted(out, key=lambda tc: tc.sort_key)
