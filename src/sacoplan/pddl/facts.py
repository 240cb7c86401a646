"""``ProblemBuilder``: a UP ``Problem`` over the domain, filled by name, checked as it is built
(UP refuses an unknown fluent, a wrong arity or a mistyped object), and the writing steps the
horizon and the window problems share: options, costs, a configuration's candidates, and the
timed literals of no-turn events and autotrack starts."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from fractions import Fraction

import unified_planning.model as up_model
from unified_planning.model import GlobalStartTiming, Problem
from unified_planning.model.metrics import MinimizeExpressionOnFinalState

from sacoplan.model.joints import JOINTS, SIDE_JOINTS, A, K
from sacoplan.model.vocabulary import SIDES
from sacoplan.pddl.candidates import CandidateObject, merge_spans
from sacoplan.pddl.domain import JOINT_CONSTANTS, SETTLE, Domain
from sacoplan.pddl.options import Options
from sacoplan.pddl.weights import Scalarisation
from sacoplan.plan.actions import angle_name
from sacoplan.rules.preferences import COLOUR_LEVELS
from sacoplan.rules.timing import distance

Time = Fraction | int


class ProblemBuilder:
    """Objects, initial facts and values, timed literals and goals of one problem."""

    def __init__(self, name: str, domain: Domain) -> None:
        self.domain = domain
        self.problem = Problem(name)
        for f in domain.fluents.values():
            self.problem.add_fluent(f, default_initial_value=False if f.type.is_bool_type()
                                    else 0)
        for a in domain.actions:
            self.problem.add_action(a)
        self.objects: dict[str, up_model.Object] = dict(domain.joints)
        self.problem.add_objects(domain.joints.values())
        # objects per type name, kept here: UP's ``Problem.objects(type)`` scans every object,
        # and counting spans that way made writing a horizon quadratic in its length
        self._per_type: Counter[str] = Counter(o.type.name for o in domain.joints.values())
        self.problem.add_quality_metric(
            MinimizeExpressionOnFinalState(domain.fluents["plan-cost"]()))
        self.autotrack_initial: dict[tuple[str, str, str], int] = {}
        self.autotrack_spans: dict[tuple[str, str, str], dict[int, str]] = {}

    def obj(self, typ: str, name: str) -> str:
        """The problem object ``name`` of type ``typ``, added on first use."""
        if name not in self.objects:
            o = up_model.Object(name, self.domain.types[typ])
            self.problem.add_object(o)
            self.objects[name] = o
            self._per_type[typ] += 1
        return name

    def angle(self, a: int) -> str:
        """The problem object of an angle, added on first use."""
        return self.obj("angle", angle_name(a))

    def count(self, typ: str) -> int:
        """Objects of type ``typ`` so far (the domain's types have no subtypes)."""
        return self._per_type[typ]

    def _exp(self, name: str, args: tuple[str, ...]) -> object:
        return self.domain.fluents[name](*(self.objects[a] for a in args))

    def fact(self, name: str, *args: str) -> None:
        """An initially true fact."""
        self.problem.set_initial_value(self._exp(name, args), True)

    def value(self, name: str, *args: str, v: int) -> None:
        """An initial value of a numeric fluent."""
        self.problem.set_initial_value(self._exp(name, args), int(v))

    def til(self, t: Time, name: str, *args: str, value: bool = True) -> None:
        """A timed initial literal at plan time ``t``."""
        self.problem.add_timed_effect(GlobalStartTiming(Fraction(t)), self._exp(name, args),
                                      value)

    def goal(self, name: str, *args: str) -> None:
        """A goal fact."""
        self.problem.add_goal(self._exp(name, args))


def write_costs(b: ProblemBuilder, sc: Scalarisation) -> None:
    """The cost fluents' initial values: what the metric weighs each level by."""
    c = sc.coefficients
    b.value("plan-cost", v=0)
    b.value("park-cost", v=c["mode"])
    b.value("lock-cost", v=2 * c["mode"])
    b.value("lock-plp-cost", v=c["mode"])
    b.value("reverse-cost", v=c["direction-changes"])
    b.value("lock-cycle-cost", v=c["lock-cycles"])


def write_statics(b: ProblemBuilder) -> None:
    """The facts that say which joints are SARJs and which BGAs."""
    for kind, js in JOINT_CONSTANTS.items():
        for j in js:
            b.fact(f"is-{kind}", j)


def write_options(b: ProblemBuilder, opts: Options, sc: Scalarisation) -> None:
    """The turns, autotracks, locks and tracks the options offer, as facts and durations."""
    td = sc.coefficients["turn-distance"]
    for (sign, j, a, c), d in sorted(opts.turn.items()):
        fa, fc = b.angle(a), b.angle(c)
        b.fact(f"can-turn-{sign}", j, fa, fc)
        b.value(f"turn-{sign}-seconds", j, fa, fc, v=d)
        b.value(f"turn-{sign}-cost", j, fa, fc, v=td * distance(a, c, sign == "pos"))
    for (j, a, c), d in sorted(opts.autotrack.items()):
        fa, fc = b.angle(a), b.angle(c)
        b.fact("can-autotrack", j, fa, fc)
        b.value("autotrack-seconds", j, fa, fc, v=d)
        b.autotrack_initial[(j, fa, fc)] = d
        for dd in opts.spans.get((j, a, c), []):
            o = b.obj("span", f"o{b.count('span'):03d}")
            b.fact("span-joint", o, j)
            b.fact("span-from", o, fa)
            b.fact("span-to", o, fc)
            b.value("span-seconds", o, v=dd)
            b.autotrack_spans.setdefault((j, fa, fc), {})[dd] = o
    for j, a in sorted(opts.lock):
        b.fact("can-lock", j, b.angle(a))
    for j, a in sorted(opts.track):
        b.fact("can-track", j, b.angle(a))
    for (j, a), t in sorted(opts.untrack.items()):
        fa = b.angle(a)
        b.til(t - SETTLE, "stop-open", j, fa)
        b.til(t + SETTLE, "stop-open", j, fa, value=False)


def write_configuration(b: ProblemBuilder, ci: int, cands: dict[str, list[CandidateObject]],
                        sc: Scalarisation) -> str:
    """Configuration ``ci``'s candidates (static facts) and its open choice per side; its
    checks happen once ``(current c)`` holds (timed literals, by the caller)."""
    cname = b.obj("config", f"c{ci:03d}")
    for side in SIDES:
        b.fact(f"unchosen-{side}", cname)
        for cand in cands[side]:
            k = b.obj("cand", cand.name)
            b.fact(f"cand-{side}", k, cname)
            b.fact("cand-in", k, cname)
            b.value("cand-cost", k,
                    v=sum(sc.coefficients[n] * cand.levels[n] for n in COLOUR_LEVELS))
            for j, (m, a) in zip(SIDE_JOINTS[side], cand.targets, strict=True):
                if m == A:
                    b.fact("cand-track", k, j)
                elif m == K:
                    kind = "req" if cand.required[j] else "free"
                    b.fact(f"cand-lock-{kind}", k, j, b.angle(a))  # type: ignore[arg-type]
                else:
                    b.fact("cand-park", k, j, b.angle(a))  # type: ignore[arg-type]
    for j in JOINTS:
        b.goal("held", j, cname)
    return cname


def configuration_starts(b: ProblemBuilder, t: Time, cname: str, previous: str | None,
                         transition_follows: bool = True) -> None:
    """What configuration start ``t`` does, ``SETTLE`` after it: every joint's state is due
    for its check against the chosen candidates (``current``), no joint acts before its
    check (``released`` false), and the turns of the next transition go to the SARJs (not
    at a window's end, where no transition follows: LPG reads a fact that a timed literal
    deletes as true until then, and let BGAs turn without the SARJ phase's end — medium-1
    window 7)."""
    at = Fraction(t) + SETTLE
    b.til(at, "current", cname)
    if previous is not None:
        b.til(at, "current", previous, value=False)
    for j in JOINTS:
        b.til(at, "released", j, value=False)
        b.til(at, "due", j)
    if not transition_follows:
        return
    for side in SIDES:
        sarj, *bgas = SIDE_JOINTS[side]
        b.til(at, "may-turn", sarj)
        for g in bgas:
            b.til(at, "may-turn", g, value=False)


def write_spans(b: ProblemBuilder, fact: str, spans: Sequence[tuple[Time, Time]]) -> None:
    """``fact`` true over each span (merged); a span that starts at or before 0 is true
    initially. The spans' ends are where the timed literals sit."""
    for s0, s1 in merge_spans(spans):  # type: ignore[arg-type]
        if s1 <= 0:
            continue
        if s0 <= 0:
            b.fact(fact)
        else:
            b.til(s0, fact)
        b.til(s1, fact, value=False)


def write_turn_allowed(b: ProblemBuilder, no_turn: list[tuple[int, int]], lo: int, hi: int
                       ) -> None:
    """(turn-allowed) over [lo, hi] (plan times relative to lo), false during no-turn events,
    at their exact boundaries: turns need it ``over all`` only, which PDDL 2.1 does not make
    mutex with a change at the turn's start or end."""
    allowed = [(-1, hi - lo + 1)]
    for s0, s1 in no_turn:
        a, c = s0 - lo, s1 - lo
        if c <= 0 or a > hi - lo:
            continue
        allowed = [piece for x0, x1 in allowed for piece in
                   ((x0, min(x1, a)), (max(x0, c), x1)) if piece[0] < piece[1]]
    allowed = [piece for piece in allowed if piece[1] > 0]
    if any(x0 <= 0 for x0, _ in allowed):
        b.fact("turn-allowed")
    for x0, x1 in allowed:
        if x0 > 0:
            b.til(x0, "turn-allowed")
        if x1 <= hi - lo:
            b.til(x1, "turn-allowed", value=False)
