"""Mutated instances and plans for the fuzz harness (tests/commands/test_fuzz.py, bench/fuzz.py).

Each mutation kind copies a base instance, damages one input the way a new user's file might be
damaged (byte flips, truncations, forged headers, hostile cell values, wrong TOML types, mangled
plan lines) and names the command to run on it. ``run_case`` runs the real CLI in-process and
``problems`` is the oracle: never a traceback, exit code in {0, 1, 2}, a one-line message naming
a file for exit 2, and a plan that validates whenever ``solve`` exits 0.
"""

from __future__ import annotations

import contextlib
import io
import random
import shutil
import signal
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import openpyxl
import pdfplumber

from .pdf import write_timeline_pdf
from .xlsx import write_headers_xlsx

HOSTILE_NUMBERS = ["nan", "inf", "-inf", "1e400", "-1e400", "9" * 400, "-0", "1e-400", "0x10",
                   "1_000", " ", "", "*", "NaN", "Infinity", "12.5.3", "-61", "61", "1e3"]
HOSTILE_TEXT = ["", " ", "*", "x" * 5000, "é", "../timeline.pdf", "/etc/passwd",
                "=1/0", '="XVV"', "=SUM(A1:A3)", "TRUE", "None", "null", "\n\n", "a/b/c.png",
                "tables/../../timeline.pdf", "{}", "[1,2]", "Docked", "Docked Soyuz"]


@dataclass(frozen=True)
class Case:
    kind: str
    what: str  # the mutation, for reports
    argv: tuple[str, ...]
    files: tuple[str, ...]  # paths an error message may name


@dataclass
class Result:
    code: int | None
    err: str
    crash: str | None = None  # an exception that escaped main(), or "hang"
    notes: list[str] = field(default_factory=list)


# --- byte-level damage ---------------------------------------------------------------------

def damage_bytes(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    d = bytearray(data)
    how = rng.choice(["flip", "flip", "truncate", "zero-run", "insert", "duplicate"])
    if not d:
        return b"\x00", "empty->zero"
    if how == "flip":
        n = rng.randint(1, 8)
        for _ in range(n):
            d[rng.randrange(len(d))] ^= 1 << rng.randrange(8)
        return bytes(d), f"flip {n} bits"
    if how == "truncate":
        at = rng.randrange(len(d))
        return bytes(d[:at]), f"truncate at {at}"
    if how == "zero-run":
        at, n = rng.randrange(len(d)), rng.randint(1, 64)
        d[at:at + n] = bytes(min(n, len(d) - at))
        return bytes(d), f"zero {n} at {at}"
    if how == "insert":
        at = rng.randrange(len(d))
        return bytes(d[:at] + rng.randbytes(rng.randint(1, 32)) + d[at:]), f"insert at {at}"
    at, n = rng.randrange(len(d)), rng.randint(1, 256)
    return bytes(d[:at] + d[at:at + n] * 2 + d[at + n:]), f"duplicate {n} at {at}"


def forge_png(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Chunk-aware damage: a forged IHDR (size, bit depth, colour type) or a chunk length, with
    the CRC recomputed half of the time so the damage passes a CRC check."""
    d = bytearray(data)
    chunks, off = [], 8
    while off + 8 <= len(d):
        (length,) = struct.unpack_from(">I", d, off)
        chunks.append((off, length))
        off += 12 + length
    how = rng.choice(["ihdr-size", "ihdr-depth", "chunk-length", "idat-body"])
    if how == "chunk-length" or len(chunks) < 2:
        at, _ = rng.choice(chunks) if chunks else (8, 0)
        d[at + rng.randrange(4)] = rng.randrange(256)
        return bytes(d), f"chunk length byte at {at}"
    if how == "ihdr-size":
        w, h = rng.choice([(100000, 100000), (0, 0), (360, 361), (2**31 - 1, 1), (1, 360)])
        d[16:24] = struct.pack(">II", w, h)
        what = f"IHDR {w}x{h}"
    elif how == "ihdr-depth":
        d[24] = rng.choice([0, 3, 5, 7, 16, 255])
        d[25] = rng.choice([0, 1, 2, 3, 5, 6, 7])
        what = f"IHDR depth {d[24]} colour {d[25]}"
    else:
        at, length = next(((o, n) for o, n in chunks if d[o + 4:o + 8] == b"IDAT"), chunks[-1])
        for _ in range(rng.randint(1, 4)):
            if length:
                d[at + 8 + rng.randrange(length)] ^= 1 << rng.randrange(8)
        what = "IDAT body bits"
        if rng.random() < 0.5:
            body = bytes(d[at + 4:at + 8 + length])
            d[at + 8 + length:at + 12 + length] = struct.pack(">I", zlib.crc32(body))
            what += " (CRC fixed)"
        return bytes(d), what
    if rng.random() < 0.5:
        d[29:33] = struct.pack(">I", zlib.crc32(bytes(d[12:29])))
        what += " (CRC fixed)"
    return bytes(d), what


# --- cell-level damage ---------------------------------------------------------------------

def pdf_cells(path: Path) -> tuple[list[list[str]], list[list[str]]]:
    """The timeline's two tables' data rows, read with pdfplumber directly (not our parser),
    for mutating cells and for tests that break them."""
    events, thrusters, cur = [], [], None
    with pdfplumber.open(path) as pdf:
        for page in pdf.pages:
            for table in page.extract_tables():
                for row in table:
                    cells = [" ".join((c or "").split()) for c in row]
                    if cells[:2] == ["#", "Start-Stop (GMT)"]:
                        cur = events if len(cells) == 8 else thrusters
                    elif cur is not None:
                        cur.append(cells)
    return events, thrusters


def hostile_value(rng: random.Random, original: str) -> str:
    pool = rng.choice([HOSTILE_NUMBERS, HOSTILE_TEXT, ["swap"]])
    value = rng.choice(pool)
    if value == "swap":  # a plausible value from elsewhere: a time, an angle, a name
        value = rng.choice(["170/06:00", "170/06:00 170/05:00", "366/23:59", "367/00:00",
                            "355.0 357.3", "355.0 357.3 358.0 1.0", "XVV", "XVV/LVLH/XPOP",
                            "Reboost (Soyuz)", "Docking", "Y N", "9", "31", original * 3])
    return value


def mutate_pdf_cells(rng: random.Random, inst: Path) -> str:
    ev, th = pdf_cells(inst / "timeline.pdf")
    table = ev if rng.random() < 0.75 or not th else th
    r, c = rng.randrange(len(table)), rng.randrange(len(table[0]))
    old = table[r][c]
    how = rng.random()
    if how < 0.1:
        del table[r]
        what = f"drop row {r + 1}"
    elif how < 0.2:
        table.insert(r, list(table[r]))
        what = f"duplicate row {r + 1}"
    else:
        table[r][c] = hostile_value(rng, old)
        what = f"cell ({r + 1},{c + 1}) {old[:20]!r} -> {table[r][c][:20]!r}"
    write_timeline_pdf(inst / "timeline.pdf", ev, th)
    return what


def mutate_header_cells(rng: random.Random, inst: Path) -> str:
    path = inst / "headers.xlsx"
    wb = openpyxl.load_workbook(path, read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    wb.close()
    cols = [str(c) for c in rows[0]]
    data = [dict(zip(cols, r, strict=True)) for r in rows[1:]]
    r, col = rng.randrange(len(data)), rng.choice(cols)
    old = data[r][col]
    value: object = hostile_value(rng, str(old))
    if rng.random() < 0.2:
        value = rng.choice([float("nan"), float("inf"), True, -1, 10**30, 1.5, 0])
    data[r][col] = value
    write_headers_xlsx(path, data, columns=cols)
    return f"row {r + 2} {col!r} {str(old)[:20]!r} -> {str(value)[:20]!r}"


# --- TOML and plans ------------------------------------------------------------------------

TOML_KEYS = ["joints", "jionts", "mode", "angle", "angel", "sarj-port", "bga-1a", "bga-4b",
             "order", "weights", "yellow-power", "mode", "lock-cycles", "x"]


def toml_value(rng: random.Random, depth: int = 0) -> str:
    choice = rng.randrange(9 if depth < 3 else 6)
    if choice == 0:
        return rng.choice(["true", "false"])
    if choice == 1:
        return str(rng.choice([0, 1, 359, 360, -1, 10**20, 2**63 - 1]))
    if choice == 2:
        return rng.choice(["1.5", "nan", "inf", "-inf", "1e400"])
    if choice == 3:
        return '"' + rng.choice(["autotrack", "park", "lock", "latch", "Lock", "", "x" * 300,
                                 "yellow-power"]) + '"'
    if choice == 4:
        return "1979-05-27T07:32:00Z"
    if choice == 5:
        return "[" * 40 + "]" * 40 if rng.random() < 0.3 else "[]"
    if choice == 6:
        return "[" + ", ".join(toml_value(rng, depth + 1) for _ in range(rng.randint(1, 3))) + "]"
    if choice == 7:
        return "{" + ", ".join(f'"{rng.choice(TOML_KEYS)}{i}" = {toml_value(rng, depth + 1)}'
                               for i in range(rng.randint(1, 2))) + "}"
    return "[" * 3000 + "]" * 3000  # the RecursionError


def valid_initial_state(rng: random.Random) -> str:
    """A well-formed initial state: what ``solve`` must either plan from (and the plan
    validate) or refuse with exit 1."""
    from sacoplan.model.joints import JOINTS, is_sarj

    out = []
    for joint in rng.sample(JOINTS, rng.randint(1, len(JOINTS))):
        mode = rng.choice(["autotrack", "park", "lock" if is_sarj(joint) else "latch"])
        out.append(f'[joints.{joint}]\nmode = "{mode}"\nangle = {rng.randrange(360)}')
    return "\n".join(out) + "\n"


def valid_preferences(rng: random.Random) -> str:
    from sacoplan.rules.preferences import LEVELS

    levels = rng.sample(LEVELS, rng.randint(1, len(LEVELS)))
    order, i = [], 0
    while i < len(levels):
        n = rng.choice([1, 1, 2])
        group = levels[i:i + n]
        order.append(f'"{group[0]}"' if len(group) == 1 else
                     "[" + ", ".join(f'"{g}"' for g in group) + "]")
        i += n
    weights = "".join(f"{lv} = {rng.randint(0, 5)}\n"
                      for lv in rng.sample(levels, min(2, len(levels))))
    return f"order = [{', '.join(order)}]\n[weights]\n{weights}"


def random_toml(rng: random.Random, valid_base: str) -> str:
    lines = valid_base.splitlines()
    for _ in range(rng.randint(1, 4)):
        how = rng.random()
        if how < 0.4 or not lines:
            lines.append(f"{rng.choice(TOML_KEYS)} = {toml_value(rng)}")
        elif how < 0.6:
            lines.append(f"[{rng.choice(['joints', 'joints.sarj-port', 'weights', 'x'])}]")
        elif how < 0.8:
            i = rng.randrange(len(lines))
            if "=" in lines[i]:
                key = lines[i].split("=", 1)[0]
                lines[i] = f"{key}= {toml_value(rng)}"
        else:
            text = "\n".join(lines)
            damaged, _ = damage_bytes(rng, text.encode())
            return damaged.decode("utf-8", "replace")
    return "\n".join(lines) + "\n"


INITIAL_STATE = ('[joints.sarj-port]\nmode = "park"\nangle = 10\n'
                 '[joints.bga-1a]\nmode = "autotrack"\nangle = 0\n')
PREFERENCES = ('order = ["yellow-power", ["yellow-loads", "yellow-shadow"], "mode"]\n'
               '[weights]\nyellow-shadow = 2\n')


def mutate_plan(rng: random.Random, text: str) -> tuple[str, str]:
    lines = text.splitlines()
    body = [i for i, line in enumerate(lines) if line.strip() and not line.startswith(";")]
    what = []
    for _ in range(rng.randint(1, 3)):
        if not body:
            break
        i = rng.choice(body)
        line = lines[i]
        how = rng.randrange(10)
        if how == 0:
            lines[i] = "9" * rng.choice([10, 400]) + line[line.index(":"):]
        elif how == 1:
            lines[i] = line.replace("(", "", 1)
        elif how == 2:
            lines[i] = line + " " + "x" * rng.choice([200, 1 << 20])
        elif how == 3:
            lines.insert(i, line)
        elif how == 4:
            lines[i] = ""
        elif how == 5:
            words = line.split()
            if len(words) > 3:
                a, b = rng.sample(range(1, len(words)), 2)
                words[a], words[b] = words[b], words[a]
            lines[i] = " ".join(words)
        elif how == 6:
            lines[i] = line.replace("a", "a" + str(rng.randrange(1000)), 1)
        elif how == 7:
            start = line.split(":", 1)[0]
            lines[i] = line.replace(start, str(rng.choice([-5, 0, 1.5, 1e9, "1e400", "nan"])),
                                    1)
        elif how == 8:
            lines[i] = line.replace("[", "[-", 1) if "[" in line else line + " [nan]"
        else:
            lines[i] = line.upper()
        what.append(f"line {i + 1} op {how}")
    return "\n".join(lines) + "\n", ", ".join(what)


CHATTER = ["Parsing domain... done", "; Plan found with metric 12.000", "; Time 0.04",
           "b (233.000 | 1.000)b (232.000 | 1.000)", ";;;; Solution Found", "Segmentation fault",
           "", "Initial heuristic = 234.000", "12: (", "0.5: (turn-pos", "x" * 5000]


def mutate_planner_output(rng: random.Random, text: str) -> tuple[str, str]:
    """A planner's output for a compiled problem, damaged the ways an untrusted planner's
    can be: cut anywhere, chatter around and inside it, several plans, names of another
    problem, unknown actions, hostile times, or the plan-file damage of ``mutate_plan``."""
    how = rng.randrange(8)
    if how == 0:
        cut = rng.randrange(len(text))
        return text[:cut], f"cut at byte {cut}"
    if how == 1:
        lines = text.splitlines()
        for _ in range(rng.randint(1, 5)):
            lines.insert(rng.randrange(len(lines) + 1), rng.choice(CHATTER))
        return "\n".join(lines) + "\n", "chatter inserted"
    if how == 2:
        return (rng.choice(CHATTER) + "\n" + text) * rng.randint(2, 3), "several plans"
    if how == 3:
        return text.replace("k000", f"k{rng.randrange(900, 1000)}"), "another problem's objects"
    if how == 4:
        return text.replace("(sc-check", "(sc-chek", 1), "an unknown action"
    if how == 5:
        bad = rng.choice(["nan", "inf", "-1", "1e400", "99999999", "1e-400", "0x10"])
        lines = text.splitlines()
        i = rng.randrange(1, len(lines))
        lines[i] = bad + lines[i][lines[i].find(":"):]
        return "\n".join(lines) + "\n", f"line {i + 1} starts at {bad}"
    if how == 6:
        return "", "empty output"
    return mutate_plan(rng, text)


_COMPILED: dict[Path, Path] = {}


def compiled_folder(base: Path, work: Path) -> Path:
    """``sacoplan compile BASE --plan builtin`` once per base instance (a folder with the
    horizon problem, its map-back record and a complete plan of it)."""
    if base not in _COMPILED or not (_COMPILED[base] / "plan.pddl").exists():
        from sacoplan.cli import main

        out = work.parent / f"compiled-{base.name}"
        with contextlib.redirect_stderr(io.StringIO()):
            assert main(["compile", str(base), "-o", str(out), "--plan", "builtin"]) == 0
        _COMPILED[base] = out
    return _COMPILED[base]


# --- cases ---------------------------------------------------------------------------------

def _copy(base: Path, work: Path) -> Path:
    inst = work / base.name
    shutil.rmtree(inst, ignore_errors=True)
    shutil.copytree(base, inst)
    return inst


def _png(rng: random.Random, inst: Path) -> Path:
    return rng.choice(sorted((inst / "tables").glob("*.png")))


def make_case(kind: str, rng: random.Random, base: Path, work: Path, plan: Path) -> Case:
    """A fresh copy of ``base`` under ``work`` with one mutation of ``kind``."""
    inst = _copy(base, work)
    files = [str(inst)]
    argv: list[str] = ["inspect", str(inst)]
    if kind == "pdf-bytes":
        p = inst / "timeline.pdf"
        data, what = damage_bytes(rng, p.read_bytes())
        p.write_bytes(data)
    elif kind == "pdf-cells":
        what = mutate_pdf_cells(rng, inst)
        if rng.random() < 0.3:
            argv = ["solve", str(inst), "-o", str(work / "out"), "--quiet"]
    elif kind == "xlsx-bytes":
        p = inst / "headers.xlsx"
        data, what = damage_bytes(rng, p.read_bytes())
        p.write_bytes(data)
    elif kind == "xlsx-cells":
        what = mutate_header_cells(rng, inst)
    elif kind in ("png-bytes", "png-forged"):
        p = _png(rng, inst)
        fn = damage_bytes if kind == "png-bytes" else forge_png
        data, what = fn(rng, p.read_bytes())
        p.write_bytes(data)
        what = f"{p.name}: {what}"
    elif kind == "initial-state":
        valid = rng.random() < 0.4
        text = valid_initial_state(rng) if valid else random_toml(rng, INITIAL_STATE)
        (inst / "initial-state.toml").write_text(text, encoding="utf-8")
        what = "initial-state.toml" + (" (well formed)" if valid else "")
        argv = ["solve", str(inst), "-o", str(work / "out"), "--quiet"]
    elif kind == "preferences":
        prefs = work / "prefs.toml"
        valid = rng.random() < 0.4
        prefs.write_text(valid_preferences(rng) if valid else random_toml(rng, PREFERENCES),
                         encoding="utf-8")
        what = "preferences" + (" (well formed)" if valid else "")
        argv = ["validate", str(inst), str(plan), "--preferences", str(prefs)]
        files.append(str(prefs))
    elif kind == "plan":
        text, what = mutate_plan(rng, plan.read_text(encoding="utf-8"))
        mutated = work / "mutated-plan.pddl"
        mutated.write_text(text, encoding="utf-8")
        argv = ["validate", str(inst), str(mutated)]
        files.append(str(mutated))
    elif kind == "planner-output":
        folder = compiled_folder(base, work)
        text, what = mutate_planner_output(rng, (folder / "plan.pddl").read_text("utf-8"))
        mutated = work / "planner-output.txt"
        mutated.write_text(text, encoding="utf-8")
        argv = ["validate", str(inst), str(mutated), "--compiled", str(folder)]
        files.append(str(mutated))
    else:
        raise ValueError(f"unknown mutation kind {kind!r}")
    return Case(kind, what, tuple(argv), tuple(files))


KINDS = ("pdf-bytes", "pdf-cells", "xlsx-bytes", "xlsx-cells", "png-bytes", "png-forged",
         "initial-state", "preferences", "plan", "planner-output")


class _Hang(Exception):
    pass


def run_cli(argv: list[str] | tuple[str, ...], timeout_s: int = 60) -> Result:
    """``sacoplan.cli.main(argv)`` in-process, stderr captured, an alarm as the hang bound."""
    from sacoplan.cli import main

    def alarm(signum, frame):  # noqa: ANN001, ARG001
        raise _Hang

    err = io.StringIO()
    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(timeout_s)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(list(argv))
        return Result(code, err.getvalue())
    except _Hang:
        return Result(None, err.getvalue(), crash="hang")
    except SystemExit as exc:  # argparse
        return Result(int(exc.code or 0), err.getvalue())
    except BaseException as exc:  # noqa: BLE001 - the oracle reports it
        return Result(None, err.getvalue(), crash=f"{exc.__class__.__name__}: {str(exc)[:200]}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def problems(case: Case, result: Result) -> list[str]:
    """What the oracle objects to (empty: the run behaved)."""
    out = []
    if result.crash:
        out.append(f"escaped main(): {result.crash}")
    if "Traceback" in result.err:
        out.append("traceback printed")
    if result.code not in (0, 1, 2):
        out.append(f"exit code {result.code}")
    if result.code == 2:
        errors = [line for line in result.err.splitlines() if line.startswith("sacoplan: ")]
        if len(errors) != 1 or not errors[0].startswith("sacoplan: error: "):
            out.append(f"not one error line: {result.err[-300:]!r}")
        elif not any(f in errors[0] for f in case.files):
            out.append(f"message names no file: {errors[0][:200]!r}")
        elif len(errors[0]) > 500:
            out.append(f"message of {len(errors[0])} characters")
        stray = [line for line in result.err.splitlines()
                 if line.strip() and not line.startswith("sacoplan: ") and "│" not in line
                 and "reading tables" not in line and not line.startswith(("wrote ", "easy",
                                                                            "medium", "hard"))]
        if stray:
            out.append(f"other output on stderr: {stray[0][:120]!r}")
    return out


def check_solved_plan(case: Case, result: Result, run: Callable = run_cli) -> list[str]:
    """Whenever ``solve`` exits 0, its plan must validate."""
    if case.argv[0] != "solve" or result.code != 0:
        return []
    out_dir = Path(case.argv[case.argv.index("-o") + 1])
    check = run(["validate", case.argv[1], str(out_dir / "plan.pddl")])
    return [] if check.code == 0 else [f"solve exited 0 but its plan fails validate "
                                       f"(exit {check.code}): {check.err[-200:]!r}"]
