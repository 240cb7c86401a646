"""Content-keyed cache of decoded tables, so a second run skips PNG decoding.

The key is a BLAKE2b digest of the PNG's bytes: a changed file gets a new key and is decoded
again, a renamed or copied one is not. Tables are smooth bands and blobs, so the classes are
stored run-length encoded (a few KB) with each row's and column's worst colour, so a warm load
reads them and expands the cells (one ``np.repeat``) only when planning first needs them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from sacoplan.atomic import write_bytes
from sacoplan.reduce.tables import ReducedTable

_MAGIC = b"SCPRLE2\n"
_SHAPE = (360, 360)
_N = _SHAPE[0]


def default_cache_dir() -> Path:
    env = os.environ.get("SACOPLAN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "sacoplan" / "tables"


def content_key(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=16).hexdigest()


def encode(table: ReducedTable) -> bytes:
    """magic, run count, worst of each row and column, run lengths, run values."""
    flat = table.cells.reshape(-1)
    starts = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate(([0], starts, [flat.size]))
    lengths = np.diff(bounds).astype(np.uint32)
    values = flat[bounds[:-1]].astype(np.uint8)
    n = np.array([values.size], dtype=np.uint32)
    return (_MAGIC + n.tobytes() + table.row_worst.astype(np.uint8).tobytes()
            + table.col_worst.astype(np.uint8).tobytes() + lengths.tobytes() + values.tobytes())


def decode(blob: bytes) -> ReducedTable | None:
    """The table from a cache blob (cells expanded on first use), or None if the blob is not
    one — then the PNG is decoded again."""
    off = len(_MAGIC)
    if not blob.startswith(_MAGIC) or len(blob) < off + 4 + 2 * _N:
        return None
    n = int(np.frombuffer(blob, dtype=np.uint32, count=1, offset=off)[0])
    off += 4
    if len(blob) != off + 2 * _N + 5 * n:
        return None
    row_worst = np.frombuffer(blob, dtype=np.uint8, count=_N, offset=off)
    col_worst = np.frombuffer(blob, dtype=np.uint8, count=_N, offset=off + _N)
    off += 2 * _N

    def expand() -> np.ndarray:
        lengths = np.frombuffer(blob, dtype=np.uint32, count=n, offset=off)
        values = np.frombuffer(blob, dtype=np.uint8, count=n, offset=off + 4 * n)
        return np.repeat(values, lengths).reshape(_SHAPE)

    return ReducedTable(row_worst, col_worst, expand=expand)


_PACK_MAGIC = b"SCPPACK1"
_ENTRY = np.dtype([("key", "u1", (16,)), ("offset", "<u8"), ("length", "<u4")])
MAX_PACKS = 8


class TableCache:
    """Pack files of encoded tables: one file written per run, however many tables it decoded
    (creating thousands of small files costs more than decoding them on some filesystems).
    Packs are merged when there are more than ``MAX_PACKS``."""

    def __init__(self, directory: Path | None = None, enabled: bool = True):
        self.directory = Path(directory) if directory else default_cache_dir()
        self.enabled = enabled
        self.hits = 0
        self.misses = 0

    def _packs(self) -> list[Path]:
        try:
            return sorted(self.directory.glob("*.pack"))
        except OSError:
            return []

    @staticmethod
    def _read_pack(path: Path) -> dict[bytes, bytes]:
        try:
            blob = path.read_bytes()
        except OSError:
            return {}
        head = len(_PACK_MAGIC) + 4
        if not blob.startswith(_PACK_MAGIC) or len(blob) < head:
            return {}
        n = int(np.frombuffer(blob, dtype="<u4", count=1, offset=len(_PACK_MAGIC))[0])
        if len(blob) < head + n * _ENTRY.itemsize:
            return {}
        index = np.frombuffer(blob, dtype=_ENTRY, count=n, offset=head)
        view = memoryview(blob)
        out = {}
        for key, off, length in zip(index["key"], index["offset"], index["length"],
                                    strict=True):
            if off + length <= len(blob):
                out[key.tobytes()] = view[off:off + length]
        return out

    def lookup(self, keys: list[str]) -> dict[str, ReducedTable]:
        """The cached tables among ``keys`` (hex digests)."""
        if not self.enabled:
            return {}
        wanted = {bytes.fromhex(k): k for k in keys}
        found: dict[str, ReducedTable] = {}
        for pack in self._packs():
            for raw, blob in self._read_pack(pack).items():
                k = wanted.get(raw)
                if k is not None and k not in found:
                    table = decode(bytes(blob))
                    if table is not None:
                        found[k] = table
            if len(found) == len(wanted):
                break
        return found

    def store(self, tables: dict[str, ReducedTable]) -> None:
        if not self.enabled or not tables:
            return
        try:
            entries = {bytes.fromhex(k): encode(t) for k, t in tables.items()}
            packs = self._packs()
            merged: list[Path] = []
            if len(packs) >= MAX_PACKS:
                for p in packs:
                    for raw, blob in self._read_pack(p).items():
                        entries.setdefault(raw, bytes(blob))
                merged = packs
            name = content_key(b"".join(sorted(entries)))
            write_bytes(self.directory / f"{name}.pack", _pack(entries))
            for p in merged:
                if p.name != f"{name}.pack":
                    p.unlink(missing_ok=True)
        except OSError:
            pass  # a read-only or full cache only costs speed


def _pack(entries: dict[bytes, bytes]) -> bytes:
    n = len(entries)
    index = np.zeros(n, dtype=_ENTRY)
    offset = len(_PACK_MAGIC) + 4 + n * _ENTRY.itemsize
    blobs = []
    for i, (key, blob) in enumerate(entries.items()):
        index[i] = (np.frombuffer(key, dtype=np.uint8), offset, len(blob))
        offset += len(blob)
        blobs.append(blob)
    return _PACK_MAGIC + np.array([n], dtype="<u4").tobytes() + index.tobytes() + b"".join(blobs)
