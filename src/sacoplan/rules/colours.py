"""Colour of one array in a mode, and the legality of its joints' modes (RULINGS §3–4).

Two forms of the same rules: ``judge`` for one concrete state (the validator, messages), and
``ArrayOptions`` for every angle at once (the optimizer, numpy). A test checks they agree.
Modes are ordered AUTOTRACK < PARK < LOCK ("most constraining wins", spec §2.4.4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sacoplan.model.joints import A, K, P
from sacoplan.model.vocabulary import (
    COLOUR_NAMES,
    GREEN,
    RED,
    TABLE_TYPE_NAMES,
    TABLE_TYPES,
    YELLOW,
)
from sacoplan.reduce.tables import ReducedTable


@dataclass(frozen=True)
class ArrayTables:
    """The four tables that apply to one array in one configuration."""

    P: ReducedTable
    L: ReducedTable
    S: ReducedTable
    E: ReducedTable

    def get(self, t: str) -> ReducedTable:
        """The table of one type by its letter (P, L, S, E)."""
        table: ReducedTable = getattr(self, t)
        return table


@dataclass(frozen=True)
class Violation:
    """A rule a state breaks, with the reason in words."""

    rule: str
    text: str


def colours(t: ArrayTables, sarj_mode: int, alpha: int, bga_mode: int, beta: int
            ) -> dict[str, int]:
    """Colour read from each table for this state (RULINGS §3)."""
    out = {}
    for name in TABLE_TYPES:
        tab = t.get(name)
        if sarj_mode == A and bga_mode == A:
            out[name] = tab.worst
        elif sarj_mode == A:
            out[name] = int(tab.col_worst[beta])
        elif bga_mode == A:
            out[name] = int(tab.row_worst[alpha])
        else:
            out[name] = tab.cell(alpha, beta)
    return out


def judge(t: ArrayTables, contingency: bool, sarj_mode: int, alpha: int, bga_mode: int,
          beta: int) -> tuple[list[Violation], dict[str, int]]:
    """Violations of one array's state, and its colours."""
    c = colours(t, sarj_mode, alpha, bga_mode, beta)
    v: list[Violation] = []
    for name, rule in (("P", "COLOUR-POWER"), ("L", "COLOUR-LOADS"), ("S", "COLOUR-SHADOW")):
        if c[name] == RED:
            v.append(Violation(rule, f"{TABLE_TYPE_NAMES[name]} is red"))
    L, E = t.L, t.E
    max_loads = YELLOW if contingency else GREEN
    if sarj_mode == A or bga_mode == A:
        if sarj_mode == A and bga_mode == A:
            swept, loads, env = "the whole table", L.worst, E.worst
        elif sarj_mode == A:
            swept, loads, env = f"column {beta}", int(L.col_worst[beta]), int(E.col_worst[beta])
        else:
            swept, loads, env = f"row {alpha}", int(L.row_worst[alpha]), int(E.row_worst[alpha])
        if loads > max_loads:
            note = " (contingency allows yellow)" if contingency else ""
            v.append(Violation("AUTOTRACK-LOADS",
                               f"autotrack sweeps {COLOUR_NAMES[loads]} loads in {swept}{note}"))
        if env == RED and not contingency:
            v.append(Violation("AUTOTRACK-ENV", f"autotrack sweeps red environment in {swept}"))
    else:
        need_s, need_b = required_fixed_modes(L, alpha, beta)
        if sarj_mode < need_s:
            rule = "LOADS-LOCK-LATCH" if int(L.col_worst[beta]) != RED else "LOADS-LOCK"
            v.append(Violation(rule, f"SARJ must be locked (loads at cell {alpha},{beta}: "
                               f"column has red={L.col_has_red(beta)}, cell "
                               f"{COLOUR_NAMES[L.cell(alpha, beta)]}, row has red="
                               f"{L.row_has_red(alpha)})"))
        if bga_mode < need_b:
            v.append(Violation("LOADS-LATCH", f"BGA must be latched (loads row {alpha} has red)"))
    return v, c


def required_fixed_modes(L: ReducedTable, alpha: int, beta: int) -> tuple[int, int]:
    """Least modes (SARJ, BGA) for a fixed SARJ and a fixed BGA at (alpha, beta)."""
    row_red = L.row_has_red(alpha)
    sarj = K if (L.col_has_red(beta) or (row_red and L.cell(alpha, beta) == YELLOW)) else P
    bga = K if row_red else P
    return sarj, bga


@dataclass(frozen=True)
class ArrayOptions:
    """Every state of one array at once.

    ``ff_*``: SARJ fixed at row α, BGA fixed at column β, shape (360, 360);
    ``af_*``: SARJ autotracking, BGA fixed at β, shape (360,);
    ``fa_*``: SARJ fixed at α, BGA autotracking, shape (360,);
    ``aa_*``: both autotracking, scalars. ``colours`` arrays have a leading axis P, L, S, E.
    ``ff_need_sarj`` / ``ff_need_bga``: least modes (PARK or LOCK) the loads rules allow.
    """

    ff_legal: np.ndarray
    ff_colours: np.ndarray
    ff_need_sarj: np.ndarray
    ff_need_bga: np.ndarray
    af_legal: np.ndarray
    af_colours: np.ndarray
    fa_legal: np.ndarray
    fa_colours: np.ndarray
    aa_legal: bool
    aa_colours: np.ndarray


def array_options(t: ArrayTables, contingency: bool) -> ArrayOptions:
    """Every state of one array judged at once, the rules written out plainly: the reference
    that the optimizer's fused per-cell lookup (``optimize/side.py``) is tested against."""
    tabs = [t.P, t.L, t.S, t.E]
    ff_col = np.stack([x.cells for x in tabs])
    af_col = np.stack([x.col_worst for x in tabs])
    fa_col = np.stack([x.row_worst for x in tabs])
    aa_col = np.array([x.worst for x in tabs], dtype=np.uint8)
    max_loads = YELLOW if contingency else GREEN

    def not_red_pls(c: np.ndarray) -> np.ndarray:
        ok: np.ndarray = (c[0] != RED) & (c[1] != RED) & (c[2] != RED)
        return ok

    def sweep_ok(c: np.ndarray) -> np.ndarray:
        ok: np.ndarray = c[1] <= max_loads
        if not contingency:
            ok = ok & (c[3] != RED)
        return ok

    L = t.L
    row_red = (L.row_worst == RED)[:, None]
    col_red = (L.col_worst == RED)[None, :]
    need_sarj = np.where(col_red | (row_red & (L.cells == YELLOW)), K, P).astype(np.uint8)
    need_bga = np.broadcast_to(np.where(row_red, K, P), L.cells.shape).astype(np.uint8)
    return ArrayOptions(
        ff_legal=not_red_pls(ff_col), ff_colours=ff_col,
        ff_need_sarj=need_sarj, ff_need_bga=need_bga,
        af_legal=not_red_pls(af_col) & sweep_ok(af_col), af_colours=af_col,
        fa_legal=not_red_pls(fa_col) & sweep_ok(fa_col), fa_colours=fa_col,
        aa_legal=bool(not_red_pls(aa_col) & sweep_ok(aa_col)), aa_colours=aa_col,
    )
