"""Read the table header file (one row per constraint table) with openpyxl.

Columns are found by name in the first row, in any order; each cell is checked against the
vocabularies of spec §2.2–2.3 and a bad one is reported with its spreadsheet row and column.
Cells must hold literal values: the workbook is read with its formulas (not the values a
spreadsheet program cached for them), and a formula is an error, never a wildcard.
"""

from __future__ import annotations

import datetime
import math
from pathlib import Path

from sacoplan.errors import InputError, excerpt
from sacoplan.model.headers import HeaderRow
from sacoplan.model.vocabulary import (
    ARRAYS,
    ATTITUDES,
    FRAMES,
    TABLE_TYPES,
    parse_event_name,
    parse_thruster,
)
from sacoplan.parse.headers_cache import cached_values, store_values

REQUIRED = ("array", "type", "solar beta", "attitude", "reference frame", "roll", "pitch", "yaw",
            "event", "roll thruster", "pitch thruster", "yaw thruster", "file")
OPTIONAL = ("contingency",)
ANGLE_LIMIT = 360.0  # |roll|, |pitch|, |yaw| in degrees
_LITERALS = (str, int, float, bool, datetime.datetime, datetime.date, datetime.time,
             datetime.timedelta)


def _blank(value: object) -> bool:
    return value is None or str(value).strip() in ("", "*")


def read_headers(path: str | Path, cache: Path | None = None) -> list[HeaderRow]:
    """Read the header file into rows, with one-line errors naming the row and column.

    ``cache``: a folder where the cells of a workbook that read without error are kept by its
    digest (``headers_cache``); every check then runs on them as on fresh ones.
    """
    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise InputError("file not found", file=src)
    digest = None
    if cache is not None:
        hit, digest = cached_values(path, cache)
        if hit is not None:
            return _table(hit[0], iter(hit[1]), src)
    import openpyxl  # here, not at the top: a warm load reads the cache only (0.4 s)

    kept: list[tuple[int, list]] = []
    header: list = []
    try:
        wb = openpyxl.load_workbook(path, read_only=True, data_only=False)
    except Exception as exc:  # openpyxl and zipfile raise many kinds on a damaged file
        raise InputError(f"not a readable xlsx workbook ({_reason(exc)})", file=src) from None
    try:
        result = _rows(wb, src, header, kept)
    except InputError:
        raise
    except Exception as exc:  # damage found while reading the sheet (bad CRC, broken XML)
        raise InputError(f"not a readable xlsx workbook ({_reason(exc)})", file=src) from None
    finally:
        wb.close()
    if not result:
        raise InputError("no table rows after the header row", file=src)
    if digest is not None and cache is not None:
        store_values(cache, digest, (header, kept))
    return result


def _reason(exc: Exception) -> str:
    return f"{exc.__class__.__name__}: {excerpt(str(exc))[1:-1]}"


def _rows(wb, src: str, header: list, kept: list) -> list[HeaderRow]:
    """The sheet's rows, checked as they are read; ``header`` and ``kept`` (spreadsheet row,
    cells) are filled with what was read, for the cache."""
    if not wb.worksheets:
        raise InputError("the workbook has no worksheet", file=src)
    rows = wb.worksheets[0].iter_rows(values_only=True)
    try:
        header.extend(next(rows))
    except StopIteration:
        raise InputError("the worksheet is empty (expected a header row)", file=src) from None
    return _table(header, enumerate(rows, start=2), src, kept)


def _table(header: list, rows, src: str, kept: list | None = None
           ) -> list[HeaderRow]:
    """Check the cells: ``rows`` gives (spreadsheet row, cells), fresh from the sheet or
    from the cache."""
    names = [" ".join(str(h or "").split()).lower() for h in header]
    missing = [c for c in REQUIRED if c not in names]
    if missing:
        found = ", ".join(repr(n) for n in names if n)
        raise InputError(f"missing column(s) {', '.join(repr(m) for m in missing)} in the "
                         f"header row (found {excerpt(found)[1:-1]})", file=src, where="row 1")
    col = {name: names.index(name) for name in REQUIRED + OPTIONAL if name in names}
    result = []
    for excel_row, values in rows:
        if values is None or all(_blank(v) for v in values):
            continue
        if kept is not None:
            kept.append((excel_row, list(values)))
        result.append(_row(values, col, excel_row, src))
    return result


def _row(values: tuple, col: dict[str, int], excel_row: int, src: str) -> HeaderRow:
    def fail(name: str, message: str) -> InputError:
        return InputError(message, file=src, where=f"row {excel_row}, column '{name}'")

    def cell(name: str) -> object:
        i = col.get(name)
        v = values[i] if i is not None and i < len(values) else None
        if v is not None and not isinstance(v, _LITERALS):
            raise fail(name, f"{type(v).__name__} cell (expected a literal value)")
        if isinstance(v, str) and v.startswith("="):
            raise fail(name, f"formula {excerpt(v)} (enter the value itself: formulas are "
                       "not evaluated)")
        if isinstance(v, str | bytes) and len(v) > 1000:
            raise fail(name, f"{len(v)} characters, far more than any field holds")
        return v

    array = str(cell("array") or "").strip().upper()
    if array not in ARRAYS:
        raise fail("array", f"unknown array {excerpt(cell('array'))} (expected P1-P4 or S1-S4)")
    ttype = str(cell("type") or "").strip().upper()
    if ttype not in TABLE_TYPES:
        raise fail("type", f"unknown table type {excerpt(cell('type'))} (expected P, L, S or E)")
    file = str(cell("file") or "").strip()
    if not file:
        raise fail("file", "no PNG file name")

    def number(name: str, kind: type) -> float | int | None:
        v = cell(name)
        if _blank(v):
            return None
        if isinstance(v, bool):
            raise fail(name, f"{v!r} is not a number")
        try:
            f = float(str(v).strip())
        except ValueError:
            raise fail(name, f"{excerpt(v)} is not a number") from None
        if not math.isfinite(f):
            raise fail(name, f"{excerpt(v)} is not a finite number")
        if kind is float and abs(f) > ANGLE_LIMIT:
            raise fail(name, f"{f:g} outside -{ANGLE_LIMIT:g}..{ANGLE_LIMIT:g} degrees")
        if kind is int:
            if f != int(f):
                raise fail(name, f"{v!r} is not an integer")
            return int(f)
        return f

    def choice(name: str, allowed: tuple[str, ...]) -> str | None:
        v = cell(name)
        if _blank(v):
            return None
        s = str(v).strip().upper()
        if s not in allowed:
            raise fail(name, f"{excerpt(v)} (expected one of {', '.join(allowed)})")
        return s

    def thruster(name: str) -> str | None:
        v = cell(name)
        if _blank(v):
            return None
        try:
            return parse_thruster(str(v))
        except ValueError as exc:
            raise fail(name, str(exc)) from None

    event = None
    if not _blank(cell("event")):
        try:
            event = parse_event_name(str(cell("event")), require_params=False)
        except ValueError as exc:
            raise fail("event", str(exc)) from None
    contingency = None
    if not _blank(cell("contingency")):
        c = str(cell("contingency")).strip().upper()
        if c not in ("Y", "N", "YES", "NO", "TRUE", "FALSE"):
            raise fail("contingency", f"{excerpt(cell('contingency'))} (expected Y or N)")
        contingency = c in ("Y", "YES", "TRUE")
    beta = number("solar beta", int)
    if beta is not None and not -60 <= beta <= 60:
        raise fail("solar beta", f"{beta} outside -60..60")
    return HeaderRow(
        row=excel_row, array=array, type=ttype, file=file,
        solar_beta=beta,  # type: ignore[arg-type]
        attitude=choice("attitude", ATTITUDES), frame=choice("reference frame", FRAMES),
        roll=number("roll", float), pitch=number("pitch", float), yaw=number("yaw", float),
        event=event, roll_thruster=thruster("roll thruster"),
        pitch_thruster=thruster("pitch thruster"), yaw_thruster=thruster("yaw thruster"),
        contingency=contingency,
    )
