"""Read the optional ``initial-state.toml``: each joint's mode and angle at the horizon start.

Joints not listed start in Autotrack at angle 0 (RULINGS §1).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from sacoplan.errors import InputError
from sacoplan.model.joints import AUTOTRACK, JOINTS, LOCK, PARK, is_sarj


@dataclass(frozen=True)
class JointState:
    mode: str  # autotrack | park | lock (lock = Lock or Latch)
    angle: int


def default_initial_state() -> dict[str, JointState]:
    return {j: JointState(AUTOTRACK, 0) for j in JOINTS}


def read_initial_state(path: str | Path) -> dict[str, JointState]:
    path = Path(path)
    state = default_initial_state()
    if not path.exists():
        return state
    src = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid TOML ({exc})", file=src) from None
    joints = data.get("joints", {})
    if not isinstance(joints, dict):
        raise InputError("[joints] must be a table", file=src)
    for joint, spec in joints.items():
        if joint not in JOINTS:
            raise InputError(f"unknown joint {joint!r} (expected one of {', '.join(JOINTS)})",
                             file=src, where=f"[joints.{joint}]")
        mode = str(spec.get("mode", AUTOTRACK)).lower()
        allowed = {AUTOTRACK: AUTOTRACK, PARK: PARK, "lock" if is_sarj(joint) else "latch": LOCK}
        if mode not in allowed:
            raise InputError(f"mode {mode!r} (expected one of {', '.join(allowed)})",
                             file=src, where=f"[joints.{joint}]")
        angle = spec.get("angle", 0)
        if not isinstance(angle, int) or not 0 <= angle < 360:
            raise InputError(f"angle {angle!r} (expected an integer 0-359)", file=src,
                             where=f"[joints.{joint}]")
        state[joint] = JointState(allowed[mode], angle)
    return state
