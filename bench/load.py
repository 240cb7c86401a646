"""Benchmark: load and reduce every table of an instance, cold and warm cache, against a bare
``cv2.imread`` loop over the same PNGs.

    python bench/load.py [INSTANCE] [--repeat N]

Targets (issue 2): cold ≤ 1.5 × bare, warm ≤ 10 % of cold. Files are read once first so every
variant runs from the OS page cache; each figure is the best of N runs.
"""

from __future__ import annotations

import argparse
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


def measure(inst: Path, repeat: int = 3) -> LoadTimes:
    headers = read_headers(inst / HEADERS_FILE)
    files = {h.file: (h.file, inst / TABLES_DIR / h.file, f"row {h.row}") for h in headers}
    paths = [p for _, p, _ in files.values()]
    for p in paths:
        p.read_bytes()  # page cache

    def bare() -> float:
        t = time.perf_counter()
        for p in paths:
            cv2.imread(str(p))
        return time.perf_counter() - t

    def cold() -> float:
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            load_tables(files.values(), TableCache(Path(d)))
            return time.perf_counter() - t

    with tempfile.TemporaryDirectory() as warm_dir:
        load_tables(files.values(), TableCache(Path(warm_dir)))

        def warm() -> float:
            t = time.perf_counter()
            cache = TableCache(Path(warm_dir))
            load_tables(files.values(), cache)
            assert cache.misses == 0
            return time.perf_counter() - t

        b = min(bare() for _ in range(repeat))
        c = min(cold() for _ in range(repeat))
        w = min(warm() for _ in range(repeat))
        t = time.perf_counter()
        load_instance(inst, cache=TableCache(Path(warm_dir)))
        full_warm = time.perf_counter() - t
    return LoadTimes(len(paths), b, c, w, full_warm)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instance", nargs="?", default="instances/hard-1")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    inst = Path(args.instance)
    m = measure(inst, args.repeat)
    b, c, w = m.bare, m.cold, m.warm
    print(f"instance            {inst}  ({m.tables} tables)")
    print(f"bare cv2.imread     {b:8.3f} s")
    print(f"cold load+reduce    {c:8.3f} s   cold/bare = {c / b:.2f}  (target ≤ 1.5)")
    print(f"warm load+reduce    {w:8.3f} s   warm/cold = {w / c:.1%}  (target ≤ 10 %)")
    print(f"load_instance warm  {m.full_warm:8.3f} s   (PDF + xlsx + applicability + tables)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
