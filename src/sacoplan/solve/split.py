"""The two sides of a solve on two cores: the starboard side in a forked process.

Why: the sides share nothing but the event times (docs/decisions.md, "The two sides on two
cores"). Their bounds (``bounds.side_bounds``) and their searches are independent, except that
the starboard side plans with the start times the port side chose for the flexible events.
Those are only known once the port side's search ends, but most of them are settled long
before: every plan the port search can still return descends from a node of its current
frontier, so a start that every frontier node's path chose is final. The port side sends
each settled start time down a pipe as it learns it (``Settler``), and the starboard search,
a few stages behind, waits only where a configuration has more than one start to choose from
and the port side has not settled it yet (``SettledStarts``).

The result is the serial solve's, exactly: the same searches on the same inputs, only in two
processes. Whenever the serial solve would take another way (a bound without a path, a side
without a plan, the fallback to nominal times) or anything goes wrong in the child, the
caller is told to solve serially (``None``), so that every exception and message is the
serial one too. The tests compare both ways on three bundled instances and on one whose
port side moves a flexible start (``tests/solve/test_split.py``).

Only with fork (Linux), in a process that is not itself a pool's or a cluster's worker and
runs no other thread (``can_fork``): forking a threaded process can copy a lock some other
thread holds.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from dataclasses import replace
from multiprocessing.connection import Connection
from typing import Any

from sacoplan.errors import PlanningError
from sacoplan.execute import default_workers
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import HorizonBounds, SideBounds, combine_bounds, side_bounds
from sacoplan.solve.candidates import CandidateSource
from sacoplan.solve.guides import side_guides
from sacoplan.solve.horizon import Node, SideSolution, solve_side


def can_fork() -> bool:
    """Whether this process may fork a helper for the second side (see the module)."""
    if not hasattr(os, "fork") or not sys.platform.startswith("linux"):
        return False
    return (default_workers() >= 2 and multiprocessing.parent_process() is None
            and threading.current_thread() is threading.main_thread()
            and threading.active_count() == 1)


class Settler:
    """The port search's ``on_stage``: sends (configuration, start) for every configuration
    whose start can no longer change, in configuration order.

    A start is settled once every node of the frontier has it on its path: the returned plan
    descends from one of them. That holds where the frontier's paths join in one node, and
    also where they differ in joint states but chose the same start (few configurations have
    a choice, and the search's paths may rejoin slowly): never later than the joined-paths
    rule alone."""

    def __init__(self, send: Callable[[int, int], None], options: Sequence[list[int]]) -> None:
        self._send = send
        self._options = options
        self.settled = -1  # configurations up to this one are settled

    def __call__(self, ci: int, frontier: list[Node]) -> None:
        nodes = list({id(n): n for n in frontier}.values())
        level = ci
        chain: list[int] = []  # the agreed start of each level walked, ci downwards
        split_at = None  # the lowest level walked whose paths chose different starts
        while level > self.settled and nodes:
            if (len(nodes) > 1 and len(self._options[level]) > 1
                    and len({n.t for n in nodes}) > 1):
                split_at = level
            chain.append(nodes[0].t)
            nodes = list({id(n.parent): n.parent for n in nodes
                          if n.parent is not None}.values())
            level -= 1
        if level > self.settled:
            return  # a path shorter than the configurations (not the search's)
        top = ci if split_at is None else split_at - 1
        if top <= self.settled:
            return
        chain.reverse()  # configurations settled + 1 .. ci
        for i, t in enumerate(chain[:top - self.settled], start=self.settled + 1):
            if len(self._options[i]) > 1:
                self._send(i, t)
        self.settled = top

    def finish(self, starts: list[int]) -> None:
        """The search's result: every start not sent yet."""
        for ci in range(self.settled + 1, len(starts)):
            if len(self._options[ci]) > 1:
                self._send(ci, starts[ci])
        self.settled = len(starts) - 1


class SettledStarts(Sequence[list[int]]):
    """The starboard search's ``starts``: a configuration's one option at once, the port
    side's choice among several when the pipe brings it."""

    def __init__(self, options: Sequence[list[int]], conn: Connection) -> None:
        self._options = options
        self._conn = conn
        self._known: dict[int, int] = {}

    def __len__(self) -> int:
        return len(self._options)

    def __getitem__(self, ci):
        if isinstance(ci, slice):
            return [self[i] for i in range(*ci.indices(len(self)))]
        opts = self._options[ci]
        if len(opts) == 1:
            return opts
        while ci not in self._known:
            i, t = self._conn.recv()
            self._known[i] = t
        return [self._known[ci]]


_exiting: list[int] = []  # children that answered and are exiting (``reap``)


def reap() -> None:
    """Wait for the children that have answered. Their exit (unmapping hundreds of MB) took
    25 ms of a hard-1 solve when waited for at once; the solver validates its plan first.
    The solve's CPU (``RUSAGE_CHILDREN``) counts a child once it is waited for."""
    while _exiting:
        os.waitpid(_exiting.pop(), 0)


def solve_sides(inst: Instance, configs: Sequence[Configuration], prefs: Preferences,
                cand_fn: CandidateSource, *, guides: bool, greedy: bool,
                options: list[list[int]], **kw: Any
                ) -> tuple[HorizonBounds, list[SideSolution]] | None:
    """The bounds and both sides' solutions as the serial solve finds them, the starboard
    side in a forked child; None where the serial solve must decide (see the module). A
    child that answered may still be exiting: ``reap`` waits for it."""
    starts_in, starts_out = multiprocessing.Pipe(duplex=False)  # port -> starboard
    answer_in, answer_out = multiprocessing.Pipe(duplex=False)  # starboard -> port
    pid = os.fork()
    if pid == 0:  # the child: never returns
        code = 0
        try:
            starts_out.close()
            answer_in.close()
            answer_out.send(_starboard(inst, configs, prefs, cand_fn, guides, greedy,
                                       SettledStarts(options, starts_in), kw))
        except BaseException:  # noqa: BLE001 - the parent solves serially and says why
            try:
                answer_out.send(("error", traceback.format_exc()))
            except BaseException:  # noqa: BLE001
                code = 1
        finally:
            os._exit(code)
    starts_in.close()
    answer_out.close()
    done = False
    try:
        port_part = side_bounds(inst, prefs, cand_fn.optimum, "port")
        if not port_part.complete:
            return None
        port_fn = cand_fn
        if guides and not greedy:
            port_fn = cand_fn.with_guides(port_part.guides, side_guides(
                inst, prefs, cand_fn.optimum, "port", port_part.stages or {},
                port_part.guides))
        settler = Settler(lambda ci, t: starts_out.send((ci, t)), options)
        port = solve_side(inst, "port", configs, prefs, port_fn, greedy=greedy,
                          starts=options, on_stage=settler, **kw)
        settler.finish(port.starts)
        answer = answer_in.recv()
        done = True
    except PlanningError:
        return None  # the serial solve raises it again, or hands it to its fallback
    except (EOFError, OSError):
        return None  # the child died without an answer: the serial solve gives it
    finally:
        starts_out.close()
        if done:
            _exiting.append(pid)  # reaped by ``reap``: its exit overlaps the caller's work
        else:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        answer_in.close()
    if answer[0] != "ok":
        return None
    _, stbd_part, stbd = answer
    hb = combine_bounds(inst, prefs, cand_fn.optimum, [port_part, stbd_part])
    return hb, [port, stbd]


def _starboard(inst: Instance, configs: Sequence[Configuration], prefs: Preferences,
               cand_fn: CandidateSource, guides: bool, greedy: bool, starts: SettledStarts,
               kw: dict) -> tuple:
    """The child's work: the starboard bounds and search; ("ok", part, solution), or
    ("serial", why) where the serial solve must decide."""
    try:
        part: SideBounds = side_bounds(inst, prefs, cand_fn.optimum, "stbd")
        if not part.complete:
            return ("serial", "a starboard joint has no path of optimal states")
        fn = cand_fn
        if guides and not greedy:
            fn = cand_fn.with_guides(part.guides, side_guides(
                inst, prefs, cand_fn.optimum, "stbd", part.stages or {}, part.guides))
        part = replace(part, stages=None)  # not carried back (``HorizonBounds.stages``)
        stbd = solve_side(inst, "stbd", configs, prefs, fn, greedy=greedy, starts=starts,
                          **kw)
    except PlanningError as exc:
        return ("serial", str(exc))
    return ("ok", part, stbd)
