"""A planner's plan of a compiled problem, back in RULINGS §8 terms (horizon time, whole
seconds, no bookkeeping)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from fractions import Fraction
from typing import Protocol

from sacoplan.model.joints import BOOKKEEPING_PREFIX
from sacoplan.pddl.domain import TRACK, UNTRACK
from sacoplan.pddl.mapback import MapBack
from sacoplan.pddl.problem import CompiledProblem
from sacoplan.plan.actions import Action, angle_name, angle_value

__all__ = ["to_plan_actions", "track_start", "whole_seconds", "timed_items", "open_tracks"]

Item = tuple[Fraction, str, tuple[str, ...], Fraction]


def whole_seconds(x: Fraction | float | int) -> int:
    """The nearest whole second (halves down). Durations in the model are whole seconds and
    every deadline and no-turn boundary is a whole second that a plan action may touch but
    not cross, so rounding an engine's start to the nearest second keeps each action inside
    the same bounds: an engine's epsilon separations (LPG 0.0002, TAMER 0.01, Aries 0.1)
    vanish, and an autotrack started inside its (track-allowed) window lands on the
    configuration start."""
    return math.ceil(Fraction(x) - Fraction(1, 2))


def to_plan_actions(problem: CompiledProblem | MapBack, plan: object,
                    lines: Sequence[int] | None = None) -> list[Action]:
    """A planner's plan for ``problem`` as RULINGS §8 actions in horizon time: bookkeeping
    (``sc-``) dropped, ``sc-untrack`` turned into the carried autotrack it ends, times shifted
    by ``offset_s`` and rounded to whole seconds (``whole_seconds``).

    Accepts a UP ``TimeTriggeredPlan``, ``(start, name, args, duration)`` tuples, or
    ``Action``s in problem time; ``lines``, one per item, are the plan file's line numbers
    the actions keep (for the validator's messages)."""
    out = []
    running = dict(problem.tracks_to_end)  # carried autotracks not (yet) stopped
    items = timed_items(plan)
    numbers = list(lines) if lines is not None else [0] * len(items)
    for (start, name, args, dur), line in zip(items, numbers, strict=True):
        if name == "sc-untrack":  # the stop, within SETTLE of its whole second
            j, to = args
            t0, frm = problem.carried[j]
            end = problem.offset_s + whole_seconds(start)
            out.append(Action(t0, "autotrack", (j, angle_name(frm), to), end - t0, line))
            running.pop(j, None)
            continue
        if name.startswith(BOOKKEEPING_PREFIX):
            continue
        out.append(Action(problem.offset_s + whole_seconds(start), name, tuple(args),
                          whole_seconds(dur), line))
    for j, to in running.items():  # the horizon's: tracking to its end
        t0, frm = problem.carried[j]
        out.append(Action(t0, "autotrack", (j, angle_name(frm), to),
                          problem.offset_s + problem.end_s - t0))
    out.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return out


def track_start(problem: CompiledProblem | MapBack, start: Fraction | float | int) -> int:
    """Where an ``sc-track`` the engine starts at plan time ``start`` puts the autotrack's
    start, on the horizon's clock: a window's ``sc-track`` is the autotrack that starts at
    the window's end (its configuration start), whenever the engine put it."""
    if problem.is_window:
        return problem.offset_s + problem.end_s
    return problem.offset_s + whole_seconds(start)


def timed_items(plan: object) -> list[Item]:
    """An engine's plan (UP plan object) as ``(start, name, args, duration)`` items."""
    items: list[Item] = []
    if hasattr(plan, "timed_actions"):
        for start, ai, dur in plan.timed_actions:
            items.append((Fraction(start), ai.action.name.lower(),
                          tuple(str(p).lower() for p in ai.actual_parameters),
                          Fraction(dur or 0)))
        return items
    for x in plan:  # type: ignore[attr-defined]
        if isinstance(x, Action):
            items.append((Fraction(x.start), x.name, x.args, Fraction(x.duration)))
        else:
            s, n, a, d = x
            items.append((Fraction(s), str(n).lower(), tuple(a), Fraction(d)))
    return items


class _Step(Protocol):
    """A plan line as the readers give it (``PlanLine``, ``IpcStep``)."""

    @property
    def start(self) -> Fraction: ...
    @property
    def name(self) -> str: ...
    @property
    def args(self) -> tuple[str, ...]: ...


def open_tracks(problem: CompiledProblem | MapBack, steps: Iterable[_Step]
                ) -> dict[str, tuple[int, int]]:
    """The autotracks running at the end of a window's plan (joint -> absolute start, FROM
    angle): those carried in that no ``sc-untrack`` stopped, and those an ``sc-track``
    starts; the next window, or the horizon end, closes them."""
    tracks = dict(problem.carried)
    for s in sorted(steps, key=lambda s: s.start):
        if s.name == UNTRACK.name and s.args:
            tracks.pop(s.args[0], None)
        elif s.name == TRACK.name and len(s.args) == 2:
            tracks[s.args[0]] = (track_start(problem, s.start), angle_value(s.args[1]))
    return tracks
