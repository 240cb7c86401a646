"""Mission time on plotly's date axis, so zooming, range sliders and DDD ticks come for free.

Plotly has no day-of-year clock, so absolute mission seconds are drawn on the dates of a
reference leap year where day DDD falls on that year's day of year DDD (``%j``), and every
tick and hover format shows only ``%j/%H:%M:%S``. Day 0, which no timeline uses, would read
as the previous year's last day.
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

from sacoplan.timefmt import format_seconds

REFERENCE_DAY_ONE = datetime(2024, 1, 1)  # a leap year: day 366 exists
TICK_FORMATS = [  # dtick ranges in milliseconds -> d3 time format
    {"dtickrange": [None, 3_600_000], "value": "%j/%H:%M:%S"},
    {"dtickrange": [3_600_000, 86_400_000], "value": "%j/%H:%M"},
    {"dtickrange": [86_400_000, None], "value": "day %j"},
]
HOVER_FORMAT = "%j/%H:%M:%S"


def axis_time(h0: int, plan_s: float) -> str:
    """Plan seconds (from the horizon start at absolute second ``h0``) -> axis date string."""
    t = REFERENCE_DAY_ONE + timedelta(seconds=h0 + plan_s - 86400)
    return t.isoformat(sep=" ", timespec="milliseconds" if plan_s % 1 else "seconds")


def plan_seconds(h0: int, axis_value: str) -> float:
    """Inverse of ``axis_time``: what tests and readers of the figure JSON need."""
    t = datetime.fromisoformat(axis_value)
    return (t - REFERENCE_DAY_ONE).total_seconds() + 86400 - h0


def mission_time(h0: int, plan_s: int) -> str:
    """Mission time of a plan second, as the report's axes and tables show it."""
    return format_seconds(h0 + plan_s)


def duration_text(seconds: int) -> str:
    """``2 h 05 min``, ``40 s``: the lengths a controller compares at a glance."""
    seconds = int(seconds)
    if seconds < 60:
        return f"{seconds} s"
    days, rest = divmod(seconds, 86400)
    h, rest = divmod(rest, 3600)
    m, s = divmod(rest, 60)
    parts = ([f"{days} d"] if days else []) + ([f"{h} h"] if h or days else [])
    parts.append(f"{m:02d} min" if parts else f"{m} min")
    if s and not days:
        parts.append(f"{s:02d} s")
    return " ".join(parts)


def date_axis(**extra) -> dict:
    """Layout of a mission-time x axis."""
    return {"type": "date", "tickformatstops": TICK_FORMATS, "hoverformat": HOVER_FORMAT,
            **extra}


def axis_epoch_ms(h0: int) -> int:
    """Plan time 0 as plotly's milliseconds (naive dates read as UTC), for report.js."""
    t = REFERENCE_DAY_ONE + timedelta(seconds=h0 - 86400)
    return int(t.replace(tzinfo=UTC).timestamp() * 1000)
