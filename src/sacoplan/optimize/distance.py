"""Circular distances of joint states from the current angles: the optimizer's tie-break.
Memoised (read-only arrays): every tie distance of a solve asks them, from a few hundred
angles."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=4096)
def layout_distance(n: int, current: int | None) -> np.ndarray:
    """Distance of every state of the layout from ``current`` (autotrack and unknown: 0).
    Memoised (read-only): every tie distance of a solve asks it, from a few hundred angles."""
    d = np.zeros(2 * n + 1, dtype=np.int64)
    if current is not None:
        d[1:n + 1] = d[n + 1:] = ring_distance(n, current)
    d.flags.writeable = False
    return d


@lru_cache(maxsize=4096)
def layout_distances(n: int, current: tuple[int | None, ...]) -> np.ndarray:
    """``layout_distance`` of each BGA's current angle, (4, 2n+1), read-only."""
    d = np.stack([layout_distance(n, c) for c in current])
    d.flags.writeable = False
    return d


FAR = np.iinfo(np.int64).max




@lru_cache(maxsize=4096)
def ring_distance(n: int, current: int | None) -> np.ndarray:
    """Circular distance (table steps) of each of the n angles from ``current`` (None: 0),
    as int16, read-only."""
    if current is None:
        ring = np.zeros(n, dtype=np.int16)
    else:
        diff = np.abs(np.arange(n) - (current % n))
        ring = np.minimum(diff, n - diff).astype(np.int16)
    ring.flags.writeable = False
    return ring


@lru_cache(maxsize=4096)
def ring_distances(n: int, current: tuple[int | None, ...]) -> np.ndarray:
    """``ring_distance`` of each BGA's current angle, shaped (4, 1, 1, n) for ``_fixed_ties``, as
    uint8 where every distance is below 255 (n ≤ 510), read-only."""
    rings = np.stack([ring_distance(n, c) for c in current])[:, None, None, :]
    rings = rings.astype(np.uint8 if n <= 510 else np.uint16)
    rings.flags.writeable = False
    return rings
