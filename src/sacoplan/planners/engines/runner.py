"""``run_engine``: one engine on one problem, in a child process that is killed hard at the
timeout.

Why a child process: TAMER ignores timeouts, some engines overshoot them, and a crash in a
native engine must not take sacoplan down. The engine's adapter writes its input into a
temporary folder (``write_inputs``: PDDL text, or the pickled UP problem), the child
(``python -m sacoplan.planners.engines.worker``) runs in a session of its own, and at the
deadline its whole process tree is frozen and killed (``proc.kill_tree``), so no engine
binary outlives the call. The plan crosses the process boundary as plan lines
``START: (ACTION ARGS) [DUR]`` in ``result.json`` (times as the engine gave them).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sacoplan.planners.engines import proc
from sacoplan.planners.engines.adapter import JOB_FILE
from sacoplan.planners.engines.factory import ENGINES, adapter_for, unavailable_reason
from sacoplan.planners.engines.problem import EngineProblem, is_horizon
from sacoplan.planners.engines.result import EngineResult, read_result
from sacoplan.planners.engines.spec import EngineSpec
from sacoplan.planners.engines.status import EngineStatus

# time the child gets past the deadline to report its own timeout before it is killed
KILL_GRACE_S = 1.0
POLL_S = 0.05


def run_engine(name: str, problem: EngineProblem, timeout: float, *,
               options: dict | None = None, workdir: Path | None = None,
               until_first_plan: bool = False) -> EngineResult:
    """Run engine ``name`` on ``problem`` (a ``CompiledProblem``, or ``PddlText``); return
    within ``timeout`` + ``KILL_GRACE_S`` seconds whatever the engine does (the time to
    build its input included). Never raises for an engine failure: that is a status.
    ``options`` go to the engine (UP ``params``; LPG ``seed`` and ``quality``), over the
    engine's ``horizon_params`` for a horizon problem.
    ``until_first_plan``: stop the engine as soon as its ``result.json`` holds a plan (an
    anytime engine writes each plan as it finds it) — a stopping condition that does not
    depend on the machine's speed."""
    why = unavailable_reason(name)
    if why is not None:
        status = EngineStatus.ERROR if name not in ENGINES else EngineStatus.UNAVAILABLE
        return EngineResult(name, status, message=why)
    spec = ENGINES[name]
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix=f"sacoplan-{name}-", dir=workdir) as tmp:
        folder = Path(tmp)
        try:
            env = adapter_for(spec.kind).write_inputs(spec, problem, folder)
        except Exception as exc:  # a problem the engine's reading rejects: a status
            return EngineResult(name, EngineStatus.ERROR, seconds=time.monotonic() - t0,
                                message=_first_line(f"{type(exc).__name__}: {exc}"))
        options = {**dict(spec.horizon_params if is_horizon(problem) else ()),
                   **(options or {})}
        return _run_in_child(spec, folder, env, t0, timeout, options, until_first_plan)


def _run_in_child(spec: EngineSpec, folder: Path, engine_env: dict[str, str], t0: float,
                  timeout: float, options: dict, until_first_plan: bool) -> EngineResult:
    deadline = t0 + timeout
    job = {"engine": spec.name, "deadline_in": deadline - time.monotonic(), "options": options}
    (folder / JOB_FILE).write_text(json.dumps(job), encoding="utf-8")
    with open(folder / "stdout.txt", "wb") as out, open(folder / "stderr.txt", "wb") as err:
        child = subprocess.Popen(
            [sys.executable, "-m", "sacoplan.planners.engines.worker", str(folder)],
            stdin=subprocess.DEVNULL, stdout=out, stderr=err, env=_child_environment(
                folder, engine_env), cwd=folder, start_new_session=True)
        stopped = ""  # why the child was killed: "at the 20 s timeout", "at its first plan"
        while child.poll() is None:
            if time.monotonic() > deadline + KILL_GRACE_S:
                stopped = f"at the {timeout:g} s timeout"
            elif until_first_plan and _has_plan(folder):
                stopped = "at its first plan (until_first_plan)"
            if stopped:
                proc.kill_tree(child.pid)
                break
            time.sleep(POLL_S)
        child.wait()
    if not stopped:
        proc.kill_tree(child.pid, include_self=False)  # orphans of an engine, if any
    seconds = time.monotonic() - t0
    outcome = read_result(folder)
    if stopped:
        if outcome is not None and outcome.status == EngineStatus.SOLVED and outcome.plan_lines:
            return EngineResult(spec.name, EngineStatus.SOLVED, outcome.plan_lines, seconds,
                                f"anytime: best plan {stopped}", child.pid)
        return EngineResult(spec.name, EngineStatus.TIMEOUT, seconds=seconds, pid=child.pid,
                            message=f"killed {stopped}")
    if outcome is None:
        tail = _tail(folder / "stderr.txt")
        return EngineResult(spec.name, EngineStatus.ERROR, seconds=seconds, pid=child.pid,
                            message=f"engine process exited {child.returncode} without a "
                            f"result{': ' + tail if tail else ''}")
    return EngineResult(spec.name, outcome.status, outcome.plan_lines, seconds,
                        outcome.message, child.pid)


def _child_environment(folder: Path, engine_env: dict[str, str]) -> dict[str, str]:
    """This process's environment, with what the engine needs, its temporary files (Aries'
    logs) in the run's folder, and this sacoplan first on the path."""
    env = dict(os.environ)
    env.update(engine_env)
    env["TMPDIR"] = str(folder)  # engines' own temp files go away with the folder
    src = str(Path(__file__).resolve().parents[3])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _has_plan(folder: Path) -> bool:
    outcome = read_result(folder)
    return outcome is not None and outcome.status == EngineStatus.SOLVED \
        and bool(outcome.plan_lines)


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0][:400] if text.strip() else "error"


def _tail(path: Path, n: int = 3) -> str:
    try:
        lines = [ln for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return " | ".join(lines[-n:])[:500]
