"""``sacoplan sweep INSTANCE [--plan PLAN] VARIANTS... [--scheduler ADDRESS] -o OUT``: many
what-if variants, each re-planned and compared with the baseline plan, in parallel on this
machine or on a Dask cluster (docs/sweep.md).

Exit 0: every variant has a valid plan; 1: some variant has none (the rows say where it
fails); 2: bad input (an unreadable variants or preferences file, a change that does not apply
to the instance in a variants file, an unreachable scheduler), nothing run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.atomic import RUN, holding, write_text
from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError
from sacoplan.execute import connect
from sacoplan.progress import task_progress
from sacoplan.rules.preferences import DEFAULT
from sacoplan.sweep.page import SweepFacts, render_sweep_page
from sacoplan.sweep.rows import FEASIBLE, INFEASIBLE, REJECTED, VariantRow, severity
from sacoplan.sweep.run import CSV_FILE, HTML_FILE, JSON_FILE, run_sweep
from sacoplan.sweep.task import SweepContext
from sacoplan.sweep.variants import (
    insert_each,
    move_each,
    parse_insert_each,
    parse_step,
    preference_variants,
    read_variants,
    stuck_each,
    unique,
)
from sacoplan.whatif import apply_changes


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan sweep`` to the parser."""
    p = sub.add_parser("sweep", help="re-plan many what-if variants in parallel (local pool or "
                       "Dask cluster) and rank them against the baseline",
                       description="Each variant (a set of whatif changes) is applied, the "
                       "baseline plan checked under it, the instance re-planned and scored. "
                       "Rows go to OUT/sweep.csv as they finish and OUT/sweep.json at the end; "
                       "the summary lists infeasible variants first, then those that hurt most."
                       " Exit 0 every variant has a plan, 1 some have none, 2 bad input.")
    p.add_argument("instance", help="instance folder")
    p.add_argument("--plan", help="the baseline plan (default: the built-in plan)")
    p.add_argument("--stuck-each", action="store_true",
                   help="every joint stuck where the baseline plan has it at each "
                   "configuration's start, from then on: one variant each")
    p.add_argument("--move-each", action="store_true",
                   help="every flexible event pinned at its earliest and at its latest start")
    p.add_argument("--insert-each", metavar="KIND+DURATION[,key=value...]",
                   help="the event (e.g. 'Maneuver (debris-avoidance)+30m', keys as whatif "
                   "--insert) inserted at every --step of the horizon: one variant each")
    p.add_argument("--step", default="1h", metavar="DURATION",
                   help="--insert-each's step (default 1h; 30m, 1h30m, 90 ...)")
    p.add_argument("--preferences", nargs="+", default=[], metavar="FILE.toml",
                   help="one variant per preferences file (docs/preferences.md)")
    p.add_argument("--variants", action="append", default=[], metavar="FILE.toml",
                   help="[[variant]] tables with the changes of sacoplan whatif")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this Dask cluster (default: a process pool on this machine)")
    p.add_argument("--workers", type=int, default=None,
                   help="local pool size (default: all cores)")
    p.add_argument("-o", "--output", required=True,
                   help="folder for sweep.csv, sweep.json and sweep.html")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in OUT/sweep.csv and run only the others")
    p.add_argument("--top", type=int, default=20, help="summary lines to print")
    p.add_argument("--no-report", action="store_true",
                   help="do not write OUT/sweep.html (the page of heatmap, time axis and "
                   "whatif commands)")
    p.add_argument("-k", type=int, default=6, help="candidate states per configuration and side")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the variants, run them on the executor and write sweep.csv and sweep.json."""
    from sacoplan.commands.validate_cmd import read_plan_file
    from sacoplan.solve.solver import solve
    from sacoplan.validate import validate_plan

    if not (args.stuck_each or args.move_each or args.insert_each or args.preferences
            or args.variants):
        raise InputError("no variants (--stuck-each, --move-each, --insert-each, --preferences"
                         " or --variants)")
    each = parse_insert_each(args.insert_each) if args.insert_each else None
    step = parse_step(args.step)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.top < 0:
        raise InputError(f"--top must be at least 0, got {args.top}")
    if args.scheduler:  # unreachable: say so before any work, with nothing written
        connect(args.scheduler).close()
    given = read_plan_file(args.plan) if args.plan else None
    from_files = [v for f in args.variants for v in read_variants(f)]
    from_prefs = preference_variants(args.preferences)
    inst = load_for_command(args.instance)
    for v in from_files:  # a change that does not apply is the file's mistake: say so now
        apply_changes(inst, v.changes)
    if given is None:
        print(f"{inst.name}: baseline: the built-in plan", file=sys.stderr)
        given = solve(inst, DEFAULT, k=args.k).actions
        source = "built-in"
    else:
        source = args.plan
    report = validate_plan(inst, given, DEFAULT)
    variants = []
    if args.stuck_each:
        variants += stuck_each(inst, given, report)
    if args.move_each:
        variants += move_each(inst)
    if each is not None:
        variants += insert_each(inst, each, step)
    variants = unique(variants + from_prefs + from_files)
    out = Path(args.output)
    meta = {"instance": inst.name, "plan": source, "baseline_valid": report.valid,
            "tiers": list(report.tiers), "baseline": list(report.score),
            "where": args.scheduler or "local"}
    print(f"{inst.name}: {len(variants)} variants on {args.scheduler or 'this machine'}",
          file=sys.stderr)
    ctx = SweepContext(inst, tuple(given), args.k)
    facts = SweepFacts(inst.name, args.instance, args.plan, tuple(report.tiers),
                       tuple(report.score), report.valid, args.scheduler or "this machine")
    with holding(out, RUN):  # the rows, sweep.json and the page: one sweep at a time
        with task_progress("sweep", len(variants)) as advance:
            rows, resumed = run_sweep(ctx, variants, out, resume=args.resume,
                                      scheduler=args.scheduler, workers=args.workers,
                                      on_row=lambda _: advance(), meta=meta)
        if not args.no_report:
            write_text(out / HTML_FILE, render_sweep_page(facts, rows, variants))
    print(summary(rows, resumed, args.top, out, report=not args.no_report))
    return 1 if any(r.status == INFEASIBLE for r in rows) else 0


def summary(rows: list[VariantRow], resumed: int, top: int, out: Path, *,
            report: bool = False) -> str:
    """The sweep's closing summary: counts by status and the most harmful variants."""
    n = {s: sum(r.status == s for r in rows) for s in (FEASIBLE, INFEASIBLE, REJECTED)}
    worse = sum(r.verdict == "worse" for r in rows)
    lines = [f"{len(rows)} variants ({resumed} from an earlier run): {n[INFEASIBLE]} without a "
             f"valid plan, {worse} worse, {n[FEASIBLE] - worse} as good or better"
             + (f", {n[REJECTED]} changes that do not apply" if n[REJECTED] else "")]
    ranked = sorted(rows, key=severity)[:top]
    if ranked:
        lines.append(f"{'status':<10} {'plan':<7} {'delta (most important tier first)':<40} "
                     "variant")
    for r in ranked:
        plan = "-" if r.plan_valid is None else ("valid" if r.plan_valid else "breaks")
        if r.status == FEASIBLE:
            what = " ".join(f"{d:+d}" if d else "0" for d in r.delta)
        elif r.status == INFEASIBLE:
            what = "no valid plan"
        else:  # the reason, without the change it repeats
            why = r.failure.removeprefix(f"{r.changes}: ")
            what = why if len(why) <= 40 else why[:37] + "..."
        lines.append(f"{r.status:<10} {plan:<7} {what:<40} {r.name}")
        if r.status == INFEASIBLE:
            lines.append(f"{'':<19}fails at configuration {r.fail_configuration}, side "
                         f"{r.fail_side or '?'}, arrays {r.fail_arrays or '?'}")
    if len(rows) > top:
        lines.append(f"... and {len(rows) - top} more")
    lines.append(f"wrote {out / CSV_FILE}, {out / JSON_FILE}"
                 + (f", {out / HTML_FILE}" if report else ""))
    return "\n".join(lines)
