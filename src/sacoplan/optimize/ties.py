"""Which BGA options tie on a SARJ row's least key, read off the byte codes."""

from __future__ import annotations

import numpy as np

from sacoplan.optimize.codes import ILLEGAL, NEEDS_LOCK, ArrayData


def tie_masks(a: ArrayData, best: np.ndarray, alpha: np.ndarray, locked: np.ndarray,
              c_park: int, c_lock: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For SARJ rows ``alpha`` (``locked``: the SARJ locked there), which BGA options are
    keyed ``best`` (the row's least option key): autotrack (per row), park and latch at each
    angle (rows × n). The options' legality is ``SideOptimum.option_keys``'s."""
    code = a.ff_code[alpha]
    rank = code & ILLEGAL
    sarj_ok = locked | (code < NEEDS_LOCK)
    sorted_keys = a.ff_table[:ILLEGAL]  # distinct colour keys ascending, then INF

    def rank_of(want: np.ndarray) -> np.ndarray:
        r = np.minimum(np.searchsorted(sorted_keys, want), ILLEGAL - 1)
        return np.where(sorted_keys[r] == want, r, 255).astype(np.uint8)[:, None]

    tie_park = sarj_ok & ~a.bga_latch[alpha][:, None] & (rank == rank_of(best - c_park))
    tie_lock = sarj_ok & (rank == rank_of(best - c_lock))
    tie_auto = a.fa[alpha] == best  # autotracking BGA: index 0
    return tie_auto, tie_park, tie_lock
