"""Benchmark (not a test): one engine on one problem, with the compiler's knobs exposed.

    python bench/engine_probe.py INSTANCE horizon ENGINE [-k K] [--timeout S] [--options JSON]
    python bench/engine_probe.py INSTANCE window N ENGINE [-k K] [--lookahead D] ...

The window is compiled from the state the built-in plan leaves at its start (not from an
engine's own chained state). Prints the problem's sizes (ground actions, candidates, turns,
carried-autotrack stops, checks), the engine's status, wall and CPU seconds of the engine
process (``getrusage`` of waited-for children: an engine binary that the worker does not wait
for, such as Aries' server, is not counted), the plan's length and how many of its actions are
bookkeeping; for a horizon plan also whether our validator and VAL accept it. What the
measurements of docs/planners.md ("Issue 9, engines session") were taken with.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.pddl import build_model, compile_horizon, compile_window
from sacoplan.pddl.candidates import plan_window_starts
from sacoplan.planners.engines.runner import run_engine
from sacoplan.rules.preferences import DEFAULT

ROOT = Path(__file__).resolve().parents[1]
SIZES = ("ground_actions", "candidates", "turns", "untracks", "checks")


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instance")
    ap.add_argument("mode", choices=("horizon", "window"))
    ap.add_argument("rest", nargs="+", help="[N] ENGINE")
    ap.add_argument("-k", type=int, default=1, help="optimizer candidates (0: the plan's only)")
    ap.add_argument("--lookahead", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--options", default=None, help="engine options as JSON")
    args = ap.parse_args(argv)
    inst = load_instance(ROOT / "instances" / args.instance)
    model = build_model(inst, DEFAULT, args.k)
    if args.mode == "window":
        index, engine = int(args.rest[0]), args.rest[1]
        start = plan_window_starts(model, 0)[index - 1]
        problem = compile_window(inst, index, start, DEFAULT, args.k, model=model,
                                 lookahead=args.lookahead)
    else:
        engine = args.rest[0]
        problem = compile_horizon(inst, DEFAULT, k=args.k, model=model)
    stats = dict(problem.stats)
    print(f"{problem.name} k={args.k}: " + ", ".join(f"{s} {stats[s]}" for s in SIZES))
    cpu = _cpu()
    res = run_engine(engine, problem, args.timeout,
                     options=json.loads(args.options) if args.options else None)
    book = sum(1 for line in res.plan_lines if "(sc-" in line)
    print(f"{engine}: {res.status}, {res.seconds:.1f} s wall, {_cpu() - cpu:.1f} s CPU, "
          f"{len(res.plan_lines)} plan actions ({book} bookkeeping) {res.message or ''}"[:300])
    if res.solved and args.mode == "horizon":
        from sacoplan.pddl.val import val_binary, validate_plan_text
        from sacoplan.planners.convert import convert
        from sacoplan.planners.run import stitch
        from sacoplan.planners.solution import WindowOutcome
        from sacoplan.validate import validate_plan

        out = WindowOutcome(problem.name, None, None, 0, res,
                            actions=tuple(convert(problem, res.plan_lines)), problem=problem)
        report = validate_plan(inst, stitch(inst, [out]), DEFAULT)
        val = (validate_plan_text(problem.domain_text, problem.problem_text,
                                  "\n".join(res.plan_lines) + "\n").ok
               if val_binary() is not None else "n/a")
        print(f"valid: {report.valid} ({len(report.violations)} violations), VAL: {val}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
