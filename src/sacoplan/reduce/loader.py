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
from sacoplan.parse.table_png import decode_tables
from sacoplan.reduce.cache import TableCache, content_key, encode
from sacoplan.reduce.tables import ReducedTable

CHUNK = 16  # tables per decoding task
MAX_TABLE_BYTES = 16 << 20  # far above any 360 × 360 PNG (16-bit RGBA raw is 1 MB)


def read_file(path: Path, named_by: str) -> bytes:
    """The file's bytes; a file too large to be a table is refused before it is read.

    Plain ``os`` calls, not a buffered file object: a warm load is thousands of reads of
    ~1 KB files, and the file object's set-up was a third of each (0.12 → 0.08 s on hard-1).
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
        try:
            size = os.fstat(fd).st_size
            if size > MAX_TABLE_BYTES:
                raise InputError(f"{size} bytes, too large for a 360 × 360 table (named by "
                                 f"{named_by})", file=str(path))
            parts: list[bytes] = []
            total = 0
            while total <= MAX_TABLE_BYTES:  # a read may return less than asked
                part = os.read(fd, MAX_TABLE_BYTES + 1 - total)
                if not part:
                    break
                parts.append(part)
                total += len(part)
            return b"".join(parts)  # one part (the usual case) is returned as it is
        finally:
            os.close(fd)
    except FileNotFoundError:
        raise InputError(f"file not found (named by {named_by})", file=str(path)) from None
    except OSError as exc:
        raise InputError(f"unreadable ({exc.strerror}; named by {named_by})",
                         file=str(path)) from None


def load_one(path: Path, cache: TableCache, named_by: str) -> ReducedTable:
    """One table through the cache (``load_tables`` does the same for many at once)."""
    return load_tables([(str(path), path, named_by)], cache)[str(path)]


def load_tables(
    files: Iterable[tuple[str, Path, str]],
    cache: TableCache,
    progress: Callable[[int], None] | None = None,
    workers: int | None = None,
) -> dict[str, ReducedTable]:
    """``files``: (name, path, who names it). Returns name -> reduced table.

    Files are read and hashed first (cheap), cached tables taken from the cache in one pass,
    the others decoded in a thread pool and stored back in one pack. The first bad file in
    header order is the one reported, whatever the thread timing.
    """
    items = list(files)
    data = [read_file(path, named_by) for _, path, named_by in items]
    keys = [content_key(d) for d in data]
    cached = cache.lookup(keys)
    result: dict[str, ReducedTable] = {}
    todo = []
    for (name, path, _), key, blob in zip(items, keys, data, strict=True):
        if key in cached:
            result[name] = cached[key]
            cache.hits += 1
            if progress:
                progress(1)
        else:
            todo.append((name, path, key, blob))
    fresh: dict[str, ReducedTable] = {}
    encoded: dict[str, bytes] = {}
    if not todo:
        cache.store(fresh)
        return result
    workers = workers or min(3, (os.cpu_count() or 1) + 1)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        # decode, and encode for the cache, in the pool: OpenCV, zlib and numpy release the
        # GIL (encoding after the pool was a serial tail of a fifth of a cold load)
        # in chunks (a task per table cost more in hand-offs than a small table's decoding);
        # each chunk stops at its first bad file and chunks are read in order
        chunks = [todo[i:i + CHUNK] for i in range(0, len(todo), CHUNK)]
        futures = [pool.submit(_decode_chunk, [(blob, str(path)) for _, path, _, blob in c],
                               [key for _, _, key, _ in c] if cache.enabled else None)
                   for c in chunks]
        for chunk, fut in zip(chunks, futures, strict=True):
            for (name, _, key, _), (table, entry) in zip(chunk, fut.result(), strict=True):
                result[name] = fresh[key] = table
                if entry is not None:
                    encoded[key] = entry
                cache.misses += 1
            if progress:
                progress(len(chunk))
    cache.store(fresh, encoded)  # also rewrites the packs without the entries that failed
    return result


def _decode_chunk(files: list[tuple[bytes, str]], keys: list[str] | None
                  ) -> list[tuple[ReducedTable, bytes | None]]:
    """The tables, and their cache entries when ``keys`` are given (so that encoding runs in
    the pool, not after it)."""
    stack = decode_tables(files)  # the first bad file in order raises
    tables = ReducedTable.from_stack(stack)
    if keys is None:
        return [(t, None) for t in tables]
    return [(t, encode(t, bytes.fromhex(k))) for t, k in zip(tables, keys, strict=True)]
