"""Benchmark: the built-in solver on every bundled instance, whole horizon against greedy.

    python bench/solve.py [INSTANCE ...]

Prints per instance: load seconds (warm cache), solve seconds (optimise + schedule + validate)
with both sides in one process (``workers=1``) and with the starboard side in a forked child
(``solve.split``, the default where the machine allows) and their ratio, the greedy solve, the
score vector of the whole-horizon plan and of the greedy (SACE-like) baseline, and which is
better; and the solves' CPU seconds (this process and the child: on a shared machine the
wall seconds carry the other processes' load, the CPU seconds much less of it). Targets:
hard-1 end to end ≤ 30 s on 2 cores (issue 3), ≤ 2 s with the validation (issue 11,
``bench/scale.py``).
"""

from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INSTANCES = ["easy-1", "easy-2", "medium-1", "medium-2", "hard-1"]


def _cpu() -> float:
    """CPU seconds of this process and of its children waited for."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ru.ru_utime + ru.ru_stime


def _timed(fn, *args, **kw):
    t, c = time.perf_counter(), _cpu()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t, _cpu() - c


def main(argv: list[str]) -> int:
    names = argv or DEFAULT_INSTANCES
    print(f"{'instance':<10} {'load s':>7} {'1 proc s':>8} {'split s':>8} {'ratio':>6} "
          f"{'greedy s':>8} {'cpu 1':>6} {'cpu sp':>6}  whole-horizon score | greedy score "
          "| verdict")
    for name in names:
        inst, load_s, _ = _timed(load_instance, ROOT / "instances" / name)
        serial, serial_s, serial_c = _timed(solve, inst, DEFAULT, workers=1)
        best, split_s, split_c = _timed(solve, inst, DEFAULT)
        greedy, greedy_s, _ = _timed(solve, inst, DEFAULT, greedy=True)
        same = "" if best.actions == serial.actions else "  SPLIT PLAN DIFFERS"
        verdict = ("better" if best.score < greedy.score else
                   "equal" if best.score == greedy.score else "WORSE")
        print(f"{name:<10} {load_s:7.2f} {serial_s:8.2f} {split_s:8.2f} "
              f"{split_s / serial_s:6.2f} {greedy_s:8.2f} {serial_c:6.2f} {split_c:6.2f}  "
              f"{list(best.score)} | {list(greedy.score)} | {verdict}{same}", flush=True)
    print("score tiers: " + ", ".join(DEFAULT.tier_names()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
