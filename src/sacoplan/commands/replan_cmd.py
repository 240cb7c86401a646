"""``sacoplan replan INSTANCE --at DDD/HH:MM --state STATE.toml [--plan PLAN] -o OUT``: where
the arrays are now, what the committed plan meets next, and a new plan from here
(docs/replan.md).

Exit 0: the current state is legal (and the committed plan, if given, stays valid) and a new
plan was found; 1: the state is illegal now, the committed plan meets a violation, or no valid
plan exists from here (nothing written then); 2: bad input, nothing written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sacoplan.commands.loading import load_for_command
from sacoplan.errors import InputError, PlanningError
from sacoplan.parse.initial_state import read_live_state
from sacoplan.rules.preferences import DEFAULT, read_preferences
from sacoplan.timefmt import format_minutes, format_seconds, parse_mission_time


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan replan`` to the parser."""
    p = sub.add_parser("replan", help="judge the live state, check the committed plan from "
                       "now on, and plan from here",
                       description="Say whether the joints' current state (STATE.toml) is "
                       "legal now; with --plan, the first violation the committed plan meets "
                       "from --at on; write a new plan from --at to the horizon end that "
                       "starts from STATE, validated from that instant on. Exit 0 all good, 1 "
                       "illegal state / violation ahead / no plan, 2 bad input.")
    p.add_argument("instance", help="instance folder")
    p.add_argument("--at", required=True, metavar="DDD/HH:MM", help="now (mission time)")
    p.add_argument("--state", required=True, metavar="STATE.toml",
                   help="each joint's mode and angle now (docs/formats.md, live state)")
    p.add_argument("--plan", help="the committed plan (a plan of the whole instance)")
    p.add_argument("--insert", action="append", default=[],
                   metavar="KIND@DDD/HH:MM+DURATION[,key=value...]",
                   help="a new event in the timeline, as sacoplan whatif --insert (it splits "
                   "or shortens the Attitude Hold it lands in); the committed plan's segments "
                   "follow it")
    p.add_argument("-o", "--output", help="write the new plan here (plan.pddl, plan.json, "
                   "summary.txt); required unless --check")
    p.add_argument("--check", action="store_true", help="only report; write nothing")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.add_argument("-k", type=int, default=6, help="candidate states per configuration and side")
    p.set_defaults(func=run)


def _at(inst, text: str) -> int:
    try:
        at = parse_mission_time(text)
    except ValueError as exc:
        raise InputError(str(exc), where="--at") from None
    if not inst.horizon_start <= at < inst.horizon_end:
        raise InputError(f"{format_minutes(at)} is outside the horizon "
                         f"{format_minutes(inst.horizon_start)} - "
                         f"{format_minutes(inst.horizon_end)}", where="--at")
    return at


def run(args: argparse.Namespace) -> int:
    """Judge the live state, check the committed plan from now, and plan from here."""
    from sacoplan.commands.validate_cmd import read_plan_file
    from sacoplan.replan.cut import (
        cut_instance,
        cut_plan,
        rest_instant,
        rest_state,
        running_turns,
    )
    from sacoplan.replan.now import state_violations, turn_violations
    from sacoplan.solve.output import judged_states, write_solution
    from sacoplan.solve.solver import solve
    from sacoplan.validate import validate_plan
    from sacoplan.validate.report import ValidationReport
    from sacoplan.validate.segments import place_events
    from sacoplan.whatif import apply_changes, parse_insert
    from sacoplan.whatif.apply import plan_under_change

    if not args.check and not args.output:
        raise InputError("-o OUT is required unless --check")
    inserts = [parse_insert(i) for i in args.insert]
    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    live = read_live_state(args.state)
    committed = read_plan_file(args.plan) if args.plan else None
    inst = load_for_command(args.instance)
    if inserts:  # the timeline as it is now: the committed plan's segments follow the change
        changed = apply_changes(inst, inserts)
        if committed is not None:
            committed = plan_under_change(inst, changed, committed)
        inst = changed
    at = _at(inst, args.at)
    h0_s = inst.horizon_start * 60
    at_s = (at - inst.horizon_start) * 60
    placement = place_events(inst, committed, []) if committed else None
    starts = placement.starts if placement is not None and placement.from_plan else None
    configs = placement.configurations if placement is not None else inst.configurations
    turns = running_turns(live, at_s, inst.timeline.sarj_rate)
    t0_s = rest_instant(at_s, turns)
    if t0_s >= (inst.horizon_end - inst.horizon_start) * 60:
        raise InputError("the running turns end after the horizon", file=args.state)
    cut = cut_instance(inst, t0_s, rest_state(live, t0_s - at_s, inst.timeline.sarj_rate),
                       starts)
    now = turn_violations(configs, turns, h0_s) + state_violations(cut)
    result: dict = {"instance": inst.name, "at": format_minutes(at),
                    "inserted": [ch.text() for ch in inserts],
                    "replan_start": format_seconds(h0_s + t0_s),
                    "running_turns": [{"joint": t.joint, "to": t.to,
                                       "ends": format_seconds(h0_s + t.end_s)} for t in turns],
                    "state_legal": not now,
                    "state_violations": [v.as_dict(h0_s + t0_s) for v in now]}
    ok = not now
    kept = None  # the committed plan from here, when it stays valid
    if committed is not None:
        actions, tracked = cut_plan(committed, t0_s, cut.initial_state)
        report = validate_plan(cut, actions, prefs)
        ahead = [v for v in report.violations
                 if not (v.rule == "AUTOTRACK-MIN" and v.time_s == 0 and v.joint in tracked)]
        result["committed_plan"] = {"source": args.plan, "stays_valid": not ahead,
                                    "first_violation": ahead[0].as_dict(h0_s + t0_s)
                                    if ahead else None, "violations": len(ahead),
                                    "score_vector": list(report.score)}
        ok = ok and not ahead
        if not ahead and not now:
            kept = (actions, report)
    if args.check:
        _print(args, result)
        return 0 if ok else 1
    print(f"{inst.name}: planning from {format_seconds(h0_s + t0_s)}", file=sys.stderr)
    try:
        new = solve(cut, prefs, k=args.k)
    except PlanningError as exc:
        if kept is None:
            result.update(new_plan=None, infeasible=str(exc).splitlines()[0], written=[])
            _print(args, result)
            return 1
        new = None
    if new is not None:
        solved = new.report
        if not isinstance(solved, ValidationReport):  # Solution.report is declared ``object``
            raise TypeError(f"the solver's report is not a ValidationReport: {solved!r}")
        plan, report, seconds, label = new.actions, solved, new.seconds, "builtin (replan)"
    if kept is not None and (new is None or kept[1].score <= report.score):
        # the search is not exact across transitions (a turn's direction is chosen as it
        # is placed): a committed plan that stays valid and scores no worse is kept
        plan, report, seconds, label = kept[0], kept[1], 0.0, "committed plan, kept"
    out = Path(args.output)
    from sacoplan.report import render_report

    page = render_report(cut, plan, report, prefs=prefs, plan_name="re-plan")
    write_solution(out, cut, label, plan, report, seconds, judged_states(cut, report),
                   extra={"report.html": page})
    result.update(new_plan={"source": label, "valid": report.valid,
                            "score_vector": list(report.score), "tiers": list(report.tiers),
                            "time_0": format_seconds(h0_s + t0_s)},
                  infeasible=None,
                  written=[str(out / n) for n in ("plan.pddl", "plan.json", "summary.txt",
                                                  "report.html")])
    _print(args, result)
    return 0 if ok else 1


def _print(args, result: dict) -> None:
    if args.json:
        print(json.dumps(result, indent=2))
        return
    lines = [f"{result['instance']} at {result['at']}"
             + (f", with {' '.join(result['inserted'])}" if result["inserted"] else "")]
    for t in result["running_turns"]:
        lines.append(f"  {t['joint']} is turning to a{t['to']:03d} until {t['ends']}")
    if result["running_turns"]:
        lines.append(f"  every joint at rest from {result['replan_start']}: judged and "
                     "re-planned from then")
    if result["state_legal"]:
        lines.append("current state: legal")
    else:
        lines.append(f"current state: ILLEGAL ({len(result['state_violations'])} violation(s))")
        for v in result["state_violations"]:
            lines.append(f"  {v['rule']:<17} {v['joint'] or '-':<10} {v['message']}")
    cp = result.get("committed_plan")
    if cp is not None:
        if cp["stays_valid"]:
            lines.append(f"committed plan {cp['source']}: stays valid to the horizon end; "
                         f"score from here {', '.join(map(str, cp['score_vector']))}")
        else:
            v = cp["first_violation"]
            lines.append(f"committed plan {cp['source']}: first violation at {v['time']}: "
                         f"{v['rule']} {v['joint'] or '-'}: {v['message']} "
                         f"({cp['violations']} in all)")
    if "new_plan" in result:
        if result["new_plan"] is None:
            lines.append(f"no valid plan from here: {result['infeasible']}")
        else:
            score = ", ".join(f"{t}={v}" for t, v in zip(result["new_plan"]["tiers"],
                                                         result["new_plan"]["score_vector"],
                                                         strict=True))
            lines.append(f"new plan ({result['new_plan']['source']}; time 0 = "
                         f"{result['new_plan']['time_0']}): valid; score {score}")
            lines.append(f"wrote {', '.join(result['written'])}")
    print("\n".join(lines))
