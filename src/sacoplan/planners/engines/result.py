"""What an engine run gives back, and its file form ``WORKDIR/result.json``.

``EngineOutcome`` is what crosses the process boundary (status, plan lines, message); the
worker writes it atomically, each time an anytime engine improves its plan too, so that the
parent can read the best plan so far after the hard kill. ``EngineResult`` is the parent's
record of the whole call: the outcome plus the engine, the wall time and the child's pid.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from sacoplan.planners.engines.status import EngineStatus

RESULT_FILE = "result.json"


@dataclass(frozen=True)
class EngineOutcome:
    """What the worker reports back: the status, the plan lines as given, a message."""

    status: EngineStatus
    plan_lines: tuple[str, ...] = ()  # ``START: (ACTION ARGS) [DUR]``, times as the engine gave
    message: str = ""

    def to_json(self) -> dict:
        """The JSON form the worker writes for its parent."""
        return {"status": self.status.value, "plan_lines": list(self.plan_lines),
                "message": self.message}

    @classmethod
    def from_json(cls, data: dict) -> EngineOutcome:
        """The outcome the worker wrote."""
        return cls(EngineStatus(data["status"]), tuple(data.get("plan_lines", ())),
                   data.get("message", ""))


def write_result(workdir: Path, outcome: EngineOutcome) -> None:
    """``WORKDIR/result.json``, replaced atomically (the parent may read it at any time)."""
    tmp = workdir / (RESULT_FILE + ".part")
    tmp.write_text(json.dumps(outcome.to_json()), encoding="utf-8")
    os.replace(tmp, workdir / RESULT_FILE)


def read_result(workdir: Path) -> EngineOutcome | None:
    """The outcome in ``WORKDIR/result.json``; None when there is none (yet) or it is not
    readable."""
    try:
        data = json.loads((workdir / RESULT_FILE).read_text(encoding="utf-8"))
        return EngineOutcome.from_json(data)
    except (OSError, ValueError, KeyError, TypeError):
        return None


@dataclass(frozen=True)
class EngineResult:
    """One engine run as its caller sees it: status, plan lines, wall time and the child's pid."""

    engine: str
    status: EngineStatus
    plan_lines: tuple[str, ...] = ()
    seconds: float = 0.0  # wall time of the whole call, child start-up included
    message: str = ""
    pid: int | None = None  # the child's pid (tests check it is gone)

    @property
    def solved(self) -> bool:
        """Did the engine return a plan?"""
        return self.status == EngineStatus.SOLVED

    def describe(self) -> str:
        """The run in one line, for progress and error messages."""
        text = f"{self.engine}: {self.status} after {self.seconds:.1f} s"
        return f"{text} ({self.message})" if self.message else text
