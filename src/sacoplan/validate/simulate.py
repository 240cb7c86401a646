"""Each joint's angle and mode through the horizon, from its initial state and its actions.

A joint's timeline alternates *rests* (parked, locked/latched, or autotracking: states that are
judged) and *moves* (turns, lock/latch, unlock/unlatch: in no mode, only constrained by time,
docs/rules.md). Rests between two actions that touch are kept with zero length, because a
configuration starting at that instant judges them. The per-action rules (FROM-ANGLE, OVERLAP,
TURN-RATE, LOCK-DURATION, AUTOTRACK-MIN, AUTOTRACK-ANGLE) are checked while simulating: they
need the state the previous action left, which only the simulation knows.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from sacoplan.model.joints import (
    JOINT_ACTIONS,
    JOINTS,
    MODE_CODE,
    MOVE_ACTIONS,
    TURN_ACTIONS,
    TURN_POS,
    A,
    JointState,
    K,
    P,
    is_sarj,
    lock_word,
)
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules import timing
from sacoplan.validate.report import PlanViolation

FOREVER = 2**62  # end of the last rest: a joint holds its last state past the horizon

LOCKS = ("lock", "latch")
UNLOCKS = ("unlock", "unlatch")


@dataclass(frozen=True)
class Rest:
    """A judged state held over [start, end] (end may equal start)."""

    start: int
    end: int
    mode: int  # A, P or K (rules.colours)
    angle: int  # the fixed angle; for autotrack, the angle at ``start``
    rate: int = 0  # deg/min while autotracking

    def angle_at(self, t: int) -> int:
        """The joint's angle at ``t`` within this rest (autotrack moves with the sun)."""
        if self.mode != A:
            return self.angle
        return timing.autotrack_end_angle(self.angle, max(0, t - self.start), self.rate)

    def key(self) -> tuple[int, int]:
        """What the colour depends on: the mode, and the angle unless autotracking."""
        return (self.mode, -1 if self.mode == A else self.angle)

    def describe(self, joint: str) -> str:
        """The rest in words, for violation messages."""
        if self.mode == A:
            return "autotracking"
        word = "parked" if self.mode == P else lock_word(joint) + "ed"
        return f"{word} at {angle_name(self.angle)}"


@dataclass(frozen=True)
class Move:
    """A turn or a mode change, during which the joint is in no mode."""

    start: int
    end: int
    action: Action


@dataclass
class JointTimeline:
    """One joint's rests and moves through the horizon, as the simulation found them."""

    joint: str
    rests: list[Rest] = field(default_factory=list)
    moves: list[Move] = field(default_factory=list)
    turns: list[Action] = field(default_factory=list)  # with their simulated FROM angles
    turn_from: list[int] = field(default_factory=list)
    autotracks: list[Action] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._rest_starts: list[int] = []
        self._move_starts: list[int] = []

    def freeze(self) -> None:
        """Index the rests and moves by start, once they are complete, for lookups by time."""
        self._rest_starts = [r.start for r in self.rests]
        self._move_starts = [m.start for m in self.moves]

    def moving_at(self, t: int) -> Move | None:
        """The move under way at instant ``t`` (started before, ending after), if any."""
        i = bisect.bisect_left(self._move_starts, t) - 1
        if i >= 0 and self.moves[i].start < t < self.moves[i].end:
            return self.moves[i]
        return None

    def rest_at(self, t: int) -> Rest | None:
        """The state judged at instant ``t``.

        The rest that holds on from ``t`` wins (a turn ending at ``t`` followed by an
        autotrack starting at ``t``: autotrack); otherwise the latest rest that contains
        ``t`` (an autotrack ending at ``t`` and a turn starting then: the zero-length park).
        """
        i = bisect.bisect_right(self._rest_starts, t) - 1
        best = None
        while i >= 0:
            r = self.rests[i]
            if r.start <= t < r.end:
                return r
            if r.end == t and (best is None or r.start > best.start):
                best = r
            if r.end < t:
                break
            i -= 1
        return best


def at_line(a: Action) -> str:
    """`` (line N)`` for an action read from a file, nothing for one built in memory."""
    return f" (line {a.line})" if a.line else ""


def well_formed(a: Action) -> str | None:
    """Why an in-memory action could not come from a plan file (parse_plan checks the same)."""
    if a.start < 0 or a.duration < 0:
        return "negative start or duration"
    if a.name == "segment":
        return None if len(a.args) == 1 else "segment takes one event id"
    if a.name not in JOINT_ACTIONS:
        return f"unknown action {a.name!r}"
    want = 3 if a.name in MOVE_ACTIONS else 2
    if len(a.args) != want or a.args[0] not in JOINTS:
        return f"{a.name} takes a joint and {want - 1} angle(s)"
    for x in a.args[1:]:
        if len(x) != 4 or x[0] != "a" or not x[1:].isdigit() or int(x[1:]) >= 360:
            return f"bad angle {x!r}"
    joint = a.args[0]
    if a.name in ("lock", "unlock") and not is_sarj(joint):
        return f"{a.name} applies to a SARJ; {joint} uses latch/unlatch"
    if a.name in ("latch", "unlatch") and is_sarj(joint):
        return f"{a.name} applies to a BGA; {joint} uses lock/unlock"
    return None


def simulate_joint(joint: str, actions: list[Action], initial: JointState, sarj_rate: int,
                   out: list[PlanViolation]) -> JointTimeline:
    """Run ``joint``'s actions (sorted by start) from its initial state."""
    rate = timing.rate(joint, sarj_rate)
    tl = JointTimeline(joint)
    mode, angle = MODE_CODE[initial.mode], initial.angle
    since = 0  # start of the current rest
    busy_until = 0
    prev: Action | None = None
    starts_tracking = mode == A
    if starts_tracking:
        first = actions[0] if actions else None
        if first is None or first.name != "autotrack" or first.start != 0:
            out.append(PlanViolation(
                "FROM-ANGLE", joint, first.start if first else 0,
                f"{joint} starts the horizon autotracking at {angle_name(angle)}: its first "
                f"action must be an autotrack from {angle_name(angle)} starting at 0",
                first.line if first else 0))
            starts_tracking = False
        mode = P  # the plan's autotrack carries the initial tracking; it leaves it parked

    for a in actions:
        start = a.start
        if prev is not None and start < busy_until:
            out.append(PlanViolation(
                "OVERLAP", joint, start,
                f"{a.name} starts at {start} s while {prev.name}{at_line(prev)} runs until "
                f"{busy_until} s", a.line))
            start = busy_until  # simulate it after the previous one
        end = start + a.duration
        initial_track = starts_tracking and prev is None and a.name == "autotrack"
        if not initial_track:
            tl.rests.append(Rest(since, start, mode, angle))
        want_mode = K if a.name in UNLOCKS else P
        stated = a.from_angle
        if mode != want_mode or stated != angle:
            now = Rest(start, start, mode, angle).describe(joint)
            if initial_track:
                now = f"autotracking at {angle_name(angle)} (its initial state)"
            need = Rest(start, start, want_mode, stated).describe(joint)
            out.append(PlanViolation("FROM-ANGLE", joint, a.start,
                                     f"{a.name} needs the joint {need}, it is {now}", a.line))
        if a.name in TURN_ACTIONS:
            positive = a.name == TURN_POS
            deg = timing.distance(angle, a.to_angle, positive)
            need_s = timing.turn_seconds(deg, rate)
            if a.duration < need_s:
                out.append(PlanViolation(
                    "TURN-RATE", joint, a.start,
                    f"{a.name} of {deg}° from {angle_name(angle)} to {a.args[2]} needs at "
                    f"least {need_s} s at {rate}°/min, the plan gives {a.duration} s", a.line))
            tl.moves.append(Move(start, end, a))
            tl.turns.append(a)
            tl.turn_from.append(angle)
            mode, angle = P, a.to_angle
        elif a.name == "autotrack":
            if a.duration < timing.AUTOTRACK_MIN_SECONDS:
                out.append(PlanViolation(
                    "AUTOTRACK-MIN", joint, a.start,
                    f"autotrack lasts {a.duration} s, at least "
                    f"{timing.AUTOTRACK_MIN_SECONDS} s (90 min) needed", a.line))
            to = timing.autotrack_end_angle(angle, a.duration, rate)
            if to != a.to_angle:
                out.append(PlanViolation(
                    "AUTOTRACK-ANGLE", joint, a.start,
                    f"autotrack from {angle_name(angle)} for {a.duration} s at {rate}°/min "
                    f"ends at {angle_name(to)}, the plan says {a.args[2]}", a.line))
            tl.rests.append(Rest(start, end, A, angle, rate))
            tl.autotracks.append(a)
            mode, angle = P, to
        else:  # lock, latch, unlock, unlatch
            if a.duration != timing.LOCK_SECONDS:
                out.append(PlanViolation(
                    "LOCK-DURATION", joint, a.start,
                    f"{a.name} takes exactly {timing.LOCK_SECONDS} s (20 min), the plan gives "
                    f"{a.duration} s", a.line))
            tl.moves.append(Move(start, end, a))
            mode = K if a.name in LOCKS else P
        since = end
        busy_until = end
        prev = a
    tl.rests.append(Rest(since, FOREVER, mode, angle))
    tl.freeze()
    return tl


def simulate(actions: list[Action], initial: dict[str, JointState], sarj_rate: int,
             out: list[PlanViolation]) -> dict[str, JointTimeline]:
    """Every joint's timeline under ``actions``, from ``initial``, with the timing rules checked
    on the way."""
    by_joint: dict[str, list[Action]] = {j: [] for j in JOINTS}
    for a in actions:
        if a.joint is not None:
            by_joint[a.joint].append(a)
    return {j: simulate_joint(j, sorted(acts, key=lambda a: (a.start, a.line)), initial[j],
                              sarj_rate, out)
            for j, acts in by_joint.items()}

