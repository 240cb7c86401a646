"""A stricter copy of a window problem for a forward-search engine (TAMER's engine profile,
docs/planners.md): fewer ways to reach the same goal states, so that its search has fewer
branches that lead nowhere. Only options are taken away (static ``can-turn-*`` facts made
false, ``stop-open`` timed windows left out), nothing is added: every plan of the narrowed
copy is a plan of the written window problem, which VAL and the chain check.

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

Two facts are added that no condition reads, for TAMER's search guide (``pddl.guide``): where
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

from sacoplan.pddl.domain import SETTLE

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model

__all__ = ["HEADING", "PAST", "Narrowing", "mark_headings", "mark_past_stops", "narrow_window",
           "quiet_horizon"]

TURNS = ("pos", "neg")
TARGET_FACTS = ("cand-park", "cand-lock-free", "cand-lock-req")
STOP = "stop-open"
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


def narrow_window(pb: unified_planning.model.Problem) -> Narrowing:
    """Narrow the engine's copy ``pb`` of a window problem in place (module docstring)."""
    em = pb.environment.expression_manager
    facts = _true_facts(pb)
    seconds = _turn_seconds(pb)
    turns = {(sign, *args): node for node, (name, args) in facts.items()
             for sign in TURNS if name == f"can-turn-{sign}"}
    dropped_turns = set()
    for key in turns:
        sign, j, a, b = key
        other = ("neg" if sign == "pos" else "pos", j, a, b)
        if other in turns and seconds[other] < seconds[key]:
            dropped_turns.add(key)
    live = {k: v for k, v in turns.items() if k not in dropped_turns}
    stops = _stops(pb)
    targets: dict[str, set[str]] = {}
    for name, args in facts.values():
        if name in TARGET_FACTS:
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
    start, taken away at its end), for TAMER's guide (``pddl.guide``): the search state says
    that ``?j`` is turning, not where to. No condition reads it, so the copy's plans are the
    same as without it."""
    import unified_planning.model as m

    env = pb.environment
    tm = env.type_manager
    heading = m.Fluent(HEADING, tm.BoolType(), j=tm.UserType("joint"),
                       a=tm.UserType("angle"), environment=env)
    pb.add_fluent(heading, default_initial_value=False)
    for sign in TURNS:
        if not pb.has_action(f"turn-{sign}"):  # a window without turns one way round
            continue
        a = pb.action(f"turn-{sign}")
        j, to = a.parameter("j"), a.parameter("to")
        a.add_effect(m.StartTiming(), heading(j, to), True)
        a.add_effect(m.EndTiming(), heading(j, to), False)


def mark_past_stops(pb: unified_planning.model.Problem) -> None:
    """A fact ``(sc-stop-past ?j ?a)`` made true by a timed literal where the stop's
    ``stop-open`` window closes, for TAMER's guide (``pddl.guide``): ``stop-open`` is false
    before its window and after it alike, and a joint whose stops are all past can never stop
    (medium-1 window 1: eleven joints' stops, one after the other). No condition reads it."""
    import unified_planning.model as m

    env = pb.environment
    tm = env.type_manager
    closes = [(t, e.fluent.args) for t, effs in pb.timed_effects.items() for e in effs
              if e.fluent.fluent().name == STOP and e.value.is_false()]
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
    out = {}
    for k, v in pb.explicit_initial_values.items():
        name = k.fluent().name
        for sign in TURNS:
            if name == f"turn-{sign}-seconds":
                out[(sign, *(str(a) for a in k.args))] = v.constant_value()
    return out


def _stops(pb: unified_planning.model.Problem) -> dict[str, dict[str, Fraction]]:
    """Carried autotracks' stops: joint -> stop angle -> stop time (the ``stop-open``
    window's middle)."""
    out: dict[str, dict[str, Fraction]] = {}
    for t, effs in pb.timed_effects.items():
        for e in effs:
            if e.fluent.fluent().name == STOP and e.value.is_true():
                j, a = (str(x) for x in e.fluent.args)
                out.setdefault(j, {})[a] = Fraction(t.delay) + SETTLE
    return out


def _reachable(facts: dict, stops: set[tuple[str, str]], turns: dict) -> dict[str, set[str]]:
    """Angles each joint can be at: where it starts (parked, locked) or stops, and where
    turns take it from there."""
    reach: dict[str, set[str]] = {}
    for name, args in facts.values():
        if name in ("parked", "locked"):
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
    keep = [(t, e) for t, effs in pb.timed_effects.items() for e in effs
            if not (e.fluent.fluent().name == STOP
                    and tuple(str(x) for x in e.fluent.args) in dropped)]
    pb.clear_timed_effects()
    for t, e in keep:
        pb.add_timed_effect(t, e.fluent, e.value)


QUIET = "quiet"
CHECK_SLOT = "check-slot"
UNHELD = "unheld"
# how long after a configuration start its checks may happen and no joint may act: plan
# actions happen on whole seconds, a configuration starts SETTLE (0.1 s) after one, so the
# first whole second after it is 0.9 s away
QUIET_SLOT = Fraction(2, 5)


def quiet_horizon(pb: unified_planning.model.Problem) -> int:
    """A stricter copy of a whole-horizon problem, in place: no fact is changed both by
    actions and by timed literals for the checks (docs/planners.md, "A quiet copy of the
    horizon"). How many timed literals it took away (0: not a horizon it knows; unchanged).

    - Where an action needs ``(released j)`` it needs ``(quiet)`` instead: true except for
      ``QUIET_SLOT`` after each configuration start (only timed literals change it).
    - A check of ``c`` needs ``(check-slot c)`` (those ``QUIET_SLOT`` seconds) and
      ``(unheld j c)`` (true initially, taken away by the check) instead of ``(due j)``, and
      gives no ``released``.

    Every plan of the copy is a plan of the written horizon: every joint is checked once in
    each configuration (the goals), within its slot, and no joint acts during a slot or
    across one, so ``released`` holds wherever the copy has ``quiet``, and each check finds
    ``due`` as the configuration start left it.
    """
    import unified_planning.model as m

    env = pb.environment
    em, tm = env.expression_manager, env.type_manager
    names = {f.name for f in pb.fluents}
    if not {"released", "due", "current", "held"} <= names:
        return 0
    released, due, current = pb.fluent("released"), pb.fluent("due"), pb.fluent("current")
    joint_t, config_t = released.signature[0].type, current.signature[0].type
    initially = {k for k, v in pb.explicit_initial_values.items() if v.is_true()}
    joints = list(pb.objects(joint_t))
    if any(released(j) not in initially for j in joints):
        return 0
    starts: dict[object, Fraction] = {}
    for t, effs in pb.timed_effects.items():
        for e in effs:
            if e.fluent.fluent() == current and e.value.is_true():
                starts[e.fluent.args[0].object()] = Fraction(t.delay)
    quiet = m.Fluent(QUIET, tm.BoolType(), environment=env)
    slot = m.Fluent(CHECK_SLOT, tm.BoolType(), c=config_t, environment=env)
    unheld = m.Fluent(UNHELD, tm.BoolType(), j=joint_t, c=config_t, environment=env)
    for f in (quiet, slot, unheld):
        pb.add_fluent(f, default_initial_value=False)
    pb.set_initial_value(quiet(), True)
    for j in joints:
        for c in starts:
            pb.set_initial_value(unheld(j, c), True)
    old = list(pb.actions)
    actions = [_quiet_action(a, released, due, quiet, slot, unheld) for a in old]
    pb.clear_actions()
    for a in actions:
        pb.add_action(a)
    metrics = list(pb.quality_metrics)  # action costs name the actions: the new ones
    pb.clear_quality_metrics()
    for q in metrics:
        if isinstance(q, m.metrics.MinimizeActionCosts):
            q = m.metrics.MinimizeActionCosts(
                {na: q.get_action_cost(a) for a, na in zip(old, actions, strict=True)},
                default=q.default, environment=env)
        pb.add_quality_metric(q)
    kept = [(t, e) for t, effs in pb.timed_effects.items() for e in effs
            if e.fluent.fluent() not in (released, due)]
    dropped = sum(len(effs) for effs in pb.timed_effects.values()) - len(kept)
    pb.clear_timed_effects()
    for t, e in kept:
        pb.add_timed_effect(t, e.fluent, e.value)
    for c, t in starts.items():
        pb.add_timed_effect(m.GlobalStartTiming(t), quiet(), em.FALSE())
        pb.add_timed_effect(m.GlobalStartTiming(t + QUIET_SLOT), quiet(), em.TRUE())
        pb.add_timed_effect(m.GlobalStartTiming(t), slot(c), em.TRUE())
        pb.add_timed_effect(m.GlobalStartTiming(t + QUIET_SLOT), slot(c), em.FALSE())
    return dropped


def _quiet_action(a, released, due, quiet, slot, unheld):  # noqa: ANN001, ANN202
    """``a`` as ``quiet_horizon`` reads it (a new action of the same name and parameters)."""
    import unified_planning.model as m

    check = next((p for p in a.parameters if p.type == slot.signature[0].type), None)
    na = m.DurativeAction(a.name, {p.name: p.type for p in a.parameters}, a.environment)
    na.set_duration_constraint(a.duration)
    for interval, conds in a.conditions.items():
        for c in conds:
            if c.is_fluent_exp() and c.fluent() == released:
                na.add_condition(interval, quiet())
            elif c.is_fluent_exp() and c.fluent() == due and check is not None:
                na.add_condition(interval, unheld(c.args[0], check))
                na.add_condition(interval, slot(check))
            else:
                na.add_condition(interval, c)
    for timing, effs in a.effects.items():
        for e in effs:
            f = e.fluent.fluent()
            if f == released:
                continue
            if f == due and check is not None:
                na.add_effect(timing, unheld(e.fluent.args[0], check), e.value, e.condition)
            elif e.is_increase():
                na.add_increase_effect(timing, e.fluent, e.value, e.condition)
            elif e.is_decrease():
                na.add_decrease_effect(timing, e.fluent, e.value, e.condition)
            else:
                na.add_effect(timing, e.fluent, e.value, e.condition)
    return na
