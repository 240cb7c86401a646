"""What the UP engine adapters share: the engines' reading of the problem is built as a UP
``Problem`` in the parent and pickled to ``WORKDIR/problem.pkl`` with the engine's
``Reading``; the worker unpickles it, applies the reading's transforms (``profiles``), runs the
engine in the problem's own UP environment, maps the plan back through the transforms and
returns it as plan lines.

Why the reading in the parent: the compiler's object problem is the engine's input, not text
written, parsed back and rebuilt in each child (issue 9, item 4); a problem the compiler
cannot turn into a UP problem is reported before any engine process starts. Why the
transforms in the worker: a transform's map-back works on the action objects of the problem
it made, which exist only where it ran, and the grounding ran there before this layout (its
problem has an action per grounding; how much more it would cost to pickle is not measured).
"""

from __future__ import annotations

import copyreg
import os
import pickle
import threading
import time
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

from sacoplan.planners.engines.adapter import EngineAdapter
from sacoplan.planners.engines.planlines import PlanLine

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem
    from sacoplan.planners.engines.spec import EngineSpec, Reading

PICKLE_FILE = "problem.pkl"  # (the UP problem, its ``Reading`` or None)

# the parent builds problems for several engines at once (the portfolio's threads) and must
# not keep one problem's environment values for the next (``to_up_problem`` once set them in
# its own process, which left the first problem's Aries horizon for every later one), so it
# builds under this lock and puts os.environ back
_ENVIRON_LOCK = threading.Lock()


def build_up_problem(spec: EngineSpec, problem: EngineProblem) -> tuple[object, dict[str, str]]:
    """The engines' reading of ``problem`` for ``spec`` (``profiles.reading``; UP's
    ``PDDLReader`` of the text when ``spec`` has no reading for it) and the environment
    variables its engine process needs (``EngineSpec.environment``; a value the user set in
    the environment wins)."""
    with _ENVIRON_LOCK:
        saved = dict(os.environ)
        try:
            reading = spec.reading_for(problem)
            if reading is None:
                from unified_planning.io import PDDLReader

                pb = PDDLReader().parse_problem_string(problem.domain_text,
                                                       problem.problem_text)
            else:
                from sacoplan.planners.engines.profiles.reading import to_up_problem

                pb = to_up_problem(problem, metric=reading.metric)  # type: ignore[arg-type]
            wanted = spec.environment(problem) if spec.environment else {}
            env = {k: saved.get(k, v) for k, v in wanted.items()}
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


def load_up_problem(spec: EngineSpec, workdir: Path) -> tuple[object, Reading | None]:
    """Worker side: the pickled problem and its reading, the problem's UP environment made
    ready for ``spec``'s engine (credits off; the engine registered when UP does not know it
    by itself)."""
    import importlib

    with open(workdir / PICKLE_FILE, "rb") as f:
        pb, reading = pickle.load(f)
    env = pb.environment
    env.credits_stream = None
    if spec.up_register:
        importlib.import_module(spec.up_register).register(env)
    return pb, reading


@dataclass(frozen=True)
class EngineInput:
    """Worker side: the problem the engine solves (after the reading's transforms), the
    transforms' results to map its plan back through, and the search heuristic (None: the
    engine's own)."""

    problem: object
    results: tuple = ()
    heuristic: object = None

    def plan_back(self, plan: object) -> object:
        """The engine's plan as a plan of the pickled problem."""
        if not self.results:
            return plan
        from sacoplan.planners.engines.profiles.transform import map_plan_back

        return map_plan_back(plan, self.results)


def up_plan_lines(plan: object) -> list[str]:
    """Plan lines of a UP ``TimeTriggeredPlan`` (or ``SequentialPlan``: one action a time
    step, duration 0)."""
    lines = []
    if hasattr(plan, "timed_actions"):
        for start, ai, dur in plan.timed_actions:
            args = tuple(str(p) for p in ai.actual_parameters)
            lines.append(PlanLine(Fraction(start), ai.action.name, args,
                                  Fraction(dur or 0)).text())
    else:
        for i, ai in enumerate(plan.actions):  # type: ignore[attr-defined]
            args = tuple(str(p) for p in ai.actual_parameters)
            lines.append(PlanLine(Fraction(i), ai.action.name, args).text())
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
        """Pickle the UP problem and its reading for the worker, so that the worker need not
        build it."""
        pb, env = build_up_problem(spec, problem)
        dump_up_problem((pb, spec.reading_for(problem)), workdir / PICKLE_FILE)
        return env

    def input_and_time(self, spec: EngineSpec, workdir: Path, seconds: float,
                       margin: float) -> tuple[EngineInput, float]:
        """``engine_input`` and the seconds left for the engine once it is loaded (and
        transformed), ``margin`` kept back for the worker to write its result."""
        t_end = time.monotonic() + seconds
        given = self.engine_input(spec, workdir)
        return given, max(0.5, t_end - time.monotonic() - margin)

    def engine_input(self, spec: EngineSpec, workdir: Path) -> EngineInput:
        """Worker side: the pickled problem through its reading's transforms, and the
        reading's search heuristic for the problem they give."""
        pb, reading = load_up_problem(spec, workdir)
        if reading is None:
            return EngineInput(pb)
        from sacoplan.planners.engines.profiles.transform import apply_transforms

        pb, results = apply_transforms(reading.transforms, pb)
        heuristic = reading.guide.heuristic(pb) if reading.guide is not None else None
        return EngineInput(pb, tuple(results), heuristic)
