"""A planner's plan of a compiled problem (``plan.ipc`` steps), checked against the problem's
vocabulary and read back to RULINGS §8 on the horizon's clock.

The planner is not trusted: a step naming an action the domain lacks, an object the problem
lacks (a plan of another problem of the same domain), the wrong number or types of objects, no
duration, or a start past the problem's end is refused with the line; everything else — a turn
in a no-turn event, a missing lock — is the flight rules' to judge, not the reader's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from sacoplan.errors import InputError, excerpt
from sacoplan.model.joints import BOOKKEEPING_PREFIX
from sacoplan.pddl.domain import UNTRACK
from sacoplan.pddl.mapback import MapBack
from sacoplan.pddl.mapping import open_tracks, to_plan_actions
from sacoplan.plan.actions import Action
from sacoplan.plan.ipc import IpcStep

__all__ = ["ReadBack", "read_back"]
# how far past its end a problem's plan may still start something before the reader calls it
# another problem's plan (a window's sc-track may sit a few bookkeeping steps after its end)
END_SLACK_S = 60


@dataclass(frozen=True)
class ReadBack:
    """A compiled problem's plan in §8 terms: its plan actions on the horizon's clock (line
    numbers kept), and the autotracks it leaves running at its end (joint -> absolute start,
    FROM angle), which a window's next window, or the horizon end, closes."""

    actions: tuple[Action, ...]
    open_tracks: dict[str, tuple[int, int]]
    bookkeeping: int  # ``sc-`` steps dropped


def _check(step: IpcStep, mb: MapBack, source: str) -> None:
    where = f"line {step.line}"
    params = mb.actions.get(step.name)
    if params is None:
        raise InputError(f"unknown action {excerpt(step.name)}: not an action of the compiled "
                         "domain (domain.pddl)", file=source, where=where)
    if len(step.args) != len(params):
        raise InputError(f"({step.name} ...) takes {len(params)} object(s) "
                         f"({' '.join(params) or 'none'}), the plan gives {len(step.args)}",
                         file=source, where=where)
    for arg, want in zip(step.args, params, strict=True):
        kind = mb.type_of(arg)
        if kind is None:
            raise InputError(f"object {excerpt(arg)} is not in problem {mb.problem} (a plan "
                             "of another problem?)", file=source, where=where)
        if kind != want:
            raise InputError(f"{arg} is a {kind}; ({step.name} ...) takes a {want} there",
                             file=source, where=where)
    if step.duration is None:
        raise InputError(f"({step.name} ...) has no [DURATION]: every action of the domain "
                         "is durative (a plan line cut off?)", file=source, where=where)
    if step.start > mb.end_s + END_SLACK_S:
        raise InputError(f"starts at {float(step.start):g} s, after problem {mb.problem} "
                         f"ends at {mb.end_s} s (a plan of another problem?)", file=source,
                         where=where)


def read_back(steps: Sequence[IpcStep], mb: MapBack, source: str = "plan") -> ReadBack:
    """``steps`` checked (``_check``) and mapped back (``mapping.to_plan_actions``)."""
    for step in steps:
        _check(step, mb, source)
    running = set(mb.carried)
    for step in sorted(steps, key=lambda s: s.start):
        if step.name == UNTRACK.name:
            joint = step.args[0]
            if joint not in running:
                raise InputError(f"({UNTRACK.name} {' '.join(step.args)}) stops an "
                                 f"autotrack of {joint} that is not running at the "
                                 f"problem's start, or was stopped already", file=source,
                                 where=f"line {step.line}")
            running.discard(joint)
    items = [(s.start, s.name, s.args, s.duration or Fraction(0)) for s in steps]
    actions = to_plan_actions(mb, items, lines=[s.line for s in steps])
    bookkeeping = sum(s.name.startswith(BOOKKEEPING_PREFIX) for s in steps)
    return ReadBack(tuple(actions), open_tracks(mb, steps) if mb.is_window else {},
                    bookkeeping)
