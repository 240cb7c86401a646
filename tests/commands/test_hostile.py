"""Hostile input (issue 12): every failure a new user's mutated files produced, as a regression.

Each test breaks one thing in a copy of a bundled instance the way the issue reports it and runs
the real CLI in-process: a one-line error naming the file and the place, exit 2 (bad input), no
traceback, and nothing printed by a library.
"""

from __future__ import annotations

import shutil
import struct
import subprocess
import sys
import zipfile
import zlib
from pathlib import Path

import openpyxl
import pytest
from sacogen.xlsx import write_headers_xlsx
from support import INSTANCES, ROOT

from sacoplan.cli import main

BASE = "easy-1"


@pytest.fixture
def inst(tmp_path: Path) -> Path:
    dst = tmp_path / "inst"
    shutil.copytree(INSTANCES / BASE, dst)
    return dst


def run(argv: list[str], capsys) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err.strip()


def assert_bad_input(code: int, err: str, *fragments: str) -> None:
    assert code == 2, (code, err)
    assert "\n" not in err and "Traceback" not in err, err
    assert err.startswith("sacoplan: error: "), err  # nothing printed before our line
    assert len(err) < 500, len(err)
    for f in fragments:
        assert f in err, (f, err)


def inspect(inst: Path, capsys) -> tuple[int, str]:
    return run(["inspect", str(inst)], capsys)


def headers_rows(path: Path) -> tuple[list[str], list[dict]]:
    wb = openpyxl.load_workbook(path, read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    wb.close()
    cols = [str(c) for c in rows[0]]
    return cols, [dict(zip(cols, r, strict=True)) for r in rows[1:]]


def set_header_cell(inst: Path, row: int, column: str, value: object) -> None:
    cols, rows = headers_rows(inst / "headers.xlsx")
    rows[row][column] = value
    write_headers_xlsx(inst / "headers.xlsx", rows, columns=cols)


# --- damaged PDF ---------------------------------------------------------------------------

def test_pdf_damaged_stream_is_bad_input(inst, capsys) -> None:
    p = inst / "timeline.pdf"
    d = bytearray(p.read_bytes())
    at = d.index(b"stream", d.index(b"/ASCII85Decode")) + 8
    d[at:at + 50] = bytes(50)  # the "Non-Ascii85 digit found" from extract_tables
    p.write_bytes(bytes(d))
    assert_bad_input(*inspect(inst, capsys), "timeline.pdf", "not a readable PDF")


@pytest.mark.parametrize("at", [300, 390])
def test_pdf_damaged_page_dictionary_is_bad_input(inst, capsys, at) -> None:
    """Found by zeroing 50 bytes at each offset: TypeError from ``pdf.pages`` (300),
    "Invalid dictionary construct" (390)."""
    p = inst / "timeline.pdf"
    d = bytearray(p.read_bytes())
    d[at:at + 50] = bytes(50)
    p.write_bytes(bytes(d))
    assert_bad_input(*inspect(inst, capsys), "timeline.pdf", "not a readable PDF")


@pytest.mark.parametrize("ypr", ["nan nan nan", "inf 0 0", "1e400 0 0", "400.0 0.0 0.0"])
def test_pdf_ypr_must_be_finite_angles(inst, capsys, ypr) -> None:
    from test_bad_input import pdf_cells, write_timeline_pdf

    ev, th = pdf_cells(inst / "timeline.pdf")
    ev[1][4] = ypr
    write_timeline_pdf(inst / "timeline.pdf", ev, th)
    assert_bad_input(*inspect(inst, capsys), "timeline.pdf", "row #2", "YPR")


def test_flexible_latest_start_after_the_next_fixed_event_is_an_error(inst, capsys) -> None:
    from test_bad_input import pdf_cells, write_timeline_pdf

    ev, th = pdf_cells(inst / "timeline.pdf")
    i = next(k for k in range(1, len(ev) - 1)
             if len(ev[k][1].split()) == 1 and len(ev[k + 1][1].split()) == 2)
    ev[i][1] = ev[i + 1][1].split()[1]  # latest start = the next fixed event's stop
    write_timeline_pdf(inst / "timeline.pdf", ev, th)
    assert_bad_input(*inspect(inst, capsys), "timeline.pdf", f"event row {i + 1}",
                     "cannot be honoured")


# --- damaged or forged xlsx ----------------------------------------------------------------

def rewrite_zip_member(path: Path, member: str, change) -> None:  # noqa: ANN001
    with zipfile.ZipFile(path) as z:
        items = [(i, z.read(i.filename)) for i in z.infolist()]
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for info, data in items:
            z.writestr(info, change(data) if info.filename == member else data)


def test_xlsx_broken_sheet_xml_is_bad_input(inst, capsys) -> None:
    rewrite_zip_member(inst / "headers.xlsx", "xl/worksheets/sheet1.xml",
                       lambda d: d[: len(d) // 2])  # ElementTree.ParseError
    assert_bad_input(*inspect(inst, capsys), "headers.xlsx", "not a readable xlsx")


def test_xlsx_bad_crc_is_bad_input(inst, capsys) -> None:
    p = inst / "headers.xlsx"
    with zipfile.ZipFile(p) as z:
        info = z.getinfo("xl/worksheets/sheet1.xml")
    d = bytearray(p.read_bytes())
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    d[start + info.compress_size // 2] ^= 0x55  # deflate data damaged: Bad CRC-32
    p.write_bytes(bytes(d))
    assert_bad_input(*inspect(inst, capsys), "headers.xlsx")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e400"])
def test_header_solar_beta_must_be_finite(inst, capsys, value) -> None:
    set_header_cell(inst, 0, "Solar Beta", value)
    assert_bad_input(*inspect(inst, capsys), "headers.xlsx", "row 2", "solar beta")


@pytest.mark.parametrize("column,formula", [("Solar Beta", "=1/0"), ("Attitude", '="XVV"')])
def test_header_formula_cells_are_errors_not_wildcards(inst, capsys, column, formula) -> None:
    set_header_cell(inst, 2, column, formula)
    assert_bad_input(*inspect(inst, capsys), "headers.xlsx", "row 4", "formula")


@pytest.mark.parametrize("name", ["../timeline.pdf", "/etc/hostname", "a/../../timeline.pdf"])
def test_header_file_must_stay_inside_tables(inst, capsys, name) -> None:
    set_header_cell(inst, 0, "File", name)
    assert_bad_input(*inspect(inst, capsys), "headers.xlsx", "row 2", "column 'file'",
                     "tables/")


def test_header_file_symlink_out_of_tables_is_refused(inst, capsys, tmp_path) -> None:
    _, rows = headers_rows(inst / "headers.xlsx")
    target = inst / "tables" / rows[0]["File"]
    outside = tmp_path / "outside.png"
    shutil.copy(target, outside)
    target.unlink()
    target.symlink_to(outside)
    assert_bad_input(*inspect(inst, capsys), "row 2", "leads outside tables/")


# --- PNG -----------------------------------------------------------------------------------

def first_png(inst: Path) -> Path:
    _, rows = headers_rows(inst / "headers.xlsx")
    return inst / "tables" / rows[0]["File"]


def forge_ihdr(path: Path, width: int, height: int) -> None:
    d = bytearray(path.read_bytes())
    body = struct.pack(">II", width, height) + bytes(d[24:29])
    d[16:29] = body
    d[29:33] = struct.pack(">I", zlib.crc32(b"IHDR" + body))
    path.write_bytes(bytes(d))


def test_png_header_claiming_100000_square_is_refused_before_decoding(inst, capsys) -> None:
    p = first_png(inst)
    forge_ihdr(p, 100000, 100000)
    assert_bad_input(*inspect(inst, capsys), p.name, "100000 × 100000", "360 × 360")


def test_png_chunk_length_byte_is_caught_by_the_structure_check(inst, capsys) -> None:
    p = first_png(inst)
    d = bytearray(p.read_bytes())
    d[33] = 0xFF  # the PLTE length: 4 GB claimed (the 4.0 GB run)
    p.write_bytes(bytes(d))
    assert_bad_input(*inspect(inst, capsys), p.name, "claims", "more than the file holds")


def test_png_damaged_iend_prints_no_libpng_warning(inst, capsys) -> None:
    p = first_png(inst)
    d = bytearray(p.read_bytes())
    d[-5] ^= 0x10  # IEND's CRC: libpng said "IEND: invalid" before our line
    p.write_bytes(bytes(d))
    assert_bad_input(*inspect(inst, capsys), p.name, "CRC")


def test_png_memory_stays_bounded_in_a_subprocess(inst, tmp_path) -> None:
    """The forged chunk length under a 1.5 GB address-space limit: an allocation of the claimed
    size would fail with MemoryError (exit 3) or be killed, not exit 2."""
    p = first_png(inst)
    d = bytearray(p.read_bytes())
    d[33] = 0xFF
    p.write_bytes(bytes(d))
    code = ("import resource, sys; lim = 1536 << 20; "
            "resource.setrlimit(resource.RLIMIT_AS, (lim, lim)); "
            "from sacoplan.cli import main; sys.exit(main(['inspect', sys.argv[1]]))")
    r = subprocess.run([sys.executable, "-c", code, str(inst)], capture_output=True, text=True,
                       cwd=ROOT, timeout=120,
                       env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin",
                            "SACOPLAN_CACHE_DIR": str(tmp_path / "c")})
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("sacoplan: error: ") and r.stderr.count("\n") == 1, r.stderr


# --- initial-state.toml --------------------------------------------------------------------

@pytest.mark.parametrize("text,fragments", [
    ('[joints.sarj-port]\nangle = true\n', ("'joints.sarj-port.angle'", "boolean")),
    ('[joints]\nsarj-port = 5\n', ("'joints.sarj-port'", "expected a table")),
    ('[joints.sarj-port]\nangel = 10\n', ("'joints.sarj-port.angel'", "unknown key")),
    ('jionts = 1\n', ("'jionts'", "unknown key")),
    ('x = ' + '[' * 5000 + ']' * 5000 + '\n', ("initial-state.toml",)),
    ('[joints.sarj-port]\nangle = 1.5\n', ("expected an integer",)),
])
def test_initial_state_checked_against_its_schema(inst, capsys, text, fragments) -> None:
    (inst / "initial-state.toml").write_text(text, encoding="utf-8")
    assert_bad_input(*inspect(inst, capsys), "initial-state.toml", *fragments)


def test_initial_state_that_is_a_folder(inst, capsys) -> None:
    (inst / "initial-state.toml").mkdir()
    assert_bad_input(*inspect(inst, capsys), "initial-state.toml", "folder")


def test_initial_state_angle_true_no_longer_passes_inspect_and_crashes_solve(inst, capsys,
                                                                             tmp_path) -> None:
    (inst / "initial-state.toml").write_text('[joints.sarj-port]\nangle = true\n')
    assert_bad_input(*run(["solve", str(inst), "-o", str(tmp_path / "out"), "--quiet"], capsys),
                     "initial-state.toml")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text,fragment", [
    ('order = ["yellow-power"]\nextra = 1\n', "unknown key"),
    ('[weights]\nyellow-power = true\n', "expected an integer"),
    ('order = [1]\n', "none of"),
])
def test_preferences_checked_against_their_schema(inst, capsys, tmp_path, text,
                                                  fragment) -> None:
    prefs = tmp_path / "prefs.toml"
    prefs.write_text(text)
    plan = tmp_path / "plan.pddl"
    plan.write_text("")
    assert_bad_input(*run(["validate", str(inst), str(plan), "--preferences", str(prefs)],
                          capsys), "prefs.toml", fragment)


# --- plan files ----------------------------------------------------------------------------

def test_plan_time_of_400_digits(inst, capsys, tmp_path) -> None:
    plan = tmp_path / "plan.pddl"
    plan.write_text("9" * 400 + ": (segment e01) [1]\n")
    assert_bad_input(*run(["validate", str(inst), str(plan)], capsys), "plan.pddl", "line 1",
                     "out of range")


def test_a_megabyte_plan_line_is_not_echoed(inst, capsys, tmp_path) -> None:
    plan = tmp_path / "plan.pddl"
    plan.write_text("0: (segment " + " " * (1 << 20) + "e01\n")
    code, err = run(["validate", str(inst), str(plan)], capsys)
    assert_bad_input(code, err, "plan.pddl", "line 1", "characters")
    assert len(err) < 400


# --- exit codes ----------------------------------------------------------------------------

def test_internal_error_is_exit_3_with_one_line_and_traceback_only_under_debug(
        inst, tmp_path) -> None:
    """A bug (here: the solver module replaced by one that raises) is not 'bad input'."""
    fake = tmp_path / "fake"
    (fake / "sacoplan_bug").mkdir(parents=True)
    (fake / "sitecustomize.py").write_text(
        "import sacoplan.solve.solver as s\n"
        "def boom(*a, **k):\n    raise ZeroDivisionError('planted bug')\n"
        "s.solve = boom\n")
    env = {"PYTHONPATH": f"{fake}:{ROOT / 'src'}", "PATH": "/usr/bin:/bin",
           "SACOPLAN_CACHE_DIR": str(tmp_path / "c")}
    argv = [sys.executable, "-m", "sacoplan.cli"]
    cmd = ["solve", str(inst), "-o", str(tmp_path / "out")]
    plain = subprocess.run(argv + cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    debug = subprocess.run(argv + ["--debug"] + cmd, capture_output=True, text=True, env=env,
                           cwd=ROOT)
    assert plain.returncode == debug.returncode == 3, plain.stderr
    assert "Traceback" not in plain.stderr and "Traceback" in debug.stderr
    last = plain.stderr.strip().splitlines()[-1]
    assert last.startswith("sacoplan: internal error, please report: ZeroDivisionError")
    assert not (tmp_path / "out").exists()


def test_library_warnings_are_shown_only_with_verbose(inst, capsys) -> None:
    """pdfminer logs a warning for a page without a MediaBox: held back, shown under
    --verbose as a note."""
    p = inst / "timeline.pdf"
    d = p.read_bytes()
    d2 = d.replace(b"/MediaBox", b"/MediaBax")
    assert d2 != d
    p.write_bytes(d2)
    code, err = inspect(inst, capsys)
    assert "MediaBox" not in err
    code_v = main(["--verbose", "inspect", str(inst)])
    err_v = capsys.readouterr().err
    assert code == code_v
    assert "sacoplan: note: pdfminer" in err_v and "MediaBox" in err_v
    notes = [line for line in err_v.splitlines() if "MediaBox" in line]
    assert notes and all(line.startswith("sacoplan: note: ") for line in notes), notes
    assert len(notes) == len(set(notes))  # each said once


# --- the energy subcommands share the exit codes -------------------------------------------

@pytest.mark.parametrize("content,fragment", [(None, "folder"), (b"\xff\xfe", "not UTF-8"),
                                              (b"x = " + b"[" * 5000 + b"]" * 5000,
                                               "nested too deeply")])
def test_energy_scenario_unreadable_is_bad_input(tmp_path, capsys, content, fragment) -> None:
    path = tmp_path / "scenario.toml"
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    assert_bad_input(*run(["energy", "plan", str(path)], capsys), "scenario.toml", fragment)
