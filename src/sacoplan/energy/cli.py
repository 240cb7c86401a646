"""``sacoplan energy plan|onboard|simulate``: the second domain on the command line."""

from __future__ import annotations

import argparse
import json
import sys

from sacoplan.atomic import write_text
from sacoplan.energy.ground import plan_ground
from sacoplan.energy.onboard import run_onboard
from sacoplan.energy.rules import activity, instantiate
from sacoplan.energy.scenario import load_scenario
from sacoplan.energy.tc import format_basic_plan, format_synthetic_plan, read_synthetic_plan
from sacoplan.errors import InputError


def _emit(text: str, out: str | None) -> None:
    if out:
        write_text(out, text)
    else:
        sys.stdout.write(text)


def write_page(path: str, text: str) -> None:
    """Write a report page atomically and say so on stderr (stdout carries the plan)."""
    write_text(path, text)
    print(f"wrote {path} ({len(text.encode('utf-8')) / 1e6:.1f} MB)", file=sys.stderr)


def cmd_plan(args: argparse.Namespace) -> int:
    """``sacoplan energy plan``: the ground's synthetic plan with its thresholds."""
    sc = load_scenario(args.scenario)
    g = plan_ground(sc)
    if args.report:
        from sacoplan.energy.pages import plan_page

        write_page(args.report, plan_page(sc, g, args.scenario))
    if args.json:
        text = json.dumps({
            "synthetic": [str(s) for s in g.synthetic],
            "robust": [str(s) for s in g.robust],
            "rejected": [c.name for c in g.rejected],
            "thresholds": [None if t == float("inf") else t for t in g.thresholds],
        }, indent=2) + "\n"
    elif args.instantiate:
        acts = [activity(s, sc.system, sc.ground_rules.delete) for s in g.synthetic]
        text = format_basic_plan(instantiate(acts, sc.system, sc.ground_rules, sc.start))
    else:
        n_opt = sum(1 for s in g.synthetic if not s.mandatory)
        header = (f"ground plan of {args.scenario}: {len(g.synthetic) - n_opt} mandatory, "
                  f"{n_opt} optional activities, {len(g.rejected)} candidates rejected")
        text = format_synthetic_plan(g.synthetic, header)
    _emit(text, args.output)
    return 0


def cmd_onboard(args: argparse.Namespace) -> int:
    """``sacoplan energy onboard``: a synthetic plan expanded onboard for one scenario."""
    sc = load_scenario(args.scenario)
    plan = read_synthetic_plan(args.plan)
    sc.check_synthetic(plan, file=args.plan)
    if args.latency is not None and args.latency <= 0:
        raise InputError(f"--latency must be > 0, got {args.latency}")
    if args.instantiate:
        acts = [activity(s, sc.system, sc.ground_rules.delete) for s in plan]
        tcs = instantiate(acts, sc.system, sc.ground_rules, sc.start)
        if args.report:
            from sacoplan.energy.pages import instantiated_page

            write_page(args.report, instantiated_page(sc, plan, tcs, args.plan))
        _emit(format_basic_plan(tcs), args.output)
        return 0
    res = run_onboard(sc, plan, args.latency)
    if args.report:
        from sacoplan.energy.pages import onboard_page

        write_page(args.report, onboard_page(sc, plan, res, args.plan, args.latency))
    if args.json:
        _emit(json.dumps(res.to_json(), indent=2) + "\n", args.output)
    else:
        _emit("".join(f"{line}\n" for line in res.trace), args.output)
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    """``sacoplan energy simulate``: many randomised runs through the executor, summarised."""
    from sacoplan.energy.simulate import format_report, simulate

    if args.runs <= 0:
        raise InputError(f"--runs must be > 0, got {args.runs}")
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    report = simulate(args.scenario, runs=args.runs, seed=args.seed, latency=args.latency,
                      scheduler=args.scheduler, workers=args.workers)
    if args.report:
        from sacoplan.energy.pages import simulate_page

        write_page(args.report, simulate_page(report, args.scenario))
    if args.json:
        _emit(json.dumps(report.to_json(), indent=2) + "\n", args.output)
    else:
        _emit(format_report(report), args.output)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sacoplan energy`` and its subcommands to the parser."""
    p = subparsers.add_parser("energy", help="energy thresholds and onboard plan adaptation",
                              description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="energy_command", required=True)

    pp = sub.add_parser("plan", help="two-phase ground plan with energy thresholds")
    pp.add_argument("scenario", help="scenario TOML file")
    pp.add_argument("--json", action="store_true", help="JSON output")
    pp.add_argument("--instantiate", action="store_true",
                    help="print the fully instantiated plan (every activity activated)")
    pp.add_argument("-o", "--output", help="write to this file instead of stdout")
    pp.add_argument("--report", metavar="FILE.html",
                    help="also write the energy story as one offline HTML page")
    pp.set_defaults(func=cmd_plan)

    po = sub.add_parser("onboard", help="run the onboard loop over a synthetic plan")
    po.add_argument("plan", metavar="SYNTHETIC_PLAN", help="synthetic TC plan file")
    po.add_argument("--scenario", required=True, help="scenario TOML file")
    po.add_argument("--latency", type=int, default=None, help="planning-loop latency Δ")
    po.add_argument("--json", action="store_true", help="JSON output")
    po.add_argument("--instantiate", action="store_true",
                    help="print the fully instantiated plan instead (every activity activated)")
    po.add_argument("-o", "--output", help="write to this file instead of stdout")
    po.add_argument("--report", metavar="FILE.html",
                    help="also write the energy story as one offline HTML page")
    po.set_defaults(func=cmd_onboard)

    ps = sub.add_parser("simulate", help="Monte-Carlo: robust ground plan vs hybrid plan")
    ps.add_argument("--scenario", default=None,
                    help="scenario TOML file (default: a generated one-day scenario)")
    ps.add_argument("--runs", "-n", type=int, default=20, help="sampled energy profiles")
    ps.add_argument("--seed", type=int, default=1)
    ps.add_argument("--latency", type=int, default=None)
    ps.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                    help="run on this Dask cluster (default: a process pool on this machine)")
    ps.add_argument("--workers", type=int, default=None,
                    help="local pool size (default: all cores; 1: in this process)")
    ps.add_argument("--json", action="store_true")
    ps.add_argument("-o", "--output")
    ps.add_argument("--report", metavar="FILE.html",
                    help="also write the energy story as one offline HTML page")
    ps.set_defaults(func=cmd_simulate)
