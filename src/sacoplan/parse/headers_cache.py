"""The header workbook's cells, cached by the workbook's digest beside the table cache.

Why: openpyxl reads a cell in tens of microseconds; on a warm load of ``hard-1`` (2,536 rows)
the header file was half of the time once the tables and the timeline came from their caches
(issue 11). What is kept is the cells as read (the header row, then each non-blank row with
its spreadsheet row number), before any check, and only for a workbook that read without
error and whose cells are all JSON's own kinds (text, numbers, booleans, blanks): every check
of ``read_headers`` runs on them as on fresh ones, so the rows are the same.

An entry cannot lie, as in the other caches (``sealed``): it carries the digest of the
workbook it came from and a CRC-32 of its content, both checked, and its shape is checked; an
entry that fails is ignored and replaced with what the workbook gives. A cache that cannot be
written only costs speed.
"""

from __future__ import annotations

import logging
import math
import re
from functools import lru_cache
from importlib.util import find_spec
from pathlib import Path

from sacoplan.atomic import write_bytes
from sacoplan.sealed import seal_json, source_digest, unseal_json

_MAGIC = b"SCPHEAD1"
MAX_XLSX_BYTES = 64 << 20  # larger workbooks are read from the file every time
_KINDS = (str, int, float, bool)
log = logging.getLogger("sacoplan.cache")

Values = tuple[list, list[tuple[int, list]]]  # header cells; (spreadsheet row, cells) a row


@lru_cache(maxsize=1)
def _reader() -> str:
    """openpyxl's ``__version__``, read from its ``_constants.py`` where it is defined:
    importing openpyxl to ask took 0.4 s of every warm start-up, where the cache answers and
    the workbook is never opened (``importlib.metadata`` costs 30 ms more to import). Falls
    back to the import should the file not say."""
    spec = find_spec("openpyxl")
    if spec is not None and spec.origin:
        try:
            text = (Path(spec.origin).parent / "_constants.py").read_text(encoding="utf-8")
        except OSError:
            text = ""
        found = re.search(r"^__version__\s*=\s*[\"']([^\"']+)[\"']", text, re.M)
        if found:
            return found.group(1)
    import openpyxl

    return str(openpyxl.__version__)


def entry_path(directory: Path, digest: bytes) -> Path:
    """One file per workbook, named by its digest: a changed file never meets an old entry."""
    return directory / f"headers-{digest.hex()}.cells"


def _plain(cells: list) -> bool:
    return all(v is None or (type(v) in _KINDS and not (type(v) is float and not
                                                        math.isfinite(v))) for v in cells)


def encode(values: Values, digest: bytes) -> bytes | None:
    """magic, the workbook's digest, CRC-32 of the rest; the cells as JSON. None when a cell
    is not text, a finite number, a boolean or blank (dates and the like are not kept)."""
    header, rows = values
    if not _plain(header) or not all(_plain(cells) for _, cells in rows):
        return None
    return seal_json(_MAGIC, digest, {"header": header, "rows": rows})


def decode(blob: bytes, digest: bytes) -> Values | None:
    """The cells of an entry, or None unless it verifies (magic, digest, checksum, shape)."""
    data = unseal_json(blob, _MAGIC, digest, {"header", "rows"})
    if data is None:
        return None
    header, rows = data["header"], data["rows"]
    if not isinstance(header, list) or not _plain(header) or not isinstance(rows, list):
        return None
    out = []
    for r in rows:
        if not (isinstance(r, list) and len(r) == 2 and type(r[0]) is int
                and isinstance(r[1], list) and _plain(r[1])):
            return None
        out.append((r[0], r[1]))
    return header, out


def cached_values(path: Path, directory: Path) -> tuple[Values | None, bytes | None]:
    """(the cached cells of the workbook at ``path`` or None, its digest or None when it
    cannot be cached)."""
    try:
        if path.stat().st_size > MAX_XLSX_BYTES:
            return None, None
        # keyed by the reader's version too: another openpyxl may read other cells
        digest = source_digest(path.read_bytes() + b"\0openpyxl " + _reader().encode())
    except OSError:
        return None, None
    entry = entry_path(directory, digest)
    try:
        blob = entry.read_bytes()
    except OSError:
        return None, digest
    values = decode(blob, digest)
    if values is None:
        log.info("header cache entry %s failed verification: discarded, the workbook read "
                 "again", entry)
    return values, digest


def store_values(directory: Path, digest: bytes, values: Values) -> None:
    """Keep the cells of a workbook that read without error (if they can be kept)."""
    blob = encode(values, digest)
    if blob is None:
        return
    try:
        write_bytes(entry_path(directory, digest), blob)
    except OSError:
        pass
