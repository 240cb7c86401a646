"""Which planning engines sacoplan can run, and ``run_engine``: one engine on one PDDL
domain/problem text, in a child process that is killed hard at the timeout.

Why a child process: TAMER ignores timeouts, some engines overshoot them, and a crash in a
native engine must not take sacoplan down. The child (``python -m sacoplan.planners.worker``)
runs in a session of its own; at the deadline its whole process tree is frozen and killed
(``proc.kill_tree``), so no engine binary outlives the call. The plan crosses the process
boundary as text lines ``START: (ACTION ARGS) [DUR]`` (RULINGS §8 form, times as the engine gave
them), which ``sacoplan.plan.actions.parse_plan`` and the compiler's ``to_plan_actions`` read.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from sacoplan.planners import proc

# result statuses
SOLVED = "solved"
UNSOLVABLE = "unsolvable"
TIMEOUT = "timeout"
ERROR = "error"  # crash, internal error, unreadable output
UNSUPPORTED = "unsupported"  # the engine rejects the problem's features
UNAVAILABLE = "unavailable"  # not installed
STATUSES = (SOLVED, UNSOLVABLE, TIMEOUT, ERROR, UNSUPPORTED, UNAVAILABLE)

# time the child gets past the deadline to report its own timeout before it is killed
KILL_GRACE_S = 1.0


@dataclass(frozen=True)
class EngineSpec:
    """How to run one engine.

    ``kind``: ``up`` — a UP ``OneshotPlanner(name=up_name)`` on the problem read by UP's
    ``PDDLReader``; ``lpg`` — the LPG binary of up-lpg run on our text (``planners/lpg.py``);
    ``command`` — a command-line PDDL planner on PATH (``executables``), through UP's
    ``PDDLPlanner`` interface (``planners/cmdline.py``).
    """

    name: str
    kind: str
    description: str
    module: str | None = None  # Python module that must be importable
    up_name: str | None = None
    executables: tuple[str, ...] = ()
    honours_timeout: bool = True  # documentation: the hard kill is there either way
    # UP engines: read the problem through ``sacoplan.pddl.up.to_up_problem`` with these
    # settings (``{"integer": bool, "metric": bool}``) instead of UP's plain PDDLReader
    up_problem: dict | None = None
    # another engine that gets a window this one finds no plan for (the window's outcome and
    # the solution's label say so)
    second: str | None = None

    def executable(self) -> str | None:
        for exe in self.executables:
            path = shutil.which(exe)
            if path:
                return path
        return None

    def available(self) -> bool:
        if self.module and importlib.util.find_spec(self.module) is None:
            return False
        if self.kind == "lpg":
            from sacoplan.planners.lpg import lpg_binary

            return lpg_binary() is not None
        if self.kind == "command":
            return self.executable() is not None
        return True


ENGINES: dict[str, EngineSpec] = {
    spec.name: spec for spec in (
        # pytamer fails on fluents over types without objects (KeyError segment-seconds):
        # the pruned problem; real fluents and the metric as in the PDDL
        EngineSpec("tamer", "up", "TAMER (up-tamer): temporal forward search; ignores timeouts",
                   module="up_tamer", up_name="tamer", honours_timeout=False,
                   up_problem={"integer": False, "metric": True}),
        # Aries: "Real types are not supported" and only constant action costs (the turn
        # costs are fluents), so integer fluents and no metric (satisficing)
        EngineSpec("aries", "up", "Aries (up-aries): constraint-based temporal planner",
                   module="up_aries", up_name="aries",
                   up_problem={"integer": True, "metric": False}),
        # the same engine optimising the metric: the grounded problem has constant action
        # costs (pddl.ground.ground_costs), and its anytime mode improves on its first plan
        # until the timeout, which it always uses
        EngineSpec("aries-anytime", "up", "Aries optimising the metric (grounded, constant "
                   "action costs; anytime: uses the whole timeout)", module="up_aries",
                   up_name="aries",
                   up_problem={"integer": True, "metric": True, "ground": True,
                               "anytime": True},
                   # the ground problem is now and then harder for Aries' search than the
                   # lifted one (medium-1 window 12: no plan in 20 s once in two runs)
                   second="aries"),
        EngineSpec("lpg", "lpg", "LPG-td (binary of up-lpg): local search, metric-aware",
                   module="up_lpg"),
        # Kairos re-writes the UP problem as PDDL for its own parser, which rejects the
        # rebuilt one (domain.pddl:244: error in durative action); the plain reading parses
        EngineSpec("kairos", "up", "Kairos (up-kairos / kairos-planner): temporal and numeric "
                   "planner, anytime with a metric", module="up_kairos", up_name="kairos"),
        EngineSpec("optic", "command", "OPTIC (optic-clp on PATH), through UP's PDDLPlanner",
                   executables=("optic-clp", "optic")),
        EngineSpec("popf", "command", "POPF (popf on PATH), through UP's PDDLPlanner",
                   executables=("popf", "popf2", "popf3")),
    )
}
# engines the portfolio tries, best first (measured: docs/planners.md)
PORTFOLIO_ORDER = ("aries-anytime", "lpg", "aries", "tamer", "kairos", "optic", "popf")


def engine_names() -> list[str]:
    return list(ENGINES)


def available_engines() -> list[str]:
    """Registered engines that are installed here."""
    return [n for n, s in ENGINES.items() if s.available()]


@dataclass
class EngineResult:
    engine: str
    status: str  # one of STATUSES
    plan_lines: list[str] = field(default_factory=list)
    seconds: float = 0.0  # wall time of the whole call, child start-up included
    message: str = ""
    pid: int | None = None  # the child's pid (tests check it is gone)

    @property
    def solved(self) -> bool:
        return self.status == SOLVED

    def plan_text(self) -> str:
        return "\n".join(self.plan_lines) + ("\n" if self.plan_lines else "")

    def describe(self) -> str:
        text = f"{self.engine}: {self.status} after {self.seconds:.1f} s"
        return f"{text} ({self.message})" if self.message else text


def run_engine(name: str, domain_text: str, problem_text: str, timeout: float,
               *, options: dict | None = None, workdir: Path | None = None,
               up_problem: dict | None = None, end_s: int = 0) -> EngineResult:
    """Run engine ``name`` on the PDDL text; return within ``timeout`` + ``KILL_GRACE_S``
    seconds whatever the engine does. Never raises for an engine failure: that is a status.
    ``up_problem`` overrides the engine's ``EngineSpec.up_problem`` (how UP reads it);
    ``end_s`` is the compiled problem's end (plan time), which ``to_up_problem`` sizes Aries'
    planning horizon from."""
    spec = ENGINES.get(name)
    if spec is None:
        return EngineResult(name, ERROR, message=f"unknown engine {name!r} (known: "
                            f"{', '.join(ENGINES)})")
    if not spec.available():
        what = (f"none of {', '.join(spec.executables)} is on PATH" if spec.kind == "command"
                else f"Python package {spec.module} is not installed")
        return EngineResult(name, UNAVAILABLE, message=what)
    with tempfile.TemporaryDirectory(prefix=f"sacoplan-{name}-", dir=workdir) as tmp:
        up = up_problem if up_problem is not None else spec.up_problem
        if up is not None:
            up = {**up, "end_s": int(end_s)}
        return _run_in_child(spec, Path(tmp), domain_text, problem_text, timeout,
                             options or {}, up)


def _run_in_child(spec: EngineSpec, tmp: Path, domain_text: str, problem_text: str,
                  timeout: float, options: dict, up_problem: dict | None = None
                  ) -> EngineResult:
    (tmp / "domain.pddl").write_text(domain_text, encoding="utf-8")
    (tmp / "problem.pddl").write_text(problem_text, encoding="utf-8")
    t0 = time.monotonic()
    deadline = t0 + timeout
    job = {"engine": spec.name, "deadline_in": timeout, "options": options,
           "up_problem": up_problem}
    (tmp / "job.json").write_text(json.dumps(job), encoding="utf-8")
    env = dict(os.environ)
    env["TMPDIR"] = str(tmp)  # engines' own temp files (Aries' logs) go away with the folder
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with open(tmp / "stdout.txt", "wb") as out, open(tmp / "stderr.txt", "wb") as err:
        child = subprocess.Popen([sys.executable, "-m", "sacoplan.planners.worker", str(tmp)],
                                 stdin=subprocess.DEVNULL, stdout=out, stderr=err, env=env,
                                 cwd=tmp, start_new_session=True)
        killed = False
        while child.poll() is None:
            if time.monotonic() > deadline + KILL_GRACE_S:
                proc.kill_tree(child.pid)
                killed = True
                break
            time.sleep(0.05)
        child.wait()
    if not killed:
        proc.kill_tree(child.pid, include_self=False)  # orphans of an engine, if any
    seconds = time.monotonic() - t0
    result_file = tmp / "result.json"
    if killed:
        best = _read_result(result_file)  # an anytime engine's best plan so far
        if best is not None and best.get("status") == SOLVED and best.get("plan_lines"):
            return EngineResult(spec.name, SOLVED, list(best["plan_lines"]), seconds=seconds,
                                pid=child.pid, message=f"anytime: best plan at the "
                                f"{timeout:g} s timeout")
        return EngineResult(spec.name, TIMEOUT, seconds=seconds, pid=child.pid,
                            message=f"killed at the {timeout:g} s timeout")
    if not result_file.is_file():
        tail = _tail(tmp / "stderr.txt")
        return EngineResult(spec.name, ERROR, seconds=seconds, pid=child.pid,
                            message=f"engine process exited {child.returncode} without a "
                            f"result{': ' + tail if tail else ''}")
    data = json.loads(result_file.read_text(encoding="utf-8"))
    return EngineResult(spec.name, data["status"], list(data.get("plan_lines", [])),
                        seconds=seconds, message=data.get("message", ""), pid=child.pid)


def _read_result(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _tail(path: Path, n: int = 3) -> str:
    try:
        lines = [ln for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return " | ".join(lines[-n:])[:500]
