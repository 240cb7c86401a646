"""The portfolio: several engines on one instance in parallel, the best valid plan by score
wins."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.planners.engines.factory import PORTFOLIO_ORDER, available_engines
from sacoplan.planners.progress import Progress, quiet
from sacoplan.planners.run import plan_external
from sacoplan.planners.solution import ExternalSolution
from sacoplan.rules.preferences import DEFAULT, Preferences


def portfolio_engines(requested: list[str] | None = None) -> list[str]:
    """The engines a portfolio runs: those requested, else every installed one, best first."""
    have = available_engines()
    names = requested or [n for n in PORTFOLIO_ORDER if n in have]
    return [n for n in names if n in have]


def plan_portfolio(inst: Instance, prefs: Preferences = DEFAULT, *,
                   engines: list[str] | None = None, jobs: int = 2,
                   progress: Progress = quiet, **kwargs) -> ExternalSolution:
    """Run several engines in parallel (``jobs`` at a time, each in its own processes); the
    best valid plan by score wins. ``kwargs`` go to ``plan_external``. PlanningError lists
    each engine's failure when none has one."""
    names = portfolio_engines(engines)
    if not names:
        raise PlanningError("portfolio: no planning engine is installed")
    progress(f"portfolio: {', '.join(names)} ({jobs} at a time)")

    def one(name: str) -> ExternalSolution | str:
        try:
            sol = plan_external(inst, name, prefs, progress=progress, **kwargs)
        except PlanningError as exc:
            return f"{name}: {str(exc).splitlines()[0]}"
        progress(f"portfolio: {name} has a valid plan, score {list(sol.score)}")
        return sol

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        results = list(pool.map(one, names))
    good = [r for r in results if isinstance(r, ExternalSolution)]
    if not good:
        raise PlanningError("portfolio: no engine found a valid plan; nothing written:\n"
                            + "\n".join(f"  {r}" for r in results))
    best = min(good, key=lambda s: (s.score, s.seconds))
    return replace(best, engine=f"portfolio:{best.engine}")
