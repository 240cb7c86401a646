"""The header cells cache (``parse.headers_cache``): a warm read gives the same rows as the
workbook, a damaged entry is ignored and rewritten, a changed workbook is read again, a
workbook with a bad cell is never cached, and cells that JSON cannot keep exactly are not
cached at all."""

from __future__ import annotations

import datetime
import shutil
from pathlib import Path

import openpyxl
import pytest
from support import INSTANCES, damaged_entries

from sacoplan.errors import InputError
from sacoplan.parse.headers_cache import decode, encode
from sacoplan.parse.headers_xlsx import read_headers


def entry(cache_dir: Path) -> Path:
    (e,) = cache_dir.glob("headers-*.cells")
    return e


def test_warm_rows_are_the_workbooks(tmp_path: Path) -> None:
    xlsx = INSTANCES / "medium-1" / "headers.xlsx"
    fresh = read_headers(xlsx)
    assert read_headers(xlsx, tmp_path) == fresh  # cold: read and stored
    blob = entry(tmp_path).read_bytes()
    assert read_headers(xlsx, tmp_path) == fresh  # warm: from the entry
    assert entry(tmp_path).read_bytes() == blob


def test_damaged_entry_is_ignored_and_rewritten(tmp_path: Path) -> None:
    xlsx = INSTANCES / "easy-2" / "headers.xlsx"
    fresh = read_headers(xlsx, tmp_path)
    e = entry(tmp_path)
    good = e.read_bytes()
    for damage, blob in damaged_entries(good, b'"S', ord("P"), seed=5):  # a cell: S -> P
        e.write_bytes(blob)
        assert decode(blob, good[8:24]) is None, damage
        assert read_headers(xlsx, tmp_path) == fresh, damage
        assert e.read_bytes() == good, damage  # rewritten from the workbook


def _edit(src: Path, dst: Path, row: int, column: int, value: object) -> Path:
    wb = openpyxl.load_workbook(src)
    wb.worksheets[0].cell(row=row, column=column, value=value)
    wb.save(dst)
    return dst


def test_changed_workbook_is_read_again_and_a_bad_one_never_cached(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    src = tmp_path / "a.xlsx"
    shutil.copy(INSTANCES / "easy-1" / "headers.xlsx", src)
    before = read_headers(src, cache)
    names = [str(c.value).lower()
             for c in next(openpyxl.load_workbook(src).worksheets[0].iter_rows())]
    col = names.index("file") + 1
    changed = _edit(src, tmp_path / "b.xlsx", 2, col, "renamed.png")
    after = read_headers(changed, cache)
    assert after[0].file == "renamed.png" and before[0].file != "renamed.png"
    assert len(list(cache.glob("headers-*.cells"))) == 2
    bad = _edit(src, tmp_path / "c.xlsx", 3, names.index("array") + 1, "Q9")
    for _ in range(2):  # the same message each time, and nothing stored for it
        with pytest.raises(InputError, match="row 3, column 'array'"):
            read_headers(bad, cache)
    assert len(list(cache.glob("headers-*.cells"))) == 2


def test_cells_json_cannot_keep_are_not_cached(tmp_path: Path) -> None:
    assert encode((["file"], [(2, ["a.png", datetime.date(2026, 1, 1)])]), bytes(16)) is None
    assert encode((["file"], [(2, ["a.png", float("nan")])]), bytes(16)) is None
    kept = encode((["file", "roll"], [(2, ["a.png", 1.0]), (3, ["b.png", 1]),
                                      (4, [True, None])]), bytes(16))
    back = decode(kept, bytes(16))
    assert back == (["file", "roll"], [(2, ["a.png", 1.0]), (3, ["b.png", 1]), (4, [True, None])])
    assert [type(v) for v in back[1][0][1] + back[1][1][1]] == [str, float, str, int]
    # a workbook with a date cell still reads (through openpyxl every time)
    src = tmp_path / "d.xlsx"
    shutil.copy(INSTANCES / "easy-1" / "headers.xlsx", src)
    wb = openpyxl.load_workbook(src)
    ws = wb.worksheets[0]
    ws.cell(row=1, column=ws.max_column + 1, value="note")
    ws.cell(row=2, column=ws.max_column, value=datetime.datetime(2026, 1, 1))
    wb.save(src)
    assert read_headers(src, tmp_path / "cache") == read_headers(src)
    assert not list((tmp_path / "cache").glob("headers-*.cells"))
