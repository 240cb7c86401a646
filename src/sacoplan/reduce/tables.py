"""What planning needs of one table: its cells and the worst colour of each row, column and of
the whole table (RULINGS §3). The lock/latch facts ("row has red", "column all green") are read
off these worst colours, so they are not stored separately.

The worst colours are always at hand; the cells may be held run-length encoded (as the cache
stores them) and expanded on first use, so that a warm load of thousands of tables costs reads,
not expansions, and tables that never apply are never expanded.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sacoplan.model.vocabulary import RED


class ReducedTable:
    """What planning needs of one table: its cells and the worst colour of each row, column and
    the whole table."""

    __slots__ = ("_cells", "_expand", "row_worst", "col_worst", "worst")

    def __init__(self, row_worst: np.ndarray, col_worst: np.ndarray,
                 cells: np.ndarray | None = None,
                 expand: Callable[[], np.ndarray] | None = None):
        if cells is None and expand is None:
            raise ValueError("a table needs its cells or a way to expand them")
        self._cells = cells
        self._expand = expand
        self.row_worst = row_worst  # (n,) worst of each row α: what a tracking BGA sweeps
        self.col_worst = col_worst  # (n,) worst of each column β: what a tracking SARJ sweeps
        self.worst = int(row_worst.max())  # both autotracking

    @classmethod
    def from_cells(cls, cells: np.ndarray) -> ReducedTable:
        """The reduction of decoded cells."""
        return cls(cells.max(axis=1), cells.max(axis=0), cells=cells)

    @classmethod
    def from_stack(cls, stack: np.ndarray) -> list[ReducedTable]:
        """The reductions of a (tables, n, n) stack of decoded cells, each table held as runs
        (as a warm load holds them) and expanded on first use: the stack can go, and the
        cache entries are written from the runs. One pass over the stack each for rows,
        columns and runs, instead of three a table."""
        rows, cols = stack.max(axis=2), stack.max(axis=1)
        runs = RunLengthCells.of_stack(stack)
        return [cls(rows[i], cols[i], expand=runs[i]) for i in range(len(stack))]

    def runs(self) -> RunLengthCells:
        """The cells as runs, in row-major order (what the cache and pickles hold)."""
        if self._cells is None and isinstance(self._expand, RunLengthCells):
            return self._expand
        return RunLengthCells.of(self.cells)

    @property
    def cells(self) -> np.ndarray:
        """(n, n) uint8, row = SARJ angle, column = BGA angle."""
        if self._cells is None:
            self._cells = self._expand()  # type: ignore[misc]
            self._expand = None
        return self._cells

    def cell(self, alpha: int, beta: int) -> int:
        """``cells[alpha, beta]``, read off the runs where the cells are not expanded: the
        validator reads a few cells of each table, and after a split solve (``solve.split``)
        half the tables were only ever expanded in the other process (expanding them here
        was about 40 ms of hard-1's first validation)."""
        if self._cells is None and isinstance(self._expand, RunLengthCells):
            return self._expand.at(alpha, beta)
        return int(self.cells[alpha, beta])

    def row_has_red(self, alpha: int) -> bool:
        """Has row ``alpha`` a red cell (a fixed SARJ there needs the BGA latched)?"""
        return bool(self.row_worst[alpha] == RED)

    def col_has_red(self, beta: int) -> bool:
        """Has column ``beta`` a red cell (a fixed BGA there needs the SARJ locked)?"""
        return bool(self.col_worst[beta] == RED)

    def __reduce__(self):
        """Pickled run-length encoded (a sweep ships an instance's thousands of tables to its
        workers once; whole cells would be 130 kB a table), expanded again on first use."""
        return (ReducedTable, (self.row_worst, self.col_worst, None, self.runs()))


class RunLengthCells:
    """A table's cells as runs: a picklable ``expand`` for ``ReducedTable``."""

    __slots__ = ("values", "lengths", "shape", "_ends")

    def __init__(self, values: np.ndarray, lengths: np.ndarray, shape: tuple[int, ...]):
        self.values, self.lengths, self.shape = values, lengths, shape
        self._ends: np.ndarray | None = None  # where each run ends, once a cell is read

    @classmethod
    def of(cls, cells: np.ndarray) -> RunLengthCells:
        """The runs of ``cells``."""
        flat = cells.ravel()
        starts = np.concatenate(([0], np.flatnonzero(flat[1:] != flat[:-1]) + 1))
        lengths = np.diff(np.append(starts, flat.size)).astype(np.uint32)
        return cls(flat[starts].copy(), lengths, cells.shape)

    @classmethod
    def of_stack(cls, stack: np.ndarray) -> list[RunLengthCells]:
        """``[of(cells) for cells in stack]``, the same runs, found in one pass over the
        stack: each table's first cell always starts a run."""
        count = len(stack)
        if not count:
            return []
        size = stack[0].size
        flat = stack.reshape(-1)
        change = flat[1:] != flat[:-1]
        change[size - 1::size] = True  # before each table's first cell
        starts = np.concatenate(([0], np.flatnonzero(change) + 1))
        lengths = np.diff(np.append(starts, flat.size)).astype(np.uint32)
        values = flat[starts]  # a copy: the stack can go
        first = np.searchsorted(starts, np.arange(count + 1) * size).tolist()
        return [cls(values[first[i]:first[i + 1]], lengths[first[i]:first[i + 1]],
                    stack.shape[1:]) for i in range(count)]

    def __call__(self) -> np.ndarray:
        return np.repeat(self.values, self.lengths).reshape(self.shape)

    def at(self, alpha: int, beta: int) -> int:
        """The cell (alpha, beta) of a 2-D table, without expanding it."""
        n_rows, n_cols = self.shape
        if not (0 <= alpha < n_rows and 0 <= beta < n_cols):
            raise IndexError(f"cell ({alpha}, {beta}) outside a {n_rows} × {n_cols} table")
        if self._ends is None:
            self._ends = np.cumsum(self.lengths, dtype=np.int64)
        run = int(np.searchsorted(self._ends, alpha * n_cols + beta, side="right"))
        return int(self.values[run])

    def __reduce__(self):
        return (RunLengthCells, (self.values, self.lengths, self.shape))
