"""Monte-Carlo figures of the energy domain: robust ground-only plan vs hybrid plan.

Usage: .venv/bin/python bench/energy_simulate.py [RUNS] [SEED | FIRST..LAST]
Prints the table of ``sacoplan energy simulate`` and the wall time, for one seed or for each
seed of a range (``50 1..3``: the three generated days of docs/energy.md).
"""

from __future__ import annotations

import sys
import time

from sacoplan.energy.simulate import format_report, simulate


def seeds(text: str) -> list[int]:
    """``3`` → [3]; ``1..3`` → [1, 2, 3]."""
    first, sep, last = text.partition("..")
    return list(range(int(first), int(last) + 1)) if sep else [int(text)]


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    for seed in seeds(sys.argv[2] if len(sys.argv) > 2 else "1"):
        t = time.perf_counter()
        rep = simulate(runs=runs, seed=seed)
        print(format_report(rep), end="")
        print(f"wall time: {time.perf_counter() - t:.1f} s")


if __name__ == "__main__":
    main()
