"""Why a configuration has no legal state: which side, which arrays, which tables.

Why a report and not a crash: an instance can be well formed and still unplannable (a table
red everywhere, two arrays that need the SARJ in disjoint places). Users need to know which
table to fix, so the report names the configuration, the side, the arrays and the tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sacoplan.errors import PlanningError
from sacoplan.model.vocabulary import RED, TABLE_TYPE_NAMES
from sacoplan.optimize.keys import INF
from sacoplan.rules.colours import ArrayTables


def angle_ranges(angles: np.ndarray) -> str:
    """``[0 1 2 5 7 8]`` -> ``"0-2, 5, 7-8"``."""
    a = [int(x) for x in np.sort(np.asarray(angles))]
    if not a:
        return "none"
    parts, lo, prev = [], a[0], a[0]
    for x in a[1:] + [None]:
        if x is not None and x == prev + 1:
            prev = x
            continue
        parts.append(str(lo) if lo == prev else f"{lo}-{prev}")
        if x is not None:
            lo = prev = x
    return ", ".join(parts)


@dataclass(frozen=True)
class ArrayBlame:
    """An array with no legal state under any SARJ choice, and why."""

    array: str
    reasons: tuple[str, ...]


@dataclass(frozen=True)
class SideInfeasibility:
    """No legal state for one side: arrays with no state at all, or arrays whose states need
    incompatible SARJ states (``allowed``: per array, the SARJ states it can live with)."""

    side: str | None
    arrays_without_state: tuple[ArrayBlame, ...]
    allowed: dict[str, str] = field(default_factory=dict)
    where: str = ""  # configuration, filled in by optimize_configuration

    def message(self) -> str:
        """Why the side has no legal state, in one line naming the arrays and the SARJ states
        they allow."""
        head = " ".join(p for p in (self.where, f"side {self.side}" if self.side else "side")
                        if p)
        if self.arrays_without_state:
            body = "; ".join(f"array {b.array} has no legal state for any SARJ choice: "
                             + ", ".join(b.reasons) for b in self.arrays_without_state)
        else:
            body = ("every array has legal states but no SARJ state serves all four: "
                    + "; ".join(f"{a} allows the SARJ {s}" for a, s in self.allowed.items()))
        return f"{head}: no legal orientation — {body}"


@dataclass(frozen=True)
class ConfigInfeasibility:
    """Why a configuration has no legal state: the sides that have none, with where it is."""

    configuration: int
    event: str  # event id, as in plan files (e03)
    event_name: str
    time: str  # DDD/HH:MM of the configuration start
    sides: tuple[SideInfeasibility, ...]

    def message(self) -> str:
        """The sides' reasons in one line."""
        return "; ".join(s.message() for s in self.sides)


class InfeasibleConfiguration(PlanningError):
    """A configuration with no legal orientation on at least one side (exit code 1)."""

    def __init__(self, report: ConfigInfeasibility):
        self.report = report
        super().__init__(report.message())


def _sarj_states(ok: np.ndarray, n: int) -> str:
    parts = []
    if ok[0]:
        parts.append("autotracking")
    for name, sl in (("parked", slice(1, n + 1)), ("locked", slice(n + 1, 2 * n + 1))):
        angles = np.flatnonzero(ok[sl])
        if len(angles):
            parts.append(f"{name} at {angle_ranges(angles)}")
    return " or ".join(parts) or "in no state"


def _blame(t: ArrayTables) -> tuple[str, ...]:
    """Which tables rule out every state of an array.

    A fixed–fixed cell whose P, L and S are not red is always legal (lock and latch meet
    every loads requirement), and every autotracking state reads a worst colour at least as
    bad as some cell of its row/column, so an array has no state exactly when no cell is
    free of red in P, L and S. Name the tables red everywhere; otherwise their share.
    """
    n = t.P.cells.shape[0]
    alone = [f"the {TABLE_TYPE_NAMES[x]} table ({x}) is red at every angle"
             for x in ("P", "L", "S") if bool((t.get(x).cells == RED).all())]
    if alone:
        return tuple(alone)
    shares = ", ".join(f"{TABLE_TYPE_NAMES[x]} red in {int((t.get(x).cells == RED).sum())}"
                       for x in ("P", "L", "S"))
    return (f"every (SARJ, BGA) cell is red in one of P, L, S ({shares} of {n * n} cells)",)


def diagnose_side(tables: Sequence[ArrayTables], best_bga: np.ndarray, names: Sequence[str],
                  side: str | None) -> SideInfeasibility:
    """Report for a side whose optimum is INF; ``best_bga[i, s]``: array i's best key under
    SARJ state s."""
    n = tables[0].P.cells.shape[0]
    ok = best_bga < INF
    blames = tuple(ArrayBlame(names[i], _blame(tables[i]))
                   for i in range(len(tables)) if not ok[i].any())
    allowed = {names[i]: _sarj_states(ok[i], n) for i in range(len(tables))}
    return SideInfeasibility(side=side, arrays_without_state=blames, allowed=allowed)
