"""How an engine run ended: one vocabulary for every engine, as UP's
``PlanGenerationResultStatus`` is for UP's.

A ``StrEnum``, so the value strings are what ``result.json`` holds and what messages print.
"""

from __future__ import annotations

from enum import StrEnum


class EngineStatus(StrEnum):
    """How an engine run ended: one word each, as messages and JSON say it."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"  # crash, internal error, unreadable output
    UNSUPPORTED = "unsupported"  # the engine rejects the problem's features
    UNAVAILABLE = "unavailable"  # not installed

    @classmethod
    def from_up(cls, up_status: object) -> EngineStatus:
        """The status of a UP ``PlanGenerationResultStatus`` (read by name, so that UP need
        not be imported to call this). An anytime engine's ``INTERMEDIATE`` result has a
        plan: solved."""
        name = getattr(up_status, "name", str(up_status))
        if name.startswith("SOLVED") or name == "INTERMEDIATE":
            return cls.SOLVED
        if name.startswith("UNSOLVABLE"):
            return cls.UNSOLVABLE
        if name == "TIMEOUT":
            return cls.TIMEOUT
        if name == "UNSUPPORTED_PROBLEM":
            return cls.UNSUPPORTED
        return cls.ERROR
