"""``sacoplan whatif INSTANCE [--plan PLAN] CHANGE... [-o OUT] [--json]``: is the plan still
good if an event moves, is cancelled, a joint fails, the preferences change? And the best plan
under the change, beside the original (docs/whatif.md).

Exit 0: the given plan is still valid under the change and a new plan was found; 1: the given
plan breaks rules under the change, or no valid plan exists under it (nothing written then);
2: bad input (an unknown event or joint, an angle outside 0-359, a time outside the horizon, a
move that breaks the timeline), nothing written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError, PlanningError
from sacoplan.rules.preferences import DEFAULT
from sacoplan.timefmt import format_minutes as fm
from sacoplan.timefmt import format_seconds
from sacoplan.validate.report import ValidationReport
from sacoplan.whatif import (
    apply_changes,
    changed_preferences,
    parse_cancel,
    parse_insert,
    parse_move,
    parse_stuck,
    read_preferences_change,
)
from sacoplan.whatif.apply import new_events, plan_under_change
from sacoplan.whatif.changes import Change
from sacoplan.whatif.compare import compare_scores, state_changes


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan whatif`` to the parser."""
    p = sub.add_parser("whatif", help="check a plan against a changed timeline, a failed "
                       "joint or other preferences, and re-plan",
                       description="Apply the changes, say whether the given plan (default: "
                       "the built-in plan of the unchanged instance) is still valid, re-plan, "
                       "and compare the scores and the planned states. Exit 0 the plan is "
                       "still valid, 1 it breaks rules under the change or no valid plan "
                       "exists, 2 bad input (nothing written).")
    p.add_argument("instance", help="instance folder")
    p.add_argument("--plan", help="the plan to check (default: the built-in plan of the "
                   "unchanged instance)")
    p.add_argument("--move", action="append", default=[], metavar="eNN=DDD/HH:MM",
                   help="the event starts then (a fixed event keeps its length; the Attitude "
                   "Holds beside it give or take the time)")
    p.add_argument("--cancel", action="append", default=[], metavar="eNN",
                   help="the event becomes an Attitude Hold with the same attitude")
    p.add_argument("--insert", action="append", default=[],
                   metavar="KIND@DDD/HH:MM+DURATION[,key=value...]",
                   help="a new event (e.g. 'Maneuver (debris-avoidance)@201/05:00+30m') in "
                   "the Attitude Hold it lands in, which it splits or shortens; keys ypr=Y/P/R,"
                   " attitude=XVV[/LVLH], beta=N, thrusters=R:V/P:V/Y:V, contingency=Y|N "
                   "(default: the hold's)")
    p.add_argument("--stuck", action="append", default=[], metavar="JOINT=ANGLE[@DDD/HH:MM]",
                   help="the joint fails at ANGLE from then on (default: the horizon start): "
                   "no turn or autotrack")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="score both plans with these preferences (docs/preferences.md)")
    p.add_argument("-o", "--output", help="write the new plan here: plan.pddl, plan.json, "
                   "summary.txt, report.html")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("-k", type=int, default=6, help="candidate states per configuration and side")
    p.add_argument("--limit", type=int, default=50,
                   help="print at most this many violations and state changes (text output)")
    p.set_defaults(func=run)


def read_changes(args: argparse.Namespace) -> list[Change]:
    """The changes in command-line order of kind: moves, cancels, inserts, failures,
    preferences."""
    changes: list[Change] = [parse_move(m) for m in args.move]
    changes += [parse_cancel(c) for c in args.cancel]
    changes += [parse_insert(i) for i in args.insert]
    changes += [parse_stuck(s) for s in args.stuck]
    if args.preferences:
        changes.append(read_preferences_change(args.preferences))
    if not changes:
        raise InputError("no change given (--move, --cancel, --insert, --stuck or "
                         "--preferences)")
    return changes


def run(args: argparse.Namespace) -> int:
    """Apply the changes, judge the plan under them, re-plan and compare the scores."""
    from sacoplan.commands.validate_cmd import read_plan_file
    from sacoplan.solve.output import judged_states, write_solution
    from sacoplan.solve.solver import solve
    from sacoplan.validate import validate_plan

    changes = read_changes(args)
    given = read_plan_file(args.plan) if args.plan else None
    inst = load_for_command(args.instance)
    changed = apply_changes(inst, changes)  # bad changes stop here, before anything is written
    prefs = changed_preferences(changes, DEFAULT)
    if given is None:
        print(f"{inst.name}: built-in plan of the unchanged instance", file=sys.stderr)
        given = solve(inst, DEFAULT, k=args.k).actions
        source = "the built-in plan of the unchanged instance"
    else:
        source = args.plan
    original = validate_plan(inst, given, prefs)
    under_change = validate_plan(changed, plan_under_change(inst, changed, given), prefs)
    print(f"{inst.name}: re-planning under the change", file=sys.stderr)
    added = [{"event": e.id, "name": str(e.name), "start": fm(start), "stop": fm(stop)}
             for e, start, stop in _spans(changed) if e in new_events(inst, changed)]
    result: dict = {"instance": inst.name, "changes": [c.text() for c in changes],
                    "new_events": added,
                    "given_plan": {"source": source, "valid": under_change.valid,
                                   "score": list(under_change.score),
                                   "violations": [v.as_dict(under_change.horizon_start_s)
                                                  for v in under_change.violations]}}
    try:
        new = solve(changed, prefs, k=args.k)
    except PlanningError as exc:
        result.update(feasible=False, infeasible=str(exc), score=None, state_changes=[],
                      written=[])
        _print(args, result, under_change, None, [], source)
        return 1
    report = new.report
    if not isinstance(report, ValidationReport):  # Solution.report is declared ``object``
        raise TypeError(f"the solver's report is not a ValidationReport: {report!r}")
    score = compare_scores(original, report)
    moved = state_changes(original, report)
    written: list[str] = []
    if args.output:
        out = Path(args.output)
        from sacoplan.report import render_report

        page = render_report(changed, new.actions, report, prefs=prefs,
                             plan_name="what-if plan")
        paths = write_solution(out, changed, "builtin (whatif)", new.actions, report,
                               new.seconds, judged_states(changed, report),
                               extra={"report.html": page})
        written = [str(p) for p in paths]
    h0 = report.horizon_start_s
    result.update(feasible=True, infeasible=None, score=score.as_dict(),
                  state_changes=[m.as_dict(h0) for m in moved], written=written)
    _print(args, result, under_change, score, moved, source)
    return 0 if under_change.valid else 1


def _spans(inst):
    """Each event with its nominal start and end (absolute minutes)."""
    bounds = inst.timeline.nominal_boundaries()
    return [(e, bounds[i], bounds[i + 1]) for i, e in enumerate(inst.timeline.events)]


def _print(args, result: dict, under_change, score, moved, source: str) -> None:
    if args.json:
        print(json.dumps(result, indent=2))
        return
    limit = args.limit
    lines = [f"{result['instance']}: what if {' '.join(result['changes'])}"]
    for e in result["new_events"]:
        lines.append(f"    new row {e['event']} {e['name']} {e['start']}-{e['stop']}")
    n = len(under_change.violations)
    verdict = "still valid" if under_change.valid else f"INVALID: {n} violation{'s' * (n != 1)}"
    lines.append(f"(1) {source} under the change: {verdict}")
    for v in under_change.violations[:limit]:
        lines.append(f"    {v.rule:<17} {v.joint or '-':<10} "
                     f"{format_seconds(under_change.horizon_start_s + v.time_s)}  {v.message}")
    if n > limit:
        lines.append(f"    ... and {n - limit} more")
    if result["new_events"]:  # the count tiers sum over configurations, and there are more
        lines.append("    its score under the change (the new rows' configurations counted, "
                     f"as in the re-plan's): {' '.join(map(str, under_change.score))}")
    if not result["feasible"]:
        lines.append(f"(2) no valid plan under the change: {result['infeasible']}")
        print("\n".join(lines))
        return
    lines.append(f"(2) re-planned: score {score.verdict} than the given plan's on the unchanged"
                 " instance (most important tier first)" if score.verdict != "equal" else
                 "(2) re-planned: the same score as the given plan's on the unchanged instance")
    lines.append(score.text())
    joints = sorted({m.joint for m in moved})
    configs = sorted({m.configuration for m in moved})
    if moved:
        lines.append(f"(3) planned states that change: {len(moved)} in {len(configs)} "
                     f"configuration(s), joint(s) {', '.join(joints)}")
        h0 = under_change.horizon_start_s
        for m in moved[:limit]:
            lines.append(f"    configuration {m.configuration:>3} {m.event} "
                         f"{format_seconds(h0 + m.start_s)}  {m.joint:<10} "
                         f"{m.before} -> {m.after}")
        if len(moved) > limit:
            lines.append(f"    ... and {len(moved) - limit} more")
    else:
        lines.append("(3) no planned state changes")
    if result["written"]:
        lines.append(f"(4) wrote {', '.join(result['written'])}")
    else:
        lines.append("(4) nothing written (-o OUT writes the new plan)")
    print("\n".join(lines))
