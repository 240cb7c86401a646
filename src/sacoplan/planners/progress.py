"""Progress messages of a planning run: which window and engine run, and how each ended."""

from __future__ import annotations

import sys
from collections.abc import Callable

Progress = Callable[[str], None]


def stderr_progress(message: str) -> None:
    """Progress messages on standard error, so that standard output stays the result."""
    print(message, file=sys.stderr, flush=True)


def quiet(message: str) -> None:
    """No progress messages (tests, library use)."""
    pass
