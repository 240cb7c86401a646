"""From configurations to header rows and tables, with the checks, then to files.

Which header key a configuration uses is decided here, type by type, so the mix is realistic
(all-wildcard quiet-period defaults; power/shadow per beta and attitude; loads/environment per
event and thrusters) and so exactly one row is the most specific match. ``checks`` then verifies
that independently, and feasibility failures re-draw the offending loads tables with a new salt.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import tables as T
from .checks import CheckReport, check_instance, check_no_turn_handover, index_headers, select
from .model import ARRAYS, FIRING_EVENTS, SIDES, Config, Event, HeaderRow, TableKey, ThrusterRow
from .pdf import DEFAULT_STYLE, TimelineStyle, write_timeline_pdf
from .png import write_table_png
from .timeline import NOMINAL_YPR, configurations
from .xlsx import write_headers_xlsx


@dataclass(frozen=True)
class Profile:
    """How severe an instance's tables are (spec §3: easy / medium / hard)."""

    all_green: bool = False
    power_red_beta: int | None = None  # P has red beyond the band when |beta| >= this
    power_red_attitudes: frozenset[str] = frozenset()  # ... or in these attitudes
    shadow: bool = True
    shadow_red_beta: int | None = None  # S bands get red cores when |beta| >= this
    shadow_generic_below: int = 0  # |beta| below this: one S table per attitude/frame
    loads: bool = False
    loads_red: bool = False
    env: bool = False
    env_red: bool = False
    ypr_specific: bool = False  # P tables keyed by YPR when it is off-nominal
    contingency_tables: bool = False  # L/E keyed by Contingency=Y in contingency
    library_margin: int = 0  # also ship P/S tables for betas this close to the used ones


def _is_nominal_ypr(c: Config) -> bool:
    y = NOMINAL_YPR.get((c.attitude, c.frame))
    return y is not None and all(abs(a - b) < 0.05 for a, b in zip(y, (c.yaw, c.pitch, c.roll),
                                                                   strict=True))


def keys_for(c: Config, prof: Profile) -> dict[str, TableKey]:
    """The header key of each table type for configuration ``c``."""
    cont = True if (c.contingency and prof.contingency_tables) else None
    # power
    if prof.ypr_specific and not _is_nominal_ypr(c):
        p = TableKey("P", beta=c.beta, attitude=c.attitude, frame=c.frame, roll=c.roll,
                     pitch=c.pitch, yaw=c.yaw)
    else:
        p = TableKey("P", beta=c.beta, attitude=c.attitude, frame=c.frame)
    # shadowing
    if prof.all_green or abs(c.beta) < prof.shadow_generic_below:
        s = TableKey("S", attitude=c.attitude, frame=c.frame)
    elif prof.ypr_specific and not _is_nominal_ypr(c):
        s = TableKey("S", beta=c.beta, attitude=c.attitude, frame=c.frame, roll=c.roll,
                     pitch=c.pitch, yaw=c.yaw)
    else:
        s = TableKey("S", beta=c.beta, attitude=c.attitude, frame=c.frame)
    # loads
    base = c.event_base
    ld = TableKey("L")
    if prof.loads and base in FIRING_EVENTS:
        if base == "Undocking":
            ld = TableKey("L", event=c.event if "Orbiter" in c.event else "Undocking")
        else:
            ld = TableKey("L", event=c.event, thrusters=c.thrusters, contingency=cont)
    # environment
    e = TableKey("E")
    if prof.env:
        if base in FIRING_EVENTS:
            e = TableKey("E", event=c.event, thrusters=c.thrusters, contingency=cont)
        elif base in ("Prop Purge", "Water Dump", "Approach"):
            e = (TableKey("E", event=c.event, thrusters=c.thrusters) if c.docked_thrusters
                 else TableKey("E", event=c.event))
        elif c.docked_thrusters:
            e = TableKey("E", thrusters=c.thrusters)
    return {"P": p, "S": s, "L": ld, "E": e}


def draw(key: TableKey, array: str, prof: Profile, seed: int, salt: int) -> np.ndarray:
    """The table of one array for one header key."""
    rng = T.rng_for(seed, key, array, salt)
    if prof.all_green:
        return np.zeros((360, 360), np.uint8)
    if key.type == "P":
        assert key.beta is not None and key.attitude and key.frame
        nominal = NOMINAL_YPR[(key.attitude, key.frame)][0]
        yaw_dev = 0.0 if key.yaw is None else ((key.yaw - nominal + 180) % 360 - 180)
        red = prof.power_red_beta is not None and (
            abs(key.beta) >= prof.power_red_beta or key.attitude in prof.power_red_attitudes)
        return T.power_table(rng, beta=key.beta, attitude=key.attitude, frame=key.frame,
                             array=array, yaw_dev=yaw_dev, red=red)
    if key.type == "S":
        assert key.attitude and key.frame
        if not prof.shadow:
            return np.zeros((360, 360), np.uint8)
        beta = key.beta if key.beta is not None else 4  # generic low-beta table
        red = prof.shadow_red_beta is not None and abs(beta) >= prof.shadow_red_beta
        return T.shadow_table(rng, beta=beta, attitude=key.attitude, frame=key.frame,
                              array=array, red=red)
    if key.event is None and key.thrusters is None:
        return np.zeros((360, 360), np.uint8)  # quiet-period default: all green
    event = key.event or "Attitude Hold"
    base = event.split("(")[0].strip()
    if key.type == "L":
        red = prof.loads_red and not (event == "Undocking" or event == "Maneuver (attitude)")
        return T.loads_table(rng, event_base=base, event=event, thrusters=key.thrusters,
                             array=array, red=red, contingency=bool(key.contingency))
    return T.env_table(rng, event_base=base, event=event, thrusters=key.thrusters, array=array,
                       red=prof.env_red, contingency=bool(key.contingency))


@dataclass
class Built:
    events: list[Event]
    thrusters: list[ThrusterRow]
    configs: list[Config]
    headers: list[HeaderRow]
    tables: dict[str, np.ndarray]
    report: CheckReport


def build(events: list[Event], thrusters: list[ThrusterRow], prof: Profile, seed: int,
          *, min_sarj: int = 5, carry_no_turn: bool = False) -> Built:
    """Assign keys, draw tables, check applicability and feasibility (re-drawing if needed).

    ``carry_no_turn``: also assert that every fixed state legal in a no-turn event stays legal
    in the event after it (``checks.check_no_turn_handover``).
    """
    configs = configurations(events, thrusters)
    # all-wildcard quiet-period defaults first (an ordered set of keys)
    keys: dict[TableKey, None] = {TableKey("L"): None, TableKey("E"): None}
    per_config: list[dict[str, TableKey]] = []
    for c in configs:
        ks = keys_for(c, prof)
        per_config.append(ks)
        for k in ks.values():
            keys.setdefault(k, None)
        if c.event_base == "Undocking" and prof.loads:
            keys.setdefault(TableKey("L", event="Undocking"), None)
    if prof.library_margin:
        # the table library is delivered for the predicted beta range plus a margin (beta
        # predictions move): power/shadow tables for nearby betas that no event uses
        for att, frame in sorted({(c.attitude, c.frame) for c in configs}):
            used = {c.beta for c in configs if (c.attitude, c.frame) == (att, frame)}
            m = prof.library_margin
            near = {b + d for b in used for d in range(-m, m + 1) if -60 <= b + d <= 60}
            for beta in sorted(near):
                keys.setdefault(TableKey("P", beta=beta, attitude=att, frame=frame), None)
                if abs(beta) >= prof.shadow_generic_below:
                    keys.setdefault(TableKey("S", beta=beta, attitude=att, frame=frame), None)
    order = {"P": 0, "S": 1, "L": 2, "E": 3}
    ordered = sorted(keys, key=lambda k: order[k.type])  # stable: first use within a type
    salts: dict[TableKey, int] = dict.fromkeys(ordered, 0)
    names: dict[TableKey, str] = {}
    count: Counter[str] = Counter()
    for k in ordered:
        count[k.type] += 1
        names[k] = f"{k.type}{count[k.type]:04d}"
    headers = [k.header(a, f"{names[k]}_{a}.png") for k in ordered for a in ARRAYS]
    tables = {f"{names[k]}_{a}.png": draw(k, a, prof, seed, 0) for k in ordered for a in ARRAYS}
    for _round in range(30):
        bad = infeasible(configs, headers, tables, min_sarj)
        if not bad:
            break
        for c, side in bad:
            ks = per_config[configs.index(c)]
            for t in ("L", "S"):
                k = ks[t]
                if k.event is None and k.thrusters is None and t == "L":
                    continue
                salts[k] += 1
                for a in SIDES[side]:
                    tables[f"{names[k]}_{a}.png"] = draw(k, a, prof, seed, salts[k])
    report = check_instance(configs, headers, tables, min_sarj=min_sarj)
    report.no_turn_handovers = check_no_turn_handover(configs, headers, tables,
                                                      carry=carry_no_turn)
    return Built(events, thrusters, configs, headers, tables, report)


def infeasible(configs: list[Config], headers: list[HeaderRow], tables: dict[str, np.ndarray],
               min_sarj: int) -> list[tuple[Config, str]]:
    by = index_headers(headers)
    bad = []
    for c in dict.fromkeys(configs):
        for side, arrays in SIDES.items():
            rows_ok = np.ones(360, bool)
            for a in arrays:
                p, ld, s = (tables[select(by, c, a, t).file] for t in ("P", "L", "S"))
                rows_ok &= ((p < 2) & (ld < 2) & (s < 2)).any(axis=1)
            if rows_ok.sum() < min_sarj:
                bad.append((c, side))
    return bad


def distinct_tables(tables: dict[str, np.ndarray]) -> int:
    return len({hashlib.sha256(t.tobytes()).hexdigest() for t in tables.values()})


def write_instance(out: Path, name: str, b: Built, *, title: str, note: str, readme: str,
                   style: TimelineStyle = DEFAULT_STYLE, wildcard: str = "") -> None:
    """Write timeline.pdf, headers.xlsx, tables/*.png and README.md into ``out/name``."""
    d = out / name
    (d / "tables").mkdir(parents=True, exist_ok=True)
    for old in (d / "tables").glob("*.png"):
        if old.name not in b.tables:
            old.unlink()
    write_timeline_pdf(d / "timeline.pdf", b.events, b.thrusters, title, instance=name,
                       note=note, style=style)
    write_headers_xlsx(d / "headers.xlsx", b.headers, wildcard=wildcard)
    for fname, tab in b.tables.items():
        write_table_png(d / "tables" / fname, tab)
    (d / "README.md").write_text(readme)
