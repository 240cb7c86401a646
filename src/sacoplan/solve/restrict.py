"""Planning around failed joints (``model.restrictions``): the one place the built-in solver
consults them.

A stuck joint is fixed at its angle (parked, or locked/latched: the lock is not the drive) in
every configuration the failure binds. The optimizer finds the best such side states exactly
when given tables in which every other angle of that joint reads red power: red power rules a
state out, autotracking the joint then sweeps red, and the stuck angle's cells keep their
colours, so the levels of the states left are the true ones.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import A, side_bgas
from sacoplan.model.restrictions import stuck_positions
from sacoplan.model.vocabulary import RED
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules.colours import ArrayTables
from sacoplan.timefmt import format_minutes

Stuck = tuple[tuple[int, int], ...]  # (position on the side: 0 SARJ, 1..4 BGAs; angle)


def stuck_on(inst: Instance, cfg: Configuration, side: str) -> Stuck:
    """Where failed joints of ``side`` are stuck in ``cfg``."""
    return stuck_positions(inst.restrictions, side, cfg.start_s, cfg.end_s)


def keeps_stuck(stuck: Stuck, targets: Sequence) -> bool:
    """Is every stuck joint fixed at its angle in ``targets`` (SARJ first)?"""
    return all(targets[pos].mode != A and targets[pos].angle == angle for pos, angle in stuck)


def stuck_tables(tables: list[ArrayTables], stuck: Stuck) -> list[ArrayTables]:
    """The side's tables with power red wherever a stuck joint is not at its angle."""
    out = list(tables)
    for pos, angle in stuck:
        for i, t in enumerate(out):
            if pos == 0:  # the SARJ: rows (SARJ angles) other than its angle
                mask = np.arange(t.P.cells.shape[0]) != angle
                cells = t.P.cells.copy()
                cells[mask, :] = RED
            elif pos == i + 1:  # this array's BGA: columns other than its angle
                mask = np.arange(t.P.cells.shape[1]) != angle
                cells = t.P.cells.copy()
                cells[:, mask] = RED
            else:
                continue
            out[i] = ArrayTables(ReducedTable.from_cells(cells), t.L, t.S, t.E)
    return out


def stuck_message(cfg: Configuration, side: str, stuck: Stuck, infeasible) -> str:
    """Where planning around the failure fails: configuration, side, arrays (``infeasible``:
    the ``SideInfeasibility`` of the optimum on the stuck tables; its reasons would blame the
    red power standing for the other angles, so only its arrays are named)."""
    joints = (f"sarj-{side}", *side_bgas(side))
    what = ", ".join(f"{joints[pos]} stuck at a{angle:03d}" for pos, angle in stuck)
    blamed = [b.array for b in infeasible.arrays_without_state]
    why = (f"array(s) {', '.join(blamed)} have no legal state then" if blamed else
           "each array has legal states, but no SARJ state serves all four: "
           + "; ".join(f"{a} allows the SARJ {s}" for a, s in infeasible.allowed.items()))
    return (f"configuration {cfg.index} ({cfg.event.id} {cfg.event.name}, "
            f"{format_minutes(cfg.start)}) side {side}: no legal orientation with {what}: "
            f"{why}")
