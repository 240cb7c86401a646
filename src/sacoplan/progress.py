"""Progress bars for long loads, shown only on a terminal so logs and pipes stay clean."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


@contextmanager
def table_progress(label: str, enabled: bool | None = None
                   ) -> Iterator[Callable[[int, int], Callable[[int], None]]]:
    """Yields a ``progress(total, done)`` factory for ``load_instance``."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield lambda total, done: (lambda n: None)
        return
    bar = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   transient=True, console=None)
    with bar:
        def factory(total: int, done: int) -> Callable[[int], None]:
            task = bar.add_task(label, total=total, completed=done)
            return lambda n: bar.advance(task, n)

        yield factory


@contextmanager
def task_progress(label: str, total: int, done: int = 0, enabled: bool | None = None
                  ) -> Iterator[Callable[[], None]]:
    """Yields an ``advance()`` for a run of ``total`` tasks (``done`` already finished), with
    the estimated time left."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield lambda: None
        return
    bar = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ETA"), TimeRemainingColumn(), console=Console(stderr=True))
    with bar:
        task = bar.add_task(label, total=total, completed=done)
        yield lambda: bar.advance(task, 1)
