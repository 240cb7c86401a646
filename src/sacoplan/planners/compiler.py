"""Everything planners/ takes from the PDDL compiler (``sacoplan.pddl``), in one place.

Why: the compiled model is being redesigned (issue 9); the planners depend on it through the
names below only — its functions, imported when called (so that the engine worker stays light
and tests can stand in for the compiler by naming another module in ``PDDL_API``), and the
names of the bookkeeping actions
the window chain reads from an engine's plan.
"""

from __future__ import annotations

import importlib
from typing import Any

from sacoplan.model.joints import SIDE_JOINTS

PDDL_API = "sacoplan.pddl"  # the module the compile functions below come from


def _pddl() -> Any:
    return importlib.import_module(PDDL_API)

# Bookkeeping actions of the PDDL model that carry meaning for the chain (planners/convert.py):
# ``(sc-track JOINT FROM)`` starts an autotrack that may run on past its window (an open
# track); ``(sc-untrack JOINT TO)`` ends the autotrack carried into a window. Every action with
# the prefix is bookkeeping, which plan files do not carry.
TRACK_ACTION = "sc-track"
UNTRACK_ACTION = "sc-untrack"


def build_model(inst: Any, prefs: Any, k: int, plans: Any = None) -> Any:
    """``pddl.build_model``, imported on first use."""
    return _pddl().build_model(inst, prefs, k, plans=plans)


def compile_window(inst: Any, index: int, start: dict, prefs: Any, k: int, *, model: Any
                   ) -> Any:
    """``pddl.compile_window``, imported on first use."""
    return _pddl().compile_window(inst, index, start, prefs, k, model=model)


def compile_horizon(inst: Any, prefs: Any, k: int, plans: Any = None) -> Any:
    """``pddl.compile_horizon``, imported on first use."""
    return _pddl().compile_horizon(inst, prefs, k=k, plans=plans)


def to_plan_actions(problem: Any, timed: list[tuple]) -> list:
    """``(start, name, args, duration)`` tuples of an engine's plan (times in whole seconds)
    as plan-file actions on the horizon's clock (bookkeeping dropped, ``sc-untrack`` turned
    into the carried autotrack it ends)."""
    return list(_pddl().to_plan_actions(problem, timed))


def whole_seconds(x: Any) -> int:
    """An engine time as the model reads it in whole seconds (``pddl.mapping``)."""
    from sacoplan.pddl.mapping import whole_seconds

    return whole_seconds(x)


def track_start(problem: Any, start: Any) -> int:
    """The horizon-clock start of the autotrack an ``sc-track`` at plan time ``start``
    begins."""
    return _pddl().track_start(problem, start)


def to_up_problem(problem: Any, *, integer: bool, metric: bool, closed_end: bool = False
                  ) -> Any:
    """``pddl.up.to_up_problem``, imported on first use."""
    from sacoplan.pddl.up import to_up_problem

    return to_up_problem(problem, integer=integer, metric=metric, closed_end=closed_end)


def narrow_window(pb: Any) -> Any:
    """``pddl.narrow.narrow_window`` on an engine's copy of a window problem (in place);
    what it took away."""
    from sacoplan.pddl.narrow import narrow_window

    return narrow_window(pb)


def quiet_horizon(pb: Any) -> int:
    """``pddl.narrow.quiet_horizon`` on an engine's copy of a horizon problem (in place);
    how many timed literals it took away."""
    from sacoplan.pddl.narrow import quiet_horizon

    return quiet_horizon(pb)


def window_guide(pb: Any) -> Any:
    """``pddl.guide.window_guide``: the search heuristic for an engine's copy of a window
    problem."""
    from sacoplan.pddl.guide import window_guide

    return window_guide(pb)


def engine_env(problem: Any) -> dict[str, str]:
    """Environment variables an engine process needs for ``problem`` (Aries' planning
    horizon)."""
    from sacoplan.pddl.up import engine_env

    return engine_env(problem)


def ground_costs(pb: Any) -> tuple[Any, Any]:
    """``pddl.ground.ground_costs``, imported on first use."""
    from sacoplan.pddl.ground import ground_costs

    return ground_costs(pb)


def side_joints() -> dict[str, tuple[str, ...]]:
    """Each side's joints, SARJ first, then its BGAs (the model's candidate sides)."""
    return SIDE_JOINTS


def histories(actions: list, initial_state: Any) -> dict:
    """Each joint's history under ``actions`` (``pddl.plans.histories``)."""
    from sacoplan.pddl.plans import histories

    return histories(actions, initial_state)


def lock_runs(states: list[dict], required: list[dict], hist: dict, starts: list[int]) -> Any:
    """``pddl.plans.lock_runs``, imported on first use."""
    from sacoplan.pddl.plans import lock_runs

    return lock_runs(states, required, hist, starts)


def joint_starts_at(hist: dict, runs: Any, required: list[dict], ci: int, t: int) -> dict:
    """``pddl.plans.joint_starts_at``, imported on first use."""
    from sacoplan.pddl.plans import joint_starts_at

    return joint_starts_at(hist, runs, required, ci, t)
