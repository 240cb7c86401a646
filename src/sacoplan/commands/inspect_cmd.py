"""``sacoplan inspect INSTANCE [--json]``: what was read, and whether every table resolves."""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter

from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError
from sacoplan.instance import HEADERS_FILE, Instance
from sacoplan.model.vocabulary import TABLE_TYPE_NAMES, TABLE_TYPES
from sacoplan.progress import table_progress
from sacoplan.timefmt import format_minutes


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan inspect`` to the parser."""
    p = sub.add_parser("inspect", help="show what an instance folder contains")
    p.add_argument("instance", help="instance folder (timeline.pdf, headers.xlsx, tables/)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--no-cache", action="store_true", help="decode every PNG again")
    p.set_defaults(func=run)


def summary(inst: Instance) -> dict:
    """What ``inspect`` reports of an instance, as one JSON-ready dict."""
    events = inst.timeline.events
    by_type = Counter(h.type for h in inst.headers)
    used = {h.file for c in inst.configurations for h in c.tables.values()}
    return {
        "instance": str(inst.path),
        "horizon": {"start": format_minutes(inst.horizon_start),
                    "end": format_minutes(inst.horizon_end),
                    "minutes": inst.horizon_end - inst.horizon_start},
        "sarj_rate": inst.timeline.sarj_rate,
        "events": {"total": len(events), "fixed": sum(e.fixed for e in events),
                   "flexible": sum(not e.fixed for e in events),
                   "no_turn": sum(e.no_turn for e in events),
                   "contingency": sum(e.contingency for e in events),
                   "by_kind": dict(Counter(e.name.kind for e in events))},
        "configurations": len(inst.configurations),
        "attitudes": sorted({f"{e.attitude}/{e.frame}" for e in events}),
        "tables": {t: by_type.get(t, 0) for t in TABLE_TYPES},
        "tables_total": len(inst.headers),
        "tables_applicable": len(used),
        "unresolved": [u.as_dict() for u in inst.unresolved],
        "load_seconds": round(inst.load_seconds, 3),
        "cache": {"hits": inst.cache_hits, "misses": inst.cache_misses},
    }


def run(args: argparse.Namespace) -> int:
    """Load an instance leniently and report what it holds, unresolved applicability included."""
    from sacoplan.reduce.cache import TableCache

    cache = TableCache(enabled=not args.no_cache)
    with table_progress("reading tables", enabled=None if not args.json else False) as prog:
        inst = load_for_command(args.instance, cache=cache, strict=False, progress=prog)
    info = summary(inst)
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        _print_human(inst, info)
    if inst.unresolved:
        first = inst.unresolved[0].message(str(inst.path / HEADERS_FILE))
        more = len(inst.unresolved) - 1
        raise InputError(first + (f" (and {more} more)" if more else ""))
    return 0


def _print_human(inst: Instance, info: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console(file=sys.stdout, highlight=False,
                  width=None if sys.stdout.isatty() else 160)
    h, ev = info["horizon"], info["events"]
    con.print(f"[bold]{inst.name}[/bold]  horizon {h['start']} → {h['end']} "
              f"({h['minutes'] / 60:.1f} h), SARJ rate {info['sarj_rate']}°/min")
    con.print(f"events: {ev['total']} ({ev['fixed']} fixed, {ev['flexible']} flexible, "
              f"{ev['no_turn']} no-turn, {ev['contingency']} in contingency)")
    con.print(f"configurations: {info['configurations']}; attitudes: "
              f"{', '.join(info['attitudes'])}")
    t = Table(title="events")
    for col in ("#", "start", "start window", "event", "β", "attitude", "thrusters R/P/Y",
                "cont."):
        t.add_column(col, no_wrap=True)
    windows = inst.timeline.windows
    shown = inst.configurations if len(inst.configurations) <= 40 else inst.configurations[:40]
    for cfg in shown:
        e = cfg.event
        lo, hi = windows[e.number - 1]
        window = "fixed" if lo == hi else f"{format_minutes(lo)} – {format_minutes(hi)}"
        t.add_row(e.id, format_minutes(cfg.start), window, str(e.name), str(e.solar_beta),
                  f"{e.attitude}/{e.frame}", " / ".join(_short(x) for x in cfg.thrusters),
                  "Y" if e.contingency else "")
    con.print(t)
    if len(inst.configurations) > len(shown):
        con.print(f"… {len(inst.configurations) - len(shown)} more configurations (--json)")
    tables = ", ".join(f"{TABLE_TYPE_NAMES[k]} {v}" for k, v in info["tables"].items())
    con.print(f"tables: {info['tables_total']} ({tables}); {info['tables_applicable']} apply")
    if inst.unresolved:
        con.print(f"[red]unresolved: {len(inst.unresolved)}[/red]")
        for u in inst.unresolved[:20]:
            con.print("  " + u.message(HEADERS_FILE))
    else:
        con.print("applicability: every configuration × array × type resolves to one table")
    c = info["cache"]
    con.print(f"loaded in {info['load_seconds']:.2f} s (cache: {c['hits']} hits, "
              f"{c['misses']} decoded)")


def _short(thruster: str) -> str:
    """``Docked Progress DC1`` -> ``Progress@DC1``; ``ISS-SM`` stays."""
    parts = thruster.split()
    return f"{parts[1]}@{parts[2]}" if parts[0] == "Docked" else thruster
