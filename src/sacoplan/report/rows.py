"""The Gantt's rows, top to bottom: the events, their start windows, then each side's joints."""

from __future__ import annotations

from sacoplan.model.joints import BGAS, SARJS

EVENTS_ROW = "events"
WINDOWS_ROW = "start windows"
JOINT_ROWS = (SARJS[0], *BGAS[:4], SARJS[1], *BGAS[4:])  # port side, then starboard


def gantt_rows(has_flexible: bool) -> list[str]:
    """The Gantt's rows top to bottom; the windows row only when an event is flexible."""
    return [EVENTS_ROW, *([WINDOWS_ROW] if has_flexible else []), *JOINT_ROWS]
