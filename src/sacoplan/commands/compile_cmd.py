"""``sacoplan compile INSTANCE -o OUT [--windows]``: the instance as PDDL 2.1 (docs/pddl.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.model.instance import load_instance
from sacoplan.progress import table_progress
from sacoplan.rules.preferences import DEFAULT, read_preferences


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compile", help="write the instance as a PDDL domain and problem(s)",
                       description="Write OUT/domain.pddl and OUT/problem.pddl (the whole "
                       "horizon); with --windows, also OUT/windows/NNN/problem.pddl, one small "
                       "problem per transition into configuration NNN. The built-in solver's "
                       "plan is embedded, so each problem has a known plan (docs/pddl.md).")
    p.add_argument("instance", help="instance folder")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--windows", action="store_true", help="also one problem per transition")
    p.add_argument("--no-horizon", action="store_true", help="with --windows: windows only")
    p.add_argument("--preferences", metavar="FILE.toml",
                   help="reorder/reweight the score levels (docs/preferences.md)")
    p.add_argument("-k", type=int, default=4, help="optimizer candidates per configuration "
                   "and side (default 4)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sacoplan.pddl.compile import build_model, compile_horizon, compile_windows, write_compiled

    prefs = read_preferences(args.preferences) if args.preferences else DEFAULT
    with table_progress("reading tables") as prog:
        inst = load_instance(args.instance, progress=prog)
    print(f"{inst.name}: {len(inst.configurations)} configurations; running the built-in "
          "solver for the embedded plan", file=sys.stderr)
    model = build_model(inst, prefs, args.k)
    horizon = None if (args.windows and args.no_horizon) else compile_horizon(
        inst, prefs, args.k, model=model)
    windows = compile_windows(inst, prefs, args.k, model=model) if args.windows else []
    paths = write_compiled(Path(args.output), horizon, windows)
    if horizon is not None:
        st = horizon.stats
        print(f"horizon: {st['angles']} angles, {st['candidates']} candidates, about "
              f"{st['ground_actions']} ground actions", file=sys.stderr)
    if windows:
        sizes = [w.stats["ground_actions"] for w in windows]
        print(f"windows: {len(windows)}, {min(sizes)}-{max(sizes)} ground actions",
              file=sys.stderr)
    print(f"wrote {len(paths)} files under {args.output}", file=sys.stderr)
    return 0
