"""Load and reduce every table the header file names, in parallel, through the cache.

OpenCV's decoder and numpy release the GIL, so a small thread pool overlaps decoding with file
reads on the two cores; the cache turns a second run into reads and ``np.repeat``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from sacoplan.errors import InputError
from sacoplan.parse.table_png import decode_table
from sacoplan.reduce.cache import TableCache, content_key
from sacoplan.reduce.tables import ReducedTable


def load_one(path: Path, cache: TableCache, named_by: str) -> ReducedTable:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError(f"file not found (named by {named_by})", file=str(path)) from None
    except OSError as exc:
        raise InputError(f"unreadable ({exc.strerror}; named by {named_by})",
                         file=str(path)) from None
    key = content_key(data)
    classes = cache.get(key)
    if classes is None:
        cache.misses += 1
        classes = decode_table(data, str(path))
        cache.put(key, classes)
    else:
        cache.hits += 1
    return ReducedTable.from_cells(classes)


def load_tables(
    files: Iterable[tuple[str, Path, str]],
    cache: TableCache,
    progress: Callable[[int], None] | None = None,
    workers: int | None = None,
) -> dict[str, ReducedTable]:
    """``files``: (name, path, who names it). Returns name -> reduced table.

    The first bad file (in header order) is the one reported, whatever the thread timing.
    """
    items = list(files)
    workers = workers or min(4, (os.cpu_count() or 1) + 1)
    result: dict[str, ReducedTable] = {}
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(load_one, path, cache, named_by) for _, path, named_by in items]
        for (name, _, _), fut in zip(items, futures, strict=True):
            result[name] = fut.result()
            if progress:
                progress(1)
    return result
