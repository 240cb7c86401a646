"""The timeline PDF's table rows, cached by the PDF's digest beside the table cache.

Why: pdfplumber reads about a page a second; on a warm load of ``hard-1`` the timeline was more
than half of the time, and a year's timeline 27 s (docs/scale.md). What is kept is the rows as
extracted (strings, page numbers), before any check: every check of ``read_timeline`` runs on
them as on fresh ones, so the messages for a bad cell are the same, and only a PDF that read
without error is stored.

An entry cannot lie, as in the table cache (``reduce.cache``): it carries the digest of the PDF
it came from and a CRC-32 of its content, both checked, and its rows' shape is checked; an
entry that fails is ignored and replaced with what the PDF gives. A cache that cannot be
written only costs speed.
"""

from __future__ import annotations

import logging
from pathlib import Path

from sacoplan.atomic import write_bytes
from sacoplan.parse.timeline_pdf import MAX_PDF_BYTES, Rows, extract_rows
from sacoplan.sealed import seal_json, source_digest, unseal_json

_MAGIC = b"SCPTIME1"
log = logging.getLogger("sacoplan.cache")


def entry_path(directory: Path, digest: bytes) -> Path:
    """One file per PDF, named by its digest: a changed PDF never meets an old entry."""
    return directory / f"timeline-{digest.hex()}.rows"


def encode(rows: Rows, digest: bytes) -> bytes:
    """magic, the PDF's digest, CRC-32 of the rest; the rows as JSON (strings stay strings)."""
    return seal_json(_MAGIC, digest, rows)


def decode(blob: bytes, digest: bytes) -> Rows | None:
    """The rows of an entry, or None unless it verifies (magic, digest, checksum, shape)."""
    data = unseal_json(blob, _MAGIC, digest, {"events", "thrusters"})
    if data is None:
        return None
    out: Rows = {}
    for name, rows in data.items():
        if not isinstance(rows, list):
            return None
        for r in rows:
            if not (isinstance(r, list) and len(r) == 2 and type(r[0]) is int
                    and isinstance(r[1], list) and all(isinstance(c, str) for c in r[1])):
                return None
        out[name] = [(page, cells) for page, cells in rows]
    return out


def timeline_rows(path: Path, directory: Path | None) -> Rows:
    """``extract_rows(path)``, from ``directory`` when an entry for this PDF's bytes is
    there (``directory`` None: no cache). Errors are ``extract_rows``'s own."""
    if directory is None or not path.is_file() or path.stat().st_size > MAX_PDF_BYTES:
        return extract_rows(path)  # which says what is wrong with the file
    try:
        data = path.read_bytes()
    except OSError:
        return extract_rows(path)
    digest = source_digest(data)
    entry = entry_path(directory, digest)
    try:
        blob = entry.read_bytes()
    except OSError:
        blob = None
    if blob is not None:
        rows = decode(blob, digest)
        if rows is not None:
            return rows
        log.info("timeline cache entry %s failed verification: discarded, the PDF read "
                 "again", entry)
    rows = extract_rows(path)
    try:
        write_bytes(entry, encode(rows, digest))
    except OSError:
        pass
    return rows
