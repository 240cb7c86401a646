"""The child process of ``run_engine``: ``python -m sacoplan.planners.worker WORKDIR``.

Reads ``WORKDIR/job.json`` (engine, seconds left, options) and the domain/problem files, runs
the engine in this process and writes ``WORKDIR/result.json`` (status, plan lines, message).
The parent kills this process (and whatever it spawned) at the deadline, so nothing here needs
to trust an engine's own timeout. Kept free of sacoplan's heavier imports so it starts fast.
"""

from __future__ import annotations

import io
import json
import os
import sys
import time
import traceback
import warnings
from contextlib import redirect_stdout
from fractions import Fraction
from pathlib import Path


def number(x) -> str:
    """A time or duration as a plan-file number: exact when it is a short decimal."""
    f = Fraction(x)
    if f.denominator == 1:
        return str(f.numerator)
    return repr(float(f))


def up_plan_lines(plan) -> list[str]:
    """``START: (action args) [DUR]`` lines of a UP TimeTriggeredPlan (or SequentialPlan)."""
    lines = []
    if hasattr(plan, "timed_actions"):
        for start, ai, dur in plan.timed_actions:
            args = " ".join(str(p) for p in ai.actual_parameters)
            body = f"{ai.action.name} {args}".strip()
            lines.append(f"{number(start)}: ({body}) [{number(dur or 0)}]")
    else:
        for i, ai in enumerate(plan.actions):
            args = " ".join(str(p) for p in ai.actual_parameters)
            lines.append(f"{i}: ({ai.action.name} {args}) [0]".replace(" )", ")"))
    return lines


def _status_of(up_status) -> str:
    name = getattr(up_status, "name", str(up_status))
    if name.startswith("SOLVED") or name == "INTERMEDIATE":
        return "solved"
    if name.startswith("UNSOLVABLE"):
        return "unsolvable"
    if name == "TIMEOUT":
        return "timeout"
    if name == "UNSUPPORTED_PROBLEM":
        return "unsupported"
    return "error"


def run_up(engine: str, up_name: str, domain: Path, problem: Path, seconds: float,
           options: dict, up_problem: dict | None = None) -> dict:
    """One UP engine on the problem files. ``up_problem`` (``{"integer": .., "metric": ..}``)
    asks for ``sacoplan.pddl.up.to_up_problem``'s rebuilt problem instead of the plain
    ``PDDLReader`` one; ``"ground": True`` grounds it with constant action costs
    (``pddl.ground.ground_costs``), ``"anytime": True`` keeps the engine's plans coming until the
    time is up and returns the last (best) one."""
    t_end = time.monotonic() + seconds
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    env = get_environment()
    env.credits_stream = None
    if engine == "kairos":
        import up_kairos

        up_kairos.register(env)
    if up_problem is not None:
        # the compiler's rebuilt problem (integer fluents, metric on or off, dead actions
        # pruned): what Aries needs ("Real types are not supported", constant action costs)
        from types import SimpleNamespace

        from sacoplan.pddl.up import to_up_problem

        compiled = SimpleNamespace(domain_text=domain.read_text(encoding="utf-8"),
                                   problem_text=problem.read_text(encoding="utf-8"),
                                   end_s=int(up_problem.get("end_s", 0)))
        pb = to_up_problem(compiled, integer=bool(up_problem.get("integer", True)),
                           metric=bool(up_problem.get("metric", True)))
        env = pb.environment
        env.credits_stream = None
        if engine == "kairos":
            import up_kairos

            up_kairos.register(env)
    else:
        pb = PDDLReader(env).parse_problem(str(domain), str(problem))
    back = None
    if up_problem is not None and up_problem.get("ground"):
        from sacoplan.pddl.ground import ground_costs

        pb, back = ground_costs(pb)
    left = max(0.5, t_end - time.monotonic() - 0.3)  # reading and grounding took some
    if up_problem is not None and up_problem.get("anytime"):
        res = _anytime(up_name, pb, left, options, back, domain.parent)
    else:
        with OneshotPlanner(name=up_name, params=options or None) as planner:
            planner.skip_checks = True  # engines under-declare TILs (UP #670); we validate
            res = planner.solve(pb, timeout=left)
    plan = res.plan
    if plan is not None and back is not None:
        plan = plan.replace_action_instances(back)
    status = _status_of(res.status)
    lines = up_plan_lines(plan) if plan is not None else []
    if lines:
        status = "solved"
    msgs = [m.message.strip() for m in (res.log_messages or []) if str(m.message).strip()]
    message = f"{res.status.name}" + (f": {msgs[-1][:300]}" if msgs and not lines else "")
    return {"status": status, "plan_lines": lines, "message": message}


QUIET_S = 5.0  # an anytime engine that has not improved its plan for this long is stopped


def _anytime(up_name: str, pb, left: float, options: dict, back, workdir: Path):  # noqa: ANN001,ANN202
    """An anytime engine's plans until ``left`` seconds are over, or until it has found no
    better plan for ``QUIET_S`` seconds (Aries improves within a second or two of its first
    plan, then searches on until the timeout without proving optimality). Each better plan is
    written to ``result.json`` as it comes, so the plan found so far survives the hard kill
    at the timeout (``engines._run_in_child`` reads it). Returns the last result."""
    import threading

    from unified_planning.engines import PlanGenerationResult, PlanGenerationResultStatus
    from unified_planning.shortcuts import AnytimePlanner

    state = {"best": None, "last": None, "at": time.monotonic()}
    done = threading.Event()

    def consume() -> None:
        try:
            with AnytimePlanner(name=up_name, params=options or None) as planner:
                planner.skip_checks = True
                for res in planner.get_solutions(pb, timeout=left):
                    state["last"] = res
                    if res.plan is not None:
                        plan = res.plan.replace_action_instances(back) if back else res.plan
                        write_result(workdir, {"status": "solved",
                                               "plan_lines": up_plan_lines(plan),
                                               "message": "anytime: best plan so far"})
                        state["best"], state["at"] = res, time.monotonic()
        finally:
            done.set()

    threading.Thread(target=consume, daemon=True).start()
    t_end = time.monotonic() + left
    while not done.wait(0.1):
        now = time.monotonic()
        if now > t_end or (state["best"] is not None and now - state["at"] > QUIET_S):
            break
    best = state["best"] or state["last"]
    if best is None:
        best = PlanGenerationResult(PlanGenerationResultStatus.TIMEOUT, None, up_name)
    return best


def write_result(workdir: Path, result: dict) -> None:
    tmp = workdir / "result.json.part"
    tmp.write_text(json.dumps(result), encoding="utf-8")
    os.replace(tmp, workdir / "result.json")


def run_job(workdir: Path) -> dict:
    job = json.loads((workdir / "job.json").read_text(encoding="utf-8"))
    engine = job["engine"]
    seconds = float(job["deadline_in"]) - (time.monotonic() - _T0)
    domain, problem = workdir / "domain.pddl", workdir / "problem.pddl"
    from sacoplan.planners.engines import ENGINES

    spec = ENGINES[engine]
    if spec.kind == "lpg":
        from sacoplan.planners.lpg import run_lpg

        out = run_lpg(domain, problem, workdir, seconds,
                      quality=bool(job["options"].get("quality")),
                      seed=job["options"].get("seed"))
        return {"status": out.status, "plan_lines": out.plan_lines, "message": out.message}
    if spec.kind == "command":
        from sacoplan.planners.cmdline import run_command_planner

        return run_command_planner(spec, domain, problem, seconds)
    return run_up(engine, spec.up_name or engine, domain, problem, seconds, job["options"],
                  job.get("up_problem"))


_T0 = time.monotonic()


def _die_with_parent() -> None:
    """Linux: SIGKILL this worker when sacoplan dies, so an engine that ignores timeouts
    (TAMER) cannot outlive a killed or interrupted sacoplan."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGKILL))  # PDEATHSIG
    except (OSError, AttributeError):
        pass


def main(argv: list[str]) -> int:
    _die_with_parent()
    workdir = Path(argv[1])
    warnings.simplefilter("ignore")
    chatter = io.StringIO()  # engines print to stdout; keep it for the log only
    try:
        with redirect_stdout(chatter):
            result = run_job(workdir)
    except Exception as exc:  # an engine's crash is a status for the parent, not a traceback
        msg = f"{type(exc).__name__}: {exc}".strip()
        result = {"status": "error", "plan_lines": [], "message": msg.splitlines()[0][:400]
                  if msg else type(exc).__name__}
        (workdir / "traceback.txt").write_text(traceback.format_exc(), encoding="utf-8")
    (workdir / "engine-output.txt").write_text(chatter.getvalue(), encoding="utf-8")
    write_result(workdir, result)
    # no engine binary outlives the worker
    from sacoplan.planners.proc import kill_tree

    kill_tree(os.getpid(), include_self=False)
    return 0


if __name__ == "__main__":
    code = main(sys.argv)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)  # an anytime engine's thread may still be inside its gRPC call
