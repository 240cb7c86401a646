"""Benchmark: load and reduce every table of an instance, cold and warm cache, against a bare
``cv2.imread`` loop over the same PNGs.

    python bench/load.py [INSTANCE] [--repeat N]

Targets: cold ≤ 1.0 × bare (issue 11; 1.5 × in issue 2), warm ≤ 10 % of cold. Files are read
once first so every variant runs from the OS page cache. The bare loop and the cold load run
alternately, N rounds, so that both see the same machine load: each figure is the best of N
runs, in wall-clock and in CPU seconds (user + system, all threads), and the ratio is given
per round too (on a shared machine single rounds vary; the load average is printed).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import cv2

from sacoplan.instance import HEADERS_FILE, TABLES_DIR, load_instance
from sacoplan.parse.headers_xlsx import read_headers
from sacoplan.reduce.cache import TableCache
from sacoplan.reduce.loader import load_tables


@dataclass(frozen=True)
class LoadTimes:
    """Best-of-N seconds for one instance's tables (files in the OS page cache)."""

    tables: int
    bare: float  # a serial cv2.imread loop over the PNGs
    cold: float  # load_tables into an empty cache
    warm: float  # load_tables from a filled cache
    full_warm: float  # load_instance, warm cache (PDF + xlsx + applicability + tables)
    bare_cpu: float = 0.0  # CPU seconds (user + system, every thread) of the same runs
    cold_cpu: float = 0.0
    full_warm_cpu: float = 0.0
    rounds: tuple[float, ...] = ()  # cold / bare wall-clock, round by round
    load: tuple[float, float] = (0.0, 0.0)  # 1-minute load average before and after


def _timed(run) -> tuple[float, float]:  # noqa: ANN001
    """(wall, CPU) seconds of ``run()``: CPU counts every thread of the process."""
    w, c = time.perf_counter(), time.process_time()
    run()
    return time.perf_counter() - w, time.process_time() - c


def measure(inst: Path, repeat: int = 3) -> LoadTimes:
    headers = read_headers(inst / HEADERS_FILE)
    files = {h.file: (h.file, inst / TABLES_DIR / h.file, f"row {h.row}") for h in headers}
    paths = [p for _, p, _ in files.values()]
    for p in paths:
        p.read_bytes()  # page cache

    def bare() -> None:
        for p in paths:
            cv2.imread(str(p))

    def cold() -> tuple[float, float]:
        with tempfile.TemporaryDirectory() as d:
            return _timed(lambda: load_tables(files.values(), TableCache(Path(d))))

    with tempfile.TemporaryDirectory() as warm_dir:
        load_tables(files.values(), TableCache(Path(warm_dir)))

        def warm() -> float:
            t = time.perf_counter()
            cache = TableCache(Path(warm_dir))
            load_tables(files.values(), cache)
            assert cache.misses == 0
            return time.perf_counter() - t

        load0 = os.getloadavg()[0]
        bares, colds = [], []
        for _ in range(repeat):  # alternately: the same load for both
            bares.append(_timed(bare))
            colds.append(cold())
        w = min(warm() for _ in range(repeat))
        load_instance(inst, cache=TableCache(Path(warm_dir)))  # the header and timeline caches
        full = min((_timed(lambda: load_instance(inst, cache=TableCache(Path(warm_dir))))
                    for _ in range(repeat)), key=lambda t: t[0])
    return LoadTimes(len(paths), min(b[0] for b in bares), min(c[0] for c in colds), w,
                     full[0], min(b[1] for b in bares), min(c[1] for c in colds), full[1],
                     tuple(c[0] / b[0] for b, c in zip(bares, colds, strict=True)),
                     (load0, os.getloadavg()[0]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instance", nargs="?", default="instances/hard-1")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    inst = Path(args.instance)
    m = measure(inst, args.repeat)
    b, c, w = m.bare, m.cold, m.warm
    rounds = " ".join(f"{r:.2f}" for r in m.rounds)
    print(f"instance            {inst}  ({m.tables} tables), load average "
          f"{m.load[0]:.1f} → {m.load[1]:.1f}")
    print(f"bare cv2.imread     {b:8.3f} s   CPU {m.bare_cpu:.3f} s")
    print(f"cold load+reduce    {c:8.3f} s   CPU {m.cold_cpu:.3f} s   cold/bare = {c / b:.2f} "
          f"(target ≤ 1.0), CPU {m.cold_cpu / m.bare_cpu:.2f}")
    print(f"  per round         {rounds}   (median {statistics.median(m.rounds):.2f})")
    print(f"warm load+reduce    {w:8.3f} s   warm/cold = {w / c:.1%}  (target ≤ 10 %)")
    print(f"load_instance warm  {m.full_warm:8.3f} s   CPU {m.full_warm_cpu:.3f} s   "
          "(PDF + xlsx + applicability + tables)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
