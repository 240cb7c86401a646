"""Shared fixtures: bundled instances read as a user's files, and a private table cache."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
INSTANCES = ROOT / "instances"
BUNDLED = ["easy-1", "easy-2", "medium-1", "medium-2", "hard-1"]
SMALL = ["easy-1", "easy-2", "medium-1", "medium-2"]
# the generator's writers, to craft deliberately broken inputs (the parsers never import them)
sys.path.insert(0, str(ROOT / "tools"))


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Tests never share the user's cache; one cache per test session keeps them fast."""
    cache = tmp_path_factory.getbasetemp() / "table-cache"
    monkeypatch.setenv("SACOPLAN_CACHE_DIR", str(cache))


_loaded: dict[str, object] = {}


def load(name: str):
    """A bundled instance, loaded once per test session."""
    from sacoplan.model.instance import load_instance

    if name not in _loaded:
        _loaded[name] = load_instance(INSTANCES / name)
    return _loaded[name]
