"""The bundled instances read as a user's files: timeline, headers, applicability, coverage."""

from __future__ import annotations

import json
import re

import pdfplumber
import pytest
from support import BUNDLED, INSTANCES, SMALL, load

from sacoplan.cli import main
from sacoplan.model.vocabulary import ARRAYS, TABLE_TYPES
from sacoplan.timefmt import format_minutes


@pytest.mark.parametrize("name", SMALL)
def test_every_event_time_is_in_the_pdf_text(name: str) -> None:
    """Independent check of the table parser: every parsed start time and event name appears
    in the raw page text, in order."""
    inst = load(name)
    with pdfplumber.open(INSTANCES / name / "timeline.pdf") as pdf:
        text = " ".join(p.extract_text() or "" for p in pdf.pages)
    times = re.findall(r"\d{3}/\d{1,2}:\d{2}", text)
    norm = [f"{t.split('/')[0]}/{int(t.split('/')[1].split(':')[0]):02d}:{t[-2:]}"
            for t in times]
    pos = 0
    for e in inst.timeline.events:
        stamp = format_minutes(e.start if e.fixed else e.latest_start)
        assert stamp in norm[pos:], (e.id, stamp)
        pos = norm.index(stamp, pos)
        assert e.name.kind.split()[0].lower() in text.lower()


@pytest.mark.parametrize("name", BUNDLED)
def test_configurations_tile_the_horizon_and_every_table_resolves(name: str) -> None:
    inst = load(name)
    cfgs = inst.configurations
    assert cfgs[0].start_s == 0
    assert cfgs[-1].end_s == (inst.horizon_end - inst.horizon_start) * 60
    for a, b in zip(cfgs, cfgs[1:], strict=False):
        assert a.end_s == b.start_s and a.start_s < a.end_s
    assert inst.unresolved == ()
    for cfg in cfgs:
        for array in ARRAYS:
            for t in TABLE_TYPES:
                h = cfg.table(array, t)
                assert h.array == array and h.type == t and h.matches(cfg.context)


def test_hard_instance_is_the_whole_enchilada() -> None:
    inst = load("hard-1")
    events = inst.timeline.events
    assert len(events) >= 150
    assert sum(not e.fixed for e in events) >= 20
    assert any(e.contingency for e in events)
    assert len({(e.attitude, e.frame) for e in events}) >= 3
    assert len(inst.headers) >= 2000
    assert inst.horizon_end - inst.horizon_start >= 27 * 1440


def test_easy_1_is_all_green_and_medium_has_red_loads() -> None:
    easy = load("easy-1")
    assert all(t.worst == 0 for t in easy.tables.values())
    med = load("medium-1")
    loads = [med.tables[h.file] for h in med.headers if h.type == "L"]
    assert any(t.worst == 2 for t in loads)


@pytest.mark.parametrize("name", ["medium-1", "medium-2"])
def test_thrusters_follow_their_axis(name: str) -> None:
    """Each configuration's thruster on an axis is that of the axis's last row started by
    then, and the thruster setting changes over the horizon (vehicles come and go)."""
    inst = load(name)
    rows = inst.timeline.thrusters
    for cfg in inst.configurations:
        for axis, value in zip("RPY", cfg.thrusters, strict=True):
            started = [r for r in rows if r.axis == axis and r.start <= cfg.start]
            assert started and started[-1].value == value
    assert len({c.thrusters for c in inst.configurations}) >= 2


@pytest.mark.parametrize("name", ["easy-1", "medium-2"])
def test_inspect_json(name: str, capsys) -> None:
    assert main(["inspect", str(INSTANCES / name), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    inst = load(name)
    assert info["events"]["total"] == len(inst.timeline.events)
    assert info["configurations"] == len(inst.configurations)
    assert sum(info["tables"].values()) == len(inst.headers)
    assert info["unresolved"] == []


def test_inspect_human_output(capsys) -> None:
    assert main(["inspect", str(INSTANCES / "medium-1")]) == 0
    out = capsys.readouterr().out
    assert "every configuration × array × type resolves" in out
    assert "flexible" in out


def test_png2txt_cli(tmp_path) -> None:
    inst = load("medium-1")
    h = next(h for h in inst.headers if inst.tables[h.file].worst == 2)
    out = tmp_path / "t.txt"
    assert main(["png2txt", str(INSTANCES / "medium-1" / "tables" / h.file), "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    cells = inst.tables[h.file].cells
    assert len(lines) == 360 and "R" in "".join(lines)
    assert all(lines[r][c] == "GYR"[cells[r, c]] for r in (0, 100, 359) for c in (0, 180, 359))
