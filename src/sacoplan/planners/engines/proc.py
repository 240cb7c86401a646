"""Process trees: find every descendant of a process and kill them all, hard.

Engines are run in a child process that is killed at the timeout, and engines spawn binaries of
their own (Aries' gRPC server, LPG, OPTIC), some in a session of their own (UP's
``run_command`` uses ``start_new_session``), so killing the child's process group is not enough:
the whole tree is frozen first (so nothing forks while we look), then killed. Linux ``/proc``
only; elsewhere only the child itself is killed.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path


def _children_map() -> dict[int, list[int]]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir() if Path("/proc").is_dir() else []:
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        # "pid (comm) state ppid ...": comm may hold spaces and parentheses
        rest = stat[stat.rfind(")") + 2:].split()
        if len(rest) >= 2:
            children.setdefault(int(rest[1]), []).append(int(entry.name))
    return children


def descendants(pid: int) -> list[int]:
    """Every live descendant of ``pid`` (not ``pid`` itself), parents before children."""
    children = _children_map()
    out: list[int] = []
    todo = list(children.get(pid, []))
    while todo:
        p = todo.pop(0)
        out.append(p)
        todo.extend(children.get(p, []))
    return out


def alive(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        try:
            os.kill(pid, 0)
        except OSError:
            return False
        return True
    return state[state.rfind(")") + 2:].split()[0] not in ("Z", "X")


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except OSError:
        pass


def kill_tree(pid: int, *, include_self: bool = True) -> list[int]:
    """SIGKILL ``pid`` (unless ``include_self`` is False) and all its descendants; returns the
    pids signalled. The tree is stopped first so that no process escapes by forking or by
    being re-parented while the tree is walked."""
    if include_self:
        _signal(pid, signal.SIGSTOP)
    seen: list[int] = []
    for _ in range(3):  # a child forked between two walks is caught on the next one
        new = [p for p in descendants(pid) if p not in seen]
        if not new:
            break
        for p in new:
            _signal(p, signal.SIGSTOP)
        seen.extend(new)
    victims = ([pid] if include_self else []) + seen
    for p in victims:
        _signal(p, signal.SIGKILL)
    if include_self:
        try:
            os.killpg(pid, signal.SIGKILL)  # the child leads its own process group
        except OSError:
            pass
    return victims
