"""Content-keyed cache of decoded tables, so a second run skips PNG decoding.

The key is a BLAKE2b digest of the PNG's bytes: a changed file gets a new key and is decoded
again, a renamed or copied one is not. Tables are smooth bands and blobs, so the classes are
stored run-length encoded (a few KB, expanded with one ``np.repeat``), which keeps warm loads
far cheaper than decoding while the cache stays small.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from sacoplan.atomic import write_bytes

_MAGIC = b"SCPRLE1\n"
_SHAPE = (360, 360)


def default_cache_dir() -> Path:
    env = os.environ.get("SACOPLAN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "sacoplan" / "tables"


def content_key(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=16).hexdigest()


def encode_rle(classes: np.ndarray) -> bytes:
    flat = classes.reshape(-1)
    starts = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate(([0], starts, [flat.size]))
    lengths = np.diff(bounds).astype(np.uint32)
    values = flat[bounds[:-1]].astype(np.uint8)
    n = np.array([values.size], dtype=np.uint32)
    return _MAGIC + n.tobytes() + lengths.tobytes() + values.tobytes()


def decode_rle(blob: bytes) -> np.ndarray | None:
    """Classes from a cache blob, or None if the blob is not one (then it is re-decoded)."""
    if not blob.startswith(_MAGIC) or len(blob) < len(_MAGIC) + 4:
        return None
    off = len(_MAGIC)
    n = int(np.frombuffer(blob, dtype=np.uint32, count=1, offset=off)[0])
    off += 4
    if len(blob) != off + 5 * n:
        return None
    lengths = np.frombuffer(blob, dtype=np.uint32, count=n, offset=off)
    values = np.frombuffer(blob, dtype=np.uint8, count=n, offset=off + 4 * n)
    if int(lengths.sum()) != _SHAPE[0] * _SHAPE[1]:
        return None
    return np.repeat(values, lengths).reshape(_SHAPE)


class TableCache:
    def __init__(self, directory: Path | None = None, enabled: bool = True):
        self.directory = Path(directory) if directory else default_cache_dir()
        self.enabled = enabled
        self.hits = 0
        self.misses = 0

    def _path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.rle"

    def get(self, key: str) -> np.ndarray | None:
        if not self.enabled:
            return None
        try:
            blob = self._path(key).read_bytes()
        except OSError:
            return None
        return decode_rle(blob)

    def put(self, key: str, classes: np.ndarray) -> None:
        if not self.enabled:
            return
        try:
            write_bytes(self._path(key), encode_rle(classes))
        except OSError:
            pass  # a read-only or full cache only costs speed
