"""Benchmark (not a test): how close each planner's plan is to the optimum, tier by tier.

    python bench/quality.py [--instances easy-1,medium-2] [--time-limit S]
                            [--engines aries-anytime,lpg --timeout S] [--markdown]

Per instance × planner — the built-in solver, built-in ``--exact`` (``--time-limit`` S: DP
rounds, the bounds tightened across no-turn events, a branch and bound; its note says whether
the search covered its space, how many transitions it scheduled, and the CPU seconds),
the greedy baseline, and with ``--engines`` each named engine on chained windows (slow; the
runner of bench/planners.py) — prints the score vector, the lower bound per tier
(``solve.bounds`` tightened by ``solve.tighten``, as ``--exact`` computes them, for every row:
each tier's bound given the tiers above it), the gap, the tiers proven
optimal (value = bound on that tier and every tier above) and the seconds. Every plan is
validated before it is scored.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.exact import solve_exact
from sacoplan.solve.solver import solve

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
DEFAULT_INSTANCES = ["easy-1", "easy-2", "medium-1", "medium-2", "hard-1"]


def short(values) -> str:
    return "[" + ",".join("-" if v is None else str(v) for v in values) + "]"


def row(name: str, planner: str, score, bounds, seconds: float, note: str = "") -> dict:
    proven = sum(1 for b in bounds if b.optimal)
    return {"instance": name, "planner": planner, "seconds": seconds, "score": short(score),
            "bound": short([b.bound for b in bounds]), "gap": short([b.gap for b in bounds]),
            "proven": f"{proven}/{len(bounds)}", "note": note}


def engine_rows(name: str, inst, builtin, tight, engines: list[str], timeout: float
                ) -> list[dict]:
    from sacoplan.planners import ExternalPlanningError, plan_external

    out = []
    for engine in engines:
        t0 = time.perf_counter()
        try:
            sol = plan_external(inst, engine, DEFAULT, windows=True, timeout=timeout,
                                builtin_actions=builtin.actions)
        except ExternalPlanningError as exc:
            out.append({"instance": name, "planner": f"{engine} (windows)",
                        "seconds": time.perf_counter() - t0, "score": "-", "bound": "-",
                        "gap": "-", "proven": "-",
                        "note": str(exc).splitlines()[0][:80]})
            continue
        out.append(row(name, f"{engine} (windows)", sol.score,
                       tight.evaluate(sol.score), sol.seconds,
                       "better than built-in" if sol.score < builtin.score else ""))
    return out


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", default=",".join(DEFAULT_INSTANCES))
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds for --exact")
    ap.add_argument("--engines", default="", help="engines to run too (chained windows)")
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per engine window")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)
    cols = ("instance", "planner", "seconds", "score", "bound", "gap", "proven", "note")
    if args.markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + "|".join("---" for _ in cols) + "|")
    for name in args.instances.split(","):
        inst = load_instance(ROOT / "instances" / name)
        rows = []
        builtin = solve(inst, DEFAULT)
        c0 = time.process_time()
        run = solve_exact(inst, DEFAULT, time_limit=args.time_limit)
        cpu = time.process_time() - c0
        nodes = sum(s.nodes for s in run.searches)
        search = ("no search" if not run.searches else
                  f"search {'complete' if run.space_complete else 'stopped'}, {nodes} transitions")
        raised = f"; no-turn coupling +{len(run.raised)}" if run.raised else ""
        rows.append(row(name, "built-in --exact", run.solution.score, run.solution.bounds,
                        run.seconds, f"{len(run.rounds)} round(s); {search}{raised}; "
                        f"CPU {cpu:.0f} s" + ("; every tier proven" if run.proven else "")))
        # every row against the instance's tightest bounds (those of --exact)
        tight = run.solution.horizon or builtin.horizon
        rows.insert(0, row(name, "built-in", builtin.score, tight.evaluate(builtin.score),
                           builtin.seconds))
        greedy = solve(inst, DEFAULT, greedy=True)
        rows.append(row(name, "greedy", greedy.score, tight.evaluate(greedy.score),
                        greedy.seconds))
        engines = [e for e in args.engines.split(",") if e]
        if engines:
            rows += engine_rows(name, inst, builtin, tight, engines, args.timeout)
        for r in rows:
            if args.markdown:
                print("| " + " | ".join(f"{r[c]:.1f}" if c == "seconds" else str(r[c])
                                        for c in cols) + " |", flush=True)
            else:
                print(f"{r['instance']:<9} {r['planner']:<22} {r['seconds']:7.1f}  "
                      f"score {r['score']}  bound {r['bound']}  gap {r['gap']}  "
                      f"proven {r['proven']}  {r['note']}", flush=True)
    print("score tiers: " + ", ".join(DEFAULT.tier_names()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
