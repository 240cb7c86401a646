"""Read the table header file (one row per constraint table) with openpyxl.

Columns are found by name in the first row, in any order; each cell is checked against the
vocabularies of spec §2.2–2.3 and a bad one is reported with its spreadsheet row and column.
"""

from __future__ import annotations

from pathlib import Path

import openpyxl

from sacoplan.errors import InputError
from sacoplan.model.headers import HeaderRow
from sacoplan.model.vocabulary import (
    ARRAYS,
    ATTITUDES,
    FRAMES,
    TABLE_TYPES,
    parse_event_name,
    parse_thruster,
)

REQUIRED = ("array", "type", "solar beta", "attitude", "reference frame", "roll", "pitch", "yaw",
            "event", "roll thruster", "pitch thruster", "yaw thruster", "file")
OPTIONAL = ("contingency",)


def _blank(value: object) -> bool:
    return value is None or str(value).strip() in ("", "*")


def read_headers(path: str | Path) -> list[HeaderRow]:
    path = Path(path)
    src = str(path)
    if not path.is_file():
        raise InputError("file not found", file=src)
    try:
        wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except Exception as exc:
        raise InputError(f"not a readable xlsx workbook ({exc.__class__.__name__}: {exc})",
                         file=src) from None
    try:
        ws = wb.worksheets[0]
        rows = ws.iter_rows(values_only=True)
        try:
            header = next(rows)
        except StopIteration:
            raise InputError("the worksheet is empty (expected a header row)", file=src) from None
        names = [" ".join(str(h or "").split()).lower() for h in header]
        missing = [c for c in REQUIRED if c not in names]
        if missing:
            raise InputError(f"missing column(s) {', '.join(repr(m) for m in missing)} in the "
                             f"header row (found {', '.join(repr(n) for n in names if n)})",
                             file=src, where="row 1")
        col = {name: names.index(name) for name in REQUIRED + OPTIONAL if name in names}
        result = []
        for excel_row, values in enumerate(rows, start=2):
            if values is None or all(_blank(v) for v in values):
                continue
            result.append(_row(values, col, excel_row, src))
    finally:
        wb.close()
    if not result:
        raise InputError("no table rows after the header row", file=src)
    return result


def _row(values: tuple, col: dict[str, int], excel_row: int, src: str) -> HeaderRow:
    def cell(name: str) -> object:
        i = col.get(name)
        return values[i] if i is not None and i < len(values) else None

    def fail(name: str, message: str) -> InputError:
        return InputError(message, file=src, where=f"row {excel_row}, column '{name}'")

    array = str(cell("array") or "").strip().upper()
    if array not in ARRAYS:
        raise fail("array", f"unknown array {cell('array')!r} (expected P1-P4 or S1-S4)")
    ttype = str(cell("type") or "").strip().upper()
    if ttype not in TABLE_TYPES:
        raise fail("type", f"unknown table type {cell('type')!r} (expected P, L, S or E)")
    file = str(cell("file") or "").strip()
    if not file:
        raise fail("file", "no PNG file name")

    def number(name: str, kind: type) -> float | int | None:
        v = cell(name)
        if _blank(v):
            return None
        try:
            f = float(str(v).strip())
        except ValueError:
            raise fail(name, f"{v!r} is not a number") from None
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
            raise fail(name, f"{v!r} (expected one of {', '.join(allowed)})")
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
            raise fail("contingency", f"{cell('contingency')!r} (expected Y or N)")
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
