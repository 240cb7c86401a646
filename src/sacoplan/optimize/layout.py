"""The optimizer's one layout of joint states, used for SARJ states and BGA options alike::

    0            autotrack (no angle)
    1 + a        park at angle a       (a = 0 .. n-1)
    1 + n + a    lock / latch at angle a

so index order is also the tie order: autotrack first, then park, then lock, by angle.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sacoplan.model.joints import MODE_NAME, Mode, Target
from sacoplan.model.joints import A as AUTO
from sacoplan.model.joints import K as LOCK
from sacoplan.model.joints import P as PARK
from sacoplan.optimize.keys import KeyCodec

Current = Sequence[int | None]  # current angles: SARJ, then the four BGAs (None: unknown)


def state_index(mode: int, angle: int | None, n: int) -> int:
    """Index of a joint state in the common layout (see the module docstring)."""
    if mode == AUTO:
        return 0
    if angle is None or not 0 <= angle < n:
        raise ValueError(f"a fixed joint needs an angle in 0..{n - 1}, got {angle!r}")
    return 1 + angle if mode == PARK else 1 + n + angle


def state_of(index: int, n: int) -> Target:
    """Inverse of ``state_index``."""
    if index == 0:
        return Target(AUTO, None)
    if index <= n:
        return Target(PARK, index - 1)
    return Target(LOCK, index - 1 - n)


def format_state(state: Target) -> str:
    """A state as the summary prints it: ``autotrack``, ``park@120``."""
    mode, angle = state
    name = MODE_NAME[Mode(mode)]
    return name if angle is None else f"{name}@{angle}"


@dataclass(frozen=True)
class ModeKeys:
    """Keys of a joint's states: one for autotrack, one per angle for park and for lock.

    Keys ≥ ``INF`` mark illegal states.
    """

    autotrack: int
    park: np.ndarray
    lock: np.ndarray

    @classmethod
    def from_layout(cls, keys: np.ndarray, n: int) -> ModeKeys:
        """The keys of one joint from the optimizer's flat layout (autotrack, then n parks, then
        n locks)."""
        return cls(autotrack=int(keys[0]), park=keys[1:n + 1].copy(),
                   lock=keys[n + 1:].copy())

    def get(self, mode: int) -> int | np.ndarray:
        """The key (or keys per angle) of one mode."""
        return (self.autotrack, self.park, self.lock)[mode]

    def best(self) -> int:
        """The least key over every mode and angle."""
        return int(min(self.autotrack, self.park.min(), self.lock.min()))


def sarj_costs(n: int, codec: KeyCodec) -> np.ndarray:
    """The SARJ's mode key of each layout state (public: ``SideOptimum`` and
    ``optimize_side`` read it)."""
    c = np.empty(2 * n + 1, dtype=np.int64)
    c[0] = codec.mode_key(AUTO)
    c[1:n + 1] = codec.mode_key(PARK)
    c[n + 1:] = codec.mode_key(LOCK)
    return c
