"""The ten rotary joints, their names in plan files (RULINGS §8) and their arrays."""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.model.vocabulary import ARRAYS

SARJS = ("sarj-port", "sarj-stbd")
BGAS = tuple(f"bga-{a.lower()}" for a in ARRAYS)
JOINTS = SARJS + BGAS
BGA_RATE = 18  # deg/min (spec §2.4.3)

AUTOTRACK, PARK, LOCK = "autotrack", "park", "lock"  # LOCK means Lock (SARJ) or Latch (BGA)
MODES = (AUTOTRACK, PARK, LOCK)

TURN = "turn"  # a live state only: the joint is turning


@dataclass(frozen=True)
class JointState:
    mode: str  # autotrack | park | lock (lock = Lock or Latch)
    angle: int


@dataclass(frozen=True)
class LiveJoint:
    """A joint's state now: at rest or autotracking (as ``JointState``; ``angle`` where it is
    now), or turning from ``angle`` (where it is now) to ``to``, the positive way round or not
    (None: the shorter way)."""

    mode: str  # autotrack | park | lock | turn
    angle: int
    to: int | None = None
    positive: bool | None = None


def side_of(joint: str) -> str:
    """'port' or 'stbd'."""
    if joint in SARJS:
        return joint.split("-")[1]
    return "port" if joint[4] == "p" else "stbd"


def sarj_of(side: str) -> str:
    return f"sarj-{side}"


def bga_of(array: str) -> str:
    return f"bga-{array.lower()}"


def is_sarj(joint: str) -> bool:
    return joint in SARJS


def side_bgas(side: str) -> tuple[str, ...]:
    return BGAS[:4] if side == "port" else BGAS[4:]


def lock_word(joint: str) -> str:
    """The name of the hard-stop mode of a joint: lock (SARJ) or latch (BGA)."""
    return "lock" if is_sarj(joint) else "latch"
