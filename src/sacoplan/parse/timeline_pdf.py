"""Read the event and thruster timelines (spec Figures 2 and 3) from the instance PDF.

The tables are found by their header rows wherever they are; a table continued on later pages
(with or without a repeated header) is joined. Every cell is checked against docs/formats.md
and a bad one is reported with its table, row and column.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from sacoplan.errors import InputError, excerpt
from sacoplan.model.timeline import Event, ThrusterRow, Timeline
from sacoplan.model.vocabulary import ATTITUDES, AXES, FRAMES, parse_event_name, parse_thruster
from sacoplan.timefmt import parse_mission_time

EVENT_HEADER = ("#", "start-stop (gmt)", "event", "solar beta", "ypr",
                "attitude name /reference frame", "contingency", "sarj turn rate")
THRUSTER_HEADER = ("#", "start-stop (gmt)", "attitude", "thruster", "spacecraft", "port")
ANGLE_LIMIT = 360.0  # |yaw|, |pitch|, |roll| in degrees
MAX_PDF_BYTES = 64 << 20


def _norm(cell: object) -> str:
    return " ".join(str(cell or "").split())


def _header_key(cell: object) -> str:
    return re.sub(r"\s*/\s*", " /", _norm(cell).lower()).replace(" /", "/")


_EVENT_KEY = tuple(_header_key(c) for c in EVENT_HEADER)
_THRUSTER_KEY = tuple(_header_key(c) for c in THRUSTER_HEADER)


Rows = dict[str, list[tuple[int, list[str]]]]  # "events"/"thrusters": (page, cells) each


def extract_rows(path: Path) -> Rows:
    """Rows of each table (page number kept for messages), joined across pages: what
    pdfplumber gives, before any check (``parse.timeline_cache`` keeps them)."""
    found: dict[str, list[tuple[int, list[str]]]] = {"events": [], "thrusters": []}
    current: str | None = None
    src = str(path)
    if not path.is_file():
        raise InputError("file not found" if not path.exists() else "not a regular file",
                         file=src)
    if path.stat().st_size > MAX_PDF_BYTES:
        raise InputError(f"{path.stat().st_size} bytes, more than the {MAX_PDF_BYTES >> 20} MB "
                         "a timeline may have", file=src)
    import pdfplumber  # here, not at the top: a warm load reads the cache only (0.1 s)

    try:
        pdf = pdfplumber.open(path)
    except Exception as exc:  # pdfminer raises many kinds on a damaged file
        raise InputError(f"not a readable PDF ({_reason(exc)})", file=src) from None
    try:
        with pdf:
            for page_no, page in enumerate(pdf.pages, start=1):
                for table in page.extract_tables():
                    current = _take_table(table, current, page_no, found)
    except InputError:
        raise
    except Exception as exc:  # damage found while reading the pages (streams, fonts, xrefs)
        raise InputError(f"not a readable PDF ({_reason(exc)})", file=src) from None
    return found


def _row_label(row: list[str]) -> str:
    return (row[0][:20] or "?") if row else "?"


def _reason(exc: Exception) -> str:
    return f"{exc.__class__.__name__}: {excerpt(str(exc))[1:-1]}"


def _take_table(table: list, current: str | None, page_no: int,
                found: dict[str, list[tuple[int, list[str]]]]) -> str | None:
    """Add one extracted table's rows to ``found``; returns the table now continuing."""
    rows = [[_norm(c) for c in row] for row in table if any(row)]
    if not rows:
        return current
    key = tuple(_header_key(c) for c in rows[0])
    if key == _EVENT_KEY:
        current, rows = "events", rows[1:]
    elif key == _THRUSTER_KEY:
        current, rows = "thrusters", rows[1:]
    elif current is None:
        return None
    width = len(EVENT_HEADER if current == "events" else THRUSTER_HEADER)
    if rows and len(rows[0]) != width:
        return None  # some other table: stop the continuation
    found[current].extend((page_no, r) for r in rows)
    return current


def _times(text: str) -> list[str]:
    return re.findall(r"\d{1,3}\s*/\s*\d{1,2}:\d{2}", text)


def _check_times(cell: str, where: str, src: str) -> list[int]:
    parts = _times(cell)
    leftover = re.sub(r"\d{1,3}\s*/\s*\d{1,2}:\d{2}", "", cell).replace("-", "").strip()
    if not parts or len(parts) > 2 or leftover:
        raise InputError(f"malformed Start-Stop {excerpt(cell)} (expected 'DDD/HH:MM' or "
                         "'DDD/HH:MM DDD/HH:MM')", file=src, where=where)
    try:
        return [parse_mission_time(p) for p in parts]
    except ValueError as exc:
        raise InputError(str(exc), file=src, where=where) from None


def _event(row: list[str], page: int, src: str) -> Event:
    where = f"event table, row #{_row_label(row)} (page {page})"
    if len(row) != len(EVENT_HEADER):
        raise InputError(f"{len(row)} cells, expected {len(EVENT_HEADER)}", file=src,
                         where=where)
    num, times, name, beta, ypr, att, cont, rate = row
    try:
        number = int(num)
    except ValueError:
        raise InputError(f"row number {excerpt(num)} is not an integer", file=src,
                         where=where) from None
    t = _check_times(times, where, src)
    try:
        ename = parse_event_name(name, require_params=True)
    except ValueError as exc:
        raise InputError(str(exc), file=src, where=where) from None
    try:
        solar_beta = int(beta)
    except ValueError:
        raise InputError(f"Solar Beta {excerpt(beta)} is not an integer", file=src,
                         where=where) from None
    if not -60 <= solar_beta <= 60:
        raise InputError(f"Solar Beta {solar_beta} outside -60..60", file=src, where=where)
    try:
        yaw, pitch, roll = (float(v) for v in ypr.split())
    except ValueError:
        raise InputError(f"YPR {excerpt(ypr)} is not three angles", file=src,
                         where=where) from None
    if not all(math.isfinite(a) and abs(a) <= ANGLE_LIMIT for a in (yaw, pitch, roll)):
        raise InputError(f"YPR {excerpt(ypr)}: each angle must be a finite number of degrees "
                         f"within ±{ANGLE_LIMIT:g}", file=src, where=where)
    att_parts = [p.strip().upper() for p in att.split("/")]
    if len(att_parts) != 2 or att_parts[0] not in ATTITUDES or att_parts[1] not in FRAMES:
        raise InputError(f"attitude {excerpt(att)} (expected {'|'.join(ATTITUDES)} / "
                         f"{'|'.join(FRAMES)})", file=src, where=where)
    if cont.upper() not in ("Y", "N"):
        raise InputError(f"Contingency {excerpt(cont)} (expected Y or N)", file=src, where=where)
    try:
        sarj_rate = int(rate)
    except ValueError:
        raise InputError(f"SARJ turn rate {excerpt(rate)} is not an integer", file=src,
                         where=where) from None
    return Event(
        number=number, name=ename,
        start=t[0] if len(t) == 2 else None, stop=t[1] if len(t) == 2 else None,
        latest_start=t[0] if len(t) == 1 else None,
        solar_beta=solar_beta, yaw=yaw, pitch=pitch, roll=roll,
        attitude=att_parts[0], frame=att_parts[1], contingency=cont.upper() == "Y",
        sarj_rate=sarj_rate,
    )


def _thruster(row: list[str], page: int, src: str) -> ThrusterRow:
    where = f"thruster table, row #{_row_label(row)} (page {page})"
    if len(row) != len(THRUSTER_HEADER):
        raise InputError(f"{len(row)} cells, expected {len(THRUSTER_HEADER)}", file=src,
                         where=where)
    num, times, axis, thruster, craft, port = row
    try:
        number = int(num)
    except ValueError:
        raise InputError(f"row number {excerpt(num)} is not an integer", file=src,
                         where=where) from None
    t = _check_times(times, where, src)
    if axis.upper() not in AXES:
        raise InputError(f"Attitude axis {excerpt(axis)} (expected R, P or Y)", file=src,
                         where=where)
    text = thruster
    if thruster.lower() == "docked":
        text = f"Docked {craft} {port}"
    try:
        value = parse_thruster(text)
    except ValueError as exc:
        raise InputError(str(exc), file=src, where=where) from None
    return ThrusterRow(number=number, axis=axis.upper(), start=t[0],
                       stop=t[1] if len(t) == 2 else None, value=value)


def read_timeline(path: str | Path, rows: Rows | None = None) -> Timeline:
    """Read both tables of the timeline PDF, with one-line errors naming the row.
    ``rows``: the PDF's ``extract_rows``, when they are at hand (a cache); every check runs
    on them all the same."""
    path = Path(path)
    src = str(path)
    tables = extract_rows(path) if rows is None else rows
    if not tables["events"]:
        raise InputError("no event table found (expected a table whose header row is "
                         f"{' | '.join(EVENT_HEADER)})", file=src)
    if not tables["thrusters"]:
        raise InputError("no thruster configuration table found (expected a table whose "
                         f"header row is {' | '.join(THRUSTER_HEADER)})", file=src)
    events = [_event(r, p, src) for p, r in tables["events"]]
    for i, e in enumerate(events, start=1):
        if e.number != i:
            raise InputError(f"event rows out of order: expected #{i}, found #{e.number}",
                             file=src, where=f"event table, row {i}")
    thrusters = [_thruster(r, p, src) for p, r in tables["thrusters"]]
    return Timeline(events=tuple(events), thrusters=tuple(thrusters), source=src)
