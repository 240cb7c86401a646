"""Content-keyed cache of decoded tables, so a second run skips PNG decoding.

The key is a BLAKE2b digest of the PNG's bytes: a changed file gets a new key and is decoded
again, a renamed or copied one is not. Tables are smooth bands and blobs, so the classes are
stored run-length encoded (a few KB) with each row's and column's worst colour, so a warm load
reads them and expands the cells (one ``np.repeat``) only when planning first needs them.

An entry cannot lie: it carries the digest of the PNG it came from and a CRC-32 of its content
(worst colours, runs), both checked at lookup together with the runs' total length; an entry
that fails is discarded (the packs are rewritten without it at the next store) and the PNG
decoded again, which ``--verbose`` says once per run. The checksum guards against damage
(disk, truncation, a killed writer), not against someone forging entries with our own encoder.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path

import numpy as np

from sacoplan.atomic import write_bytes
from sacoplan.reduce.tables import ReducedTable, RunLengthCells
from sacoplan.sealed import CHECK_SIZE, DIGEST_SIZE, seal, source_digest, unseal

_MAGIC = b"SCPRLE3\n"
_SHAPE = (360, 360)
_N = _SHAPE[0]
_HEAD = len(_MAGIC) + DIGEST_SIZE + CHECK_SIZE  # magic, PNG digest, checksum; then the content
log = logging.getLogger("sacoplan.cache")


def default_cache_dir() -> Path:
    """Where decoded tables are cached: ``SACOPLAN_CACHE_DIR``, else the user cache folder."""
    env = os.environ.get("SACOPLAN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "sacoplan" / "tables"


def content_key(data: bytes) -> str:
    """The cache key of a PNG: a digest of its bytes, so a changed file is decoded again."""
    return source_digest(data).hex()


def encode(table: ReducedTable, png_digest: bytes = bytes(DIGEST_SIZE)) -> bytes:
    """magic, PNG digest, checksum of the rest; run count, worst of each row and column, run
    lengths, run values."""
    runs = table.runs()
    lengths = runs.lengths.astype(np.uint32)
    values = runs.values.astype(np.uint8)
    n = np.array([values.size], dtype=np.uint32)
    content = (n.tobytes() + table.row_worst.astype(np.uint8).tobytes()
               + table.col_worst.astype(np.uint8).tobytes() + lengths.tobytes()
               + values.tobytes())
    return seal(_MAGIC, png_digest, content)


def decode(blob: bytes, png_digest: bytes | None = None) -> ReducedTable | None:
    """The table from a cache blob (cells expanded on first use), or None if the blob does
    not verify — then the PNG is decoded again. ``png_digest``: the PNG it must come from."""
    if len(blob) < _HEAD + 4 + 2 * _N or unseal(blob, _MAGIC, png_digest) is None:
        return None
    off = _HEAD
    n = int.from_bytes(blob[off:off + 4], sys.byteorder)  # written as a native uint32
    off += 4
    if len(blob) != off + 2 * _N + 5 * n:
        return None
    worst = np.frombuffer(blob, dtype=np.uint8, count=2 * _N, offset=off)
    row_worst, col_worst = worst[:_N], worst[_N:]
    off += 2 * _N
    lengths = np.frombuffer(blob, dtype=np.uint32, count=n, offset=off)
    values = np.frombuffer(blob, dtype=np.uint8, count=n, offset=off + 4 * n)
    if int(lengths.sum(dtype=np.uint64)) != _N * _N:  # what the reshape needs
        return None

    return ReducedTable(row_worst, col_worst, expand=RunLengthCells(values, lengths, _SHAPE))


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
        self.discarded = 0  # entries that failed verification in this run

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
        out: dict[bytes, bytes] = {}
        for key, off, length in zip(index["key"], index["offset"], index["length"],
                                    strict=True):
            if off + length <= len(blob):
                out[key.tobytes()] = bytes(view[off:off + length])
        return out

    def lookup(self, keys: list[str]) -> dict[str, ReducedTable]:
        """The cached tables among ``keys`` (hex digests of the PNGs) that verify."""
        if not self.enabled:
            return {}
        wanted = {bytes.fromhex(k): k for k in keys}
        found: dict[str, ReducedTable] = {}
        bad = 0
        for pack in self._packs():
            for raw, blob in self._read_pack(pack).items():
                k = wanted.get(raw)
                if k is not None and k not in found:
                    table = decode(bytes(blob), raw)
                    if table is not None:
                        found[k] = table
                    else:
                        bad += 1
            if len(found) == len(wanted):
                break
        if bad:
            self.discarded += bad
            log.info("%d cache entr%s in %s failed verification: discarded, the PNG%s decoded "
                     "again", bad, "y" if bad == 1 else "ies", self.directory,
                     "" if bad == 1 else "s")
        return found

    def store(self, tables: dict[str, ReducedTable],
              encoded: dict[str, bytes] | None = None) -> None:
        """Write newly decoded tables to the cache (and drop entries that failed verification).
        ``encoded``: entries already encoded (``encode(table, digest)``), by key."""
        if not self.enabled or not (tables or self.discarded):
            return
        encoded = encoded or {}
        try:
            entries = {bytes.fromhex(k): encoded.get(k) or encode(t, bytes.fromhex(k))
                       for k, t in tables.items()}
            packs = self._packs()
            merged: list[Path] = []
            if len(packs) >= MAX_PACKS or self.discarded:  # merge, dropping what fails
                for p in packs:
                    for raw, blob in self._read_pack(p).items():
                        if raw not in entries and decode(bytes(blob), raw) is not None:
                            entries[raw] = bytes(blob)
                merged = packs
            name = content_key(b"".join(sorted(entries)))
            if entries:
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
