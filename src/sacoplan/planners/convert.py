"""An engine's plan lines → plan-file actions (RULINGS §8) on the horizon's clock, and what a
window plan leaves behind (open autotracks) or gets wrong (actions past the window's end).

Times are snapped to whole seconds first (``snap_seconds``); the compiler's
``to_plan_actions`` then drops the bookkeeping actions and rebuilds carried autotracks.
``lines_to_actions`` is the reading for a problem that is not compiled (toys, tests): the same
snapping, bookkeeping dropped by name, the offset added. The bookkeeping names the chain reads
(``sc-track``, ``sc-untrack``) are the domain's handles (``pddl.domain``).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from sacoplan.model.joints import BOOKKEEPING_PREFIX
from sacoplan.pddl import CompiledProblem, to_plan_actions
from sacoplan.pddl.mapping import open_tracks, whole_seconds
from sacoplan.plan.actions import Action
from sacoplan.planners.chain import OpenTracks
from sacoplan.planners.engines.planlines import read_plan_lines


def snap_seconds(x: Fraction | float) -> int:
    """An engine time in whole seconds, as the compiled model reads it
    (``pddl.mapping.whole_seconds``: the nearest second). Engines' fractions are their
    epsilon separations (LPG 0.0002, TAMER 0.01, Aries 0.1) and the model's timed literals
    sit a tenth of a second off the whole seconds, never on them (docs/pddl.md, Time)."""
    return whole_seconds(x)


def lines_to_actions(lines: list[str] | tuple[str, ...], offset_s: int = 0) -> list[Action]:
    """Plan actions of an engine plan: bookkeeping actions dropped, times snapped to whole
    seconds (``snap_seconds``) and shifted by ``offset_s``."""
    return [Action(offset_s + snap_seconds(r.start), r.name, r.args, snap_seconds(r.duration))
            for r in read_plan_lines(lines)
            if not r.name.startswith(BOOKKEEPING_PREFIX)]


def convert(problem: object, lines: list[str] | tuple[str, ...]) -> list[Action]:
    """Engine lines → plan actions on the horizon's clock, through the compiler's
    ``to_plan_actions`` (it knows its bookkeeping actions and rounds to whole seconds)."""
    return list(to_plan_actions(problem, [  # type: ignore[arg-type]
        (r.start, r.name, r.args, r.duration)
        for r in read_plan_lines(lines)]))


def open_after(problem: CompiledProblem, lines: list[str] | tuple[str, ...]) -> OpenTracks:
    """The autotracks running at the end of a window plan's lines (``pddl.open_tracks``)."""
    return open_tracks(problem, read_plan_lines(lines))


def outside_window(actions: Sequence[Action], lo: int, hi: int) -> str:
    """Why a window plan does not fit its window [lo, hi] (empty when it does). The window's
    TILs close at ``hi`` (the configuration start), but an engine may ignore them (LPG does);
    an action running past ``hi`` would leave the next window a state the plan only reaches
    later, so such a plan is no plan of the window."""
    for a in sorted(actions, key=lambda a: -a.end):
        if a.name == "segment" or a.name == "autotrack" and a.start < lo:
            continue  # a carried autotrack starts before lo; it ends inside (sc-untrack)
        if a.end > hi or a.start < lo:
            return (f"({a.name} {' '.join(a.args)}) at {a.start}-{a.end} s runs past the "
                    f"window's end at {hi} s (the configuration start; its deadline TILs "
                    "were ignored)")
    for a in actions:
        if a.name == "autotrack" and a.end > hi:
            return (f"(autotrack {' '.join(a.args)}) ends at {a.end} s, past the window's end "
                    f"at {hi} s")
    return ""
