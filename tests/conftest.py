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
