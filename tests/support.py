"""Shared test helpers: bundled instances read as a user's files (imported as ``support``;
``conftest`` names collide between test folders)."""

from __future__ import annotations

import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INSTANCES = ROOT / "instances"
BUNDLED = ["easy-1", "easy-2", "medium-1", "medium-2", "hard-1"]
SMALL = ["easy-1", "easy-2", "medium-1", "medium-2"]
# the generator's writers, to craft deliberately broken inputs (the parsers never import them)
if str(ROOT / "tools") not in sys.path:
    sys.path.insert(0, str(ROOT / "tools"))

_loaded: dict[str, object] = {}


def load(name: str):
    """A bundled instance, loaded once per test session."""
    from sacoplan.instance import load_instance

    if name not in _loaded:
        _loaded[name] = load_instance(INSTANCES / name)
    return _loaded[name]


def damaged_entries(good: bytes, marker: bytes, replacement: int, seed: int):
    """(kind, blob): a sealed cache entry damaged four ways — one content byte changed in place
    (the byte after ``marker``, the checksum left as it was), cut in half, random bytes of the
    same length, empty — for the tests that every cache rejects each of them."""
    rng = random.Random(seed)
    flip = bytearray(good)
    flip[good.index(marker, 30) + 1] = replacement
    yield "flip", bytes(flip)
    yield "truncate", good[:len(good) // 2]
    yield "garbage", rng.randbytes(len(good))
    yield "empty", b""
