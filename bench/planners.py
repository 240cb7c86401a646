"""Benchmark (not a test): every bundled instance × engine × mode.

    python bench/planners.py [--instances easy-1,medium-1] [--engines aries,lpg]
                             [--modes windows,horizon] [--timeout S] [--markdown]
                             [--from-window N]

Prints per row: windows solved / total, seconds (compile + engines + validation), the plan's
score vector, the built-in plan's, the proven lower bound per tier (the built-in solver's
bounds, ``solve/bounds/``) and how many tiers of the engine's plan meet it ("optimal
tiers": a tier counts when it and every tier above meet their bounds), and — where the
external plan is worse — the first tier where they differ with the ratio of the two values
there. "invalid" means every window was solved but the stitched plan failed
``validate_plan`` (the first violation is shown). "VAL" counts the engine's plans (each
window's, as the engine gave it, bookkeeping included) that VAL (``Validate -t 0.001``)
accepts for the problem the engine was given. "CPU" is the CPU seconds of the engine
processes (``getrusage`` of waited-for children; Aries' server binary is not counted), the
row's total and its largest window's, with the window. Windows are solved in order, each
from the engine's own state, so the first unsolved window ends the row (the windows after it
count as unsolved). ``--from-window N`` takes windows 1..N-1 from the built-in plan (not
counted as solved) and chains the engine from the state they leave, to look at one late
window without re-planning the ones before. Target (issue 4): at least two UP engines solve
every window of easy-* and medium-*.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

from sacoplan.instance import load_instance
from sacoplan.planners import (
    ExternalPlanningError,
    available_engines,
    plan_external,
    score_ratio,
)
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INSTANCES = ["easy-1", "easy-2", "medium-1", "medium-2"]
DEFAULT_ENGINES = ["tamer", "aries", "aries-anytime", "lpg", "kairos", "optic", "popf"]


def short(score) -> str:
    return "[" + ",".join(str(v) for v in score) + "]"


def val_column(outcomes) -> str:
    """How many of the engine's plans VAL accepts, of those it found."""
    from sacoplan.pddl.val import val_binary, validate_plan_text

    if val_binary() is None:
        return "n/a"
    plans = [w for w in outcomes if w.result is not None and w.result.plan_lines
             and w.problem is not None and not w.fallback]
    ok = sum(validate_plan_text(w.problem.domain_text, w.problem.problem_text,
                                "\n".join(w.result.plan_lines) + "\n").ok for w in plans)
    return f"{ok}/{len(plans)}"


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class CpuMeter:
    """Engine CPU seconds per window, read off the chain's progress messages (a window's
    "running" message to its "solved"/"failed" one)."""

    def __init__(self) -> None:
        self.start = _cpu()
        self.mark = self.start
        self.windows: dict[str, float] = {}

    def __call__(self, message: str) -> None:
        print(message, file=sys.stderr, flush=True)
        place, _, rest = message.partition(": ")
        if " running " in f" {rest}":
            self.mark = _cpu()
        elif " solved in " in rest or " failed: " in rest:
            self.windows[place] = self.windows.get(place, 0.0) + _cpu() - self.mark

    def text(self) -> str:
        total = _cpu() - self.start
        if not self.windows:
            return f"{total:.1f}"
        place, most = max(self.windows.items(), key=lambda kv: kv[1])
        return f"{total:.1f} (max {most:.1f}, {place.split(' (')[0]})"


def run_row(inst, engine: str, mode: str, timeout: float, builtin, first: int = 1) -> dict:
    t0 = time.perf_counter()
    meter = CpuMeter()
    row = _run_row(inst, engine, mode, timeout, builtin, meter, t0, first)
    row["cpu"] = meter.text()
    return row


def _run_row(inst, engine: str, mode: str, timeout: float, builtin, meter, t0,
             first: int) -> dict:
    try:
        sol = plan_external(inst, engine, DEFAULT, windows=(mode == "windows"),
                            timeout=timeout, builtin_actions=builtin.actions,
                            progress=meter, first_window=first if mode == "windows" else 1)
    except ExternalPlanningError as exc:
        outs = exc.outcomes
        solved = sum(1 for w in outs if w.solved and not w.fallback)
        first = str(exc).splitlines()[1].strip() if len(str(exc).splitlines()) > 1 else ""
        # chained windows stop at the first failure: count against every window
        return {"solved": f"{solved}/{exc.total}", "seconds": time.perf_counter() - t0,
                "score": "invalid" if exc.stage == "validation" else "-",
                "val": val_column(outs), "note": first[:110]}
    except Exception as exc:  # noqa: BLE001 — a benchmark row, not a crash of the bench
        return {"solved": "0/?", "seconds": time.perf_counter() - t0, "score": "-",
                "val": "-", "note": f"{type(exc).__name__}: {exc}"[:110]}
    note = ""
    worse = score_ratio(sol.score, builtin.score, list(sol.report.tiers))
    if worse is not None:
        tier, ratio = worse
        i = list(sol.report.tiers).index(tier)
        note = (f"worse: {tier} {sol.score[i]}/{builtin.score[i]}"
                + (f" = {ratio:.2f}" if ratio is not None else ""))
    elif sol.score < builtin.score:
        note = "better than built-in"
    else:
        note = "equal"
    for eng, ws in sol.seconded.items():
        note += f"; {eng} solved window(s) {','.join(map(str, ws))}"
    taken = f" ({len(sol.fallbacks)} built-in)" if sol.fallbacks else ""
    tiers = builtin.horizon.evaluate(sol.score) if builtin.horizon else []
    proven = f"{sum(t.optimal for t in tiers)}/{len(tiers)}" if tiers else "-"
    return {"solved": f"{sol.windows_solved}/{len(sol.windows)}{taken}", "seconds": sol.seconds,
            "score": short(sol.score), "val": val_column(sol.windows), "note": note,
            "proven": proven}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", default=",".join(DEFAULT_INSTANCES))
    ap.add_argument("--engines", default=",".join(DEFAULT_ENGINES))
    ap.add_argument("--modes", default="windows,horizon")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per engine run")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    ap.add_argument("--from-window", type=int, default=1, metavar="N",
                    help="windows before N from the built-in plan, the engine's chain from N")
    args = ap.parse_args(argv)
    have = set(available_engines())
    engines = [e for e in args.engines.split(",") if e]
    missing = [e for e in engines if e not in have]
    if missing:
        print(f"not installed, skipped: {', '.join(missing)}", file=sys.stderr)
    engines = [e for e in engines if e in have]
    cols = ("instance", "engine", "mode", "solved", "seconds", "CPU", "VAL", "score",
            "built-in", "bound", "optimal tiers", "note")
    if args.markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + "|".join("---" for _ in cols) + "|")
    else:
        print(f"{'instance':<9} {'engine':<7} {'mode':<8} {'solved':>7} {'s':>7}  "
              "score | built-in | note")
    for name in args.instances.split(","):
        inst = load_instance(ROOT / "instances" / name)
        builtin = solve(inst, DEFAULT)
        bound = ("[" + ",".join("?" if b.bound is None else str(b.bound) for b in
                                builtin.horizon.evaluate(builtin.score)) + "]"
                 if builtin.horizon else "-")
        for engine in engines:
            for mode in args.modes.split(","):
                r = run_row(inst, engine, mode, args.timeout, builtin, args.from_window)
                if args.markdown:
                    print(f"| {name} | {engine} | {mode} | {r['solved']} | "
                          f"{r['seconds']:.1f} | {r['cpu']} | {r['val']} | {r['score']} | "
                          f"{short(builtin.score)} | {bound} | {r.get('proven', '-')} | "
                          f"{r['note']} |", flush=True)
                else:
                    print(f"{name:<9} {engine:<7} {mode:<8} {r['solved']:>7} "
                          f"{r['seconds']:7.1f} CPU {r['cpu']} VAL {r['val']:>5}  "
                          f"{r['score']} | "
                          f"{short(builtin.score)} | {r['note']}", flush=True)
    print("score tiers: " + ", ".join(DEFAULT.tier_names()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
