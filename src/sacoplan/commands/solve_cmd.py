"""``sacoplan solve INSTANCE --planner builtin -o OUT [--greedy]``: plan, validate, write."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.model.instance import load_instance
from sacoplan.progress import table_progress
from sacoplan.rules.preferences import DEFAULT, read_preferences

PLANNERS = ("builtin",)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="plan the solar arrays over the horizon",
                       description="Find safe, preferred states for the ten joints through every "
                       "configuration, schedule the turns and mode changes, validate the plan "
                       "and write OUT/plan.pddl, OUT/plan.json and OUT/summary.txt. Exit 0 "
                       "with a valid plan, 1 when no valid plan was found (nothing written), "
                       "2 on unreadable input.")
    p.add_argument("instance", help="instance folder")
    p.add_argument("--planner", default="builtin", choices=PLANNERS,
                   help="planner (default: builtin)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--greedy", action="store_true",
                   help="baseline: best state per configuration independently, as SACE does")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.add_argument("-k", type=int, default=6, help="candidate states per configuration and side")
    p.add_argument("--quiet", action="store_true", help="do not print the summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sacoplan.solve.output import write_solution
    from sacoplan.solve.solver import solve

    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    with table_progress("reading tables") as prog:
        inst = load_instance(args.instance, progress=prog)
    mode = "greedy" if args.greedy else "whole horizon"
    print(f"{inst.name}: {len(inst.configurations)} configurations, {len(inst.tables)} tables, "
          f"loaded in {inst.load_seconds:.2f} s; solving ({mode})", file=sys.stderr)
    sol = solve(inst, prefs, greedy=args.greedy, k=args.k)
    planner = "builtin-greedy" if args.greedy else "builtin"
    states = [[(t.mode, t.angle) for side in sol.sides for t in side.states[i].targets]
              for i in range(len(inst.configurations))]
    # joints in JOINTS order: sarj-port, sarj-stbd, then the BGAs
    states = [[row[0], row[5], *row[1:5], *row[6:10]] for row in states]
    out = Path(args.output)
    write_solution(out, inst, planner, sol.actions, sol.report, sol.seconds, states)
    if not args.quiet:
        print((out / "summary.txt").read_text(encoding="utf-8"), end="")
    print(f"wrote {out / 'plan.pddl'}, {out / 'plan.json'}, {out / 'summary.txt'}",
          file=sys.stderr)
    return 0
