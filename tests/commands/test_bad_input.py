"""Bad input gets one line naming the file and the place, exit code 2, and no traceback.

Each test copies a bundled instance and breaks one thing with the generator's writers (tools/),
then runs the real CLI on it as a user would.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import openpyxl
import pytest
from sacogen.fuzz import pdf_cells  # the two tables' rows, read with pdfplumber directly
from sacogen.pdf import write_timeline_pdf
from sacogen.png import write_table_png
from sacogen.xlsx import write_headers_xlsx
from support import INSTANCES, ROOT

from sacoplan.cli import main

BASE = "easy-2"


@pytest.fixture
def inst(tmp_path: Path) -> Path:
    dst = tmp_path / "inst"
    shutil.copytree(INSTANCES / BASE, dst)
    return dst


def run_inspect(path: Path, capsys) -> tuple[int, str]:
    code = main(["inspect", str(path)])
    err = capsys.readouterr().err.strip()
    return code, err


def assert_one_line_error(code: int, err: str, *fragments: str) -> None:
    assert code == 2, err
    assert "\n" not in err and "Traceback" not in err, err
    assert err.startswith("sacoplan: error: ")
    for f in fragments:
        assert f in err, (f, err)


def headers_rows(path: Path) -> tuple[list[str], list[dict]]:
    wb = openpyxl.load_workbook(path, read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    wb.close()
    cols = [str(c) for c in rows[0]]
    return cols, [dict(zip(cols, r, strict=True)) for r in rows[1:]]


# --- PNG tables -------------------------------------------------------------------------

def first_table(inst: Path) -> tuple[str, Path]:
    _, rows = headers_rows(inst / "headers.xlsx")
    name = rows[0]["File"]
    return name, inst / "tables" / name


def test_png_wrong_size(inst, capsys) -> None:
    name, path = first_table(inst)
    write_table_png(path, np.zeros((360, 359), dtype=np.uint8))
    assert_one_line_error(*run_inspect(inst, capsys), name, "359 × 360 pixels", "360 × 360")


def test_png_pixel_far_from_every_colour(inst, capsys) -> None:
    name, path = first_table(inst)
    import cv2

    img = cv2.imread(str(path))
    img[12, 34] = (255, 0, 0)  # blue in BGR
    cv2.imwrite(str(path), img)
    assert_one_line_error(*run_inspect(inst, capsys), name, "row 12", "column 34",
                          "RGB(0,0,255)")


def test_png_unreadable(inst, capsys) -> None:
    name, path = first_table(inst)
    path.write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    assert_one_line_error(*run_inspect(inst, capsys), name, "unreadable")


def test_png_missing_names_the_header_row(inst, capsys) -> None:
    name, path = first_table(inst)
    path.unlink()
    assert_one_line_error(*run_inspect(inst, capsys), name, "file not found",
                          "headers.xlsx row 2")


# --- header file --------------------------------------------------------------------------

def test_headers_missing_column(inst, capsys) -> None:
    cols, rows = headers_rows(inst / "headers.xlsx")
    cols = [c for c in cols if c != "Yaw"]
    write_headers_xlsx(inst / "headers.xlsx", rows, columns=cols)
    assert_one_line_error(*run_inspect(inst, capsys), "headers.xlsx", "missing column",
                          "'yaw'")


@pytest.mark.parametrize("column,value,expect", [("Array", "P9", "unknown array 'P9'"),
                                                 ("Type", "X", "unknown table type 'X'"),
                                                 ("Event", "Spacewalk", "unknown event name")])
def test_headers_unknown_values(inst, capsys, column, value, expect) -> None:
    cols, rows = headers_rows(inst / "headers.xlsx")
    rows[4][column] = value
    write_headers_xlsx(inst / "headers.xlsx", rows, columns=cols)
    assert_one_line_error(*run_inspect(inst, capsys), "headers.xlsx", "row 6",
                          f"column '{column.lower()}'", expect)


def test_no_applicable_table(inst, capsys) -> None:
    cols, rows = headers_rows(inst / "headers.xlsx")
    rows = [r for r in rows if not (r["Array"] == "P1" and r["Type"] == "L")]
    write_headers_xlsx(inst / "headers.xlsx", rows, columns=cols)
    assert_one_line_error(*run_inspect(inst, capsys), "headers.xlsx", "array P1, type L",
                          "no table applies")


def test_two_equally_specific_tables(inst, capsys) -> None:
    cols, rows = headers_rows(inst / "headers.xlsx")
    dup = next(r for r in rows if r["Array"] == "S2" and r["Type"] == "E")
    rows.append(dict(dup))
    write_headers_xlsx(inst / "headers.xlsx", rows, columns=cols)
    code, err = run_inspect(inst, capsys)
    assert_one_line_error(code, err, "array S2, type E", "equally specific",
                          "candidate rows")
    assert str(len(rows) + 1) in err  # the duplicate's spreadsheet row is named


# --- timeline PDF -----------------------------------------------------------------------

def rewrite_pdf(inst: Path, events=None, thrusters=None, **kw) -> None:
    ev, th = pdf_cells(inst / "timeline.pdf")
    write_timeline_pdf(inst / "timeline.pdf", events if events is not None else ev,
                       thrusters if thrusters is not None else th, **kw)


def test_pdf_without_event_table(inst, capsys) -> None:
    rewrite_pdf(inst, event_header=("#", "When", "What", "Beta", "YPR", "Attitude",
                                    "Contingency", "Rate"))
    assert_one_line_error(*run_inspect(inst, capsys), "timeline.pdf", "no event table")


@pytest.mark.parametrize("bad", ["170/25:00", "17O/06:00", "170-06:00"])
def test_pdf_malformed_time(inst, capsys, bad) -> None:
    ev, _ = pdf_cells(inst / "timeline.pdf")
    ev[2][1] = bad
    rewrite_pdf(inst, events=ev)
    assert_one_line_error(*run_inspect(inst, capsys), "timeline.pdf", "row #3")


def _fixed_pair(ev: list[list[str]]) -> int:
    """Index i such that rows i and i+1 both have fixed start and stop."""
    for i in range(len(ev) - 1):
        if len(ev[i][1].split()) == 2 and len(ev[i + 1][1].split()) == 2:
            return i
    raise AssertionError("no two consecutive fixed events")


@pytest.mark.parametrize("shift,kind", [(+10, "gap"), (-10, "overlap")])
def test_pdf_gap_or_overlap_between_fixed_events(inst, capsys, shift, kind) -> None:
    ev, _ = pdf_cells(inst / "timeline.pdf")
    i = _fixed_pair(ev)
    start, stop = ev[i + 1][1].split()
    day, hm = start.split("/")
    h, m = map(int, hm.split(":"))
    t = h * 60 + m + shift
    ev[i + 1][1] = f"{day}/{t // 60:02d}:{t % 60:02d} {stop}"
    rewrite_pdf(inst, events=ev)
    assert_one_line_error(*run_inspect(inst, capsys), "timeline.pdf", kind,
                          f"event rows {i + 1}-{i + 2}")


def test_pdf_unknown_event_name(inst, capsys) -> None:
    ev, _ = pdf_cells(inst / "timeline.pdf")
    ev[1][2] = "Spacewalk (EV1)"
    rewrite_pdf(inst, events=ev)
    assert_one_line_error(*run_inspect(inst, capsys), "timeline.pdf", "row #2",
                          "unknown event name 'Spacewalk'")


def test_pdf_unknown_event_parameter(inst, capsys) -> None:
    ev, _ = pdf_cells(inst / "timeline.pdf")
    ev[1][2] = "Water Dump (Kitchen)"
    rewrite_pdf(inst, events=ev)
    assert_one_line_error(*run_inspect(inst, capsys), "row #2", "unknown parameter 'Kitchen'")


def test_missing_instance_folder(tmp_path, capsys) -> None:
    assert_one_line_error(*run_inspect(tmp_path / "nope", capsys), "instance folder not found")


def test_debug_flag_shows_the_traceback(inst) -> None:
    (inst / "timeline.pdf").write_bytes(b"%PDF-1.4 broken")
    plain = subprocess.run([sys.executable, "-m", "sacoplan.cli", "inspect", str(inst)],
                           capture_output=True, text=True, cwd=ROOT)
    debug = subprocess.run([sys.executable, "-m", "sacoplan.cli", "--debug", "inspect",
                            str(inst)], capture_output=True, text=True, cwd=ROOT)
    assert plain.returncode == debug.returncode == 2
    assert "Traceback" not in plain.stderr and "Traceback" in debug.stderr
