"""An array's cells as the optimizer reads them: one byte code a cell (its colour
combination's key rank, ILLEGAL, NEEDS_LOCK), the swept rows' and columns' keys, and the
colours and levels of a chosen state."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from sacoplan.model.joints import A as AUTO
from sacoplan.model.joints import K as LOCK
from sacoplan.model.joints import P as PARK
from sacoplan.model.vocabulary import GREEN, RED, YELLOW
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.rules.colours import ArrayTables
from sacoplan.rules.preferences import array_colour_levels

# shadowing is red, plus NEEDS_LOCK where the loads rules want the SARJ locked
ILLEGAL = 127
NEEDS_LOCK = 128


@dataclass(frozen=True)
class ArrayData:
    """What the optimizer keeps of one array: keys with illegal states at INF.

    The (n, n) part is one byte a cell (``ff_code``, read through ``ff_keys``): a side
    optimum is kept for every distinct context of the horizon, and as int64 keys and a bool
    mask it was 4.7 MB a side, 6 GB for a year (docs/scale.md)."""

    ff_code: np.ndarray  # (n, n) uint8: both joints fixed at (α, β), see ILLEGAL, NEEDS_LOCK
    ff_table: np.ndarray  # (256,) int64: key of each code (INF for ILLEGAL)
    bga_latch: np.ndarray  # (n,) bool: with both fixed, the BGA must be latched (row α)
    af: np.ndarray  # (n,) SARJ autotracking, BGA fixed at β
    fa: np.ndarray  # (n,) SARJ fixed at α, BGA autotracking
    aa: int  # both autotracking

    def ff_keys(self, alpha: np.ndarray | slice = slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``alpha`` of the fixed-fixed keys (INF if P/L/S red), and where the SARJ
        must be locked."""
        code = self.ff_code[alpha]
        return self.ff_table[code], code >= NEEDS_LOCK


def _ff_codes(codec: KeyCodec) -> tuple[np.ndarray, np.ndarray]:
    """The ``ff_code`` of each of the 81 colour combinations (uint8: the rank of its key,
    ILLEGAL where power, loads or shadowing is red; NEEDS_LOCK is the caller's), and the key
    of each ``ff_code`` (256 entries)."""
    keys = codec.colour_table
    # sorted distinct values in Python: np.unique's first call in a process imports
    # numpy.ma (about 20 ms, part of a fresh process's first solve)
    distinct = np.array(sorted(set(keys.tolist())), dtype=np.int64)
    rank = np.searchsorted(distinct, keys).astype(np.uint8)
    combos = np.arange(81)
    red = ((combos // 27 == RED) | (combos // 9 % 3 == RED) | (combos // 3 % 3 == RED))
    rank[red] = ILLEGAL
    table = np.full(256, INF, dtype=np.int64)
    table[:len(distinct)] = distinct
    table[NEEDS_LOCK:NEEDS_LOCK + len(distinct)] = distinct
    return rank, table


ArrayCells = tuple[np.ndarray, np.ndarray | None]  # see ``array_cells``


def array_cells(t: ArrayTables) -> ArrayCells:
    """What of one array's cells does not depend on the preferences: each cell's colour
    combination (uint8, 27·P + 9·L + 3·S + E) and NEEDS_LOCK where the loads rules want the
    SARJ locked (the column has red, or the row has red and the cell is yellow,
    ``rules.colours.required_fixed_modes``), None where no cell does (no red in the loads
    table: most arrays). Optimizer runs of one side under several preference orders share
    them (``optimize_side(cells=...)``)."""
    P, L, S, E = t.P, t.L, t.S, t.E
    # ((P·3 + L)·3 + S)·3 + E in place: one new array, no temporaries (the products were
    # three; a third of the time over 130 k cells)
    three = np.uint8(3)
    combo = P.cells * three
    combo += L.cells
    combo *= three
    combo += S.cells
    combo *= three
    combo += E.cells
    row_red = L.row_worst == RED
    if not row_red.any():  # no red row: no red column either
        return combo, None
    need_lock = (L.cells == YELLOW)
    need_lock &= row_red[:, None]
    need_lock |= (L.col_worst == RED)[None, :]
    return combo, need_lock.view(np.uint8) << np.uint8(7)


def colours_of(t: ArrayTables, sarj_mode: int, alpha: int, bga_mode: int, beta: int
               ) -> tuple[int, int, int, int]:
    """``rules.colours.colours`` as a (P, L, S, E) tuple (a test checks they agree): the
    solver materialises thousands of choices, four arrays each."""
    P, L, S, E = t.P, t.L, t.S, t.E
    if sarj_mode == AUTO and bga_mode == AUTO:
        return P.worst, L.worst, S.worst, E.worst
    if sarj_mode == AUTO:
        return (P.col_worst.item(beta), L.col_worst.item(beta), S.col_worst.item(beta),
                E.col_worst.item(beta))
    if bga_mode == AUTO:
        return (P.row_worst.item(alpha), L.row_worst.item(alpha), S.row_worst.item(alpha),
                E.row_worst.item(alpha))
    return (P.cells.item(alpha, beta), L.cells.item(alpha, beta), S.cells.item(alpha, beta),
            E.cells.item(alpha, beta))


_LEVELS_OF: dict[tuple[int, int, int, int], tuple[tuple[str, int], ...]] = {}


def colour_levels(cc: tuple[int, int, int, int]) -> tuple[tuple[str, int], ...]:
    """``array_colour_levels`` of a colour combination, as items, memoised (81 of them)."""
    hit = _LEVELS_OF.get(cc)
    if hit is None:
        hit = _LEVELS_OF[cc] = tuple(array_colour_levels(*cc).items())
    return hit


NO_CODE = 254  # a wanted code no cell has (codes are < 81, 127, 128 + (< 81) or 255)


_CODES_OF: list = [None, None]  # [the codec last asked about, its _ff_codes and lookups]


def _side_codes(codec: KeyCodec, contingency: bool
                ) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray, np.ndarray]:
    """``_ff_codes(codec)``, the same codes as a 256-entry uint8 lookup (``cv2.LUT``), and
    the key of a swept row or column by its colour combination (INF where a rule of the
    reference ``array_data``'s ``swept`` rules it out), for the codec last asked about (a
    solve has one)."""
    if _CODES_OF[0] is not codec:
        codes = _ff_codes(codec)
        lut = np.zeros(256, dtype=np.uint8)
        lut[:81] = codes[0]
        c = np.arange(81)
        p, ld, sh, e = c // 27, c // 9 % 3, c // 3 % 3, c % 3
        ok = (p != RED) & (ld != RED) & (sh != RED)
        swept = {cont: np.where(ok & (ld <= (YELLOW if cont else GREEN))
                                & ((e != RED) | cont), codec.colour_table, INF)
                 for cont in (False, True)}
        _CODES_OF[0], _CODES_OF[1] = codec, (codes, lut, swept)
    codes, lut, swept = _CODES_OF[1]
    return codes, lut, swept[contingency]


def side_arrays(tables: list[ArrayTables], contingency: bool, codec: KeyCodec,
                cells: Sequence[ArrayCells | None]
                ) -> tuple[list[ArrayData], np.ndarray, np.ndarray]:
    """``[array_data(t, ...) for t in tables]`` and their ``best_option_keys``, the four
    arrays at once (a test checks them against those references in
    tests/optimize/side_reference.py): the codes by one ``cv2.LUT`` a table (the byte lookup
    numpy's ``take`` does at a third of the speed), the swept rows and columns of all four as
    one combination lookup, the row minima from one reduction of the (4, n, n) block (the
    locked one only where a cell needs the SARJ locked). Returns the arrays, the block and
    ``best_bga``."""
    (_, table), lut, swept_key = _side_codes(codec, contingency)
    m, n = len(tables), tables[0].P.cells.shape[0]
    block = np.empty((m, n, n), dtype=np.uint8)
    worst = np.empty((m, 4, 2 * n + 1), dtype=np.uint8)  # col | row | table worst, P L S E
    lock_bits = []
    for i, (t, c) in enumerate(zip(tables, cells, strict=True)):
        combo, bits = c or array_cells(t)
        code = cv2.LUT(combo, lut, dst=block[i])
        if not np.shares_memory(code, block):
            block[i] = code
        if bits is not None:
            block[i] |= bits
        lock_bits.append(bits is not None)
        for j, x in enumerate((t.P, t.L, t.S, t.E)):
            worst[i, j, :n] = x.col_worst
            worst[i, j, n:2 * n] = x.row_worst
            worst[i, j, 2 * n] = x.worst
    combo = worst[:, 0] * np.uint8(27)
    combo += worst[:, 1] * np.uint8(9)
    combo += worst[:, 2] * np.uint8(3)
    combo += worst[:, 3]
    keys = swept_key[combo]  # (m, 2n+1) int64
    af, fa, aa = keys[:, :n], keys[:, n:2 * n], keys[:, 2 * n]
    latch = worst[:, 1, n:2 * n] == RED
    arrays = [ArrayData(ff_code=block[i], ff_table=table, bga_latch=latch[i], af=af[i],
                        fa=fa[i], aa=int(aa[i])) for i in range(m)]
    # best_option_keys of each array
    c_park, c_lock = codec.mode_key(PARK), codec.mode_key(LOCK)
    least = block.min(axis=2)
    parked = np.minimum(least, ILLEGAL)
    locked = least.copy()
    for i in range(m):
        if lock_bits[i]:
            locked[i] = (block[i] & ILLEGAL).min(axis=1)
    fixed_mode = np.where(latch, c_lock, c_park)
    best = np.empty((m, 2 * n + 1), dtype=np.int64)
    best[:, 0] = np.minimum(aa, af.min(axis=1) + c_park)
    best[:, 1:n + 1] = np.minimum(fa, table[parked] + fixed_mode)
    best[:, n + 1:] = np.minimum(fa, table[locked] + fixed_mode)
    np.minimum(best, INF, out=best)
    return arrays, block, best
