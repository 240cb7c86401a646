"""Generator-side checks: applicability (RULINGS §2) and feasibility, asserted before writing.

These are an independent, deliberately simple reading of the rules (not the toolkit's parser),
so a bundled instance is known good by construction.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np

from .model import ARRAYS, NO_TURN_EVENTS, SIDES, TYPES, Config, HeaderRow

RED = 2


def _norm(s: str) -> str:
    return " ".join(s.replace("(", " ( ").replace(")", " ) ").replace(",", " , ").split()).lower()


def event_matches(header_event: str, event: str) -> bool:
    """A header event without parameters matches the event with any parameters."""
    if "(" in header_event:
        return _norm(header_event) == _norm(event)
    return _norm(header_event) == _norm(event.split("(")[0])


def matches(h: HeaderRow, c: Config) -> bool:
    checks: list[bool] = []
    if h.beta is not None:
        checks.append(h.beta == c.beta)
    if h.attitude is not None:
        checks.append(h.attitude == c.attitude)
    if h.frame is not None:
        checks.append(h.frame == c.frame)
    for hv, cv in ((h.roll, c.roll), (h.pitch, c.pitch), (h.yaw, c.yaw)):
        if hv is not None:
            checks.append(abs(hv - cv) < 0.05)
    if h.event is not None:
        checks.append(event_matches(h.event, c.event))
    for hv, cv in zip((h.roll_thruster, h.pitch_thruster, h.yaw_thruster), c.thrusters,
                      strict=True):
        if hv is not None:
            checks.append(hv == cv)
    if h.contingency is not None:
        checks.append(h.contingency == c.contingency)
    return all(checks)


def specificity(h: HeaderRow) -> tuple[int, int]:
    """(number of non-wildcard fields, 1 if the event carries parameters)."""
    vals = (h.beta, h.attitude, h.frame, h.roll, h.pitch, h.yaw, h.event, h.roll_thruster,
            h.pitch_thruster, h.yaw_thruster, h.contingency)
    n = sum(v is not None for v in vals)
    return (n, 1 if h.event is not None and "(" in h.event else 0)


def _alt_specificity(h: HeaderRow) -> int:
    """Another reading a parser might take: event parameters count as one more field."""
    n, p = specificity(h)
    return n + p


def select(headers_by: dict[tuple[str, str], list[HeaderRow]], c: Config, array: str,
           typ: str) -> HeaderRow:
    """The single most specific matching row; asserts there is exactly one (both readings)."""
    cands = [h for h in headers_by.get((array, typ), []) if matches(h, c)]
    assert cands, f"no {typ} table for {array} in {c}"
    for key in (specificity, _alt_specificity):
        best = max(key(h) for h in cands)  # type: ignore[operator]
        top = [h for h in cands if key(h) == best]  # type: ignore[operator]
        assert len(top) == 1, f"tie for {typ} {array} in {c}: {[t.file for t in top]}"
    a = max(cands, key=specificity)
    b = max(cands, key=_alt_specificity)
    assert a is b, f"readings disagree for {typ} {array} in {c}: {a.file} vs {b.file}"
    return a


def index_headers(headers: list[HeaderRow]) -> dict[tuple[str, str], list[HeaderRow]]:
    by: dict[tuple[str, str], list[HeaderRow]] = defaultdict(list)
    for h in headers:
        by[(h.array, h.type)].append(h)
    return by


@dataclass
class CheckReport:
    """What the checks found, for the instance README and the final report."""

    configs: int = 0
    used_files: set[str] = field(default_factory=set)
    min_feasible_sarj: int = 360
    autotrack: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    lock_latch: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    no_turn_handovers: int = 0  # no-turn events checked by ``check_no_turn_handover``


def check_instance(configs: list[Config], headers: list[HeaderRow],
                   tables: dict[str, np.ndarray], *, min_sarj: int = 1) -> CheckReport:
    """Assert applicability for every configuration x array x type and feasibility per side.

    Feasibility: some SARJ angle a where each of the side's four arrays has a BGA angle b with
    P, L and S not red at (a, b). Also counts, per configuration x array, which Autotrack modes
    the tables would allow (RULINGS §3-4, no contingency relaxation) and whether lock/latch
    rules bite, so the README can say what the instance exercises.
    """
    by = index_headers(headers)
    rep = CheckReport(configs=len(set(configs)))
    for c in dict.fromkeys(configs):
        sel = {(a, t): select(by, c, a, t) for a in ARRAYS for t in TYPES}
        rep.used_files.update(h.file for h in sel.values())
        for side, arrays in SIDES.items():
            rows_ok = np.ones(360, bool)
            for a in arrays:
                p, ld, s = (tables[sel[(a, t)].file] for t in ("P", "L", "S"))
                ok = (p < RED) & (ld < RED) & (s < RED)
                rows_ok &= ok.any(axis=1)
            n = int(rows_ok.sum())
            assert n >= min_sarj, f"{side} infeasible ({n} SARJ angles) in {c}"
            rep.min_feasible_sarj = min(rep.min_feasible_sarj, n)
        for a in ARRAYS:
            p, ld, s, e = (tables[sel[(a, t)].file] for t in TYPES)
            hard = np.maximum(np.maximum(p, s), ld)  # worst of the no-red tables
            col_ok = (hard < RED).all(0) & (ld == 0).all(0) & (e < RED).all(0)
            row_ok = (hard < RED).all(1) & (ld == 0).all(1) & (e < RED).all(1)
            if col_ok.any():
                rep.autotrack["sarj"] += 1
            if row_ok.any():
                rep.autotrack["bga"] += 1
            if (hard < RED).all() and (ld == 0).all() and (e < RED).all():
                rep.autotrack["both"] += 1
            if (ld == RED).any():
                rep.lock_latch["l-red"] += 1
                red_rows = (ld == RED).any(1)
                if ((ld == 1) & red_rows[:, None]).any():
                    rep.lock_latch["yellow-in-red-row"] += 1
            if (e == RED).any():
                rep.lock_latch["e-red"] += 1
    return rep


def _fixed_ok(by: dict[tuple[str, str], list[HeaderRow]], tables: dict[str, np.ndarray],
              c: Config, array: str) -> np.ndarray:
    """(SARJ, BGA) cells where the array may hold both joints fixed: P, L and S not red (a
    Lock and a Latch satisfy every loads rule, and a joint may always be more constrained)."""
    p, ld, s = (tables[select(by, c, array, t).file] for t in ("P", "L", "S"))
    return (p < RED) & (ld < RED) & (s < RED)


def check_no_turn_handover(configs: list[Config], headers: list[HeaderRow],
                           tables: dict[str, np.ndarray], *, carry: bool = False) -> int:
    """Assert that no joint is forced to turn during a no-turn event (RULINGS §5).

    Nothing turns during a Docking, Undocking, Reboost or Maneuver, so the state a side holds
    through it is the state it holds when the next configuration starts: for each no-turn
    event and the event after it, some fixed state of each side (one SARJ angle, a BGA angle
    per array) must be legal in both. With ``carry`` every fixed state legal in the no-turn
    event must stay legal after it (the long-horizon instances, so that a planner which keeps
    the no-turn event's state finds it legal next: issue "Scale"). Returns the number of
    no-turn events checked.
    """
    by = index_headers(headers)
    n = 0
    for c, nxt in zip(configs, configs[1:], strict=False):
        if c.event_base not in NO_TURN_EVENTS:
            continue
        n += 1
        for side, arrays in SIDES.items():
            rows_ok = np.ones(360, bool)
            for a in arrays:
                here, after = _fixed_ok(by, tables, c, a), _fixed_ok(by, tables, nxt, a)
                rows_ok &= (here & after).any(axis=1)
                if carry:
                    lost = here & ~after
                    assert not lost.any(), (
                        f"{side} {a}: {int(lost.sum())} states legal in {c.event} are not "
                        f"legal in the {nxt.event} after it, e.g. cell "
                        f"{tuple(int(x) for x in np.argwhere(lost)[0])}")
            assert rows_ok.any(), (f"{side}: no fixed state legal in both {c} and the "
                                   f"{nxt.event} after it")
    return n
