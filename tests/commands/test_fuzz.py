"""Fuzz harness (issue 12): property-based inputs (hypothesis) and a seeded corpus of mutated
instances and plans through the real CLI. Whatever the input: no traceback, exit code in
{0, 1, 2}, a one-line message naming the file, bounded memory, and a plan ``solve`` accepts
(exit 0) validates. Bounded to a couple of minutes; bench/fuzz.py is the larger run.
"""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sacogen.fuzz import (
    HOSTILE_NUMBERS,
    HOSTILE_TEXT,
    KINDS,
    TOML_KEYS,
    check_solved_plan,
    make_case,
    problems,
    run_cli,
)
from support import INSTANCES, ROOT

from sacoplan.errors import InputError
from sacoplan.model.joints import JOINTS
from sacoplan.parse.initial_state import read_initial_state
from sacoplan.parse.table_png import decode_table
from sacoplan.plan.actions import ACTIONS, parse_plan

BASE = INSTANCES / "easy-1"
CORPUS_PER_KIND = 15


def prop(examples: int) -> settings:
    """Seeded (derandomized) and bounded, so the suite's run time does not vary."""
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


@pytest.fixture(scope="module")
def base_plan(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("base") / "out"
    r = run_cli(["solve", str(BASE), "-o", str(out), "--quiet"])
    assert r.code == 0, r.err
    return out / "plan.pddl"


# --- the seeded corpus ---------------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_seeded_corpus(kind, base_plan, tmp_path, capfd) -> None:
    capfd.readouterr()
    seen = set()
    for i in range(CORPUS_PER_KIND):
        rng = random.Random(f"suite-{kind}-{i}")
        case = make_case(kind, rng, BASE, tmp_path / "work", base_plan)
        result = run_cli(case.argv)
        bad = problems(case, result) + check_solved_plan(case, result)
        assert not bad, (case.what, bad, result.err[-500:])
        seen.add(result.code)
    assert seen <= {0, 1, 2}
    raw = capfd.readouterr()  # what C libraries wrote past Python (libpng, OpenCV logs)
    assert raw.err == "" and raw.out == "", raw.err[-500:]


def test_memory_stays_bounded_under_rlimit() -> None:
    """The byte-level corpus in a child process whose address space is capped at 1.5 GB: a
    forged length that made a decoder allocate 4 GB would fail here (MemoryError or a kill)."""
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "fuzz.py"), "--n", "8",
                        "--instances", "easy-1", "--kinds", "png-bytes,png-forged,pdf-bytes",
                        "--rlimit-mb", "1536", "--json", "--seed", "7"],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode in (0, 1), r.stderr[-2000:]
    report = json.loads(r.stdout)
    assert report["failures"] == [], report["failures"]
    assert r.stderr == "", r.stderr[-500:]  # no libpng or OpenCV line reached the terminal
    assert sum(sum(c.values()) for c in report["counts"].values()) == 24


# --- properties ----------------------------------------------------------------------------

@prop(150)
@given(st.text(max_size=300))
def test_any_plan_text_reads_or_is_an_input_error(text) -> None:
    try:
        actions = parse_plan(text, source="p.pddl")
    except InputError as exc:
        assert str(exc).startswith("p.pddl") and len(str(exc)) < 600
        return
    for a in actions:
        assert a.name in ACTIONS and 0 <= a.start <= 10**8 and 0 <= a.duration <= 10**8


plan_line = st.builds(
    lambda t, name, args, d: f"{t}: ({name} {' '.join(args)}) [{d}]",
    st.one_of(st.integers(-5, 10**6), st.sampled_from(["1e400", "9" * 400, "nan", "0.5"])),
    st.sampled_from(list(ACTIONS) + ["TURN-POS", "fly"]),
    st.lists(st.sampled_from(list(JOINTS) + ["a000", "a090", "a359", "a360", "e01", "x"]),
             max_size=4),
    st.one_of(st.integers(0, 10**5), st.sampled_from(["-1", "1e9", "nan"])))


@prop(25)
@given(st.lists(plan_line, min_size=1, max_size=4), st.integers(0, 30))
def test_plans_with_hostile_lines_are_judged_or_refused(base_plan, lines, at) -> None:
    text = base_plan.read_text().splitlines()
    text[at % len(text):at % len(text)] = lines
    path = base_plan.parent / "hyp-plan.pddl"
    path.write_text("\n".join(text) + "\n")
    r = run_cli(["validate", str(BASE), str(path)])
    from sacogen.fuzz import Case

    case = Case("plan", "hypothesis", ("validate", str(BASE), str(path)), (str(path),))
    assert not problems(case, r), (lines, r.err[-300:])


toml_scalar = st.one_of(st.booleans(), st.integers(-10**20, 10**20),
                        st.floats(allow_nan=True, allow_infinity=True).map(repr),
                        st.sampled_from(["autotrack", "park", "lock", "latch", "", "x"]).map(
                            lambda s: f'"{s}"'))
toml_value = st.recursive(toml_scalar.map(lambda v: str(v).lower() if isinstance(v, bool)
                                          else str(v)),
                          lambda inner: st.lists(inner, max_size=3).map(
                              lambda xs: "[" + ", ".join(xs) + "]"), max_leaves=6)


@prop(150)
@given(st.lists(st.tuples(st.sampled_from(["", "joints", "joints.sarj-port", "joints.bga-1a",
                                           "jionts", "joints.sarj-port.x"]),
                          st.sampled_from(TOML_KEYS), toml_value), max_size=5))
def test_initial_state_any_toml_reads_to_a_valid_state_or_an_input_error(tmp_path,
                                                                         entries) -> None:
    lines, tables = [], set()
    for table, key, value in entries:
        if table and table not in tables:
            lines.append(f"[{table}]")
            tables.add(table)
        lines.append(f"{key} = {value}")
    p = tmp_path / "initial-state.toml"
    p.write_text("\n".join(lines) + "\n")
    try:
        state = read_initial_state(p)
    except InputError as exc:
        assert str(exc).startswith(str(p))
        return
    assert set(state) == set(JOINTS)
    for s in state.values():
        assert type(s.angle) is int and 0 <= s.angle < 360
        assert s.mode in ("autotrack", "park", "lock")


@prop(200)
@given(st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), min_size=1,
                max_size=6), st.integers(0, 10**6))
def test_any_damaged_png_decodes_or_is_an_input_error(edits, cut) -> None:
    png = sorted((BASE / "tables").glob("*.png"))[0].read_bytes()
    data = bytearray(png)
    for at, value in edits:
        data[at % len(data)] = value
    data = data[: max(1, cut % (len(data) + 1))]
    try:
        classes = decode_table(bytes(data), "t.png")
    except InputError as exc:
        assert str(exc).startswith("t.png: ")
        return
    assert classes.shape == (360, 360) and int(classes.max()) <= 2


@prop(12)
@given(st.sampled_from(["Solar Beta", "Roll", "Pitch", "Yaw", "Attitude", "Event", "File",
                        "Contingency", "Roll Thruster"]),
       st.one_of(st.sampled_from(HOSTILE_NUMBERS + HOSTILE_TEXT),
                 st.floats(allow_nan=True, allow_infinity=True), st.booleans()))
def test_header_cells_hostile_values(tmp_path_factory, column, value) -> None:
    import shutil

    import openpyxl
    from sacogen.xlsx import write_headers_xlsx

    from sacoplan.parse.headers_xlsx import read_headers

    inst = tmp_path_factory.mktemp("h") / "inst"
    shutil.copytree(BASE, inst)
    wb = openpyxl.load_workbook(inst / "headers.xlsx", read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    wb.close()
    cols = [str(c) for c in rows[0]]
    data = [dict(zip(cols, r, strict=True)) for r in rows[1:]]
    data[0][column] = value
    write_headers_xlsx(inst / "headers.xlsx", data, columns=cols)
    try:
        headers = read_headers(inst / "headers.xlsx")
    except InputError as exc:
        assert "headers.xlsx" in str(exc)
        return
    for h in headers:
        for v in (h.roll, h.pitch, h.yaw, h.solar_beta):
            assert v is None or math.isfinite(v)


@prop(6)
@given(st.sampled_from(["sarj-port", "sarj-stbd", "bga-1a", "bga-4b"]),
       st.sampled_from(["autotrack", "park", "lock", "latch"]), st.integers(0, 359))
def test_whenever_solve_exits_0_its_plan_validates(tmp_path_factory, joint, mode,
                                                   angle) -> None:
    import shutil

    inst = tmp_path_factory.mktemp("s") / "inst"
    shutil.copytree(BASE, inst)
    (inst / "initial-state.toml").write_text(f'[joints.{joint}]\nmode = "{mode}"\n'
                                             f"angle = {angle}\n")
    out = inst.parent / "out"
    from sacogen.fuzz import Case

    case = Case("solve", "hypothesis", ("solve", str(inst), "-o", str(out), "--quiet"),
                (str(inst),))
    r = run_cli(case.argv)
    assert not problems(case, r), r.err[-300:]
    assert not check_solved_plan(case, r)
