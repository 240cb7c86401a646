"""Reference forms of the optimizer's fused code, which only the tests call: each array on
its own (``array_data``, ``best_option_keys``) where ``optimize.codes.side_arrays`` does a
side's four at once. Moved from ``optimize/side.py`` unchanged (``ff_row_minima`` was a method
of the array data)."""

from __future__ import annotations

import numpy as np

from sacoplan.model.joints import K as LOCK
from sacoplan.model.joints import P as PARK
from sacoplan.model.vocabulary import GREEN, RED, YELLOW
from sacoplan.optimize.codes import (
    ILLEGAL,
    ArrayCells,
    ArrayData,
    _ff_codes,
    array_cells,
)
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.rules.colours import ArrayTables


def array_data(t: ArrayTables, contingency: bool, codec: KeyCodec,
               codes: tuple[np.ndarray, np.ndarray] | None = None,
               cells: ArrayCells | None = None, out: np.ndarray | None = None
               ) -> ArrayData:
    """The rules of ``rules.colours.array_options`` (a test checks they agree), fused into
    one lookup per cell: legality is a function of the cell's colour combination, so the
    combination's code says it (``codes._ff_codes``), and only the loads rules' "SARJ must be
    locked" needs the rows and columns (``array_cells``). One side's four arrays were most
    of an optimizer run (hard-1 has 298 distinct sides, a year 1,068). ``out``: an (n, n)
    uint8 array the codes are written to (a side's four are one (4, n, n) block)."""
    code_of, table = codes or _ff_codes(codec)
    P, L, S, E = t.P, t.L, t.S, t.E
    combo, lock_bits = cells or array_cells(t)
    # as code_of[combo], in half the time (combo < 81: 'clip' clips nothing, and with
    # ``out`` it spares the buffer 'raise' takes)
    code = code_of.take(combo, out=out, mode="clip")
    if lock_bits is not None:
        code |= lock_bits
    row_red = L.row_worst == RED  # with both fixed, the BGA must be latched in this row
    max_loads = YELLOW if contingency else GREEN

    def swept(c: list[np.ndarray]) -> np.ndarray:
        # a tracking joint sweeps a row or column: its worst colours, the sweep rules too
        ok = (c[0] != RED) & (c[1] != RED) & (c[2] != RED) & (c[1] <= max_loads)
        if not contingency:
            ok &= c[3] != RED
        return np.where(ok, codec.colour_keys(np.stack(c)), INF).astype(np.int64)

    worst = np.array([[x.worst] for x in (P, L, S, E)], dtype=np.uint8)
    return ArrayData(
        ff_code=code,
        ff_table=table,
        bga_latch=row_red,
        af=swept([x.col_worst for x in (P, L, S, E)]),
        fa=swept([x.row_worst for x in (P, L, S, E)]),
        aa=int(swept(list(worst))[0]),
    )


def ff_row_minima(a: ArrayData) -> tuple[np.ndarray, np.ndarray]:
    """Least fixed-fixed key of each row: with the SARJ parked (cells that need it locked
    excluded) and with it locked; INF where none is legal."""
    code = a.ff_code
    parked = np.minimum(code.min(axis=1), ILLEGAL)
    locked = (code & ILLEGAL).min(axis=1)
    return a.ff_table[parked], a.ff_table[locked]


def best_option_keys(n: int, a: ArrayData, codec: KeyCodec) -> np.ndarray:
    """``SideOptimum.option_keys(i, every state).min(axis=1)`` without the (2n+1)² array: a
    fixed BGA is best in the least mode it is allowed (Park costs no more than Latch)."""
    c_park, c_lock = codec.mode_key(PARK), codec.mode_key(LOCK)
    out = np.empty(2 * n + 1, dtype=np.int64)
    out[0] = min(a.aa, int(a.af.min()) + c_park)
    fixed_mode = np.where(a.bga_latch, c_lock, c_park)
    park_min, lock_min = ff_row_minima(a)
    under_park = park_min + fixed_mode
    under_lock = lock_min + fixed_mode
    out[1:n + 1] = np.minimum(a.fa, under_park)
    out[n + 1:] = np.minimum(a.fa, under_lock)
    np.minimum(out, INF, out=out)
    return out
