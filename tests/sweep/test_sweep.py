"""``sacoplan sweep`` and ``sacoplan.execute``: variants from whatif's change records, rows that
survive a round trip through the CSV, the local pool against one-by-one runs, ``--resume``,
and a real Dask cluster on 127.0.0.1 (a scheduler and two workers, stopped at the end) giving
the local run's rows, also when a worker is killed mid-sweep."""

from __future__ import annotations

import csv
import json
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from support import INSTANCES, ROOT, load

from sacoplan.cli import main
from sacoplan.energy.simulate import simulate
from sacoplan.execute import run_tasks
from sacoplan.model.joints import JOINTS
from sacoplan.model.restrictions import FailedJoint
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve
from sacoplan.sweep.rows import (
    COLUMNS,
    FEASIBLE,
    INFEASIBLE,
    REJECTED,
    failure_place,
    from_csv,
    read_rows,
    severity,
    to_csv,
)
from sacoplan.sweep.run import run_sweep
from sacoplan.sweep.task import SweepContext, run_variant
from sacoplan.sweep.variants import move_each, read_variants, stuck_each, variant
from sacoplan.timefmt import parse_mission_time
from sacoplan.validate import validate_plan
from sacoplan.whatif import CancelEvent, MoveEvent, StuckJoint

TIMEOUT = 600  # generous: the machine may be shared; nothing here measures speed

VARIANTS_EASY2 = """\
[[variant]]
name = "port SARJ stuck at a090"
stuck = "sarj-port=90"

[[variant]]
stuck = "bga-p2=40"

[[variant]]
stuck = ["bga-s1=200@120/11:00"]

[[variant]]
cancel = "e02"

[[variant]]
name = "e03 early"
move = "e03=120/03:01"
"""
# a change that does not apply to easy-2 (a variants file with it is bad input; a generated
# variant like it is a row of its own)
OVERLAP = variant("cannot move: overlaps the purge",
                  [MoveEvent("e05", parse_mission_time("120/10:00"))])


@pytest.fixture(scope="module")
def easy2():
    inst = load("easy-2")
    return inst, solve(inst, DEFAULT).actions


@pytest.fixture(scope="module")
def variants_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("variants") / "v.toml"
    p.write_text(VARIANTS_EASY2)
    return p


def _no_seconds(rows):
    return sorted(({k: v for k, v in r.as_dict().items() if k != "seconds"} for r in rows),
                  key=lambda d: d["id"])


def _csv_records(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# --- pieces ---------------------------------------------------------------------------------

def test_instance_pickles_compact_and_whole():
    inst = load("easy-2")
    blob = pickle.dumps(inst)
    back = pickle.loads(blob)
    assert set(back.tables) == set(inst.tables)
    for name, t in inst.tables.items():
        u = back.tables[name]
        assert np.array_equal(u.cells, t.cells)
        assert np.array_equal(u.row_worst, t.row_worst) and u.worst == t.worst
    assert len(blob) < sum(t.cells.nbytes for t in inst.tables.values()) / 4


def test_stuck_each_one_variant_per_joint_and_configuration(easy2):
    inst, plan = easy2
    report = validate_plan(inst, plan, DEFAULT)
    vs = stuck_each(inst, plan, report)
    assert len(vs) == len(report.configurations) * len(JOINTS)
    assert len({v.id for v in vs}) == len(vs)
    prev = None
    for cfg in report.configurations:
        mine = [v for v in vs if f"configuration {cfg.index} " in v.name]
        assert sorted(v.changes[0].joint for v in mine) == sorted(JOINTS)
        for v in mine:
            (ch,) = v.changes
            assert isinstance(ch, StuckJoint)
            assert (ch.at - inst.horizon_start) * 60 >= cfg.start_s
            assert (ch.at - inst.horizon_start) * 60 - cfg.start_s < 60
            j = cfg.joints[ch.joint]
            # a joint held in the same fixed state since the configuration before: that angle
            if prev is not None and j.mode != "autotrack" and prev.joints[ch.joint] == j:
                assert ch.angle == j.angle
        prev = cfg
    # the failure binds from its configuration on, as the solver reads it
    v = vs[-1]
    f = FailedJoint(v.changes[0].joint, v.changes[0].angle,
                    (v.changes[0].at - inst.horizon_start) * 60)
    assert f.from_s < report.configurations[-1].end_s


def test_move_each_pins_flexible_events_at_both_ends(easy2):
    inst, _ = easy2
    vs = move_each(inst)
    want = {(e.id, t) for e, (lo, hi) in zip(inst.timeline.events, inst.timeline.windows,
                                              strict=True)
            if not e.fixed and lo != hi for t in (lo, hi)}
    got = {(v.changes[0].event, v.changes[0].start) for v in vs}
    assert got == want and len(vs) == len(want) and want
    assert all(isinstance(v.changes[0], MoveEvent) for v in vs)


def test_variants_file_uses_whatif_syntax(variants_file):
    vs = read_variants(variants_file)
    assert [v.name for v in vs][:2] == ["port SARJ stuck at a090", "--stuck bga-p2=40"]
    assert vs[0].changes == (StuckJoint("sarj-port", 90, None),)
    assert vs[3].changes == (CancelEvent("e02"),)
    assert read_variants(variants_file) == vs  # ids are stable


def test_row_survives_csv(easy2, variants_file):
    inst, plan = easy2
    ctx = SweepContext(inst, tuple(plan))
    for v in read_variants(variants_file)[:1] + [OVERLAP]:
        row = run_variant(ctx, v)
        back = from_csv(to_csv(row))
        assert back.as_dict() | {"seconds": 0} == row.as_dict() | {"seconds": 0}
        assert abs(back.seconds - row.seconds) < 1e-3


def test_failure_place_reads_whatif_messages():
    m1 = ("configuration 7 (e08 Approach (Progress), 201/01:15) side port: no legal orientation "
          "with bga-p2 stuck at a040: array(s) P2 have no legal state then")
    assert failure_place(m1) == (7, "port", "P2")
    m2 = ("configuration 3 (e04 Reboost, 120/18:30) side stbd: no legal orientation — array S4 "
          "has no legal state for any SARJ choice: power red; array S1 has no legal state")
    assert failure_place(m2) == (3, "stbd", "S1 S4")
    m3 = "no reachable legal state for the port side at e09 (Docking, 201/02:40:00): 4 ..."
    assert failure_place(m3) == (None, "port", "")


def test_severity_infeasible_first_then_worst_delta(easy2, variants_file):
    inst, plan = easy2
    ctx = SweepContext(inst, tuple(plan))
    rows = [run_variant(ctx, v) for v in read_variants(variants_file) + [OVERLAP]]
    status = {r.name: r.status for r in rows}
    assert status["cannot move: overlaps the purge"] == REJECTED
    assert all(s == FEASIBLE for n, s in status.items() if not n.startswith("cannot"))
    ranked = sorted(rows, key=severity)
    feasible = [r.delta for r in ranked if r.status == FEASIBLE]
    assert feasible == sorted(feasible, reverse=True)  # lexicographic, worst first
    assert ranked[-1].status == REJECTED
    fake = rows[0].__class__(**(rows[0].as_dict() | {"status": INFEASIBLE, "delta": (),
                                                     "tiers": (), "baseline": (), "score": ()}))
    assert sorted(rows + [fake], key=severity)[0] is fake


# --- local runs -----------------------------------------------------------------------------

def test_local_pool_gives_the_one_by_one_rows(easy2, variants_file, tmp_path):
    inst, plan = easy2
    ctx = SweepContext(inst, tuple(plan))
    vs = read_variants(variants_file) + [OVERLAP]
    one_by_one = [run_variant(ctx, v) for v in vs]
    seen = []
    rows, resumed = run_sweep(ctx, vs, tmp_path, workers=2, on_row=seen.append)
    assert resumed == 0 and [r.id for r in rows] == [v.id for v in vs]
    assert _no_seconds(rows) == _no_seconds(one_by_one)
    assert sorted(r.id for r in seen) == sorted(v.id for v in vs)
    recs = _csv_records(tmp_path / "sweep.csv")
    assert list(recs[0]) == COLUMNS and sorted(r["id"] for r in recs) == sorted(r.id for r in rows)
    doc = json.loads((tmp_path / "sweep.json").read_text())
    assert doc["complete"] and doc["finished"] == len(vs) == len(doc["rows"])


def test_cli_sweep_summary_and_exit(tmp_path, capsys):
    """medium-1's bga-p2 stuck at a040 has no valid plan (docs/whatif.md): it leads the
    summary, with where it fails, and the exit code is 1."""
    vfile = tmp_path / "v.toml"
    vfile.write_text('[[variant]]\nstuck = "bga-p2=40"\n\n[[variant]]\n'
                     'stuck = "sarj-port=0@201/02:40"\n')
    out = tmp_path / "out"
    code = main(["sweep", str(INSTANCES / "medium-1"), "--variants", str(vfile), "-o", str(out),
                 "--workers", "2"])
    assert code == 1
    text = capsys.readouterr().out
    lines = text.splitlines()
    assert "1 without a valid plan" in lines[0]
    assert lines[2].startswith("infeasible") and "--stuck bga-p2=40" in lines[2]
    assert "configuration 7, side port, arrays P2" in lines[3]
    assert lines[4].startswith("feasible")
    rows = {r.changes: r for r in read_rows(out / "sweep.csv")}
    bad = rows["--stuck bga-p2=40"]
    assert (bad.status, bad.fail_configuration, bad.fail_side, bad.fail_arrays) == (
        INFEASIBLE, 7, "port", "P2")
    good = rows["--stuck sarj-port=0@201/02:40"]
    assert good.plan_valid is False and good.verdict == "worse"
    assert good.delta == tuple(n - o for o, n in zip(good.baseline, good.score, strict=True))


def test_cli_bad_input_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[variant]]\nmove = "e42=120/03:00"\n')
    out = tmp_path / "out"
    assert main(["sweep", str(INSTANCES / "easy-2"), "--variants", str(bad), "-o", str(out)]) == 2
    assert "e42" in capsys.readouterr().err and not out.exists()
    bad.write_text("[[variant]\n")
    assert main(["sweep", str(INSTANCES / "easy-2"), "--variants", str(bad), "-o", str(out)]) == 2
    assert main(["sweep", str(INSTANCES / "easy-2"), "-o", str(out)]) == 2
    assert not out.exists()


def test_resume_runs_only_the_rest(variants_file, tmp_path, capsys):
    full = tmp_path / "full"
    args = ["sweep", str(INSTANCES / "easy-2"), "--variants", str(variants_file), "--workers", "2"]
    main(args + ["-o", str(full)])
    capsys.readouterr()
    done = _csv_records(full / "sweep.csv")
    part = tmp_path / "part"
    part.mkdir()
    with open(full / "sweep.csv") as fh:
        lines = fh.read().splitlines(keepends=True)
    # the header, two finished rows, and a third cut short by a crash
    (part / "sweep.csv").write_text("".join(lines[:3]) + lines[3][:25])
    assert main(args + ["-o", str(part), "--resume"]) == 0
    assert "(2 from an earlier run)" in capsys.readouterr().out
    again = _csv_records(part / "sweep.csv")
    ids = [r["id"] for r in again]
    assert len(ids) == len(set(ids)) == len(done)
    assert again[:2] == done[:2]  # kept as written, seconds and all: not re-run
    strip = [{k: v for k, v in r.items() if k != "seconds"} for r in done]
    assert sorted(strip, key=lambda r: r["id"]) == sorted(
        ({k: v for k, v in r.items() if k != "seconds"} for r in again), key=lambda r: r["id"])
    # a resume with nothing left runs nothing
    assert main(args + ["-o", str(part), "--resume"]) == 0
    assert f"({len(done)} from an earlier run)" in capsys.readouterr().out
    assert _csv_records(part / "sweep.csv") == again


def test_energy_simulate_same_report_in_a_pool():
    assert simulate(runs=4, seed=3, workers=2).to_json() == simulate(runs=4, seed=3).to_json()


# --- a real Dask cluster on 127.0.0.1 -------------------------------------------------------

def _dask_cli() -> list[str]:
    exe = Path(sys.executable).with_name("dask")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "dask"]


def _wait_for(pred, what: str, timeout: float = TIMEOUT):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        got = pred()
        if got:
            return got
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


NO_TRIM_YAML = """\
distributed:
  nanny:
    pre-spawn-environ:
      MALLOC_TRIM_THRESHOLD_: null
"""


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker`` processes (process groups of their own,
    killed at the end), importing this checkout's sacoplan and the tests' task module."""
    pytest.importorskip("distributed")
    from distributed import Client

    d = tmp_path_factory.mktemp("dask")
    (d / "config").mkdir()
    (d / "config" / "sweep.yaml").write_text(NO_TRIM_YAML)  # as docs/sweep.md advises
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT / "src"), str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")]),
        DASK_CONFIG=str(d / "config"))
    info = d / "scheduler.json"
    procs = []

    def start(args: list[str], log: str) -> subprocess.Popen:
        p = subprocess.Popen(_dask_cli() + args, cwd=d, env=env, start_new_session=True,
                             stdout=open(d / log, "w"), stderr=subprocess.STDOUT)
        procs.append(p)
        return p

    try:
        start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address",
               "127.0.0.1:0", "--scheduler-file", str(info)], "scheduler.log")
        _wait_for(lambda: info.exists() and info.stat().st_size, "the scheduler", 120)
        address = json.loads(info.read_text())["address"]
        workers = [start(["worker", address, "--nworkers", "1", "--nthreads", "1",
                          "--no-dashboard", "--local-directory", str(d / f"w{i}")],
                         f"worker{i}.log") for i in (1, 2)]
        with Client(address, timeout=120) as client:
            client.wait_for_workers(2, timeout=120)
            trim = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
            assert list(trim.values()) == [None, None]
        yield address, workers, d
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=60)


def test_cluster_rows_equal_local_rows(cluster, variants_file, tmp_path, capsys):
    address, _, _ = cluster
    args = ["sweep", str(INSTANCES / "easy-2"), "--variants", str(variants_file)]
    assert main(args + ["-o", str(tmp_path / "local"), "--workers", "2"]) == 0
    assert main(args + ["-o", str(tmp_path / "dask"), "--scheduler", address]) == 0
    local = read_rows(tmp_path / "local" / "sweep.csv")
    remote = read_rows(tmp_path / "dask" / "sweep.csv")
    assert len(local) == 5 and _no_seconds(remote) == _no_seconds(local)
    doc = json.loads((tmp_path / "dask" / "sweep.json").read_text())
    assert doc["where"] == address and doc["complete"]


def test_cluster_energy_simulate_equals_local(cluster):
    address, _, _ = cluster
    assert (simulate(runs=4, seed=5, scheduler=address).to_json()
            == simulate(runs=4, seed=5).to_json())


def test_cluster_gets_the_shared_input_once_per_worker(cluster, tmp_path):
    from sweep_tasks import CountsUnpickling, log_of

    address, _, _ = cluster
    log = tmp_path / "unpickled"
    got = dict(run_tasks(log_of, CountsUnpickling(str(log)), range(20), scheduler=address))
    assert sorted(got) == list(range(20))
    workers = {pid for _, pid in got.values()}
    unpickled = log.read_text().split()
    assert {int(p) for p in unpickled} >= workers and len(unpickled) <= 2  # not per task


def test_killed_worker_loses_no_task(cluster, tmp_path):
    """Item 0 blocks on a worker until the test kills that worker: Dask runs it again on a
    worker that is alive, and every index comes back once."""
    from sweep_tasks import square_blocking_once

    address, _, _ = cluster
    got: list = []
    errors: list = []

    def run():
        try:
            got.extend(run_tasks(square_blocking_once, str(tmp_path), range(8),
                                 scheduler=address))
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    th = threading.Thread(target=run)
    th.start()
    pid = int(_wait_for(lambda: (tmp_path / "pid").exists() and (tmp_path / "pid").read_text(),
                        "the blocking task"))
    os.kill(pid, signal.SIGKILL)
    _wait_for(lambda: not Path(f"/proc/{pid}").exists(), "the worker to die", 120)
    (tmp_path / "go").write_text("")
    th.join(TIMEOUT)
    assert not th.is_alive() and not errors
    assert sorted(got) == [(i, i * i) for i in range(8)]
    attempts = (tmp_path / "attempts").read_text().split()
    assert len(attempts) >= 2 and attempts[0] == str(pid) and attempts[-1] != str(pid)


def test_a_task_the_cluster_cancels_is_submitted_again(cluster, tmp_path):
    """Item 0 is cancelled on the scheduler (by another client, forcibly) while it runs: the
    sweep submits it again instead of failing, and every index comes back once."""
    from distributed import Client, Future
    from sweep_tasks import square_waits_once

    address, _, _ = cluster
    got: list = []
    errors: list = []

    def run():
        try:
            got.extend(run_tasks(square_waits_once, str(tmp_path), range(8), scheduler=address))
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    th = threading.Thread(target=run)
    th.start()
    key = _wait_for(lambda: (tmp_path / "key").exists() and (tmp_path / "key").read_text(),
                    "the waiting task")
    with Client(address, timeout=120) as other:
        other.cancel([Future(key, client=other)], force=True)
    (tmp_path / "go").write_text("")
    th.join(TIMEOUT)
    assert not th.is_alive() and not errors, errors
    assert sorted(got) == [(i, i * i) for i in range(8)]
    assert len((tmp_path / "attempts").read_text().split()) >= 2


def test_sweep_survives_a_killed_worker(cluster, easy2, tmp_path):
    """A whole worker (its nanny and process) killed once the first row is written: the sweep
    still finishes every variant, each row once, as the local run has them."""
    address, workers, _ = cluster
    inst, plan = easy2
    report = validate_plan(inst, plan, DEFAULT)
    vs = stuck_each(inst, plan, report)[:16]
    vfile = tmp_path / "v.toml"
    vfile.write_text("".join(f'[[variant]]\nname = "{v.name}"\nstuck = "{v.changes[0].text()[8:]}"'
                             "\n\n" for v in vs))
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "src"),
                                                      os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-m", "sacoplan.cli", "sweep",
                             str(INSTANCES / "easy-2"), "--variants", str(vfile),
                             "--scheduler", address, "-o", str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _wait_for(lambda: (out / "sweep.csv").exists()
                  and len(_csv_records(out / "sweep.csv")) >= 1, "the first row")
        os.killpg(workers[1].pid, signal.SIGKILL)
        text, _ = proc.communicate(timeout=TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, text
    rows = read_rows(out / "sweep.csv")
    assert sorted(r.id for r in rows) == sorted(v.id for v in read_variants(vfile))
    ctx = SweepContext(inst, tuple(plan))
    assert _no_seconds(rows) == _no_seconds([run_variant(ctx, v) for v in read_variants(vfile)])


# --- --insert-each (issue 26) ---------------------------------------------------------------

DEBRIS = "Maneuver (debris-avoidance)"


def test_insert_each_one_variant_per_step(easy2):
    from sacoplan.sweep.variants import insert_each, parse_insert_each, variant_start

    inst, _ = easy2
    event = parse_insert_each(f"{DEBRIS}+30m,beta=-17")
    vs = insert_each(inst, event, 120)
    starts = [variant_start(v) for v in vs]
    assert starts == list(range(inst.horizon_start, inst.horizon_end, 120))
    assert all(v.changes[0].minutes == 30 and v.changes[0].beta == -17 for v in vs)
    assert vs[0].name == f"{DEBRIS} at 120/00:00 for 30m"
    assert [v.id for v in insert_each(inst, event, 120)] == [v.id for v in vs]  # stable
    with pytest.raises(Exception, match="KIND\\+DURATION"):
        parse_insert_each(f"{DEBRIS}@120/00:00")


def test_cli_insert_each_when_can_a_maneuver_still_be_taken(tmp_path, capsys):
    """easy-2's plan with a turn of bga-p1 at 120/13:53:20 (test_whatif's hand-worked case),
    a 30-minute maneuver every 30 minutes: the one at 13:30 (over the turn) breaks the plan,
    the one at 14:00 does not; those that start in a water dump, purge or reboost do not
    apply (rejected, saying where they fall); every other one has a valid re-plan."""
    from sacoplan.plan.actions import Action, format_plan

    inst = load("easy-2")
    plan = solve(inst, DEFAULT).actions + [Action(50000, "turn-pos", ("bga-p1", "a184",
                                                                       "a194"), 34)]
    path = tmp_path / "turn.pddl"
    path.write_text(format_plan(plan))
    out = tmp_path / "out"
    code = main(["sweep", str(INSTANCES / "easy-2"), "--plan", str(path), "--insert-each",
                 f"{DEBRIS}+30m", "--step", "30m", "-o", str(out), "--workers", "2",
                 "--no-report", "--top", "100"])
    assert code == 0
    rows = {r.name.split(" at ")[1].split(" for ")[0]: r for r in read_rows(out / "sweep.csv")}
    assert len(rows) == len(range(inst.horizon_start, inst.horizon_end, 30))
    assert rows["120/13:30"].plan_valid is False and rows["120/14:00"].plan_valid is True
    assert rows["120/03:30"].status == REJECTED and "falls in e02 Water Dump" in \
        rows["120/03:30"].failure
    assert rows["121/06:00"].status == REJECTED  # would end past the horizon end
    assert {r.status for r in rows.values()} == {FEASIBLE, REJECTED}
    assert sum(r.plan_valid is False for r in rows.values()) == 1
    text = capsys.readouterr().out
    rejected = [line for line in text.splitlines() if line.startswith("rejected")]
    assert len(rejected) == sum(r.status == REJECTED for r in rows.values())
    assert all(" falls in e0" in line or "would end at" in line or " overlaps " in line
               for line in rejected), rejected  # the reason, not the change repeated
    assert not (out / "sweep.html").exists() and "sweep.html" not in text


def test_insert_in_a_variants_file_is_the_whatif_change(easy2, tmp_path):
    from sacoplan.whatif import parse_insert

    v = tmp_path / "v.toml"
    v.write_text(f'[[variant]]\ninsert = "{DEBRIS}@120/13:50+30m"\n')
    (got,) = read_variants(v)
    assert got.changes == (parse_insert(f"{DEBRIS}@120/13:50+30m"),)
    v.write_text(f'[[variant]]\ninsert = "{DEBRIS}@120/03:50+30m"\n')
    out = tmp_path / "out"
    assert main(["sweep", str(INSTANCES / "easy-2"), "--variants", str(v), "-o", str(out)]) == 2
    assert not out.exists()


# --- two sweeps, one OUT (issue 26) ---------------------------------------------------------

def _sweep_cmd(vfile, out):
    return [sys.executable, "-m", "sacoplan.cli", "sweep", str(INSTANCES / "easy-2"),
            "--variants", str(vfile), "-o", str(out), "--workers", "1"]


def test_a_sweep_meeting_another_in_progress_exits_2_and_writes_nothing(variants_file,
                                                                        tmp_path):
    from sacoplan.atomic import RUN, holding

    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    with holding(out, RUN):  # as the first sweep holds it
        r = subprocess.run(_sweep_cmd(variants_file, out), cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1] == (
        f"sacoplan: error: {out} is being written by another sacoplan (pid {os.getpid()})")
    assert not (out / "sweep.csv").exists()


def test_several_sweeps_into_one_out_at_once(variants_file, tmp_path):
    """Three sweeps started together: each finishes whole or stops with the busy message;
    the CSV left has every variant once."""
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    procs = [subprocess.Popen(_sweep_cmd(variants_file, out), cwd=ROOT, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for _ in range(3)]
    results = [(p.wait(timeout=TIMEOUT), p.stderr.read()) for p in procs]
    assert 0 in [rc for rc, _ in results]
    for rc, err in results:
        assert rc in (0, 2), err
        if rc == 2:
            assert "is being written by another sacoplan (pid " in err.splitlines()[-1], err
        assert ".out." not in err
    rows = read_rows(out / "sweep.csv")
    assert len(rows) == len({r.id for r in rows}) == len(read_variants(variants_file))
    assert json.loads((out / "sweep.json").read_text())["complete"]
    assert (out / "sweep.html").exists()
