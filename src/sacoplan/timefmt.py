"""Mission times: ``DDD/HH:MM`` (day of year, GMT) in inputs, ``DDD/HH:MM:SS`` in reports.

Internally the model counts minutes from the start of day 0 of the year (absolute) and plans
count seconds from the horizon start; these helpers are the only place that converts.
"""

from __future__ import annotations

import re

_TIME = re.compile(r"^\s*(\d{1,3})\s*/\s*(\d{1,2}):(\d{2})(?::(\d{2}))?\s*$")


def parse_mission_time(text: str) -> int:
    """``DDD/HH:MM`` -> absolute minutes. Raises ValueError with the reason."""
    m = _TIME.match(text)
    if not m:
        raise ValueError(f"malformed time {text!r} (expected DDD/HH:MM)")
    day, hour, minute = int(m.group(1)), int(m.group(2)), int(m.group(3))
    if not 0 <= day <= 366 or hour > 23 or minute > 59:
        raise ValueError(f"time {text!r} out of range (day 0-366, hour 0-23, minute 0-59)")
    return day * 1440 + hour * 60 + minute


def format_minutes(abs_minutes: int) -> str:
    """Absolute minutes -> ``DDD/HH:MM``."""
    day, rest = divmod(int(abs_minutes), 1440)
    return f"{day:03d}/{rest // 60:02d}:{rest % 60:02d}"


def format_seconds(abs_seconds: int) -> str:
    """Absolute seconds -> ``DDD/HH:MM:SS``."""
    day, rest = divmod(int(abs_seconds), 86400)
    return f"{day:03d}/{rest // 3600:02d}:{rest % 3600 // 60:02d}:{rest % 60:02d}"
