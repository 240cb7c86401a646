"""Fuzz run: many mutated instances and plans through the real CLI, counted per mutation kind
and outcome (issue 12). The test suite runs a small seeded slice of the same corpus.

    python bench/fuzz.py [--n 40] [--instances easy-1,easy-2] [--kinds K,...] [--seed 1]
                         [--rlimit-mb 2048] [--json]

Every run gets a fresh cache folder and a 60 s alarm. Outcomes: ``exit 0/1/2`` when the oracle
is satisfied (tools/sacogen/fuzz.py ``problems``), else ``FAIL`` with the first objection,
printed in full at the end. ``--rlimit-mb`` caps this process's address space, so an input that
makes a decoder allocate gigabytes fails (MemoryError) instead of swapping.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from sacogen.fuzz import KINDS, check_solved_plan, make_case, problems, run_cli  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="runs per kind and instance")
    ap.add_argument("--instances", default="easy-1,easy-2")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rlimit-mb", type=int, default=0, help="address-space limit (0: none)")
    ap.add_argument("--timeout", type=int, default=60, help="seconds per run")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    if args.rlimit_mb:
        limit = args.rlimit_mb << 20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    kinds = [k for k in args.kinds.split(",") if k]
    counts: dict[str, Counter] = defaultdict(Counter)
    failures: list[dict] = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sacoplan-fuzz-") as tmp:
        tmp_path = Path(tmp)
        for name in args.instances.split(","):
            base = ROOT / "instances" / name
            plan = _base_plan(base, tmp_path / f"{name}-plan")
            for kind in kinds:
                for i in range(args.n):
                    rng = random.Random(f"{args.seed}-{name}-{kind}-{i}")
                    work = tmp_path / "work"
                    os.environ["SACOPLAN_CACHE_DIR"] = str(tmp_path / f"cache-{kind}-{i}")
                    case = make_case(kind, rng, base, work, plan)
                    result = run_cli(case.argv, args.timeout)
                    bad = problems(case, result) + check_solved_plan(case, result)
                    outcome = f"exit {result.code}" if not bad else "FAIL"
                    counts[kind][outcome] += 1
                    if bad:
                        failures.append({"instance": name, "kind": kind, "i": i,
                                         "what": case.what, "argv": " ".join(case.argv[:1]),
                                         "problems": bad})
    seconds = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"counts": {k: dict(v) for k, v in counts.items()},
                          "failures": failures, "seconds": round(seconds, 1)}, indent=1))
        return 1 if failures else 0
    outcomes = ["exit 0", "exit 1", "exit 2", "FAIL"]
    print(f"{'kind':<14}" + "".join(f"{o:>8}" for o in outcomes))
    for kind in kinds:
        print(f"{kind:<14}" + "".join(f"{counts[kind][o]:>8}" for o in outcomes))
    total = Counter()
    for c in counts.values():
        total.update(c)
    print(f"{'total':<14}" + "".join(f"{total[o]:>8}" for o in outcomes))
    print(f"{sum(total.values())} runs in {seconds:.0f} s (instances {args.instances}, "
          f"seed {args.seed})")
    for f in failures:
        print(f"FAIL {f['instance']} {f['kind']} #{f['i']} ({f['what']}): "
              + "; ".join(f["problems"]))
    return 1 if failures else 0


def _base_plan(base: Path, out: Path) -> Path:
    """The built-in plan of the unmutated instance: what plan mutations start from."""
    os.environ["SACOPLAN_CACHE_DIR"] = str(out.parent / "cache-base")
    r = run_cli(["solve", str(base), "-o", str(out), "--quiet"])
    if r.code != 0:
        raise SystemExit(f"cannot solve {base}: {r.err[-300:]}")
    return out / "plan.pddl"


if __name__ == "__main__":
    sys.exit(main())
