"""Read the optional ``initial-state.toml``: each joint's mode and angle at the horizon start.

Joints not listed start in Autotrack at angle 0 (RULINGS §1). The file is checked against
``SCHEMA`` (unknown keys and wrong types are errors).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sacoplan.errors import InputError, excerpt
from sacoplan.model.joints import AUTOTRACK, JOINTS, LOCK, PARK, is_sarj
from sacoplan.parse.toml_schema import Table, check, load_toml

SCHEMA = Table({"joints": Table(values=Table({"mode": str, "angle": int}))})


@dataclass(frozen=True)
class JointState:
    mode: str  # autotrack | park | lock (lock = Lock or Latch)
    angle: int


def default_initial_state() -> dict[str, JointState]:
    return {j: JointState(AUTOTRACK, 0) for j in JOINTS}


def read_initial_state(path: str | Path) -> dict[str, JointState]:
    path = Path(path)
    state = default_initial_state()
    if not path.exists() and not path.is_symlink():
        return state
    src = str(path)
    data = load_toml(path)
    check(data, SCHEMA, src)
    joints = data.get("joints", {})
    for joint, spec in joints.items():
        if joint not in JOINTS:
            raise InputError(f"unknown joint {excerpt(joint)} (expected one of "
                             f"{', '.join(JOINTS)})", file=src, where="[joints]")
        mode = str(spec.get("mode", AUTOTRACK)).lower()
        allowed = {AUTOTRACK: AUTOTRACK, PARK: PARK, "lock" if is_sarj(joint) else "latch": LOCK}
        if mode not in allowed:
            raise InputError(f"mode {excerpt(mode)} (expected one of {', '.join(allowed)})",
                             file=src, where=f"[joints.{joint}]")
        angle = spec.get("angle", 0)
        if not 0 <= angle < 360:
            raise InputError(f"angle {angle} (expected an integer 0-359)", file=src,
                             where=f"[joints.{joint}]")
        state[joint] = JointState(allowed[mode], angle)
    return state
