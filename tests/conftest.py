"""Fixtures for the whole suite: a private table cache per test session."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(_HERE))  # ``import support``
sys.path.insert(0, str(_HERE.parent / "tools"))  # the generator's writers (``sacogen``)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Tests never share the user's cache; one cache per test session keeps them fast."""
    cache = tmp_path_factory.getbasetemp() / "table-cache"
    monkeypatch.setenv("SACOPLAN_CACHE_DIR", str(cache))


# --- markers (pyproject.toml): engine, cluster, browser, slow; `make quick` runs "not slow" ---

_ENGINE_CALLS = ("run_engine(", "plan_external(", "plan_portfolio(", "solve_problem(",
                 "solve_in_window(", '"--planner"', '"--planner-cmd"', "engines.worker",
                 "adapter.solve(")
_ENGINE_MODULES = {"test_pddl_peers.py", "test_planners_cli.py"}
# modules whose tests take seconds each on two shared cores (pytest --durations: brute
# forces, every bundled table or instance, worker pools, multi-process writers), beside what
# runs an engine, a cluster or a browser; every test of hard-1, and single tests measured so
_SLOW_MODULES = {"test_compiled_plans.py", "test_fuzz.py", "test_scale.py", "test_exact.py",
                 "test_split.py", "test_hostile.py", "test_narrow.py", "test_sweep.py",
                 "test_optimize.py", "test_lookahead.py", "test_cache_integrity.py",
                 "test_output_set.py", "test_replan.py", "test_oracle.py",
                 "test_propagation.py", "test_png_palette.py", "test_quiet_horizon.py"}


_SLOW_TESTS = {"test_whole_horizon_strictly_better_than_greedy_somewhere",
               "test_debug_flag_shows_the_traceback", "test_simulate_small",
               "test_pickled_up_problem_is_well_formed_in_a_fresh_process"}


def _calls_an_engine(item: pytest.Item) -> bool:
    import inspect

    try:
        source = inspect.getsource(item.function)  # type: ignore[attr-defined]
    except (OSError, TypeError, AttributeError):
        return False
    return any(call in source for call in _ENGINE_CALLS)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark each test by what it needs, read off the test itself: a test that starts a
    planning engine (it calls one), a Dask cluster (it takes the ``cluster`` fixture) or a
    browser (marked ``browser``) is also ``slow``, as are the modules measured slow."""
    for item in items:
        if item.path.name in _ENGINE_MODULES or _calls_an_engine(item):
            item.add_marker(pytest.mark.engine)
        if "cluster" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.cluster)
        if (item.get_closest_marker("engine") or item.get_closest_marker("cluster")
                or item.get_closest_marker("browser") or item.path.name in _SLOW_MODULES
                or "hard" in item.name or item.name in _SLOW_TESTS):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium for a module's browser tests (``offline_page.launched``)."""
    from offline_page import launched

    yield from launched()
