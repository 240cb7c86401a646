"""Outputs are replaced as a set (issue 12): a run killed at any step leaves the previous set or
the new one, never a mix; the next run removes what the killed one left; files get 0666 minus
the umask; files in OUT that no sacoplan run wrote are kept.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from support import INSTANCES, ROOT

from sacoplan.atomic import MANIFEST, write_output_set
from sacoplan.cli import main

OLD = {"plan.pddl": "old plan\n", "plan.json": "{\"old\": 1}\n", "summary.txt": "old\n"}
NEW = {"plan.pddl": "new plan\n", "plan.json": "{\"new\": 1}\n", "summary.txt": "new\n",
       "report.html": "<p>new</p>\n"}


def contents(out: Path) -> dict[str, str]:
    return {p.relative_to(out).as_posix(): p.read_text() for p in out.rglob("*")
            if p.is_file() and p.name != MANIFEST}


def leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}."))


# A child process writes NEW over OLD and is SIGKILLed at one step of the swap.
KILLER = f"""
NEW = {NEW!r}
import os, signal, sys
import sacoplan.atomic as atomic
step, out = sys.argv[1], sys.argv[2]
def die(*a, **k):
    os.kill(os.getpid(), signal.SIGKILL)
if step == "while-writing":
    real = atomic._write_synced
    calls = []
    def partial(path, data):
        calls.append(path)
        if len(calls) == 3:
            die()
        real(path, data)
    atomic._write_synced = partial
elif step == "before-swap":
    atomic._swap_into_place = die
elif step == "between-renames":  # a system without renameat2: rename OUT away, then die
    atomic._exchange = lambda a, b: False
    real_rename = os.rename
    def rename(a, b):
        real_rename(a, b)
        if ".old-" in str(b):
            die()
    atomic.os.rename = rename
atomic.write_output_set(out, NEW)
"""


@pytest.mark.parametrize("step", ["while-writing", "before-swap", "between-renames"])
def test_killed_run_leaves_the_old_set_and_the_next_run_cleans_up(tmp_path, step) -> None:
    out = tmp_path / "OUT"
    write_output_set(out, OLD)
    r = subprocess.run([sys.executable, "-c", KILLER, step, str(out)], cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert r.returncode == -9
    assert leftovers(out), "the kill should leave something to clean up"
    if out.exists():
        assert contents(out) == OLD  # never a mix
    else:
        assert step == "between-renames"
    write_output_set(out, NEW)  # the next run: recover, then write
    assert contents(out) == NEW
    assert leftovers(out) == []


def test_recover_puts_back_an_old_set_whose_new_one_never_arrived(tmp_path) -> None:
    from sacoplan.atomic import recover

    out = tmp_path / "OUT"
    write_output_set(out, OLD)
    r = subprocess.run([sys.executable, "-c", KILLER, "between-renames", str(out)], cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    assert r.returncode == -9 and not out.exists()
    recover(out)
    assert contents(out) == OLD and leftovers(out) == []


@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o027, 0o640)])
def test_mode_is_0666_minus_the_umask(tmp_path, umask, mode) -> None:
    old = os.umask(umask)
    try:
        paths = write_output_set(tmp_path / "OUT", {"a.txt": "a", "sub/b.txt": b"b"})
    finally:
        os.umask(old)
    assert [p.stat().st_mode & 0o777 for p in paths] == [mode, mode]


def test_foreign_files_are_kept_and_files_of_the_previous_set_are_not(tmp_path) -> None:
    out = tmp_path / "OUT"
    write_output_set(out, {"windows/001/problem.pddl": "w", "domain.pddl": "d1"})
    (out / "notes.txt").write_text("mine")
    (out / "mine").mkdir()
    (out / "mine" / "x.txt").write_text("x")
    write_output_set(out, {"domain.pddl": "d2"})
    assert contents(out) == {"domain.pddl": "d2", "notes.txt": "mine", "mine/x.txt": "x"}


def test_a_file_in_the_way_is_bad_input(tmp_path, capsys) -> None:
    out = tmp_path / "OUT"
    out.write_text("not a folder")
    code = main(["solve", str(INSTANCES / "easy-1"), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and err.startswith("sacoplan: error: ") and str(out) in err, err
    assert leftovers(out) == []


def test_solve_writes_its_files_as_one_set(tmp_path) -> None:
    out = tmp_path / "OUT"
    assert main(["solve", str(INSTANCES / "easy-1"), "-o", str(out), "--quiet"]) == 0
    names = set(contents(out))
    assert {"plan.pddl", "plan.json", "summary.txt", "report.html"} <= names
    assert (out / MANIFEST).read_text().split() == ["plan.pddl", "plan.json", "summary.txt",
                                                    "report.html"]
    assert leftovers(out) == []


def test_a_symlinked_out_stays_a_symlink(tmp_path) -> None:
    real = tmp_path / "real"
    write_output_set(real, OLD)
    link = tmp_path / "OUT"
    link.symlink_to(real)
    write_output_set(link, NEW)
    assert link.is_symlink() and contents(link) == NEW
    assert leftovers(real) == [] and leftovers(link) == []


# --- two writers, one folder (issue 26) ----------------------------------------------------

# A child waits for the GO file (so that all start writing at the same instant, however long
# each took to start), then writes its own set ROUNDS times; every file names the writer. Its
# move of a finished set onto OUT waits a second first: without one writer at a time, every
# writer would find no OUT, and all but the first would fail to rename onto the one it made
# (the "Directory not empty").
RACER = """
import os, sys, time
from pathlib import Path
import sacoplan.atomic as atomic
from sacoplan.atomic import write_output_set
out, go, rounds = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3])
real_rename = os.rename
def slow_rename(a, b):
    if str(b) == str(out):
        time.sleep(1)
    real_rename(a, b)
atomic.os.rename = slow_rename
while not go.exists():
    time.sleep(0.001)
me = str(os.getpid())
for r in range(rounds):
    write_output_set(out, {"plan.pddl": me, "plan.json": me, "sub/summary.txt": me})
"""


def _env():
    return {**os.environ, "PYTHONPATH": str(ROOT / "src")}


def test_several_writers_into_one_new_out_at_once_one_set_wins_whole(tmp_path) -> None:
    out, go = tmp_path / "OUT", tmp_path / "go"
    racers = [subprocess.Popen([sys.executable, "-c", RACER, str(out), str(go), "3"],
                               cwd=ROOT, env=_env(), stderr=subprocess.PIPE, text=True)
              for _ in range(6)]
    go.write_text("")
    results = [(p.wait(timeout=300), p.stderr.read()) for p in racers]
    assert [rc for rc, _ in results] == [0] * 6, results
    assert all(err == "" for _, err in results), results
    got = contents(out)
    assert set(got) == {"plan.pddl", "plan.json", "sub/summary.txt"}
    assert len(set(got.values())) == 1  # every file from one writer
    assert set(got.values()) <= {str(p.pid) for p in racers}
    assert leftovers(out) == []


def test_a_writer_meets_a_run_in_progress_and_exits_2_naming_its_pid(tmp_path) -> None:
    from sacoplan.atomic import RUN, holding

    out = tmp_path / "OUT"
    with holding(out, RUN):  # as a sweep holds its OUT for the whole sweep
        r = subprocess.run([sys.executable, "-m", "sacoplan.cli", "solve",
                            str(INSTANCES / "easy-1"), "-o", str(out), "--quiet"],
                           cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1] == (
        f"sacoplan: error: {out} is being written by another sacoplan (pid {os.getpid()})")
    assert ".OUT." not in r.stderr and not out.exists()
    assert leftovers(out) == []  # the lock file went with its holder


def test_a_set_writer_waits_for_the_one_writing_and_then_writes_whole(tmp_path) -> None:
    import time

    from sacoplan.atomic import SET, holding

    out = tmp_path / "OUT"
    with holding(out, SET):
        child = subprocess.Popen([sys.executable, "-m", "sacoplan.cli", "solve",
                                  str(INSTANCES / "easy-1"), "-o", str(out), "--quiet"],
                                 cwd=ROOT, env=_env(), stderr=subprocess.PIPE, text=True)
        time.sleep(2)
        assert child.poll() is None and not out.exists()  # it cannot finish while we write
    assert child.wait(timeout=300) == 0, child.stderr.read()
    assert (out / MANIFEST).read_text().split() == ["plan.pddl", "plan.json", "summary.txt",
                                                    "report.html"]
    assert leftovers(out) == []


def test_a_message_of_the_machine_names_out_not_the_temporary_folder(tmp_path, capsys,
                                                                     monkeypatch) -> None:
    """A full disk while the set is written (injected: the first file write fails as the
    kernel would fail it) is said of OUT, not of the temporary folder beside it."""
    import errno

    import sacoplan.atomic as atomic

    def full(path, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    out = tmp_path / "OUT"
    monkeypatch.setattr(atomic, "_write_synced", full)
    code = main(["solve", str(INSTANCES / "easy-1"), "-o", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and err == f"sacoplan: error: {out}: No space left on device", err
    assert leftovers(out) == [] and not out.exists()
