"""Restrictions on the joints beyond the flight rules: a joint that failed at an angle.

A what-if (``sacoplan whatif --stuck``) or a re-plan may know that a joint can no longer move.
The record lives in the model so that the solver (which must plan around it) and the validator
(which must flag a plan that moves the joint) read the same fact; neither invents its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.model.joints import JOINTS, side_bgas, side_of


@dataclass(frozen=True)
class FailedJoint:
    """``joint`` stays at ``angle`` from ``from_s`` (seconds from the horizon start) on: no
    turn or autotrack on it from then; it may still lock/latch there (rule ``JOINT-STUCK``)."""

    joint: str
    angle: int
    from_s: int

    def __post_init__(self) -> None:
        if self.joint not in JOINTS:
            raise ValueError(f"unknown joint {self.joint!r}")
        if not 0 <= self.angle < 360:
            raise ValueError(f"angle {self.angle} outside 0-359")


def binds(failure: FailedJoint, start_s: int, end_s: int) -> bool:
    """Does the failure bind a configuration spanning [start_s, end_s)?  It does from the
    configuration in progress at the failure on: that configuration's planned state already
    has the joint where it fails (the conservative reading, docs/whatif.md)."""
    return end_s > failure.from_s


def stuck_positions(failures: tuple[FailedJoint, ...], side: str, start_s: int, end_s: int
                    ) -> tuple[tuple[int, int], ...]:
    """(position on the side — 0 the SARJ, 1..4 its BGAs — , angle) of every joint of
    ``side`` that a failure holds fixed in a configuration spanning [start_s, end_s)."""
    joints = (f"sarj-{side}", *side_bgas(side))
    out = []
    for f in failures:
        if side_of(f.joint) == side and binds(f, start_s, end_s):
            out.append((joints.index(f.joint), f.angle))
    return tuple(sorted(out))

