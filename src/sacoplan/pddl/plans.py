"""What a §8 plan does to each joint, read the way the PDDL model reads it.

The compiler needs, for the plans it embeds (the built-in solver's, or any plan a caller
passes), each joint's rest at every configuration start, the autotrack it is in, its last
direction of motion and its lock run (preference 5). The same reading completes a plan with
the ``sc-`` bookkeeping actions (``bookkeeping.py``), so it follows the model's semantics: the
state at instant T is the one after every action that ends or starts at T has taken effect
(docs/pddl.md, "When states are judged").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from sacoplan.model.joints import (
    JOINTS,
    MOVE_ACTIONS,
    TURN_ACTIONS,
    TURN_POS,
    A,
    JointState,
    K,
    P,
    Target,
)
from sacoplan.plan.actions import Action
from sacoplan.rules.timing import distance


@dataclass(frozen=True)
class StateAt:
    """A joint's state at an instant: mode, angle (fixed angle; for autotrack the FROM angle),
    and for autotrack the action's start. ``mode`` is None while the joint turns or locks."""

    mode: int | None
    angle: int | None
    since: int = 0
    action: Action | None = None

    @property
    def target(self) -> Target | None:
        """The state as a target, None while the joint turns or locks."""
        if self.mode is None:
            return None
        return Target(A, None) if self.mode == A else Target(self.mode, self.angle)


class JointHistory:
    """One joint's actions in time order, from its initial state."""

    def __init__(self, joint: str, actions: list[Action], init_mode: int, init_angle: int):
        self.joint = joint
        self.actions = sorted((a for a in actions if a.joint == joint),
                              key=lambda a: (a.start, a.end))
        self.init_mode = init_mode
        self.init_angle = init_angle

    def state_at(self, t: int) -> StateAt:
        """State after every happening at ``t`` (actions starting at t have started)."""
        mode, angle = (P if self.init_mode == A else self.init_mode), self.init_angle
        for a in self.actions:
            if a.start > t:
                break
            if a.end > t or (a.start == t and a.duration == 0):
                if a.name == "autotrack":
                    return StateAt(A, a.from_angle, a.start, a)
                return StateAt(None, None, a.start, a)
            mode = K if a.name in ("lock", "latch") else P
            if a.name in MOVE_ACTIONS:
                angle = a.to_angle
            else:
                angle = a.to_angle
        if self.init_mode == A and not self.actions:
            return StateAt(A, self.init_angle, 0)
        return StateAt(mode, angle)

    def direction_before(self, t: int) -> int:
        """+1/-1: the direction of the last motion that started before ``t``; 0 for none (a
        joint starting parked whose first motion is still to come)."""
        last = 1 if self.init_mode == A else 0
        cur = self.init_angle
        for a in self.actions:
            if a.start >= t:
                break
            if a.name == "autotrack":
                last, cur = 1, a.to_angle
            elif a.name in TURN_ACTIONS:
                positive = a.name == TURN_POS
                if distance(cur, a.to_angle, positive):
                    last = 1 if positive else -1
                cur = a.to_angle
        return last


def histories(actions: list[Action], initial: Mapping[str, JointState]
              ) -> dict[str, JointHistory]:
    """Each joint's history under ``actions`` from the initial state."""
    from sacoplan.model.joints import MODE_CODE

    return {j: JointHistory(j, actions, MODE_CODE[initial[j].mode], initial[j].angle)
            for j in JOINTS}


def lock_runs(states: list[dict[str, Target | None]], required: list[dict[str, bool]],
              hist: Mapping[str, JointHistory], starts: list[int]) -> list[dict[str, str]]:
    """Per configuration and locked joint, the lock-run state *before* its hold: 'new' (no
    configuration judged in this lock yet), 'lone' (one, not required) or 'old'."""
    out: list[dict[str, str]] = []
    run: dict[str, str | None] = dict.fromkeys(JOINTS)
    for i, st in enumerate(states):
        row: dict[str, str] = {}
        for j in JOINTS:
            tgt = st.get(j)
            locked = tgt is not None and tgt[0] == K
            if not locked:
                run[j] = None
                continue
            same = False
            if i > 0 and run[j] is not None:
                prev = states[i - 1].get(j)
                relocked = any(a.name in ("lock", "latch", "unlock", "unlatch")
                               and starts[i - 1] < a.end <= starts[i]
                               for a in hist[j].actions)
                same = prev == tgt and not relocked
            before = run[j] if same else "new"
            row[j] = before  # type: ignore[assignment]
            req = required[i].get(j, False)
            if before == "new":
                run[j] = "old" if req else "lone"
            else:
                run[j] = "old"
        out.append(row)
    return out


@dataclass(frozen=True)
class JointStart:
    """A joint's state at a window start: mode A/P/K, angle (FROM for autotrack), and for an
    autotrack its start (absolute plan seconds); last direction (+1/-1/0); lock run."""

    mode: int
    angle: int
    since: int = 0
    direction: int = 0
    run: str | None = None  # 'new' | 'lone' | 'old' for a locked joint


def joint_starts_at(hist: Mapping[str, JointHistory], runs: list[dict[str, str]],
                    req: list[dict[str, bool]], ci: int, t: int) -> dict[str, JointStart]:
    """Every joint's start state at configuration ``ci`` (time ``t``) from its history; the
    one place that reads the lock-run state, for embedded plans and engine plans alike."""
    out = {}
    for j in JOINTS:
        r = hist[j].state_at(t)
        run = None
        if r.mode == K:
            before = runs[ci][j]
            run = ("old" if req[ci].get(j) else "lone") if before == "new" else "old"
        out[j] = JointStart(r.mode if r.mode is not None else -1, r.angle or 0, r.since,
                            hist[j].direction_before(t + 1), run)
    return out
