"""Timing constants and durations (RULINGS §5, §8). Plans count integer seconds; durations are
rounded up so that no rate is ever exceeded."""

from __future__ import annotations

import math

from sacoplan.model.joints import BGA_RATE, is_sarj

LOCK_SECONDS = 20 * 60
AUTOTRACK_MIN_SECONDS = 90 * 60


def rate(joint: str, sarj_rate: int) -> int:
    """Degrees per minute."""
    return sarj_rate if is_sarj(joint) else BGA_RATE


def distance(frm: int, to: int, positive: bool) -> int:
    """Degrees turned going the positive (increasing angle) or negative way round."""
    d = (to - frm) % 360
    return d if positive else (360 - d) % 360


def shortest(frm: int, to: int) -> tuple[int, bool]:
    """(distance, positive) of the shorter way round; ties go positive."""
    d = (to - frm) % 360
    return (d, True) if d <= 180 else (360 - d, False)


def turn_seconds(degrees: int, deg_per_min: int) -> int:
    """Seconds a turn of ``degrees`` takes, rounded up so that no rate is exceeded."""
    return math.ceil(degrees * 60 / deg_per_min)


def autotrack_end_angle(frm: int, seconds: int, deg_per_min: int) -> int:
    """FROM advanced by rate × duration, modulo 360, to the nearest degree (halves round up)."""
    return int(math.floor(frm + deg_per_min * seconds / 60 + 0.5)) % 360
