"""What planning needs of one table: its cells and the worst colour of each row, column and of
the whole table (RULINGS §3). The lock/latch facts ("row has red", "column all green") are read
off these worst colours, so they are not stored separately.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sacoplan.model.vocabulary import GREEN, RED


@dataclass(frozen=True)
class ReducedTable:
    cells: np.ndarray  # (360, 360) uint8, row = SARJ angle, column = BGA angle
    row_worst: np.ndarray  # (360,) worst over each row α: what an autotracking BGA sweeps
    col_worst: np.ndarray  # (360,) worst over each column β: what an autotracking SARJ sweeps
    worst: int  # worst of the whole table: both autotracking

    @classmethod
    def from_cells(cls, cells: np.ndarray) -> ReducedTable:
        row_worst = cells.max(axis=1)
        col_worst = cells.max(axis=0)
        return cls(cells=cells, row_worst=row_worst, col_worst=col_worst,
                   worst=int(row_worst.max()))

    def row_has_red(self, alpha: int) -> bool:
        return bool(self.row_worst[alpha] == RED)

    def col_has_red(self, beta: int) -> bool:
        return bool(self.col_worst[beta] == RED)

    def row_all_green(self, alpha: int) -> bool:
        return bool(self.row_worst[alpha] == GREEN)

    def col_all_green(self, beta: int) -> bool:
        return bool(self.col_worst[beta] == GREEN)
