"""Where many independent tasks run: a pool of processes on this machine, or a Dask cluster.

A task is ``fn(shared, item)`` with ``fn`` a top-level function (so it pickles by name) and
``shared`` the large read-only input every task needs (an instance, a scenario). ``shared``
goes to each worker once, not with every task: the local pool hands it to each process's
initializer; on Dask it is scattered to every worker (``broadcast=True``) and the tasks get a
reference to it. Results come back as they complete, with the item's index, so the caller can
write each one at once (a sweep keeps what finished when it is interrupted) and order them
afterwards (a Monte-Carlo run gives the same numbers however the tasks were spread).

Dask re-runs the tasks of a worker that dies on the workers left (its scheduler does that, not
this module); each index is still yielded once.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, TypeVar

from sacoplan.errors import InputError

S = TypeVar("S")
T = TypeVar("T")
R = TypeVar("R")

_shared: Any = None  # the local pool's shared input, set once in each worker process


def _init_worker(shared: Any) -> None:
    global _shared
    _shared = shared


def _call_local(fn: Callable[[Any, T], R], item: T) -> R:
    return fn(_shared, item)


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def run_tasks(fn: Callable[[S, T], R], shared: S, items: Iterable[T], *,
              scheduler: str | None = None, workers: int | None = None
              ) -> Iterator[tuple[int, R]]:
    """``(index, fn(shared, item))`` for every item, in the order they complete.

    ``scheduler``: a Dask scheduler address (``tcp://HOST:PORT``); None runs a local pool of
    ``workers`` processes (default: all cores; 1 runs the tasks here, one after the other).
    An exception raised by a task is raised here.
    Closing the generator early (an interrupt) cancels the tasks not yet started.
    """
    items = list(items)
    if not items:
        return iter(())
    if scheduler:
        return _run_dask(fn, shared, items, scheduler)
    workers = workers or default_workers()
    if workers == 1:
        return ((i, fn(shared, item)) for i, item in enumerate(items))
    return _run_local(fn, shared, items, workers)


def _run_local(fn, shared, items: list, workers: int) -> Iterator[tuple[int, Any]]:
    pool = ProcessPoolExecutor(max_workers=min(workers, len(items)), initializer=_init_worker,
                               initargs=(shared,))
    try:
        pending = {pool.submit(_call_local, fn, item): i for i, item in enumerate(items)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                yield pending.pop(fut), fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def connect(scheduler: str, timeout: float = 30.0):
    """A Dask ``Client`` of the cluster at ``scheduler``; an unreachable one is bad input."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a dependency
        raise InputError("--scheduler needs the 'distributed' package") from None
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InputError(f"cannot reach the Dask scheduler: {exc}",
                         where=f"--scheduler {scheduler}") from None


# times a task the cluster cancelled (its worker or the shared input lost, a dropped
# connection) is submitted again before the sweep gives up on it
RESUBMITS = 3


def _run_dask(fn, shared, items: list, scheduler: str) -> Iterator[tuple[int, Any]]:
    from concurrent.futures import CancelledError

    from distributed import as_completed

    client = connect(scheduler)
    futures = []
    try:
        ref = client.scatter(shared, broadcast=True, hash=False)
        futures = [client.submit(fn, ref, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        resubmitted = [0] * len(items)
        completed = as_completed(futures, loop=client.loop)
        for fut in completed:
            i = index[fut.key]
            try:
                result = fut.result()
            except CancelledError:
                # Dask re-runs a task whose worker died, but a task it cancelled (seen once
                # under load after a worker was killed) is gone unless submitted again
                resubmitted[i] += 1
                if resubmitted[i] > RESUBMITS:
                    raise
                if ref.status != "finished":
                    ref = client.scatter(shared, broadcast=True, hash=False)
                again = client.submit(fn, ref, items[i], pure=False)
                index[again.key] = i
                futures.append(again)
                completed.add(again)
                continue
            yield i, result
    finally:
        if futures:
            client.cancel(futures)
        client.close()
