"""Cache entries that cannot lie: a magic, the digest of the file they came from, a CRC-32.

One module because the table cache (``reduce/cache.py``) and the timeline rows and header
cells caches (``parse/timeline_cache.py``, ``parse/headers_cache.py``) share a folder and
must reject a damaged or stale entry the same way. The CRC guards against damage (disk,
truncation, a killed writer), the digest against an entry of another version of the file;
neither against a forger.
"""

from __future__ import annotations

import hashlib
import json
import zlib

DIGEST_SIZE = 16  # bytes of a source file's BLAKE2b digest
CHECK_SIZE = 4  # bytes of an entry's CRC-32: damage detection at 800 MB/s, 2.5 × BLAKE2b's


def source_digest(data: bytes) -> bytes:
    """The digest an entry is keyed and stamped by: a changed file never meets its old entry."""
    return hashlib.blake2b(data, digest_size=DIGEST_SIZE).digest()


def _check(content: bytes | memoryview) -> bytes:
    return zlib.crc32(content).to_bytes(CHECK_SIZE, "little")


def seal(magic: bytes, digest: bytes, content: bytes) -> bytes:
    """``magic``, the source's digest, the CRC-32 of ``content``, then ``content``."""
    return magic + digest + _check(content) + content


def unseal(blob: bytes, magic: bytes, digest: bytes | None) -> memoryview | None:
    """The content of a sealed entry, or None unless magic, digest (when given) and CRC-32
    all verify."""
    head = len(magic) + DIGEST_SIZE + CHECK_SIZE
    if len(blob) < head or not blob.startswith(magic):
        return None
    view = memoryview(blob)
    if digest is not None and view[len(magic):len(magic) + DIGEST_SIZE] != digest:
        return None
    content = view[head:]
    if view[head - CHECK_SIZE:head] != _check(content):
        return None
    return content


def seal_json(magic: bytes, digest: bytes, data: dict) -> bytes:
    """``data`` sealed as compact JSON: the parsed-file caches keep plain cells, not pickles
    (an entry must never run code when read)."""
    content = json.dumps(data, separators=(",", ":"), ensure_ascii=False,
                         allow_nan=False).encode()
    return seal(magic, digest, content)


def unseal_json(blob: bytes, magic: bytes, digest: bytes, keys: set[str]) -> dict | None:
    """The JSON object of a sealed entry, or None unless the seal verifies and the object has
    exactly ``keys``; the caller checks the shape under each key."""
    content = unseal(blob, magic, digest)
    if content is None:
        return None
    try:
        data = json.loads(bytes(content))
    except ValueError:
        return None
    if not isinstance(data, dict) or set(data) != keys:
        return None
    return data
