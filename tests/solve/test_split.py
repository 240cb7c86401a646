"""The two sides on two cores (``solve.split``): the same solution as one process, whatever
the child does, and start times passed on only once they are settled."""

from __future__ import annotations

import multiprocessing
import os
import threading

import numpy as np
import pytest
from examples import make_instance
from support import load
from test_flexible import EVENTS

from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve import split
from sacoplan.solve.horizon import Candidate, Node
from sacoplan.solve.solver import SPLIT_MIN_CONFIGS, solve


@pytest.fixture(autouse=True)
def _no_other_thread():
    """``split.can_fork`` refuses beside another thread: let threads an earlier test left
    (an engine's output reader, a pool's worker) end first, so that these tests run the
    split they are about."""
    for t in threading.enumerate():
        if t is not threading.main_thread():
            t.join(timeout=60)
    left = [t.name for t in threading.enumerate() if t is not threading.main_thread()]
    assert not left, f"threads still running before a split test: {left}"


def _same(a, b) -> None:
    """Two solutions are the same plan, bounds and per-side results."""
    assert a.actions == b.actions
    assert a.score == b.score
    assert a.bounds == b.bounds
    for x, y in zip(a.sides, b.sides, strict=True):
        assert (x.side, x.actions, x.levels, x.states, x.starts) == \
            (y.side, y.actions, y.levels, y.states, y.starts)
    if a.horizon is None or b.horizon is None:
        assert a.horizon is b.horizon is None
        return
    ha, hb = a.horizon, b.horizon
    assert (ha.config_levels, ha.plan_tiers, ha.plan_bound, ha.guides) == \
        (hb.config_levels, hb.plan_tiers, hb.plan_bound, hb.guides)
    assert ha.stages() == hb.stages()  # the starboard projections recomputed on demand


def _counting(monkeypatch) -> list[int]:
    """Counts the forks ``split.solve_sides`` makes (so a test knows the split ran)."""
    calls: list[int] = []
    real = split.solve_sides

    def counted(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr("sacoplan.solve.solver.split_sides", counted)
    return calls


@pytest.mark.parametrize(("name", "greedy"), [("easy-1", False), ("easy-1", True),
                                              ("medium-2", False), ("medium-2", True),
                                              ("hard-1", False)])
def test_two_processes_give_the_serial_solution(name: str, greedy: bool, monkeypatch) -> None:
    inst = load(name)
    serial = solve(inst, DEFAULT, greedy=greedy, workers=1)
    calls = _counting(monkeypatch)
    both = solve(inst, DEFAULT, greedy=greedy, workers=2)
    assert calls == [1]
    _same(both, serial)


def test_the_child_is_reaped_by_the_time_solve_returns(monkeypatch) -> None:
    pids: list[int] = []
    real_fork = os.fork

    def fork() -> int:
        pid = real_fork()
        if pid:
            pids.append(pid)
        return pid

    monkeypatch.setattr(os, "fork", fork)
    solve(load("easy-2"), DEFAULT, workers=2)
    assert len(pids) == 1
    with pytest.raises(ChildProcessError):  # waited for already: no zombie left behind
        os.waitpid(pids[0], os.WNOHANG)


def test_moved_start_times_reach_the_starboard_side(monkeypatch) -> None:
    # test_flexible's instance: the port side must move the Water Dump earlier; the
    # starboard side plans with the moved start, which only the pipe can tell it
    dump = np.full((360, 360), 2, dtype=np.uint8)
    dump[0:11, :] = 0
    purge = np.full((360, 360), 2, dtype=np.uint8)
    purge[175:186, :] = 0
    inst = make_instance(EVENTS, {("P1", "P", "Water Dump"): dump,
                                  ("P1", "P", "Prop Purge"): purge})
    serial = solve(inst, DEFAULT, workers=1)
    assert serial.sides[0].starts != [c.start_s for c in inst.configurations]
    assert serial.sides[1].starts == serial.sides[0].starts
    calls = _counting(monkeypatch)
    _same(solve(inst, DEFAULT, workers=2), serial)
    assert calls == [1]


@pytest.mark.parametrize("trouble", ["raises", "exits", "asks"])
def test_whatever_the_child_does_the_solution_is_the_serial_one(trouble: str,
                                                                monkeypatch) -> None:
    inst = load("easy-2")
    serial = solve(inst, DEFAULT, workers=1)
    answered: list[object] = []
    real = split.solve_sides

    def broken(*a, **k):
        answered.append(real(*a, **k))
        return answered[-1]

    def child(*a, **k):  # runs in the forked child only
        if trouble == "raises":
            raise RuntimeError("a bug in the child")
        if trouble == "exits":
            os._exit(3)
        return ("serial", "the serial solve must decide")

    monkeypatch.setattr(split, "_starboard", child)
    monkeypatch.setattr("sacoplan.solve.solver.split_sides", broken)
    _same(solve(inst, DEFAULT, workers=2), serial)
    assert answered == [None]  # the split gave up, and the serial solve answered


def _chain(ts: list[int], parent: Node | None = None) -> list[Node]:
    out = []
    for t in ts:
        parent = Node(Candidate((), ()), [], 0, parent, t=t)
        out.append(parent)
    return out


def test_settler_sends_a_start_once_every_node_descends_from_it() -> None:
    sent: list[tuple[int, int]] = []
    options = [[0], [100, 50], [200], [300, 250], [400, 350]]
    settler = split.Settler(lambda ci, t: sent.append((ci, t)), options)
    root = Node(Candidate((), ()), [], 0, None)
    a0, a1 = _chain([0, 50], root)  # configurations 0 and 1
    # configuration 2: two nodes with one parent: configurations 0 and 1 are settled, and 2
    # too (its one option)
    b, c = _chain([200], a1)[0], _chain([200], a1)[0]
    settler(2, [b, c])
    assert sent == [(1, 50)]  # configurations 0 and 2 have one option: nothing to send
    assert settler.settled == 2
    # configuration 3: children of b and c (different parents) at different starts: 3 is
    # open
    d, e = _chain([300], b)[0], _chain([250], c)[0]
    settler(3, [d, e])
    assert sent == [(1, 50)] and settler.settled == 2
    # configuration 4: both descend from e: configurations 2 and 3 are settled, 3 at 250
    f, g = _chain([400], e)[0], _chain([350], e)[0]
    settler(4, [f, g])
    assert sent == [(1, 50), (3, 250)] and settler.settled == 3
    settler.finish([0, 50, 200, 250, 350])
    assert sent == [(1, 50), (3, 250), (4, 350)] and settler.settled == 4


def test_settler_sends_a_start_every_path_chose_before_the_paths_join() -> None:
    sent: list[tuple[int, int]] = []
    options = [[0], [100, 50], [200, 150], [300, 250]]
    settler = split.Settler(lambda ci, t: sent.append((ci, t)), options)
    root = Node(Candidate((), ()), [], 0, None)
    # two paths that never join after the root, both at 50 in configuration 1 and 150 in 2
    p = _chain([0, 50, 150], root)
    q = _chain([0, 50, 150], root)
    settler(2, [p[-1], q[-1]])
    assert sent == [(1, 50), (2, 150)] and settler.settled == 2
    # configuration 3: they choose differently: 3 stays open until the search ends
    settler(3, [_chain([300], p[-1])[0], _chain([250], q[-1])[0]])
    assert sent == [(1, 50), (2, 150)] and settler.settled == 2
    settler.finish([0, 50, 150, 250])
    assert sent[-1] == (3, 250) and settler.settled == 3


def test_settler_keeps_a_start_open_below_a_later_agreement() -> None:
    sent: list[tuple[int, int]] = []
    options = [[0], [100, 50], [200]]
    settler = split.Settler(lambda ci, t: sent.append((ci, t)), options)
    root = Node(Candidate((), ()), [], 0, None)
    # configuration 1 differs between the paths, configuration 2 agrees: nothing is settled
    settler(2, [_chain([0, 100, 200], root)[-1], _chain([0, 50, 200], root)[-1]])
    assert sent == [] and settler.settled == 0


def test_settled_starts_wait_for_the_pipe_only_where_there_is_a_choice() -> None:
    recv, send = multiprocessing.Pipe(duplex=False)
    starts = split.SettledStarts([[0], [100, 50], [200]], recv)
    assert len(starts) == 3
    assert starts[0] == [0] and starts[2] == [200]  # no message needed
    assert not recv.poll()
    send.send((1, 50))
    assert starts[1] == [50]
    assert starts[1] == [50]  # kept: asked twice, read once
    send.close()
    recv.close()


def test_the_default_splits_large_instances_only(monkeypatch) -> None:
    calls = _counting(monkeypatch)
    small = load("medium-1")
    assert len(small.configurations) < SPLIT_MIN_CONFIGS
    solve(small, DEFAULT)
    assert calls == []
    hard = load("hard-1")
    assert len(hard.configurations) >= SPLIT_MIN_CONFIGS
    solve(hard, DEFAULT, greedy=True)
    assert calls == [1]
    solve(hard, DEFAULT, greedy=True, workers=1)
    assert calls == [1]


def test_no_fork_beside_another_thread() -> None:
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert not split.can_fork()
    finally:
        stop.set()
        t.join()
    assert split.can_fork()
