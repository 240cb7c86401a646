"""What the UP engine adapters share: the problem is built as a UP ``Problem`` in the parent
and pickled to ``WORKDIR/problem.pkl``; the worker unpickles it, runs the engine in the
problem's own UP environment and returns the plan as plan lines.

Why in the parent: the compiler's object problem is the engine's input, not text written,
parsed back and rebuilt in each child (issue 9, item 4); a problem the compiler cannot turn
into a UP problem is reported before any engine process starts.
"""

from __future__ import annotations

import copyreg
import os
import pickle
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

from sacoplan.planners.engines.adapter import EngineAdapter
from sacoplan.planners.engines.planlines import PlanLine
from sacoplan.planners.engines.problem import is_horizon, is_window

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem
    from sacoplan.planners.engines.spec import EngineSpec

PICKLE_FILE = "problem.pkl"
GROUND_FILE = "ground"  # present: the worker grounds the problem (``UpReading``)
GUIDE_FILE = "guide"  # present: the engine's search gets ``pddl.guide``'s heuristic

# the parent builds problems for several engines at once (the portfolio's threads) and must
# not keep one problem's environment values for the next (``to_up_problem`` once set them in
# its own process, which left the first problem's Aries horizon for every later one), so it
# builds under this lock and puts os.environ back
_ENVIRON_LOCK = threading.Lock()


def build_up_problem(spec: EngineSpec, problem: EngineProblem) -> tuple[object, dict[str, str]]:
    """``spec``'s UP problem for ``problem`` and the environment variables its engine process
    needs (``engine_env``; a value the user set in the environment wins)."""
    from sacoplan.planners import compiler

    with _ENVIRON_LOCK:
        saved = dict(os.environ)
        try:
            window, horizon = is_window(problem), is_horizon(problem)
            reading = spec.reading_for(horizon)
            if reading is None:
                from unified_planning.io import PDDLReader

                pb = PDDLReader().parse_problem_string(problem.domain_text,
                                                       problem.problem_text)
                env: dict[str, str] = {}
            else:
                pb = compiler.to_up_problem(problem, integer=reading.integer,
                                            metric=reading.metric,
                                            closed_end=reading.closed_end)
                if reading.narrow and window:
                    compiler.narrow_window(pb)
                if reading.quiet_horizon and horizon:
                    compiler.quiet_horizon(pb)
                env = {k: saved.get(k, v) for k, v in compiler.engine_env(problem).items()}
        finally:  # key by key: another thread may be copying os.environ
            for k in [k for k in os.environ if k not in saved]:
                del os.environ[k]
            for k, v in saved.items():
                if os.environ.get(k) != v:
                    os.environ[k] = v
    return pb, env


def _up_bool() -> object:
    from unified_planning.model.types import BOOL

    return BOOL


def _up_time() -> object:
    from unified_planning.model.types import TIME

    return TIME


def dump_up_problem(pb: object, path: Path) -> None:
    """Pickle a UP problem so that it is well-formed where it is unpickled.

    Why not plain ``pickle.dump``: UP compares types by identity, and its type checker
    compares with the module singletons ``types.BOOL`` and ``types.TIME``; an unpickled
    problem would hold copies of them, and the first expression built on it (the simplifier's
    ``Not``, when ``problem.kind`` is computed) fails with "The expression '(not …)' is not
    well-formed". The two singletons are pickled as a call that returns the unpickling
    process's own."""
    from unified_planning.model import types

    with open(path, "wb") as f:
        pickler = pickle.Pickler(f, protocol=pickle.HIGHEST_PROTOCOL)
        pickler.dispatch_table = {**copyreg.dispatch_table,
                                  type(types.BOOL): lambda _: (_up_bool, ()),
                                  type(types.TIME): lambda _: (_up_time, ())}
        pickler.dump(pb)


def load_up_problem(spec: EngineSpec, workdir: Path) -> object:
    """Worker side: the pickled problem, its UP environment made ready for ``spec``'s engine
    (credits off; the engine registered when UP does not know it by itself)."""
    import importlib

    with open(workdir / PICKLE_FILE, "rb") as f:
        pb = pickle.load(f)
    env = pb.environment
    env.credits_stream = None
    if spec.up_register:
        importlib.import_module(spec.up_register).register(env)
    return pb


def up_plan_lines(plan: object) -> list[str]:
    """Plan lines of a UP ``TimeTriggeredPlan`` (or ``SequentialPlan``: one action a time
    step, duration 0)."""
    lines = []
    if hasattr(plan, "timed_actions"):
        for start, ai, dur in plan.timed_actions:  # type: ignore[attr-defined]
            args = tuple(str(p) for p in ai.actual_parameters)
            lines.append(PlanLine(start, ai.action.name, args, dur or 0).text())
    else:
        for i, ai in enumerate(plan.actions):  # type: ignore[attr-defined]
            args = tuple(str(p) for p in ai.actual_parameters)
            lines.append(PlanLine(i, ai.action.name, args).text())
    return lines


def up_message(res: object, solved: bool) -> str:
    """A UP result's status name, with the engine's last log message when it has no plan."""
    msgs = [str(m.message).strip() for m in (res.log_messages or [])  # type: ignore[attr-defined]
            if str(m.message).strip()]
    name = res.status.name  # type: ignore[attr-defined]
    return name + (f": {msgs[-1][:300]}" if msgs and not solved else "")


class UpAdapter(EngineAdapter):
    """A UP engine: the problem pickled by the parent."""

    def write_inputs(self, spec: EngineSpec, problem: EngineProblem, workdir: Path
                     ) -> dict[str, str]:
        """Pickle the UP problem for the worker, so that the worker need not build it."""
        pb, env = build_up_problem(spec, problem)
        dump_up_problem(pb, workdir / PICKLE_FILE)
        horizon = is_horizon(problem)
        reading = spec.reading_for(horizon)
        if reading is not None and (reading.ground or (reading.ground_horizon and horizon)):
            (workdir / GROUND_FILE).write_text("", encoding="utf-8")
        if reading is not None and reading.guide and not horizon:
            (workdir / GUIDE_FILE).write_text("", encoding="utf-8")
        return env

    def guide(self, workdir: Path, pb: object) -> object:
        """Worker side: the heuristic for the engine's search when the parent asked for it
        (``GUIDE_FILE``), else None."""
        if not (workdir / GUIDE_FILE).exists():
            return None
        from sacoplan.planners import compiler

        return compiler.window_guide(pb)

    def problem_and_time(self, spec: EngineSpec, workdir: Path, seconds: float,
                         margin: float) -> tuple[object, object, float]:
        """``problem_for_engine`` and the seconds left for the engine once it is loaded (and
        grounded), ``margin`` kept back for the worker to write its result."""
        t_end = time.monotonic() + seconds
        pb, back = self.problem_for_engine(spec, workdir)
        return pb, back, max(0.5, t_end - time.monotonic() - margin)

    def problem_for_engine(self, spec: EngineSpec, workdir: Path) -> tuple[object, object]:
        """Worker side: the problem the engine solves and the map of its action instances
        back to the pickled problem's (None when it is that problem): grounded with constant
        action costs when the parent asked for it (``GROUND_FILE``)."""
        pb = load_up_problem(spec, workdir)
        if (workdir / GROUND_FILE).exists():
            from sacoplan.planners import compiler

            return compiler.ground_costs(pb)
        return pb, None
