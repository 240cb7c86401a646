"""Read joint states: ``initial-state.toml`` (each joint's mode and angle at the horizon start)
and a live ``STATE.toml`` (``sacoplan replan``: the same format, where a joint may also be in
the middle of a turn or of an autotrack).

In ``initial-state.toml`` joints not listed start in Autotrack at angle 0 (RULINGS §1); a live
state names every joint, since a default would hide a joint the operator forgot. Both files are
checked against ``SCHEMA`` first (unknown keys and wrong types are errors naming the key).
"""

from __future__ import annotations

from pathlib import Path

from sacoplan.errors import InputError, excerpt
from sacoplan.model.joints import (
    AUTOTRACK,
    JOINTS,
    LOCK,
    PARK,
    TURN,
    JointState,
    LiveJoint,
    is_sarj,
)
from sacoplan.parse.toml_schema import Table, check, load_toml

SCHEMA = Table({"joints": Table(values=Table({"mode": str, "angle": int, "to": int,
                                              "direction": str}))})

def default_initial_state() -> dict[str, JointState]:
    """Every joint in Autotrack at angle 0: the state when no initial-state.toml is given
    (RULINGS §1)."""
    return {j: JointState(AUTOTRACK, 0) for j in JOINTS}


def _read_joints(path: Path) -> dict:
    src = str(path)
    data = load_toml(path)
    check(data, SCHEMA, src)
    joints = data.get("joints", {})
    if not isinstance(joints, dict):
        raise InputError("[joints] must be a table", file=src)
    for joint, spec in joints.items():
        if joint not in JOINTS:
            raise InputError(f"unknown joint {excerpt(joint)} (expected one of "
                             f"{', '.join(JOINTS)})", file=src, where="[joints]")
        if not isinstance(spec, dict):
            raise InputError("expected a table (mode, angle)", file=src,
                             where=f"[joints.{joint}]")
    return joints


def _angle(spec: dict, key: str, src: str, where: str, default: int | None = 0) -> int:
    angle = spec.get(key, default)
    if angle is None:
        raise InputError(f"{key} is missing", file=src, where=where)
    if isinstance(angle, bool) or not isinstance(angle, int) or not 0 <= angle < 360:
        raise InputError(f"{key} {angle!r} (expected an integer 0-359)", file=src, where=where)
    return angle


def _joint(joint: str, spec: dict, src: str, live: bool) -> LiveJoint:
    where = f"[joints.{joint}]"
    mode = str(spec.get("mode", AUTOTRACK)).lower()
    allowed = {AUTOTRACK: AUTOTRACK, PARK: PARK, "lock" if is_sarj(joint) else "latch": LOCK}
    if live:
        allowed[TURN] = TURN
    if mode not in allowed:
        raise InputError(f"mode {excerpt(mode)} (expected one of {', '.join(allowed)})",
                         file=src, where=where)
    mode = allowed[mode]
    extra = set(spec) - {"mode", "angle"} - ({"to", "direction"} if mode == TURN else set())
    if extra:
        raise InputError(f"unexpected key(s) {', '.join(sorted(extra))} for mode {mode}",
                         file=src, where=where)
    angle = _angle(spec, "angle", src, where)
    if mode == TURN:
        to = _angle(spec, "to", src, where, default=None)
        direction = str(spec.get("direction", "shortest")).lower()
        if direction not in ("pos", "neg", "shortest"):
            raise InputError(f"direction {excerpt(direction)} (expected pos, neg or shortest)",
                             file=src, where=where)
        positive = None if direction == "shortest" else direction == "pos"
        return LiveJoint(TURN, angle, to=to, positive=positive)
    return LiveJoint(mode, angle)


def read_initial_state(path: str | Path) -> dict[str, JointState]:
    """Read initial-state.toml (optional): listed joints as given, the others at the default."""
    path = Path(path)
    state = default_initial_state()
    if not path.exists() and not path.is_symlink():
        return state
    for joint, spec in _read_joints(path).items():
        j = _joint(joint, spec, str(path), live=False)
        state[joint] = JointState(j.mode, j.angle)
    return state


def read_live_state(path: str | Path) -> dict[str, LiveJoint]:
    """A live ``STATE.toml``: every joint, at rest, autotracking or turning."""
    path = Path(path)
    joints = _read_joints(path)
    missing = [j for j in JOINTS if j not in joints]
    if missing:
        raise InputError(f"joint(s) {', '.join(missing)} not given (a live state names all "
                         "ten)", file=str(path))
    return {j: _joint(j, joints[j], str(path), live=True) for j in JOINTS}
