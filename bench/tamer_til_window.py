"""Benchmark (not a test): why TAMER finds no plan for our windows.

A window problem ends with one choose per side and one hold per joint (12 bookkeeping actions)
that must all start inside the one-second ``cfg-open`` TIL window at the configuration start.
This toy has only that: N ``hold`` actions (and one ``choose``) that need a one-second TIL
window at 8999 s. TAMER's time grows steeply with N (measured here, each run in its own
process: N=2 and 4 2.5 s, N=6 27 s, N=8 and 12 past the 30 s timeout), while Aries solves
every N in 2.5-2.8 s (LPG crashes on this toy, exit -11). Run with
``python bench/tamer_til_window.py [N ...] [--timeout S] [--engines tamer,aries]``.
"""

from __future__ import annotations

import argparse
import sys

from sacoplan.planners import PddlText, available_engines, run_engine

DOMAIN = """(define (domain toy-window)
  (:requirements :typing :durative-actions :timed-initial-literals)
  (:types j)
  (:predicates (open) (chosen) (held ?x - j))
  (:durative-action choose
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (open))
    :effect (at start (chosen)))
  (:durative-action hold
    :parameters (?x - j)
    :duration (= ?duration 1)
    :condition (and (at start (open)) (at end (chosen)))
    :effect (at start (held ?x))))
"""


def problem(n: int) -> str:
    objs = " ".join(f"x{i}" for i in range(n))
    goals = " ".join(f"(held x{i})" for i in range(n))
    return (f"(define (problem toy-{n}) (:domain toy-window) (:objects {objs} - j)\n"
            f"  (:init (at 8999 (open)) (at 9000 (not (open))))\n"
            f"  (:goal (and {goals})))\n")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="*", type=int, default=[2, 4, 6, 8, 12])
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--engines", default="tamer,aries")
    args = ap.parse_args(argv)
    have = set(available_engines())
    engines = [e for e in args.engines.split(",") if e in have]
    print(f"{'N':>3}  " + "  ".join(f"{e:>22}" for e in engines))
    for n in args.n:
        cells = []
        for e in engines:
            r = run_engine(e, PddlText(DOMAIN, problem(n)), args.timeout)
            cells.append(f"{r.status} {r.seconds:6.1f} s")
        print(f"{n:>3}  " + "  ".join(f"{c:>22}" for c in cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
