"""The one PDDL 2.1 domain of the ISS solar-array problem, built as UP objects (docs/pddl.md).

Every problem (whole horizon or one window) is a UP ``Problem`` over this domain, and
``domains/iss-solar-arrays/domain.pddl`` is ``writer.domain_text`` of it, byte for byte. The
eight actions of RULINGS §8 carry the plan vocabulary's names and parameters; ``sc-`` actions
are bookkeeping, dropped from plans. Everything that varies per instance is a problem fact or
function value, so the domain never changes with the instance or the preferences.

The semantics are PDDL 2.1's (VAL's): a condition ``at start``/``at end`` is mutex with a
change of its fact at the same instant, an ``over all`` condition is not (it holds on the open
interval). So the plan vocabulary's actions read facts that timed literals change only
``over all``, or at instants where no timed literal sits: timed literals change at a
configuration start T only at T ± ``SETTLE`` (a tenth of a second), never at the whole seconds
where plan actions happen (docs/pddl.md, "Time").
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import unified_planning.model as up_model
from unified_planning.environment import get_environment
from unified_planning.model import (
    DurativeAction,
    EndTiming,
    Fluent,
    OpenTimeInterval,
    StartTiming,
)

from sacoplan.model.joints import BGAS, SARJS, SIDE_JOINTS

DOMAIN_NAME = "iss-solar-arrays"
JOINT_CONSTANTS = {"sarj": SARJS, "bga": BGAS}
# timed literals sit this far from a configuration start (never on a whole second)
SETTLE = Fraction(1, 10)
LOCK_RUNS = ("new", "lone", "old")

_TYPES = ("joint", "angle", "event", "config", "cand", "span")
_PREDICATES = {
    "is-sarj": ("joint",), "is-bga": ("joint",),
    "parked": ("joint", "angle"), "locked": ("joint", "angle"), "tracking": ("joint",),
    "idle-turn": ("joint",), "idle-track": ("joint",), "idle-lock": ("joint",),
    "released": ("joint",), "due": ("joint",), "may-turn": ("joint",),
    "turn-allowed": (), "track-allowed": (),
    "dir-free": ("joint",), "dir-pos": ("joint",), "dir-neg": ("joint",),
    "turning-pos": ("joint",), "turning-neg": ("joint",),
    "lk-new": ("joint",), "lk-lone": ("joint",), "lk-old": ("joint",),
    "lk-unowed": ("joint",),
    "can-turn-pos": ("joint", "angle", "angle"), "can-turn-neg": ("joint", "angle", "angle"),
    "can-autotrack": ("joint", "angle", "angle"),
    # a span's joint and end angles, three facts rather than one of arity 4: LPG addresses a
    # fact by constants^arity in 32 bits, so medium-1's 800 constants overflow it (segfault)
    "span-joint": ("span", "joint"), "span-from": ("span", "angle"), "span-to": ("span", "angle"),
    "can-lock": ("joint", "angle"), "can-track": ("joint", "angle"),
    "stop-open": ("joint", "angle"), "carry": ("joint",),
    "seg-open": ("event",), "unsegmented": ("event",), "segmented": ("event",),
    "current": ("config",),
    "cand-port": ("cand", "config"), "cand-stbd": ("cand", "config"),
    "cand-in": ("cand", "config"),
    "unchosen-port": ("config",), "unchosen-stbd": ("config",), "chosen": ("cand",),
    "cand-park": ("cand", "joint", "angle"),
    "cand-lock-free": ("cand", "joint", "angle"), "cand-lock-req": ("cand", "joint", "angle"),
    "cand-track": ("cand", "joint"),
    "held": ("joint", "config"),
}
_FUNCTIONS = {
    "plan-cost": (),
    "turn-pos-seconds": ("joint", "angle", "angle"),
    "turn-neg-seconds": ("joint", "angle", "angle"),
    "turn-pos-cost": ("joint", "angle", "angle"), "turn-neg-cost": ("joint", "angle", "angle"),
    "autotrack-seconds": ("joint", "angle", "angle"), "span-seconds": ("span",),
    "segment-seconds": ("event",),
    "cand-cost": ("cand",),
    "park-cost": (), "lock-cost": (), "lock-plp-cost": (), "reverse-cost": (),
    "lock-cycle-cost": (),
}


@dataclass(frozen=True)
class FluentHandle:
    """A fluent of the domain as code outside the model finds it in a problem (the engines'
    profiles, ``sacoplan.planners.engines.profiles``). Named once, here, and checked against
    the domain's declarations when made: a transform that found facts by string literals
    found nothing after a rename and switched itself off without a word (issue 27)."""

    name: str

    def __post_init__(self) -> None:
        if self.name not in _PREDICATES and self.name not in _FUNCTIONS:
            raise ValueError(f"{self.name!r} is no fluent of the domain")

    def in_problem(self, problem: up_model.Problem) -> bool:
        """Does ``problem`` declare this fluent (an engine's copy may have left it out)?"""
        return bool(problem.has_fluent(self.name))

    def of(self, problem: up_model.Problem) -> Fluent:
        """``problem``'s fluent of this name (``KeyError`` when it has none)."""
        if not problem.has_fluent(self.name):
            raise KeyError(f"problem {problem.name!r} has no fluent {self.name!r}")
        return problem.fluent(self.name)

    def names(self, node: object) -> bool:
        """Is ``node`` (an expression) a fact or value of this fluent?"""
        return node.is_fluent_exp() and node.fluent().name == self.name  # type: ignore


@dataclass(frozen=True)
class ActionHandle:
    """An action of the domain as code outside the model finds it in a problem or a plan
    (engines' profiles, the window chain); every handle names an action of ``build_domain``
    (a test checks)."""

    name: str

    def in_problem(self, problem: up_model.Problem) -> bool:
        """Does ``problem`` have this action (an engine's copy may have left it out)?"""
        return bool(problem.has_action(self.name))


RELEASED, DUE, CURRENT, HELD = (FluentHandle(n) for n in ("released", "due", "current", "held"))
MAY_TURN, PARKED, LOCKED = (FluentHandle(n) for n in ("may-turn", "parked", "locked"))
TRACKING, CARRY, STOP_OPEN = (FluentHandle(n) for n in ("tracking", "carry", "stop-open"))
IDLE_TURN, IDLE_LOCK = FluentHandle("idle-turn"), FluentHandle("idle-lock")
CHOSEN, CAND_PARK, CAND_TRACK = (FluentHandle(n) for n in ("chosen", "cand-park",
                                                            "cand-track"))
CAND_LOCK = (FluentHandle("cand-lock-free"), FluentHandle("cand-lock-req"))
# a candidate's side: (cand-port k c), (cand-stbd k c)
CAND_SIDE = (FluentHandle("cand-port"), FluentHandle("cand-stbd"))
PLAN_COST = FluentHandle("plan-cost")
# per turning direction ("pos", "neg"): the static fact that offers the turn, its seconds,
# the fact true while it runs, the direction it leaves the joint with
TURN_SIGNS = ("pos", "neg")
CAN_TURN = {s: FluentHandle(f"can-turn-{s}") for s in TURN_SIGNS}
TURN_SECONDS = {s: FluentHandle(f"turn-{s}-seconds") for s in TURN_SIGNS}
TURNING = {s: FluentHandle(f"turning-{s}") for s in TURN_SIGNS}
DIRECTION = {s: FluentHandle(f"dir-{s}") for s in TURN_SIGNS}
TURN = {s: ActionHandle(f"turn-{s}") for s in TURN_SIGNS}
# ``(sc-track J FROM)`` starts an autotrack that may run on past its window (an open
# track); ``(sc-untrack J TO)`` ends the autotrack carried into a window
TRACK, UNTRACK = ActionHandle("sc-track"), ActionHandle("sc-untrack")
AUTOTRACK_SPAN = ActionHandle("sc-autotrack-span")


@dataclass(frozen=True)
class Domain:
    """The domain's UP objects: types, fluents by name, actions in writing order, the joint
    constants, and a comment per action (the ``;;`` lines of the written domain)."""

    types: dict[str, up_model.Type]
    fluents: dict[str, Fluent]
    actions: tuple[DurativeAction, ...]
    joints: dict[str, up_model.Object]
    comments: dict[str, str]

    def __post_init__(self) -> None:
        names = [a.name for a in self.actions]
        if len(set(names)) != len(names):
            raise ValueError("duplicate action names in the domain")


class _Act:
    """Builds one durative action: conditions and effects by name, with PDDL's timings."""

    START, END = "start", "end"

    def __init__(self, name: str, params: list[tuple[str, str]], dom: _Vocab,
                 duration: object) -> None:
        self.v = dom
        self.a = DurativeAction(name, OrderedDict((p, dom.types[t]) for p, t in params))
        self.p = {p: self.a.parameter(p) for p, _ in params}
        self.a.set_fixed_duration(duration(self) if callable(duration) else duration)

    def arg(self, x: str) -> object:
        return self.p[x[1:]] if x.startswith("?") else self.v.joints[x]

    def f(self, name: str, *args: str) -> object:
        return self.v.fluents[name](*(self.arg(a) for a in args))

    def at(self, when: str, name: str, *args: str) -> _Act:
        self.a.add_condition(StartTiming() if when == self.START else EndTiming(),
                             self.f(name, *args))
        return self

    def over(self, name: str, *args: str) -> _Act:
        self.a.add_condition(OpenTimeInterval(StartTiming(), EndTiming()), self.f(name, *args))
        return self

    def eff(self, when: str, name: str, *args: str, value: bool = True) -> _Act:
        self.a.add_effect(StartTiming() if when == self.START else EndTiming(),
                          self.f(name, *args), value)
        return self

    def cost(self, expr: object) -> _Act:
        self.a.add_increase_effect(StartTiming(), self.v.fluents["plan-cost"](), expr)
        return self


@dataclass
class _Vocab:
    types: dict[str, up_model.Type]
    fluents: dict[str, Fluent]
    joints: dict[str, up_model.Object]


_LETTER = {"joint": "j", "angle": "a", "event": "e", "config": "c", "cand": "k", "span": "o"}


def _signature(types: dict[str, up_model.Type], sig: tuple[str, ...]
               ) -> OrderedDict[str, up_model.Type]:
    """Parameters named by type (?j ?a ?a2), as a reader of the domain expects."""
    out: OrderedDict[str, up_model.Type] = OrderedDict()
    for t in sig:
        name = _LETTER[t]
        n = 2
        while name in out:
            name, n = f"{_LETTER[t]}{n}", n + 1
        out[name] = types[t]
    return out


def _vocab() -> _Vocab:
    tm = get_environment().type_manager  # not unified_planning.shortcuts: it loads UP's engines
    types = {t: tm.UserType(t) for t in _TYPES}
    fluents = {}
    for name, sig in _PREDICATES.items():
        fluents[name] = Fluent(name, tm.BoolType(), _signature(types, sig))
    for name, sig in _FUNCTIONS.items():
        fluents[name] = Fluent(name, tm.IntType(), _signature(types, sig))
    joints = {j: up_model.Object(j, types["joint"]) for js in JOINT_CONSTANTS.values()
              for j in js}
    return _Vocab(types, fluents, joints)


S, E = _Act.START, _Act.END
J, FROM, TO, A = ("j", "joint"), ("from", "angle"), ("to", "angle"), ("a", "angle")
C, K = ("c", "config"), ("k", "cand")


def _turn(v: _Vocab, sign: str) -> tuple[_Act, str]:
    name = f"turn-{sign}"
    x = _Act(name, [J, FROM, TO], v, lambda x: x.f(f"{name}-seconds", "?j", "?from", "?to"))
    x.at(S, f"can-{name}", "?j", "?from", "?to").at(S, "idle-turn", "?j")
    x.at(S, "released", "?j")
    x.over("parked", "?j", "?from").over("idle-track", "?j").over("idle-lock", "?j")
    x.over("turn-allowed").over("released", "?j").over("may-turn", "?j")
    x.at(E, f"dir-{sign}", "?j")
    x.eff(S, "idle-turn", "?j", value=False)
    x.cost(x.f(f"{name}-cost", "?j", "?from", "?to"))
    x.eff(E, "parked", "?j", "?from", value=False).eff(E, "parked", "?j", "?to")
    x.eff(E, "idle-turn", "?j")
    x.eff(S, f"turning-{sign}", "?j").eff(E, f"turning-{sign}", "?j", value=False)
    way = "positive" if sign == "pos" else "negative"
    return x, (f"RULINGS §8 ({name} J FROM TO) [d]: a parked joint turns the {way} way round; "
               "d is the angular distance over the joint's rate, rounded up. It needs "
               "(released ?j) throughout: the joint's state at the last configuration start "
               "has been checked, and the next one has not begun (no turn spans it).")


def _start_tracking(x: _Act) -> None:
    x.eff(S, "idle-track", "?j", value=False).eff(S, "tracking", "?j")
    x.eff(S, "dir-pos", "?j").eff(S, "dir-neg", "?j", value=False)
    x.eff(S, "dir-free", "?j", value=False)


def _autotrack(v: _Vocab) -> tuple[_Act, str]:
    x = _Act("autotrack", [J, FROM, TO], v,
             lambda x: x.f("autotrack-seconds", "?j", "?from", "?to"))
    x.at(S, "can-autotrack", "?j", "?from", "?to").at(S, "track-allowed")
    x.at(S, "idle-track", "?j").at(S, "released", "?j")
    x.over("parked", "?j", "?from").over("idle-turn", "?j").over("idle-lock", "?j")
    x.at(E, "released", "?j")
    _start_tracking(x)
    x.eff(E, "tracking", "?j", value=False).eff(E, "idle-track", "?j")
    x.eff(E, "parked", "?j", "?from", value=False).eff(E, "parked", "?j", "?to")
    return x, ("RULINGS §8 (autotrack J FROM TO) [d]: track the sun for d seconds; TO is FROM "
               "advanced by rate x d. d is the fluent (autotrack-seconds J FROM TO), read at "
               "the start (sc-autotrack-span switches it between durations whole revolutions "
               "apart). It starts only while (track-allowed) holds: around a configuration "
               "start, or in an Attitude Hold (AUTOTRACK-START); it ends while (released ?j) "
               "holds, so not between a configuration start and the check of its state.")


def _lock(v: _Vocab, name: str, kind: str) -> tuple[_Act, str]:
    x = _Act(name, [J, A], v, 1200)
    x.at(S, f"is-{kind}", "?j").at(S, "can-lock", "?j", "?a").at(S, "idle-lock", "?j")
    x.at(S, "released", "?j")
    x.over("parked", "?j", "?a").over("idle-turn", "?j").over("idle-track", "?j")
    x.over("released", "?j")
    x.eff(S, "idle-lock", "?j", value=False).cost(x.f("lock-cycle-cost"))
    x.eff(E, "parked", "?j", "?a", value=False).eff(E, "locked", "?j", "?a")
    x.eff(E, "idle-lock", "?j").eff(E, "lk-new", "?j").eff(E, "lk-old", "?j", value=False)
    what = "SARJ: locked" if kind == "sarj" else "BGA: latched"
    return x, f"RULINGS §8 ({name} J A) [1200]: parked -> {what}."


def _unlock(v: _Vocab, name: str, kind: str) -> tuple[_Act, str]:
    x = _Act(name, [J, A], v, 1200)
    x.at(S, f"is-{kind}", "?j").at(S, "can-lock", "?j", "?a").at(S, "idle-lock", "?j")
    x.at(S, "lk-unowed", "?j").at(S, "released", "?j")
    x.over("locked", "?j", "?a").over("released", "?j")
    x.eff(S, "idle-lock", "?j", value=False)
    x.eff(E, "locked", "?j", "?a", value=False).eff(E, "parked", "?j", "?a")
    x.eff(E, "idle-lock", "?j")
    return x, (f"RULINGS §8 ({name} J A) [1200]: back to parked. A lock judged in one "
               "configuration only, where the loads rules did not need it, first pays its "
               "full mode cost (sc-lone-lock).")


def _segment(v: _Vocab) -> tuple[_Act, str]:
    x = _Act("segment", [("e", "event")], v, lambda x: x.f("segment-seconds", "?e"))
    x.at(S, "seg-open", "?e").at(S, "unsegmented", "?e")
    x.eff(S, "unsegmented", "?e", value=False).eff(E, "segmented", "?e")
    return x, "RULINGS §8 (segment E) [d]: event E runs from the action's start for d seconds."


def _choose(v: _Vocab, side: str) -> tuple[_Act, str]:
    x = _Act(f"sc-choose-{side}", [C, K], v, 1)
    x.at(S, f"cand-{side}", "?k", "?c").at(S, f"unchosen-{side}", "?c")
    x.eff(S, f"unchosen-{side}", "?c", value=False).eff(S, "chosen", "?k")
    x.cost(x.f("cand-cost", "?k"))
    return x, (f"Bookkeeping: the {side} side picks its planned state (candidate ?k) for "
               "configuration ?c and pays its colour cost. Any time: the checks of ?c need it.")


def _bga_turns(v: _Vocab, side: str) -> tuple[_Act, str]:
    sarj, *bgas = SIDE_JOINTS[side]
    x = _Act(f"sc-bga-turns-{side}", [], v, 1)
    x.at(S, "may-turn", sarj).eff(S, "may-turn", sarj, value=False)
    for b in bgas:
        x.eff(S, "may-turn", b)
    return x, (f"Bookkeeping: the {side} SARJ's turns of this transition are over; its BGAs "
               "may turn (SARJ-BEFORE-BGA). Each configuration start gives the turns back to "
               "the SARJ (timed literals).")


def _check(v: _Vocab, name: str, state: list[tuple[str, tuple[str, ...]]], static: str,
           params: list[tuple[str, str]], cost: str | None, doc: str,
           run: tuple[str, str | None] | None = None) -> tuple[_Act, str]:
    x = _Act(name, params, v, 1)
    x.at(S, "current", "?c").at(S, "due", "?j").at(S, "cand-in", "?k", "?c")
    x.at(S, "chosen", "?k")
    x.at(S, static, "?k", "?j", *(["?a"] if ("a", "angle") in params else []))
    for fact, args in state:
        x.at(S, fact, *args)
    x.eff(S, "due", "?j", value=False).eff(S, "released", "?j").eff(S, "held", "?j", "?c")
    if cost:
        x.cost(x.f(cost))
    if run is not None:
        before, after = run
        x.at(S, f"lk-{before}", "?j")
        if after is not None:
            x.eff(S, f"lk-{before}", "?j", value=False).eff(S, f"lk-{after}", "?j")
            if after == "lone":
                x.eff(S, "lk-unowed", "?j", value=False)
            elif before == "lone":
                x.eff(S, "lk-unowed", "?j")
    return x, doc


def _checks(v: _Vocab) -> list[tuple[_Act, str]]:
    idle = [("idle-turn", ("?j",)), ("idle-track", ("?j",)), ("idle-lock", ("?j",))]
    head = ("Bookkeeping (IN-POSITION): after configuration ?c starts and before ?j acts "
            "again, ?j is ")
    out = [
        _check(v, "sc-check-park", [("parked", ("?j", "?a")), *idle], "cand-park",
               [J, C, K, A], "park-cost", head + "parked at ?a, as candidate ?k plans."),
        _check(v, "sc-check-track", [("tracking", ("?j",))], "cand-track", [J, C, K], None,
               head + "autotracking, as candidate ?k plans."),
    ]
    for kind, cost in (("free", "lock-plp-cost"), ("req", "lock-cost")):
        for before in LOCK_RUNS:
            after = {"new": "lone" if kind == "free" else "old", "lone": "old", "old": None}
            why = "required by the loads rules" if kind == "req" else "not required"
            out.append(_check(
                v, f"sc-check-lock-{kind}-{before}", [("locked", ("?j", "?a")),
                                                      ("idle-lock", ("?j",))],
                f"cand-lock-{kind}", [J, C, K, A], cost,
                head + f"locked/latched at ?a ({why}); its lock run was {before}.",
                run=(before, after[before])))
    return out


def _small(v: _Vocab) -> list[tuple[_Act, str]]:
    out = []
    x = _Act("sc-lone-lock", [J], v, 1)
    x.at(S, "lk-lone", "?j").eff(S, "lk-lone", "?j", value=False).eff(S, "lk-old", "?j")
    x.eff(S, "lk-unowed", "?j").cost(x.f("park-cost"))
    out.append((x, "Bookkeeping: a lock judged in one configuration only, not required: "
                   "its full mode cost (preference 5)."))
    for sign, other in (("pos", "neg"), ("neg", "pos")):
        x = _Act(f"sc-first-{sign}", [J], v, 1)
        x.at(S, f"turning-{sign}", "?j").at(S, "dir-free", "?j")
        x.eff(S, "dir-free", "?j", value=False).eff(S, f"dir-{sign}", "?j")
        out.append((x, "Bookkeeping: the first motion of a joint that starts parked is free "
                       "of direction cost. Only during a turn that way round."))
        x = _Act(f"sc-reverse-{sign}", [J], v, 1)
        x.at(S, f"turning-{sign}", "?j").at(S, f"dir-{other}", "?j")
        x.eff(S, f"dir-{other}", "?j", value=False).eff(S, f"dir-{sign}", "?j")
        x.cost(x.f("reverse-cost"))
        out.append((x, "Bookkeeping: a change of turning direction (preference 3), made during "
                       "the turn that changes it ((turning-pos ?j) / (turning-neg ?j)): free "
                       "to happen at any time, the changes were a loop that TAMER's search "
                       "went round (easy-2 window 1: no plan in 300 s; 19 s without them)."))
    x = _Act("sc-autotrack-span", [("o", "span"), J, FROM, TO], v, 1)
    x.at(S, "span-joint", "?o", "?j").at(S, "span-from", "?o", "?from")
    x.at(S, "span-to", "?o", "?to")
    x.a.add_effect(StartTiming(), x.f("autotrack-seconds", "?j", "?from", "?to"),
                   x.f("span-seconds", "?o"))
    out.append((x, "Bookkeeping: the next (autotrack ?j ?from ?to) lasts (span-seconds ?o), "
                   "one of the durations with the same end angle."))
    x = _Act("sc-track", [J, FROM], v, 1)
    x.at(S, "can-track", "?j", "?from").at(S, "idle-track", "?j").at(S, "released", "?j")
    x.over("parked", "?j", "?from").over("idle-turn", "?j").over("idle-lock", "?j")
    _start_tracking(x)
    x.eff(E, "parked", "?j", "?from", value=False)
    out.append((x, "Window problems only: a parked joint's autotrack that starts at the "
                   "window's end (its configuration start) and outlasts the window. Any time "
                   "after the joint's last move: the joint does nothing else in the window, so "
                   "nothing ties it to one instant."))
    x = _Act("sc-untrack", [J, TO], v, 1)
    x.at(S, "stop-open", "?j", "?to").at(S, "carry", "?j").at(S, "tracking", "?j")
    x.at(S, "released", "?j")
    x.eff(S, "carry", "?j", value=False).eff(S, "tracking", "?j", value=False)
    x.eff(S, "idle-track", "?j").eff(S, "parked", "?j", "?to")
    out.append((x, "Window problems only: the autotrack running at the window start stops "
                   "at ?to, where tracking has taken it at the stop's time: (stop-open ?j ?to) "
                   "holds a tenth of a second either side of that time. It is the end of one "
                   "(autotrack J FROM TO) started in an earlier window."))
    return out


@lru_cache(maxsize=1)
def build_domain() -> Domain:
    """The domain, once per process (UP objects are shared, immutable expressions)."""
    v = _vocab()
    built = [_turn(v, "pos"), _turn(v, "neg"), _autotrack(v),
             _lock(v, "lock", "sarj"), _lock(v, "latch", "bga"),
             _unlock(v, "unlock", "sarj"), _unlock(v, "unlatch", "bga"), _segment(v),
             _choose(v, "port"), _choose(v, "stbd"), _bga_turns(v, "port"),
             _bga_turns(v, "stbd"), *_checks(v), *_small(v)]
    return Domain(types=v.types, fluents=v.fluents, actions=tuple(x.a for x, _ in built),
                  joints=v.joints, comments={x.a.name: doc for x, doc in built})
