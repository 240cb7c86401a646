"""Benchmark (not a test): how much TAMER's narrowed copy (``profiles.tamer.narrow``) takes away.

    python bench/narrow_sizes.py [--instances easy-1,medium-2] [-k 1]

Every window of each instance, compiled from the state the built-in plan leaves at its start
(the chain's windows start from the engine's own states, so theirs differ), with TAMER's k:
ground actions (``profiles.ground.ground_costs``: the groundings the static facts allow) of
TAMER's closed reading before and after narrowing, the turns and stops narrowing took away,
and the compiler's own count (``stats["ground_actions"]``). Prints per window and a median /
max line per instance. No engine runs.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.pddl import build_model, compile_window
from sacoplan.pddl.candidates import plan_window_starts
from sacoplan.planners.engines.factory import ENGINES
from sacoplan.planners.engines.profiles.ground import ground_costs
from sacoplan.planners.engines.profiles.reading import to_up_problem
from sacoplan.planners.engines.profiles.tamer.closed_end import ClosedEnd
from sacoplan.planners.engines.profiles.tamer.narrow import narrow_window
from sacoplan.rules.preferences import DEFAULT

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", default="easy-1,easy-2,medium-1,medium-2")
    ap.add_argument("-k", type=int, default=ENGINES["tamer"].candidates)
    args = ap.parse_args(argv)
    for name in args.instances.split(","):
        inst = load_instance(ROOT / "instances" / name)
        model = build_model(inst, DEFAULT, args.k)
        starts = plan_window_starts(model, 0)
        before, after = [], []
        for ci in range(1, len(model.cfgs)):
            p = compile_window(inst, ci, starts[ci - 1], DEFAULT, args.k, model=model)
            pb = ClosedEnd().compile(to_up_problem(p, metric=False)).problem
            n0 = len(ground_costs(pb)[0].actions)
            took = narrow_window(pb)
            n1 = len(ground_costs(pb)[0].actions)
            before.append(n0)
            after.append(n1)
            print(f"{name} window {ci}: ground actions {n0} -> {n1} (turns -{took.turns}, "
                  f"stops -{took.stops}; compiler's count {p.stats['ground_actions']}, "
                  f"{p.stats['untracks']} stops)", flush=True)
        print(f"{name}: median/max {statistics.median(before):g}/{max(before)} -> "
              f"{statistics.median(after):g}/{max(after)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
