"""Benchmark: ``sacoplan sweep --stuck-each`` throughput, local pool against a Dask cluster.

    python bench/sweep.py [INSTANCE ...] [--limit N]

Per instance (default: medium-1 and hard-1): the stuck-each variants (every joint stuck where
the built-in plan has it at each configuration start; ``--limit N``: the first N of them),
run with 1 local worker (in process), a pool of 2, and a local Dask cluster of 2 worker
processes (one thread each, started here, on 127.0.0.1), once as Dask configures workers by
default and once without the ``MALLOC_TRIM_THRESHOLD_`` its nannies set (setting it turns off
glibc's dynamic mmap threshold, so every table-sized numpy array, 360 x 360 bytes, is mapped
and unmapped again: docs/sweep.md). Prints seconds, variants per second and the
ratio to 1 worker, and checks that every run gives the same rows. The timing covers the
variants only (the instance load and the baseline plan come first, once).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import tempfile
import time
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve
from sacoplan.sweep.run import run_sweep
from sacoplan.sweep.task import SweepContext
from sacoplan.sweep.variants import stuck_each
from sacoplan.validate import validate_plan

ROOT = Path(__file__).resolve().parents[1]


def _rows(rows) -> list[dict]:
    return sorted(({k: v for k, v in r.as_dict().items() if k != "seconds"} for r in rows),
                  key=lambda d: d["id"])


@contextlib.contextmanager
def _where(where: str):
    """``run_sweep``'s keywords for ``where``; a Dask cluster lives for one run."""
    if not where.startswith("dask"):
        yield {"workers": int(where.split()[-1]) if where != "1 worker" else 1}
        return
    import dask
    from distributed import LocalCluster

    cfg = {}
    if "no trim" in where:
        cfg = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}
        # a nanny puts it in this process's environment for good, for the next ones to inherit
        os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set(cfg), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                         dashboard_address="127.0.0.1:0") as cluster:
        yield {"scheduler": cluster.scheduler_address}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instances", nargs="*", default=["medium-1", "hard-1"])
    ap.add_argument("--limit", type=int, default=None, help="the first N variants only")
    args = ap.parse_args()
    print(f"{'instance':<10} {'variants':>8} {'where':<26} {'seconds':>8} {'var/s':>7} "
          f"{'x 1 worker':>10}")
    for name in args.instances:
        inst = load_instance(ROOT / "instances" / name)
        plan = solve(inst, DEFAULT).actions
        variants = stuck_each(inst, plan, validate_plan(inst, plan, DEFAULT))
        variants = variants[:args.limit] if args.limit else variants
        ctx = SweepContext(inst, tuple(plan))
        base = None
        first = None
        for where in ("1 worker", "pool of 2", "dask 2 workers",
                      "dask 2 workers, no trim env"):
            with _where(where) as kw, tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                rows, _ = run_sweep(ctx, variants, Path(out), **kw)
                dt = time.perf_counter() - t0
            rate = len(rows) / dt
            base = base or rate
            same = "" if first is None or _rows(rows) == first else "  ROWS DIFFER"
            first = first or _rows(rows)
            print(f"{name:<10} {len(rows):>8} {where:<26} {dt:8.1f} {rate:7.2f} "
                  f"{rate / base:10.2f}{same}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
