"""Header workbook writer (``headers.xlsx``), byte-for-byte deterministic.

openpyxl stamps the document properties and every zip member with the current time; we fix the
properties and then rewrite the archive with a constant member date so regenerating an instance
changes nothing in git.
"""

from __future__ import annotations

import datetime as dt
import io
import re
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path

from openpyxl import Workbook
from openpyxl.styles import Font, PatternFill

from .model import HeaderRow

HEADER_COLUMNS: tuple[str, ...] = (
    "Array", "Type", "Solar Beta", "Attitude", "Reference Frame", "Roll", "Pitch", "Yaw",
    "Event", "Roll Thruster", "Pitch Thruster", "Yaw Thruster", "Contingency", "File",
)
_ATTR = {
    "Array": "array", "Type": "type", "Solar Beta": "beta", "Attitude": "attitude",
    "Reference Frame": "frame", "Roll": "roll", "Pitch": "pitch", "Yaw": "yaw",
    "Event": "event", "Roll Thruster": "roll_thruster", "Pitch Thruster": "pitch_thruster",
    "Yaw Thruster": "yaw_thruster", "Contingency": "contingency", "File": "file",
}
FIXED_TIME = dt.datetime(2012, 1, 6, 0, 0, 0)
_ZIP_TIME = (2012, 1, 6, 0, 0, 0)
assert set(_ATTR.values()) == {f.name for f in fields(HeaderRow)}


def _cell(value: object, wildcard: str) -> object:
    if value is None:
        return wildcard or None
    if isinstance(value, bool):
        return "Y" if value else "N"
    return value


def write_headers_xlsx(
    path: str | Path,
    rows: Sequence[HeaderRow | Mapping[str, object] | Sequence[object]],
    *,
    columns: Sequence[str] = HEADER_COLUMNS,
    wildcard: str = "",
    sheet_title: str = "Headers",
) -> None:
    """Write the header workbook: first row the column names, one table a row.

    ``rows`` are ``HeaderRow`` objects (wildcards written as ``wildcard``: blank or ``*``),
    mappings column name -> value, or raw sequences in ``columns`` order (tests use the last two
    to write missing columns, odd orders or bad values).
    """
    wb = Workbook()
    ws = wb.active
    ws.title = sheet_title
    ws.append(list(columns))
    for c in ws[1]:
        c.font = Font(bold=True)
        c.fill = PatternFill("solid", fgColor="D9E1F2")
    for row in rows:
        if isinstance(row, HeaderRow):
            values = [_cell(getattr(row, _ATTR[c]), wildcard) if c in _ATTR else None
                      for c in columns]
        elif isinstance(row, Mapping):
            values = [row.get(c) for c in columns]
        else:
            values = list(row)
        ws.append(values)
    for j, name in enumerate(columns):
        if name in ("Roll", "Pitch", "Yaw"):
            for (cell,) in ws.iter_rows(min_row=2, min_col=j + 1, max_col=j + 1):
                if isinstance(cell.value, float):
                    cell.number_format = "0.0"
        letter = ws.cell(row=1, column=j + 1).column_letter
        ws.column_dimensions[letter].width = {"Event": 26, "File": 22}.get(
            name, 16 if "Thruster" in name else 11)
    ws.freeze_panes = "A2"
    props = wb.properties
    props.creator = "sacoplan tools/generate_instances.py"
    props.lastModifiedBy = "sacoplan"
    props.created = FIXED_TIME
    props.modified = FIXED_TIME
    buf = io.BytesIO()
    wb.save(buf)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(_normalise_zip(buf.getvalue()))


def _normalise_zip(data: bytes) -> bytes:
    """Rewrite the archive with constant member dates (and the same order and content)."""
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(data)) as zin, \
            zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            content = zin.read(info.filename)
            if info.filename == "docProps/core.xml":
                content = _fix_core(content)
            zi = zipfile.ZipInfo(info.filename, date_time=_ZIP_TIME)
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.external_attr = 0o600 << 16
            zout.writestr(zi, content)
    return out.getvalue()


def _fix_core(content: bytes) -> bytes:
    """openpyxl overwrites ``modified`` with now() at save time; put the fixed date back."""
    stamp = FIXED_TIME.strftime("%Y-%m-%dT%H:%M:%SZ").encode()
    return re.sub(rb"(<dcterms:modified[^>]*>)[^<]*(</dcterms:modified>)",
                  rb"\g<1>" + stamp + rb"\g<2>", content)
