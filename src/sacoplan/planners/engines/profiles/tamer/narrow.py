"""TAMER's window problems narrowed: a stricter copy with fewer ways to reach the same goal
states, so that its search has fewer branches that lead nowhere. Only options are taken away
(static ``can-turn-*`` facts made false, ``stop-open`` timed windows left out), nothing is
added: every plan of the narrowed copy is a plan of the written window problem, which VAL and
the chain check.

Why, measured (CPU seconds of TAMER, weight 1, closed window; docs/planners.md): medium-1
window 7 from the built-in plan's state offers each parked BGA both ways round to each
target (a 20 s turn and a 1 180 s one the other way); TAMER found no plan within 90 s of
CPU, with the longer ways left out in 4.0 s. A carried autotrack is offered a stop per target
and direction (the latest stop from which a turn reaches the target either way round, and
the stop of the embedded plan); one per target is enough for a plan.

What is kept, and why no window loses all its plans by it:

- **The shorter way round** of each turn (both when they take equally long): the two turns
  join the same angles, and the shorter one fits wherever the longer one does (the same
  start, a sub-interval of its no-turn and lock conditions). The turning direction a joint
  ends with changes only the next window's direction cost, not what it may do.
- **One stop per target** of a carried autotrack: the stop at the target itself when there is
  one (no turn: nothing else of the side waits for it), otherwise the one whose turn ends
  first (a SARJ's turns must end before its BGAs may turn). Each stop the compiler offers was
  built to reach its target in time by itself.
- Turns from an angle the joint can no longer reach are dead and left out too.

Two facts are added that no condition reads, for TAMER's search guide (``guide.py``): where
a running turn ends (``mark_headings``; medium-2 window 12) and which stops have passed
(``mark_past_stops``; medium-1 window 1).

One condition is added, for a TAMER fault: a condition an action needs ``over all`` on a fact
that actions change (``parked``, ``idle-track``, …) is also needed ``at start``. TAMER's plan
for medium-2 window 10 started a SARJ's ``lock`` at 11 399.92 while the joint was still
tracking and stopped it (``sc-untrack``, which makes it ``parked``) at 12 599.91, inside the
lock — its ``over all (parked ?j ?a)`` broken; VAL rejected the plan. With the condition at
the start as well TAMER must stop the joint first. Stricter again (the written problem needs
the fact on the open interval; now also at its start).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

from sacoplan.planners.engines.profiles.transform import Transform, require, same_actions

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult

__all__ = ["HEADING", "PAST", "Narrow", "Narrowing", "mark_headings", "mark_past_stops",
           "narrow_window"]

# an effect-only fact of the copy: where a running turn ends (``mark_headings``)
HEADING = "sc-heading"
# another: a carried autotrack's stop whose window has closed (``mark_past_stops``)
PAST = "sc-stop-past"


@dataclass(frozen=True)
class Narrowing:
    """What ``narrow_window`` took away (turn groundings, carried-autotrack stops) and how
    many ``over all`` conditions it also asks at the start."""

    turns: int
    stops: int
    conditions: int = 0


@dataclass(frozen=True)
class Narrow(Transform):
    """The narrowed copy of a window problem (module docstring); how much it took away is
    the result's log message."""

    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """The narrowed copy; ``TransformError`` when ``problem`` has no ``held`` goal (not a
        window of the model: no target to narrow toward). Finding no turn or stop to take
        away is no error: a window may have none (easy-1's, all of them)."""
        from unified_planning.engines.results import LogLevel, LogMessage

        from sacoplan.pddl.domain import HELD

        require(any(HELD.names(g) for g in problem.goals), self, "no (held j c) goal")
        out = problem.clone()
        took = narrow_window(out)
        res = same_actions(problem, out, self)
        res.log_messages = [LogMessage(LogLevel.INFO, f"{self.name}: {took}")]
        return res


def narrow_window(pb: unified_planning.model.Problem) -> Narrowing:
    """Narrow the engine's copy ``pb`` of a window problem in place (module docstring)."""
    from sacoplan.pddl.domain import CAN_TURN, TURN_SIGNS

    em = pb.environment.expression_manager
    facts = _true_facts(pb)
    seconds = _turn_seconds(pb)
    turns = {(sign, *args): node for node, (name, args) in facts.items()
             for sign in TURN_SIGNS if name == CAN_TURN[sign].name}
    dropped_turns = set()
    for key in turns:
        sign, j, a, b = key
        other = (TURN_SIGNS[1 - TURN_SIGNS.index(sign)], j, a, b)
        if other in turns and seconds[other] < seconds[key]:
            dropped_turns.add(key)
    live = {k: v for k, v in turns.items() if k not in dropped_turns}
    from sacoplan.pddl.domain import CAND_LOCK, CAND_PARK

    stops = _stops(pb)
    targets: dict[str, set[str]] = {}
    target_facts = {h.name for h in (CAND_PARK, *CAND_LOCK)}
    for name, args in facts.values():
        if name in target_facts:
            targets.setdefault(args[1], set()).add(args[2])
    kept_stops = set()
    for j, at in stops.items():
        for b in targets.get(j, ()):
            ways = [(0, at[b], b)] if b in at else []
            ways += [(seconds[k], at[k[2]] + seconds[k], k[2]) for k in live
                     if k[1] == j and k[3] == b and k[2] in at]
            if ways:
                kept_stops.add((j, min(ways)[2]))
    all_stops = {(j, a) for j, at in stops.items() for a in at}
    dropped_stops = all_stops - kept_stops
    reach = _reachable(facts, kept_stops, live)
    dropped_turns |= {k for k in live if k[2] not in reach.get(k[1], ())}
    for key in dropped_turns:
        pb.set_initial_value(turns[key], em.FALSE())
    if dropped_stops:
        _drop_stops(pb, dropped_stops)
    conditions = hold_at_start(pb)
    mark_headings(pb)
    mark_past_stops(pb)
    return Narrowing(turns=len(dropped_turns), stops=len(dropped_stops),
                     conditions=conditions)


def mark_headings(pb: unified_planning.model.Problem) -> None:
    """A fact ``(sc-heading ?j ?to)`` true while a turn of ``?j`` to ``?to`` runs (made at its
    start, taken away at its end), for TAMER's guide (``guide.py``): the search state says
    that ``?j`` is turning, not where to. No condition reads it, so the copy's plans are the
    same as without it."""
    import unified_planning.model as m

    from sacoplan.pddl.domain import TURN, TURN_SIGNS

    env = pb.environment
    tm = env.type_manager
    heading = m.Fluent(HEADING, tm.BoolType(), j=tm.UserType("joint"),
                       a=tm.UserType("angle"), environment=env)
    pb.add_fluent(heading, default_initial_value=False)
    for sign in TURN_SIGNS:
        if not TURN[sign].in_problem(pb):  # a window without turns one way round
            continue
        a = pb.action(TURN[sign].name)
        j, to = a.parameter("j"), a.parameter("to")
        a.add_effect(m.StartTiming(), heading(j, to), True)
        a.add_effect(m.EndTiming(), heading(j, to), False)


def mark_past_stops(pb: unified_planning.model.Problem) -> None:
    """A fact ``(sc-stop-past ?j ?a)`` made true by a timed literal where the stop's
    ``stop-open`` window closes, for TAMER's guide (``guide.py``): ``stop-open`` is false
    before its window and after it alike, and a joint whose stops are all past can never stop
    (medium-1 window 1: eleven joints' stops, one after the other). No condition reads it."""
    import unified_planning.model as m

    from sacoplan.pddl.domain import STOP_OPEN

    env = pb.environment
    tm = env.type_manager
    closes = [(t, e.fluent.args) for t, effs in pb.timed_effects.items() for e in effs
              if STOP_OPEN.names(e.fluent) and e.value.is_false()]
    if not closes:
        return
    past = m.Fluent(PAST, tm.BoolType(), j=tm.UserType("joint"), a=tm.UserType("angle"),
                    environment=env)
    pb.add_fluent(past, default_initial_value=False)
    for t, args in closes:
        pb.add_timed_effect(t, past(*args), True)


def hold_at_start(pb: unified_planning.model.Problem) -> int:
    """Every ``over all`` condition on a fact an action changes also asked ``at start``
    (module docstring: TAMER let a lock start before its joint was parked); how many."""
    import unified_planning.model as m

    fve = pb.environment.free_vars_extractor
    changed = {e.fluent.fluent().name for a in pb.actions for es in a.effects.values()
               for e in es}
    during = m.OpenTimeInterval(m.StartTiming(), m.EndTiming())
    start = m.TimePointInterval(m.StartTiming())
    added = 0
    for a in pb.actions:
        conds = a.conditions
        at_start = set(conds.get(start, ()))
        for c in list(conds.get(during, ())):
            if c not in at_start and any(fx.fluent().name in changed for fx in fve.get(c)):
                a.add_condition(m.StartTiming(), c)
                added += 1
    return added


def _true_facts(pb: unified_planning.model.Problem) -> dict:
    """Initially true facts: node -> (fluent name, argument names)."""
    return {k: (k.fluent().name, tuple(str(a) for a in k.args))
            for k, v in pb.explicit_initial_values.items() if v.is_true()}


def _turn_seconds(pb: unified_planning.model.Problem) -> dict[tuple[str, ...], int]:
    """(sign, joint, from, to) -> the turn's seconds."""
    from sacoplan.pddl.domain import TURN_SECONDS, TURN_SIGNS

    out = {}
    for k, v in pb.explicit_initial_values.items():
        for sign in TURN_SIGNS:
            if TURN_SECONDS[sign].names(k):
                out[(sign, *(str(a) for a in k.args))] = v.constant_value()
    return out


def _stops(pb: unified_planning.model.Problem) -> dict[str, dict[str, Fraction]]:
    """Carried autotracks' stops: joint -> stop angle -> stop time (the ``stop-open``
    window's middle)."""
    from sacoplan.pddl.domain import SETTLE, STOP_OPEN

    out: dict[str, dict[str, Fraction]] = {}
    for t, effs in pb.timed_effects.items():
        for e in effs:
            if STOP_OPEN.names(e.fluent) and e.value.is_true():
                j, a = (str(x) for x in e.fluent.args)
                out.setdefault(j, {})[a] = Fraction(t.delay) + SETTLE
    return out


def _reachable(facts: dict, stops: set[tuple[str, str]], turns: dict) -> dict[str, set[str]]:
    """Angles each joint can be at: where it starts (parked, locked) or stops, and where
    turns take it from there."""
    from sacoplan.pddl.domain import LOCKED, PARKED

    reach: dict[str, set[str]] = {}
    for name, args in facts.values():
        if name in (PARKED.name, LOCKED.name):
            reach.setdefault(args[0], set()).add(args[1])
    for j, a in stops:
        reach.setdefault(j, set()).add(a)
    grown = True
    while grown:
        grown = False
        for _, j, a, b in turns:
            if a in reach.get(j, ()) and b not in reach[j]:
                reach[j].add(b)
                grown = True
    return reach


def _drop_stops(pb: unified_planning.model.Problem, dropped: set[tuple[str, str]]) -> None:
    """The timed literals of ``dropped`` stops (both ends of their windows) left out."""
    from sacoplan.pddl.domain import STOP_OPEN

    keep = [(t, e) for t, effs in pb.timed_effects.items() for e in effs
            if not (STOP_OPEN.names(e.fluent)
                    and tuple(str(x) for x in e.fluent.args) in dropped)]
    pb.clear_timed_effects()
    for t, e in keep:
        pb.add_timed_effect(t, e.fluent, e.value)
