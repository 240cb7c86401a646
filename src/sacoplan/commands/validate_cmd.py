"""``sacoplan validate INSTANCE PLAN [--json] [--preferences FILE.toml] [--compiled DIR
[--plan-index N] [--val] [-o PLAN.pddl]]``.

PLAN is a RULINGS §8 plan file, or with ``--compiled`` any planner's output for the problem in
DIR (``planners.judge``). Exit 0 when the plan breaks no rule (and, with ``--val``, VAL agrees),
1 when it breaks some or VAL disagrees, 2 when the instance, the plan, the compiled folder or
the preferences file cannot be read (the message names the file and the line).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError
from sacoplan.plan.actions import parse_plan
from sacoplan.rules.preferences import DEFAULT, read_preferences
from sacoplan.validate import validate_plan


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan validate`` to the parser."""
    p = sub.add_parser("validate", help="check a plan file against the flight rules and score it",
                       description="Simulate every joint through the horizon, report each "
                       "broken rule (rule id, joint, mission time, expected and found) and the "
                       "plan's preference score. Exit 0 valid, 1 violations, 2 unreadable input.")
    p.add_argument("instance", help="instance folder (timeline.pdf, headers.xlsx, tables/)")
    p.add_argument("plan", help="plan file: START: (ACTION ARG ...) [DURATION] per line")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.add_argument("--configurations", action="store_true",
                   help="with --json: add the judged state of every configuration")
    p.add_argument("--limit", type=int, default=200,
                   help="print at most this many violations (text output; default 200)")
    p.add_argument("--compiled", metavar="DIR",
                   help="PLAN is a planner's output for the problem in DIR (the folder "
                   "`sacoplan compile` wrote, or one of its windows/NNN folders): its last "
                   "complete plan is read back (bookkeeping dropped, a window's times "
                   "shifted) and judged; a window plan over the window's span")
    p.add_argument("--plan-index", type=int, metavar="N",
                   help="with --compiled: judge the output's N-th plan (1 = first; default: "
                   "the last, an anytime planner's best)")
    p.add_argument("--val", action="store_true",
                   help="with --compiled: also run VAL on DIR's domain and problem and the "
                   "plan; exit 1 when VAL and the flight rules disagree")
    p.add_argument("-o", "--output", metavar="PLAN.pddl",
                   help="with --compiled: write the plan read back as a RULINGS §8 plan file")
    p.set_defaults(func=run)


MAX_PLAN_BYTES = 64 << 20  # a plan line is ~60 bytes: a million actions fit


def read_plan_file(path: str):
    """A plan file read with a size limit and one-line errors: every command that takes a plan
    reads it here."""
    src = Path(path)
    try:
        if src.stat().st_size > MAX_PLAN_BYTES:
            raise InputError(f"{src.stat().st_size} bytes, more than a plan file may have "
                             f"({MAX_PLAN_BYTES >> 20} MB)", file=path)
        text = src.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("plan file not found", file=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read plan file ({exc})", file=path) from None
    return parse_plan(text, source=path)


def run(args: argparse.Namespace) -> int:
    """Validate a plan file and print the verdict; exit 1 on a violation."""
    if args.compiled is None and (args.plan_index is not None or args.val or args.output):
        raise InputError("--plan-index, --val and -o go with --compiled DIR")
    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    if args.compiled is not None:
        from sacoplan.commands.validate_compiled import run_compiled

        return run_compiled(args, prefs)
    actions = read_plan_file(args.plan)
    inst = load_for_command(args.instance)
    report = validate_plan(inst, actions, prefs)
    if args.json:
        print(json.dumps(report.as_dict(with_configurations=args.configurations), indent=2))
    else:
        print(f"{args.plan}: {len(actions)} actions against {inst.name} "
              f"({len(report.configurations)} configurations)")
        print(report.text(limit=args.limit))
    return 0 if report.valid else 1
