"""``sacoplan solve INSTANCE [--planner NAME] [--timeout S] [--windows] -o OUT``: plan,
validate, write.

``builtin`` is sacoplan's own solver; any other NAME is an external engine
(``sacoplan.planners``, docs/planners.md) or ``portfolio``. An external plan is converted,
validated and compared with the built-in plan's score before anything is written."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError, PlanningError
from sacoplan.progress import table_progress
from sacoplan.rules.preferences import DEFAULT, read_preferences

PLANNERS = ("builtin", "aries", "aries-anytime", "lpg", "tamer", "kairos", "tempest", "optic",
            "popf", "portfolio")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan solve`` to the parser."""
    p = sub.add_parser("solve", help="plan the solar arrays over the horizon",
                       description="Find safe, preferred states for the ten joints through every "
                       "configuration, schedule the turns and mode changes, validate the plan "
                       "and write OUT/plan.pddl, OUT/plan.json, OUT/summary.txt and "
                       "OUT/report.html. Exit 0 "
                       "with a valid plan, 1 when no valid plan was found (nothing written), "
                       "2 on unreadable input.")
    p.add_argument("instance", help="instance folder")
    p.add_argument("--planner", default="builtin", choices=PLANNERS,
                   help="builtin, a planning engine (aries-anytime: Aries optimising the "
                   "metric; aries: its first plan; lpg, tamer, kairos; optic, popf when on "
                   "PATH) or portfolio: several engines in parallel, the best valid plan wins "
                   "(default: builtin)")
    p.add_argument("--planner-cmd", metavar="'CMD {domain} {problem} [{plan}]'",
                   help="any PDDL 2.1 planner binary, run on the compiled files (the whole "
                   "horizon, or each window with --windows); its plan is read from {plan} "
                   "(or the last numbered {plan}.N) when the command names it, else from "
                   "standard output, the last complete plan; judged by VAL and the flight "
                   "rules before anything is written (docs/planners.md)")
    p.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="seconds per engine run (per window with --windows); the engine is "
                   "killed at S (default: 60)")
    p.add_argument("--windows", action="store_true",
                   help="external planners: one PDDL problem per transition window, solved "
                   "in order, each from the state the engine's previous windows leave, and "
                   "stitched into one horizon plan (default: the whole horizon as one "
                   "problem)")
    p.add_argument("--fallback", action="store_true",
                   help="with --windows: use the built-in plan's actions for a window the "
                   "engine cannot solve (said in the output) instead of failing; possible "
                   "where the engine's earlier windows leave the built-in plan's state")
    p.add_argument("--engines", metavar="A,B,...",
                   help="portfolio: the engines to run (default: every installed one)")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--greedy", action="store_true",
                   help="baseline: best state per configuration independently, as SACE does")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.add_argument("-k", type=int, default=6, help="candidate states per configuration and side")
    p.add_argument("--workers", type=int, choices=(1, 2), default=None,
                   help="built-in: 1 plans both sides in this process, 2 the starboard side "
                   "in a second process where this machine allows it (the same plan either "
                   "way, docs/scale.md); default: 2 from 32 configurations on")
    p.add_argument("--exact", action="store_true",
                   help="built-in: widen the search round by round until every score tier "
                   "meets its lower bound or --time-limit passes; the best valid plan so far "
                   "is kept (docs/optimizer.md)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="--exact: seconds for the search (default: 60)")
    p.add_argument("--node-limit", type=int, default=None, metavar="N",
                   help="--exact: transitions the branch and bound may schedule per side (a "
                   "stop that does not depend on the machine's speed)")
    p.add_argument("--json", action="store_true",
                   help="print plan.json's content (score, bounds per tier, actions) instead "
                   "of the summary")
    p.add_argument("--quiet", action="store_true", help="do not print the summary")
    p.add_argument("--no-report", action="store_true",
                   help="do not write OUT/report.html (the plan report, docs/report.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve with the built-in solver or an external planner and write the validated plan."""
    from sacoplan.solve.output import write_solution
    from sacoplan.solve.solver import solve

    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    if args.planner_cmd is not None:
        _check_planner_cmd(args)
    if args.planner == "builtin" and (args.windows or args.fallback or args.engines
                                      or args.timeout is not None):
        raise InputError("--timeout, --windows, --fallback and --engines are options of the "
                         "external planners (--planner NAME)")
    if args.timeout is not None and args.timeout <= 0:
        raise InputError(f"--timeout must be positive, got {args.timeout:g}")
    if (args.exact or args.time_limit is not None) and (args.planner != "builtin"
                                                          or args.greedy):
        raise InputError("--exact and --time-limit are options of the built-in solver "
                         "(without --greedy)")
    if args.time_limit is not None and not args.exact:
        raise InputError("--time-limit goes with --exact")
    if args.node_limit is not None and (not args.exact or args.node_limit < 0):
        raise InputError("--node-limit goes with --exact and is a count of 0 or more")
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError(f"--time-limit must be positive, got {args.time_limit:g}")
    with table_progress("reading tables") as prog:
        inst = load_for_command(args.instance, progress=prog)
    if args.planner != "builtin":
        return run_external(args, inst, prefs)
    mode = "greedy" if args.greedy else "exact" if args.exact else "whole horizon"
    print(f"{inst.name}: {len(inst.configurations)} configurations, {len(inst.tables)} tables, "
          f"loaded in {inst.load_seconds:.2f} s; solving ({mode})", file=sys.stderr)
    if args.exact:
        from sacoplan.solve.exact import solve_exact

        limit = args.time_limit if args.time_limit is not None else 60.0
        run = solve_exact(inst, prefs, time_limit=limit, k=args.k, node_limit=args.node_limit)
        sol = run.solution
        for width, n_states, secs, score in run.rounds:
            print(f"  round k={width} states={n_states}: {secs:.2f} s, score {list(score)}",
                  file=sys.stderr)
        for i, side, d in run.raised:
            print(f"  bound: {inst.configurations[i].event.id}-"
                  f"{inst.configurations[i + 1].event.id} {side} coupled across the no-turn "
                  f"event, +{list(d)}", file=sys.stderr)
        print(f"  {run.space_line()}", file=sys.stderr)
        for line in run.tier_lines():
            print(f"  {line}", file=sys.stderr)
        print(f"exact: {'every tier proven optimal' if run.proven else 'gap remains'} "
              f"after {run.seconds:.2f} s (proven: over every legal plan, by the bounds)",
              file=sys.stderr)
    else:
        sol = solve(inst, prefs, greedy=args.greedy, k=args.k, workers=args.workers)
    planner = ("builtin-greedy" if args.greedy else "builtin-exact" if args.exact
               else "builtin")
    states = [[(t.mode, t.angle) for side in sol.sides for t in side.states[i].targets]
              for i in range(len(inst.configurations))]
    # joints in JOINTS order: sarj-port, sarj-stbd, then the BGAs
    states = [[row[0], row[5], *row[1:5], *row[6:10]] for row in states]
    out = Path(args.output)
    extra = report_files(args, inst, sol.actions, sol.report, prefs, planner)
    write_solution(out, inst, planner, sol.actions, sol.report, sol.seconds, states, extra,
                   bounds=sol.bounds)
    _show(args, out, extra)
    return 0


def _check_planner_cmd(args: argparse.Namespace) -> None:
    """``--planner-cmd`` stands for ``--planner command``; its program must be runnable."""
    from sacoplan.planners.engines.cmdline import command_argv, executable_problem

    if args.planner != "builtin":
        raise InputError("--planner-cmd is a planner of its own: drop --planner")
    try:
        command_argv(args.planner_cmd, Path("."))
    except ValueError as exc:
        raise InputError(f"--planner-cmd: {exc}") from None
    why = executable_problem(args.planner_cmd)
    if why is not None:
        raise InputError(f"--planner-cmd: {why}")
    args.planner = "command"


def _show(args: argparse.Namespace, out: Path, extra) -> None:
    """The summary (or with --json plan.json) on standard output, what was written on
    standard error."""
    if args.json:
        print((out / "plan.json").read_text(encoding="utf-8"), end="")
    elif not args.quiet:
        print((out / "summary.txt").read_text(encoding="utf-8"), end="")
    print(wrote_line(out, extra), file=sys.stderr)


def report_files(args: argparse.Namespace, inst, actions, report, prefs, planner: str
                 ) -> dict[str, str]:
    """``report.html`` for ``write_solution``, unless ``--no-report``."""
    if args.no_report:
        return {}
    from sacoplan.report import render_report

    return {"report.html": render_report(inst, actions, report, prefs=prefs,
                                         plan_name=f"{args.output}/plan.pddl ({planner})")}


def wrote_line(out: Path, extra: dict[str, str]) -> str:
    """The line that tells the user which files were written."""
    names = ["plan.pddl", "plan.json", "summary.txt", *extra]
    return "wrote " + ", ".join(str(out / n) for n in names)


def _states(inst, report) -> list[list[tuple[int, int]]]:
    """Planned (mode, angle) of every joint (JOINTS order) at each configuration start, as the
    validator judged them."""
    from sacoplan.solve.output import judged_states

    return judged_states(inst, report)


def run_external(args: argparse.Namespace, inst, prefs) -> int:
    """An external engine or the portfolio: plan, validate, compare with the built-in plan,
    write. Any failure raises PlanningError (exit 1) before anything is written."""
    from sacoplan.planners import (
        DEFAULT_TIMEOUT_S,
        ENGINES,
        compare_text,
        plan_external,
        plan_portfolio,
        stderr_progress,
    )
    from sacoplan.solve.output import write_solution
    from sacoplan.solve.solver import solve

    timeout = args.timeout if args.timeout is not None else DEFAULT_TIMEOUT_S
    print(f"{inst.name}: {len(inst.configurations)} configurations; built-in plan for the "
          "score comparison", file=sys.stderr)
    try:
        # without the coupled pass: the plan whose states the external engines' models
        # offered before it (LPG's --windows chain on medium-1 finds no plan for window 10
        # from the coupled plan's states; docs/optimizer.md, "The default plan")
        builtin = solve(inst, prefs, k=args.k, couple=False)
    except PlanningError as exc:
        builtin = None
        print(f"built-in solver: {str(exc).splitlines()[0]} (no comparison)", file=sys.stderr)
    common = dict(windows=args.windows, timeout=timeout, fallback=args.fallback,
                  builtin_actions=builtin.actions if builtin else None,
                  progress=stderr_progress)
    if args.fallback and builtin is None:
        raise PlanningError("--fallback needs the built-in plan, which failed")
    if args.planner == "portfolio":
        engines = None
        if args.engines:
            engines = [e.strip() for e in args.engines.split(",") if e.strip()]
            unknown = [e for e in engines if e not in ENGINES]
            if unknown:
                raise InputError(f"--engines: unknown engine(s) {', '.join(unknown)} "
                                 f"(known: {', '.join(ENGINES)})")
        # one engine at a time, as before plan_external lost its unused ``jobs`` (which this
        # call also passed to the portfolio); docs/planners.md says two at a time
        sol = plan_portfolio(inst, prefs, engines=engines, jobs=1, **common)
    else:
        if args.engines:
            raise InputError("--engines is an option of --planner portfolio")
        options = {"command": args.planner_cmd} if args.planner_cmd else None
        sol = plan_external(inst, args.planner, prefs, options=options, **common)
    report = sol.report
    if sol.fallbacks:
        print(f"note: window(s) {', '.join(map(str, sol.fallbacks))} use the built-in "
              "plan's actions (--fallback)", file=sys.stderr)
    if builtin is not None:
        print(f"score: {compare_text(sol.score, builtin.score, list(report.tiers))}",
              file=sys.stderr)
    out = Path(args.output)
    extra = report_files(args, inst, sol.actions, report, prefs, sol.label())
    bounds = builtin.horizon.evaluate(sol.score) if builtin and builtin.horizon else None
    write_solution(out, inst, sol.label(), sol.actions, report, sol.seconds,
                   _states(inst, report), extra, bounds=bounds)
    _show(args, out, extra)
    return 0
