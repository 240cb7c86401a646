"""Pausing Python's cyclic garbage collector around work that makes millions of short-lived,
cycle-free objects (the solver's search, the validator's judging).

Why: a full collection walks every tracked object still alive, and a library caller that
validates after solving holds the solver's results too. At 52 weeks such passes were up to two
thirds of a validation's time (0.33 s of CPU with the collector off, 0.32-1.05 s with it on;
run J in docs/scale.md). Neither stage makes reference cycles, so reference counting frees their
garbage as before; a cycle made by mistake would only wait for the next pass after the block.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def collector_paused() -> Iterator[None]:
    """The cyclic collector off for the block, back on after it only if it was on before
    (so nested pauses and callers that manage it themselves are left as they were)."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()
