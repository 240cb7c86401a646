"""The ten rotary joints, their names in plan files (RULINGS §8) and their arrays, their modes,
the names of the actions that move them, and the records of a joint's state."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

from sacoplan.model.vocabulary import ARRAYS, SIDES

SARJS = ("sarj-port", "sarj-stbd")
BGAS = tuple(f"bga-{a.lower()}" for a in ARRAYS)
JOINTS = SARJS + BGAS
BGA_RATE = 18  # deg/min (spec §2.4.3)



class Mode(IntEnum):
    """A joint's mode, ranked as the rules rank them ("most constraining wins", spec §2.4.4):
    an int, so that numpy arrays of modes and comparisons take it as it is."""

    AUTOTRACK = 0
    PARK = 1
    LOCK = 2  # Lock (SARJ) or Latch (BGA)

    @property
    def word(self) -> str:
        """The mode as state files and ``JointState.mode`` spell it."""
        return self.name.lower()


A, P, K = Mode.AUTOTRACK, Mode.PARK, Mode.LOCK  # short names for the array code
AUTOTRACK, PARK, LOCK = (m.word for m in Mode)  # the words JointState.mode holds
MODE_CODE = {m.word: m for m in Mode}
MODE_NAME = {m: m.word for m in Mode}

TURN = "turn"  # a live state only: the joint is turning

# the actions of plan files (RULINGS §8) that move a joint: first those with a target angle
TURN_POS, TURN_NEG = "turn-pos", "turn-neg"
TURN_ACTIONS = (TURN_POS, TURN_NEG)
MOVE_ACTIONS = (*TURN_ACTIONS, "autotrack")
LOCK_ACTIONS = ("lock", "latch", "unlock", "unlatch")
JOINT_ACTIONS = MOVE_ACTIONS + LOCK_ACTIONS
BOOKKEEPING_PREFIX = "sc-"  # the PDDL model's own actions (docs/pddl.md), never in plan files


@dataclass(frozen=True)
class JointState:
    """A joint's mode word and angle where it rests: the initial state, and a planned state."""

    mode: str  # autotrack | park | lock (lock = Lock or Latch)
    angle: int


class Target(NamedTuple):
    """A joint's planned state in a configuration, what its turns and mode changes reach: a
    tuple, so that the ``(mode, angle)`` pairs of the optimizer and the PDDL model are targets
    as they are."""

    mode: int
    angle: int | None  # None when autotracking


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
    """The SARJ that turns a side's arrays."""
    return f"sarj-{side}"


def bga_of(array: str) -> str:
    """The BGA that turns one array."""
    return f"bga-{array.lower()}"


def is_sarj(joint: str) -> bool:
    """SARJs and BGAs differ in rate, lock word and the rules of their mode."""
    return joint in SARJS


def side_bgas(side: str) -> tuple[str, ...]:
    """The four BGAs a side's SARJ carries, in array order."""
    return BGAS[:4] if side == "port" else BGAS[4:]


def lock_word(joint: str) -> str:
    """The name of the hard-stop mode of a joint: lock (SARJ) or latch (BGA)."""
    return "lock" if is_sarj(joint) else "latch"


# each side's joints, SARJ first, then its BGAs
SIDE_JOINTS = {side: (sarj_of(side), *side_bgas(side)) for side in SIDES}
