"""``sacoplan report INSTANCE PLAN [-o report.html] [--json] [--preferences FILE.toml]``.

Validates the plan and writes one self-contained HTML page (docs/report.md), valid plan or
not. Exit 0 valid, 1 the plan breaks rules (the report is written all the same), 2 unreadable
input (nothing written).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sacoplan.commands.loading import load_for_command
from sacoplan.commands.validate_cmd import read_plan_file
from sacoplan.rules.preferences import DEFAULT, read_preferences
from sacoplan.validate import validate_plan


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan report`` to the parser."""
    p = sub.add_parser("report", help="write an HTML report of a plan (timeline, angles, "
                       "tables, score, findings)",
                       description="Validate PLAN on INSTANCE and write one HTML file that "
                       "opens offline: the timeline Gantt, each joint's angle over time, the "
                       "applicable tables with the planned states, the score by tier and "
                       "every violation marked. Exit 0 valid, 1 violations (report written), "
                       "2 unreadable input.")
    p.add_argument("instance", help="instance folder (timeline.pdf, headers.xlsx, tables/)")
    p.add_argument("plan", help="plan file: START: (ACTION ARG ...) [DURATION] per line")
    p.add_argument("-o", "--output", default="report.html",
                   help="HTML file to write (default: report.html)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: the file, its size and the validation")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate a plan and write its HTML report; the exit code says whether it is valid."""
    from sacoplan.report import write_report

    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    actions = read_plan_file(args.plan)
    inst = load_for_command(args.instance)
    report = validate_plan(inst, actions, prefs)
    out = Path(args.output)
    size = write_report(out, inst, actions, report, prefs=prefs, plan_name=args.plan)
    if args.json:
        print(json.dumps({"output": str(out), "bytes": size, **report.as_dict()}, indent=2))
    else:
        n = len(report.violations)
        verdict = "valid" if report.valid else f"INVALID, {n} violation{'s' if n != 1 else ''}"
        print(f"wrote {out} ({size / 1e6:.1f} MB): {args.plan} on {inst.name}, {verdict}",
              file=sys.stderr)
    return 0 if report.valid else 1
