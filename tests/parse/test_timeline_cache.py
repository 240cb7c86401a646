"""The timeline rows cache (``parse.timeline_cache``): a warm load reads the same timeline as
the PDF gives, an entry damaged in place (its checksum left as it was) is ignored and
rewritten, and a changed PDF is read again."""

from __future__ import annotations

import shutil
from pathlib import Path

from support import INSTANCES, damaged_entries

from sacoplan.instance import TIMELINE_FILE, load_instance
from sacoplan.parse.timeline_cache import decode, timeline_rows
from sacoplan.parse.timeline_pdf import extract_rows, read_timeline
from sacoplan.reduce.cache import TableCache


def entry(cache_dir: Path) -> Path:
    (e,) = cache_dir.glob("timeline-*.rows")
    return e


def test_warm_rows_are_the_pdfs(tmp_path: Path) -> None:
    pdf = INSTANCES / "medium-1" / TIMELINE_FILE
    cold = timeline_rows(pdf, tmp_path)
    assert cold == extract_rows(pdf)
    blob = entry(tmp_path).read_bytes()
    warm = timeline_rows(pdf, tmp_path)
    assert warm == cold and entry(tmp_path).read_bytes() == blob
    assert read_timeline(pdf, warm) == read_timeline(pdf)
    inst = load_instance(INSTANCES / "medium-1", cache=TableCache(tmp_path))
    assert inst.timeline.events == read_timeline(pdf).events


def test_damaged_entry_is_ignored_and_rewritten(tmp_path: Path) -> None:
    pdf = INSTANCES / "easy-2" / TIMELINE_FILE
    fresh = timeline_rows(pdf, tmp_path)
    e = entry(tmp_path)
    good = e.read_bytes()
    for damage, blob in damaged_entries(good, b'"1', ord("2"), seed=3):  # a cell: 1 -> 2
        e.write_bytes(blob)
        assert decode(blob, good[8:24]) is None, damage
        assert timeline_rows(pdf, tmp_path) == fresh, damage
        assert e.read_bytes() == good, damage  # rewritten from the PDF


def test_changed_pdf_is_read_again(tmp_path: Path) -> None:
    inst = tmp_path / "inst"
    inst.mkdir()
    pdf = inst / TIMELINE_FILE
    shutil.copy(INSTANCES / "easy-1" / TIMELINE_FILE, pdf)
    first = timeline_rows(pdf, tmp_path / "c")
    shutil.copy(INSTANCES / "easy-2" / TIMELINE_FILE, pdf)
    second = timeline_rows(pdf, tmp_path / "c")
    assert first != second and second == extract_rows(pdf)
    assert len(list((tmp_path / "c").glob("timeline-*.rows"))) == 2
