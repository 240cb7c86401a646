"""Benchmark: the built-in solver on every bundled instance, whole horizon against greedy.

    python bench/solve.py [INSTANCE ...]

Prints per instance: load seconds (warm cache), solve seconds (optimise + schedule + validate),
the score vector of the whole-horizon plan and of the greedy (SACE-like) baseline, and which is
better; and the load's and the solve's CPU seconds (``time.process_time``: on a shared machine
the wall seconds carry the other processes' load, the CPU seconds much less of it). Targets:
hard-1 end to end ≤ 30 s on 2 cores (issue 3), ≤ 2 s with the validation (issue 11,
``bench/scale.py``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INSTANCES = ["easy-1", "easy-2", "medium-1", "medium-2", "hard-1"]


def main(argv: list[str]) -> int:
    names = argv or DEFAULT_INSTANCES
    print(f"{'instance':<10} {'load s':>7} {'solve s':>8} {'greedy s':>8} {'total s':>8} "
          f"{'load cpu':>8} {'solve cpu':>9}  whole-horizon score | greedy score | verdict")
    for name in names:
        t0, c0 = time.perf_counter(), time.process_time()
        inst = load_instance(ROOT / "instances" / name)
        t1, c1 = time.perf_counter(), time.process_time()
        best = solve(inst, DEFAULT)
        t2, c2 = time.perf_counter(), time.process_time()
        greedy = solve(inst, DEFAULT, greedy=True)
        t3 = time.perf_counter()
        verdict = ("better" if best.score < greedy.score else
                   "equal" if best.score == greedy.score else "WORSE")
        print(f"{name:<10} {t1 - t0:7.2f} {t2 - t1:8.2f} {t3 - t2:8.2f} {t2 - t0:8.2f} "
              f"{c1 - c0:8.2f} {c2 - c1:9.2f}  "
              f"{list(best.score)} | {list(greedy.score)} | {verdict}")
    print("score tiers: " + ", ".join(DEFAULT.tier_names()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
