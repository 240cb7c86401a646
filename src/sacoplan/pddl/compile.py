"""Compile an instance into PDDL 2.1: the whole horizon, or one small problem per transition.

Public API (used by ``sacoplan compile`` and the external-planner side):
``compile_horizon``, ``compile_windows``, ``compile_window``, ``domain_text``,
``to_plan_actions``, ``write_compiled``; ``CompiledProblem`` carries what a caller needs to map
a planner's plan back to RULINGS §8 (``offset_s``, the autotracks carried into a window).
The model is explained in docs/pddl.md.

What becomes a problem object is what the exact optimizer proposes: for each configuration and
side its k best states (plus the best state of each of its k best SARJ states), and the states
of the plans passed in (by default the built-in solver's), so the built-in plan is always a
plan of the compiled problem. Turns, autotracks and locks are offered between those states;
durations and costs are integers fixed per grounding, so no duration inequality is needed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from sacoplan.atomic import write_text
from sacoplan.model.instance import Instance
from sacoplan.model.joints import BGA_RATE, JOINTS, is_sarj
from sacoplan.model.vocabulary import ATTITUDE_HOLD, SIDES
from sacoplan.pddl.domain import BOOKKEEPING_PREFIX, JOINT_CONSTANTS, SIDE_JOINTS, domain_text
from sacoplan.pddl.lookahead import DEFAULT_DEPTH, filter_goals
from sacoplan.pddl.plans import JointStart, Target, histories, joint_starts_at, lock_runs
from sacoplan.pddl.weights import Scalarisation, scalarise
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules.colours import MODE_CODE, A, K, required_fixed_modes
from sacoplan.rules.preferences import COLOUR_LEVELS, DEFAULT, LEVELS, Preferences
from sacoplan.rules.timing import (
    AUTOTRACK_MIN_SECONDS,
    LOCK_SECONDS,
    autotrack_end_angle,
    distance,
    turn_seconds,
)

SCAN_STEP = 30  # seconds between tried stop times of an autotrack alternative
MAX_RUN = 3  # an autotrack alternative spans at most this many configurations
TURNS_PER_TRANSITION = 2  # plan-level bound used for the metric weights (docs/pddl.md)

__all__ = ["CompiledProblem", "compile_horizon", "compile_windows", "compile_window",
           "domain_text", "to_plan_actions", "write_compiled", "Candidate", "build_model",
           "JointStart", "plan_window_starts", "track_start"]


@dataclass(frozen=True)
class Candidate:
    """A legal planned state of one side in one configuration, as a problem object."""

    name: str
    side: str
    configuration: int
    targets: tuple[Target, ...]  # SARJ first, then its four BGAs
    levels: dict[str, int]  # configuration-level preference levels (colour, plain mode)
    required: dict[str, bool]  # joint -> the loads rules require its lock/latch


@dataclass
class CompiledProblem:
    name: str
    domain_text: str
    problem_text: str
    offset_s: int  # plan time 0 of this problem = this many seconds after the horizon start
    window: int | None  # window index, None for the horizon problem
    configuration: int | None  # the configuration this window leads into
    end_s: int = 0  # plan time of the horizon end / of the window's configuration start
    carried: dict[str, tuple[int, int]] = field(default_factory=dict)  # joint -> (abs start,
    # FROM angle) of the autotrack running at the window start (ended by sc-untrack)
    scalarisation: Scalarisation | None = None
    stats: dict[str, int | float] = field(default_factory=dict)
    candidates: dict[tuple[str, int], list[Candidate]] = field(default_factory=dict)
    config_starts: dict[int, int] = field(default_factory=dict)  # cfg index -> plan time
    initial_runs: dict[str, str] = field(default_factory=dict)  # window: joint -> lock run
    initial_dirs: dict[str, int] = field(default_factory=dict)  # joint -> +1/-1/0
    events: list[tuple[str, int, int]] = field(default_factory=list)  # (id, start, duration)
    # (joint, FROM, TO) angle names -> the initial value of (autotrack-seconds J FROM TO) and
    # {duration: span object} for groundings with several durations (sc-autotrack-span)
    autotrack_initial: dict[tuple[str, str, str], int] = field(default_factory=dict)
    autotrack_spans: dict[tuple[str, str, str], dict[int, str]] = field(default_factory=dict)

    @property
    def is_window(self) -> bool:
        return self.window is not None


# ---------------------------------------------------------------------------------- model


class _Options:
    """Groundings offered to the planner, with their integer durations."""

    def __init__(self) -> None:
        self.turn: dict[tuple[str, str, int, int], int] = {}  # (pos|neg, j, from, to) -> s
        self.autotrack: dict[tuple[str, int, int], int] = {}  # the first (initial) duration
        # every duration offered per grounding, when there are several (they differ by whole
        # revolutions): sc-autotrack-span switches between them
        self.spans: dict[tuple[str, int, int], list[int]] = {}
        self.untrack: dict[tuple[str, int], int] = {}
        self.track: set[tuple[str, int]] = set()
        self.lock: set[tuple[str, int]] = set()
        self.collisions = 0
        self.plan_collisions = 0  # embedded plans' own autotracks that could not be kept

    def add_turn(self, sign: str, j: str, a: int, b: int, d: int) -> None:
        self.turn.setdefault((sign, j, a, b), d)

    def add_autotrack(self, j: str, a: int, b: int, d: int) -> bool:
        """Offer (autotrack j a b) [d]. A grounding may carry several durations (ending at the
        same angle, whole revolutions apart); the first is the fluent's initial value."""
        old = self.autotrack.setdefault((j, a, b), d)
        if old != d:
            ds = self.spans.setdefault((j, a, b), [old])
            if d not in ds:
                ds.append(d)
        return True


class _Model:
    def __init__(self, inst: Instance, prefs: Preferences, k: int,
                 plans: Sequence[list[Action]]) -> None:
        from sacoplan.solve.candidates import make_candidate_fn

        self.inst, self.prefs = inst, prefs
        self.cfgs = inst.configurations
        self.starts = [c.start_s for c in self.cfgs]
        self.end = (inst.horizon_end - inst.horizon_start) * 60
        self.sarj_rate = inst.timeline.sarj_rate
        self.no_turn = _merge([(c.start_s, c.end_s) for c in self.cfgs if c.event.no_turn])
        self.plans = list(plans)
        self.hist = [histories(p, inst.initial_state) for p in self.plans]
        cand_fn = make_candidate_fn(inst, prefs, k)
        self.cands: dict[tuple[str, int], list[Candidate]] = {}
        # per plan: per configuration the joint targets, and the plan's lock runs
        self.plan_states: list[list[dict[str, Target | None]]] = []
        for h in self.hist:
            self.plan_states.append([{j: h[j].rest_at(t).target for j in JOINTS}
                                     for t in self.starts])
        for ci, cfg in enumerate(self.cfgs):
            for side in SIDES:
                joints = SIDE_JOINTS[side]
                seen: dict[tuple[Target, ...], Candidate] = {}
                proposals: list[tuple[Target, ...]] = []
                for st in self.plan_states:
                    tg = tuple(st[ci][j] for j in joints)
                    if all(t is not None for t in tg):
                        proposals.append(tg)  # type: ignore[arg-type]
                for c in cand_fn(cfg, side, None):
                    proposals.append(tuple((t.mode, t.angle) for t in c.targets))
                for tg in proposals:
                    if tg in seen:
                        continue
                    cand = self._candidate(ci, side, tg, len(seen))
                    if cand is not None:
                        seen[tg] = cand
                self.cands[(side, ci)] = list(seen.values())
        self.required = [{} for _ in self.cfgs]  # type: list[dict[str, bool]]
        self.plan_runs = []
        for st in self.plan_states:
            req: list[dict[str, bool]] = []
            for ci in range(len(self.cfgs)):
                row: dict[str, bool] = {}
                for side in SIDES:
                    tg = tuple(st[ci][j] for j in SIDE_JOINTS[side])
                    c = self.find(side, ci, tg)  # type: ignore[arg-type]
                    if c is not None:
                        row.update(c.required)
                req.append(row)
            self.plan_runs.append(req)

    def _candidate(self, ci: int, side: str, tg: tuple[Target, ...], n: int
                   ) -> Candidate | None:
        from sacoplan.solve.evaluate import side_levels
        from sacoplan.solve.transition import Target as SolverTarget

        cfg = self.cfgs[ci]
        levels = side_levels(self.inst, cfg, side, [SolverTarget(m, a) for m, a in tg])
        if levels is None:
            return None
        joints = SIDE_JOINTS[side]
        required = dict.fromkeys(joints, False)
        sm, sa = tg[0]
        for array, bga, (bm, ba) in zip(SIDES[side], joints[1:], tg[1:], strict=True):
            if sm != A and bm != A:
                need_s, need_b = required_fixed_modes(self.inst.array_tables(cfg, array).L,
                                                      sa or 0, ba or 0)
                required[joints[0]] |= need_s == K
                required[bga] = need_b == K
        name = f"k{ci:03d}{side[0]}{n}"
        return Candidate(name, side, ci, tg, levels, required)

    def find(self, side: str, ci: int, tg: tuple[Target, ...]) -> Candidate | None:
        for c in self.cands.get((side, ci), []):
            if c.targets == tg:
                return c
        return None

    def rate(self, j: str) -> int:
        return self.sarj_rate if is_sarj(j) else BGA_RATE

    def joint_targets(self, j: str, ci: int, top: int | None = None) -> set[Target]:
        """Joint j's states in the candidates of configuration ci; with ``top``, only in the
        embedded plans' states and the ``top`` best optimizer candidates."""
        side = "port" if j in SIDE_JOINTS["port"] else "stbd"
        idx = SIDE_JOINTS[side].index(j)
        cands = self.cands[(side, ci)]
        if top is not None:
            cands = cands[:len(self.plans) + top]  # plan states come first
        return {c.targets[idx] for c in cands}

    def turn_ok(self, s: int, d: int) -> bool:
        return all(not (s < w1 and s + d > w0) for w0, w1 in self.no_turn)

    # -- option generation ---------------------------------------------------------------

    def fixed_to_fixed(self, opts: _Options, j: str, rests: Iterable[Target],
                       targets: Iterable[Target], span: int) -> None:
        rate = self.rate(j)
        targets = [t for t in targets if t[0] != A]
        for m1, a in rests:
            if m1 == A:
                continue
            for m2, b in targets:
                if m1 == K:
                    opts.lock.add((j, a))  # type: ignore[arg-type]
                if m2 == K:
                    opts.lock.add((j, b))  # type: ignore[arg-type]
                if a == b:
                    continue
                extra = LOCK_SECONDS * ((m1 == K) + (m2 == K))
                for positive in (True, False):
                    d = turn_seconds(distance(a, b, positive), rate)  # type: ignore[arg-type]
                    if d + extra <= span:
                        opts.add_turn("pos" if positive else "neg", j, a, b, d)  # type: ignore

    def stops(self, j: str, t0: int, frm: int, target: Target, lo: int, deadline: int
              ) -> list[tuple[int, int, bool, int]]:
        """Latest stop times of an autotrack (started at t0 from frm) then a turn to target,
        both ways round: (stop time, stop angle, positive, turn seconds)."""
        rate = self.rate(j)
        m, b = target
        end_max = deadline - (LOCK_SECONDS if m == K else 0)
        s_min = max(t0 + AUTOTRACK_MIN_SECONDS, lo)
        out = []
        for positive in (True, False):
            s = end_max
            while s >= s_min:
                a = autotrack_end_angle(frm, s - t0, rate)
                d = turn_seconds(distance(a, b, positive), rate)  # type: ignore[arg-type]
                if s + d <= end_max and (d == 0 or self.turn_ok(s, d)):
                    out.append((s, a, positive, d))
                    break
                s -= SCAN_STEP
        return out

    def add_plan_actions(self, opts: _Options, plan: list[Action], lo: int, hi: int,
                         window: bool) -> None:
        # in time order, so a grounding's first use in the plan gets the fluent's initial
        # duration (complete_plan switches the others with sc-autotrack-span before them)
        for a in sorted(plan, key=lambda x: (x.start, x.end)):
            if a.joint is None or not (lo <= a.start < hi):
                continue
            j = a.joint
            if a.name in ("turn-pos", "turn-neg") and a.duration > 0:
                opts.add_turn(a.name[5:], j, a.from_angle, a.to_angle, a.duration)
            elif a.name == "autotrack" and not window:
                opts.add_autotrack(j, a.from_angle, a.to_angle, a.duration)
            elif a.name in ("lock", "latch", "unlock", "unlatch"):
                opts.lock.add((j, a.to_angle))

    def horizon_options(self) -> _Options:
        opts = _Options()
        for p in self.plans:
            self.add_plan_actions(opts, p, 0, self.end + 1, window=False)
        opts.plan_collisions = opts.collisions
        C = len(self.cfgs)
        for ci in range(1, C):
            span = self.starts[ci] - self.starts[ci - 1]
            for j in JOINTS:
                # from the embedded plans' states and the best candidate to every candidate
                # (all pairs would make the horizon problem too big for UP's reader)
                self.fixed_to_fixed(opts, j, self.joint_targets(j, ci - 1, top=1),
                                    self.joint_targets(j, ci), span)
        for j in JOINTS:
            init = self.inst.initial_state[j]
            for a in range(C):
                if (A, None) not in self.joint_targets(j, a):
                    continue
                if a == 0:
                    if MODE_CODE[init.mode] == K:
                        continue
                    froms = {init.angle}
                else:
                    froms = {ang for m, ang in self.joint_targets(j, a - 1) if m != A}
                    if MODE_CODE[init.mode] == A and all(
                            (A, None) in self.joint_targets(j, x) for x in range(a)):
                        continue  # tracking since the start: covered by a = 0
                for b in range(a + 1, min(a + MAX_RUN, C) + 1):
                    if (A, None) not in self.joint_targets(j, b - 1):
                        break
                    self._run(opts, j, a, b, froms)  # type: ignore[arg-type]
        return opts

    def _run(self, opts: _Options, j: str, a: int, b: int, froms: set[int]) -> None:
        t0 = self.starts[a]
        rate = self.rate(j)
        for frm in froms:
            if b == len(self.cfgs):
                d = self.end - t0
                if d >= AUTOTRACK_MIN_SECONDS:
                    opts.add_autotrack(j, frm, autotrack_end_angle(frm, d, rate), d)
                continue
            for tgt in self.joint_targets(j, b):
                if tgt[0] == A:
                    continue
                for s, ang, positive, d in self.stops(j, t0, frm, tgt, self.starts[b - 1],
                                                      self.starts[b]):
                    if opts.add_autotrack(j, frm, ang, s - t0):
                        if d:
                            opts.add_turn("pos" if positive else "neg", j, ang,
                                          tgt[1], d)  # type: ignore[arg-type]
                        if tgt[0] == K:
                            opts.lock.add((j, tgt[1]))  # type: ignore[arg-type]

    # -- metric ----------------------------------------------------------------------------

    def scalarisation(self, configs: Sequence[int], transitions: int) -> Scalarisation:
        ranges = dict.fromkeys(LEVELS, 0)
        maxima = dict.fromkeys(LEVELS, 0)
        for ci in configs:
            for side in SIDES:
                cs = self.cands[(side, ci)]
                if not cs:
                    continue
                for n in COLOUR_LEVELS:
                    vals = [c.levels[n] for c in cs]
                    ranges[n] += max(vals) - min(vals)
                    maxima[n] += max(vals)
                hi = max(c.levels["mode"] for c in cs)
                lo = min(c.levels["mode"] - sum(1 for m, _ in c.targets if m == K) for c in cs)
                ranges["mode"] += hi - lo
                maxima["mode"] += hi
        per = TURNS_PER_TRANSITION * transitions * len(JOINTS)
        ranges["direction-changes"] = maxima["direction-changes"] = per
        ranges["turn-distance"] = maxima["turn-distance"] = per * 359
        ranges["lock-cycles"] = maxima["lock-cycles"] = per
        return scalarise(self.prefs, ranges, maxima)


def _merge(spans: list[tuple[int, int]]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for lo, hi in sorted(spans):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


# ---------------------------------------------------------------------------------- writing


class _Writer:
    def __init__(self) -> None:
        self.objects: dict[str, set[str]] = {"angle": set(), "event": set(), "config": set(),
                                             "cand": set(), "span": set()}
        self.init: list[str] = [f"(is-{kind} {j})" for kind, js in JOINT_CONSTANTS.items()
                                for j in js]
        self.autotrack_initial: dict[tuple[str, str, str], int] = {}
        self.autotrack_spans: dict[tuple[str, str, str], dict[int, str]] = {}
        self.tils: list[tuple[int, str]] = []
        self.goals: list[str] = []

    def angle(self, a: int) -> str:
        n = angle_name(a)
        self.objects["angle"].add(n)
        return n

    def fact(self, text: str) -> None:
        self.init.append(f"({text})")

    def value(self, fn: str, v: int) -> None:
        self.init.append(f"(= ({fn}) {int(v)})")

    def til(self, t: int, text: str) -> None:
        self.tils.append((t, text))

    def text(self, name: str, header: list[str]) -> str:
        lines = [f"; {h}" for h in header]
        lines.append(f"(define (problem {name})")
        lines.append("  (:domain iss-solar-arrays)")
        lines.append("  (:objects")
        for typ in ("angle", "event", "config", "cand", "span"):
            names = sorted(self.objects[typ])
            for i in range(0, len(names), 12):
                lines.append(f"    {' '.join(names[i:i + 12])} - {typ}")
        lines.append("  )")
        lines.append("  (:init")
        lines += [f"    {f}" for f in self.init]
        for t, f in sorted(self.tils):
            lines.append(f"    (at {t} {f})")
        lines.append("  )")
        lines.append("  (:goal (and")
        lines += [f"    {g}" for g in self.goals]
        lines.append("  ))")
        lines.append("  (:metric minimize (total-cost))")
        lines.append(")")
        return "\n".join(lines) + "\n"


def _write_options(w: _Writer, opts: _Options, sc: Scalarisation) -> None:
    td = sc.coefficients["turn-distance"]
    for j in sorted({j for _, j, _, _ in opts.turn}):
        w.fact(f"turns {j}")
    for (sign, j, a, b), d in sorted(opts.turn.items()):
        fa, fb = w.angle(a), w.angle(b)
        deg = distance(a, b, sign == "pos")
        w.fact(f"can-turn-{sign} {j} {fa} {fb}")
        w.value(f"turn-{sign}-seconds {j} {fa} {fb}", d)
        w.value(f"turn-{sign}-cost {j} {fa} {fb}", td * deg)
    for (j, a, b), d in sorted(opts.autotrack.items()):
        fa, fb = w.angle(a), w.angle(b)
        w.fact(f"can-autotrack {j} {fa} {fb}")
        w.value(f"autotrack-seconds {j} {fa} {fb}", d)
        w.autotrack_initial[(j, fa, fb)] = d
        for dd in opts.spans.get((j, a, b), []):
            o = f"o{len(w.objects['span']):03d}"
            w.objects["span"].add(o)
            w.fact(f"span-of {o} {j} {fa} {fb}")
            w.value(f"span-seconds {o}", dd)
            w.autotrack_spans.setdefault((j, fa, fb), {})[dd] = o
    for j, a in sorted(opts.lock):
        w.fact(f"can-lock {j} {w.angle(a)}")
    for j, a in sorted(opts.track):
        w.fact(f"can-track {j} {w.angle(a)}")
    for (j, b), d in sorted(opts.untrack.items()):
        fb = w.angle(b)
        w.fact(f"can-untrack {j} {fb}")
        w.value(f"untrack-seconds {j} {fb}", d)


def _write_costs(w: _Writer, sc: Scalarisation) -> None:
    c = sc.coefficients
    w.value("total-cost", 0)
    w.value("park-cost", c["mode"])
    w.value("lock-cost", 2 * c["mode"])
    w.value("lock-plp-cost", c["mode"])
    w.value("reverse-cost", c["direction-changes"])
    w.value("lock-cycle-cost", c["lock-cycles"])


def _open_at(w: _Writer, fact: str, t: int) -> None:
    """``fact`` holds only around instant ``t`` (a one-second TIL window; at 0 it starts
    true), so the action needing it happens exactly then."""
    if t == 0:
        w.fact(fact)
        w.til(1, f"(not ({fact}))")
    else:
        w.til(t - 1, f"({fact})")
        w.til(t, f"(not ({fact}))")


def _write_config(w: _Writer, model: _Model, ci: int, t_rel: int, sc: Scalarisation,
                  goals: bool = True, cands: dict[str, list[Candidate]] | None = None,
                  last: bool = False) -> None:
    """``last``: the configuration ends the problem (a window's), chosen by
    ``sc-choose-last-*``, which starts no transition."""
    cname = f"c{ci:03d}"
    w.objects["config"].add(cname)
    w.fact(f"cfg-{'last' if last else 'next'} {cname}")
    _open_at(w, f"cfg-open {cname}", t_rel)
    for side in SIDES:
        w.fact(f"unchosen-{side} {cname}")
        for cand in (cands[side] if cands is not None else model.cands[(side, ci)]):
            w.objects["cand"].add(cand.name)
            w.fact(f"cand-{side} {cand.name} {cname}")
            w.fact(f"cand-in {cand.name} {cname}")
            w.value(f"cand-cost {cand.name}",
                    sum(sc.coefficients[n] * cand.levels[n] for n in COLOUR_LEVELS))
            for j, (m, a) in zip(SIDE_JOINTS[side], cand.targets, strict=True):
                if m == A:
                    w.fact(f"cand-track {cand.name} {j}")
                elif m == K:
                    kind = "req" if cand.required[j] else "free"
                    w.fact(f"cand-lock-{kind} {cand.name} {j} {w.angle(a)}")  # type: ignore
                else:
                    w.fact(f"cand-park {cand.name} {j} {w.angle(a)}")  # type: ignore
    if goals:
        w.goals += [f"(held {j} {cname})" for j in JOINTS]


def _track_allowed(w: _Writer, spans: list[tuple[int, int]]) -> None:
    """(track-allowed) over ``spans`` (plan times, merged here): an autotrack starts only at
    a configuration start or inside an Attitude Hold (rule AUTOTRACK-START). A span starting
    at or before 0 is true initially."""
    for s0, s1 in _merge(spans):
        if s1 <= 0:
            continue
        if s0 <= 0:
            w.fact("track-allowed")
        else:
            w.til(s0, "(track-allowed)")
        w.til(s1, "(not (track-allowed))")


def _horizon_track_spans(model: _Model) -> list[tuple[int, int]]:
    """Every configuration start's one-second window (as ``_open_at``), and each Attitude
    Hold configuration whole."""
    out = [(0, 1)]
    for c in model.cfgs:
        t = c.start_s
        out.append((t - 1, c.end_s if c.event.name.kind == ATTITUDE_HOLD else t))
    return out


def _window_track_spans(model: _Model, ci: int, span: int) -> list[tuple[int, int]]:
    """In window ``ci`` (plan time 0 = configuration ci-1's start): the window's end, where
    configuration ci starts, and all of it when configuration ci-1 is an Attitude Hold — but
    not its start, which belongs to the previous window (a joint tracking from there would
    autotrack through a configuration that planned it fixed)."""
    if model.cfgs[ci - 1].event.name.kind == ATTITUDE_HOLD:
        return [(1, span)]
    return [(span - 1, span)]


def track_start(problem: CompiledProblem, start: int) -> int:
    """Where an ``sc-track`` the engine starts at plan time ``start`` (whole seconds) puts
    the autotrack's start, on the horizon's clock: one started in the last second of a window
    (its (track-allowed) TIL window, like cfg-open's) belongs to the configuration start at
    the window's end."""
    if problem.is_window and start >= problem.end_s - 1:
        start = problem.end_s
    return problem.offset_s + start


def _no_turn(w: _Writer, spans: list[tuple[int, int]], lo: int, hi: int,
             close: bool = False) -> None:
    """turn-allowed over [lo, hi] (plan times relative to lo), false during no-turn events.
    ``close`` (windows): false from hi on as well. The window's goal already needs every
    turn over by hi, but LPG now and then starts a turn in the last second that runs on past
    the window (medium-2 window 3); a turn needs turn-allowed over all, which LPG keeps."""
    allowed_at_0 = True
    end = hi - lo
    closed = False
    for s0, s1 in spans:
        a, b = s0 - lo, s1 - lo
        if b <= 0 or a >= end + 1:
            continue
        if a <= 0:
            allowed_at_0 = False
        else:
            w.til(a, "(not (turn-allowed))")
            closed |= a == end
        if close and b >= end:
            closed = True
            continue
        w.til(b, "(turn-allowed)")
    if allowed_at_0:
        w.fact("turn-allowed")
    if close and not closed:
        w.til(end, "(not (turn-allowed))")


def _stats(w: _Writer, opts: _Options, model: _Model, configs: Sequence[int],
           kept: dict[str, list[Candidate]] | None = None) -> dict:
    def cands(s: str, ci: int) -> list[Candidate]:
        return kept[s] if kept is not None else model.cands[(s, ci)]

    n_cands = sum(len(cands(s, ci)) for ci in configs for s in SIDES)
    movers = len({j for _, j, _, _ in opts.turn})
    ground = (len(opts.turn) + len(opts.autotrack) + 2 * len(opts.lock) + len(opts.track)
              + len(opts.untrack) + len(w.objects["event"]) + n_cands
              + sum(1 for ci in configs for s in SIDES for c in cands(s, ci)
                    for _ in c.targets) + 4 * movers + 2 + len(w.objects["span"]))
    return {"angles": len(w.objects["angle"]), "configurations": len(configs),
            "candidates": n_cands, "turns": len(opts.turn), "autotracks": len(opts.autotrack),
            "lock_angles": len(opts.lock), "untracks": len(opts.untrack),
            "spans": len(w.objects["span"]),
            "tracks": len(opts.track), "ground_actions": ground,
            "collisions": opts.collisions, "collisions_in_plans": opts.plan_collisions}


def _header(inst: Instance, what: str, offset: int, sc: Scalarisation) -> list[str]:
    from sacoplan.timefmt import format_seconds

    h = [f"sacoplan compile: {inst.name}, {what}",
         f"offset_s {offset}: plan time 0 = {format_seconds(inst.horizon_start * 60 + offset)}"
         f" ({offset} s after the horizon start)",
         "tier weights " + " ".join(str(x) for x in sc.tier_weights),
         *sc.describe(),
         "total-cost exact in doubles: " + ("yes" if sc.exact_below_2_53 else
                                            "no (exceeds 2^53; exact in rationals)")]
    return h


# ---------------------------------------------------------------------------------- horizon


def _default_plans(inst: Instance, prefs: Preferences, plans: Sequence[list[Action]] | None
                   ) -> list[list[Action]]:
    if plans is not None:
        return list(plans)
    from sacoplan.solve.solver import solve

    return [solve(inst, prefs).actions]


def compile_horizon(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4, *,
                    plans: Sequence[list[Action]] | None = None,
                    model: _Model | None = None) -> CompiledProblem:
    """The whole horizon as one problem. ``plans`` (default: the built-in solver's plan) are
    embedded: their states become candidates and their actions options, so each is a plan of
    the compiled problem (completed with bookkeeping by ``bookkeeping.complete_plan``)."""
    t0 = time.perf_counter()
    model = model or _Model(inst, prefs, k, _default_plans(inst, prefs, plans))
    C = len(model.cfgs)
    configs = list(range(C))
    sc = model.scalarisation(configs, max(C - 1, 1))
    opts = model.horizon_options()
    w = _Writer()
    _write_costs(w, sc)
    for j in JOINTS:
        st = inst.initial_state[j]
        mode = MODE_CODE[st.mode]
        ang = w.angle(st.angle)
        w.fact(f"lk-unowed {j}")
        w.fact(f"idle-turn {j}")
        w.fact(f"idle-lock {j}")
        w.fact(f"idle-track {j}")
        if mode == A:
            w.fact(f"parked {j} {ang}")
            w.til(1, f"(not (idle-track {j}))")  # its first action: autotrack at 0
            w.fact(f"dir-pos {j}")
        elif mode == K:
            w.fact(f"locked {j} {ang}")
            w.fact(f"lk-new {j}")
            w.fact(f"dir-free {j}")
        else:
            w.fact(f"parked {j} {ang}")
            w.fact(f"dir-free {j}")
    for s in ("sarj-port", "sarj-stbd"):
        w.fact(f"may-turn {s}")
    _no_turn(w, model.no_turn, 0, model.end)
    _track_allowed(w, _horizon_track_spans(model))
    w.fact("in-window")
    events = []
    bounds = [c.start_s for c in model.cfgs]
    ev_starts: dict[str, int] = {}
    for c in model.cfgs:
        ev_starts.setdefault(c.event.id, c.start_s)
    ids = [e.id for e in inst.timeline.events]
    seg_starts = [ev_starts[e] for e in ids]
    for i, e in enumerate(ids):
        s = seg_starts[i]
        d = (seg_starts[i + 1] if i + 1 < len(ids) else model.end) - s
        events.append((e, s, d))
        w.objects["event"].add(e)
        w.fact(f"unsegmented {e}")
        w.value(f"segment-seconds {e}", d)
        _open_at(w, f"seg-open {e}", s)
        w.goals.append(f"(segmented {e})")
    for ci in configs:
        _write_config(w, model, ci, bounds[ci], sc)
    w.goals += [f"(lk-unowed {j})" for j in JOINTS]
    _write_options(w, opts, sc)
    name = f"{inst.name}-horizon"
    text = w.text(name, _header(inst, f"whole horizon, {C} configurations", 0, sc))
    stats = _stats(w, opts, model, configs)
    stats["seconds"] = round(time.perf_counter() - t0, 3)
    return CompiledProblem(name=name, domain_text=domain_text(), problem_text=text, offset_s=0,
                           window=None, configuration=None, end_s=model.end, scalarisation=sc,
                           stats=stats,
                           candidates={key: v for key, v in model.cands.items()},
                           config_starts={ci: bounds[ci] for ci in configs},
                           initial_dirs={}, events=events,
                           autotrack_initial=w.autotrack_initial,
                           autotrack_spans=w.autotrack_spans)


# ---------------------------------------------------------------------------------- windows


def plan_window_starts(model: _Model, plan_index: int = 0) -> list[dict[str, JointStart]]:
    """Each configuration's start state of every joint in one embedded plan, after the
    configuration's hold (the lock run counts it)."""
    h = model.hist[plan_index]
    states = model.plan_states[plan_index]
    req = model.plan_runs[plan_index]
    runs = lock_runs(states, req, h, model.starts)
    return [joint_starts_at(h, runs, req, ci, t) for ci, t in enumerate(model.starts)]


def compile_window(inst: Instance, index: int, start: dict[str, JointStart],
                   prefs: Preferences = DEFAULT, k: int = 4, *,
                   plans: Sequence[list[Action]] | None = None,
                   model: _Model | None = None,
                   lookahead: int = DEFAULT_DEPTH) -> CompiledProblem:
    """Window ``index`` (1 .. C-1): from the joint states ``start`` at the start of
    configuration index-1 to a candidate of configuration ``index`` at its start. Plan time 0
    is configuration index-1's start (``offset_s``). The goal offers only the candidates from
    which the next ``lookahead`` configurations can still be planned (``pddl.lookahead``;
    0 offers every reachable one)."""
    model = model or _Model(inst, prefs, k, _default_plans(inst, prefs, plans))
    t_start = time.perf_counter()
    ci = index
    lo, dl = model.starts[ci - 1], model.starts[ci]
    span = dl - lo
    sc = model.scalarisation([ci], 1)
    opts = _Options()
    w = _Writer()
    _write_costs(w, sc)
    carried: dict[str, tuple[int, int]] = {}
    runs: dict[str, str] = {}
    dirs: dict[str, int] = {}
    for j in JOINTS:
        st = start[j]
        ang = w.angle(st.angle)
        targets = model.joint_targets(j, ci)
        dirs[j] = st.direction
        w.fact(f"idle-turn {j}")
        w.fact(f"idle-lock {j}")
        if st.mode != A:
            w.fact(f"idle-track {j}")
        w.fact({1: f"dir-pos {j}", -1: f"dir-neg {j}"}.get(st.direction, f"dir-free {j}"))
        if st.mode == A:
            w.fact(f"tracking {j}")
            w.fact(f"carry {j}")
            w.til(1, f"(not (carry {j}))")
            carried[j] = (st.since, st.angle)
            for tgt in targets:
                if tgt[0] == A:
                    continue
                for s, a, positive, d in model.stops(j, st.since, st.angle, tgt, lo, dl):
                    if s - lo < 1:
                        continue
                    opts.untrack.setdefault((j, a), s - lo)
                    if d:
                        opts.add_turn("pos" if positive else "neg", j, a, tgt[1], d)  # type: ignore
                    if tgt[0] == K:
                        opts.lock.add((j, tgt[1]))  # type: ignore[arg-type]
        else:
            w.fact(f"{'locked' if st.mode == K else 'parked'} {j} {ang}")
            model.fixed_to_fixed(opts, j, [(st.mode, st.angle)], targets, span)
            if (A, None) in targets:
                if st.mode == K:
                    opts.lock.add((j, st.angle))
                opts.track.add((j, st.angle))
        if st.run is not None:
            runs[j] = st.run
            w.fact(f"lk-{st.run} {j}")
        if st.run != "lone":
            w.fact(f"lk-unowed {j}")
    for p in model.plans:
        for a in p:
            if a.joint is None or not (lo <= a.start < dl):
                continue
            if a.name in ("turn-pos", "turn-neg") and a.duration > 0:
                opts.add_turn(a.name[5:], a.joint, a.from_angle, a.to_angle, a.duration)
            elif a.name in ("lock", "latch", "unlock", "unlatch"):
                opts.lock.add((a.joint, a.to_angle))
            elif a.name == "autotrack" and a.end > dl:
                opts.track.add((a.joint, a.from_angle))
        for a in p:  # the carried autotrack's end, if inside this window (the same autotrack:
            # same start and FROM; hard-1: LPG's track from a001 was offered the built-in
            # plan's stop for its track from a000, one degree off — AUTOTRACK-ANGLE)
            if (a.name == "autotrack" and a.joint in carried
                    and (a.start, a.from_angle) == carried[a.joint] and lo < a.end <= dl):
                opts.untrack.setdefault((a.joint, a.to_angle), a.end - lo)
    for s in ("sarj-port", "sarj-stbd"):
        w.fact(f"may-turn {s}")
    _no_turn(w, model.no_turn, lo, dl, close=True)
    _track_allowed(w, _window_track_spans(model, ci, span))
    w.fact("in-window")
    w.til(span, "(not (in-window))")  # no lock may run on past the window (Aries did)
    kept, dropped = _prune_window(model, ci, start, opts, lookahead)
    _write_config(w, model, ci, span, sc, cands=kept, last=True)
    if ci == len(model.cfgs) - 1:
        w.goals += [f"(lk-unowed {j})" for j in JOINTS]
    _write_options(w, opts, sc)
    name = f"{inst.name}-w{ci:03d}"
    cfg = model.cfgs[ci]
    text = w.text(name, _header(inst, f"window {ci}: into configuration {ci} ({cfg.event.id} "
                                f"{cfg.event.name}), {span} s", lo, sc))
    stats = _stats(w, opts, model, [ci], kept)
    stats["seconds"] = round(time.perf_counter() - t_start, 3)
    stats["candidates_pruned"] = sum(len(model.cands[(s, ci)]) - len(kept[s]) for s in SIDES)
    stats["candidates_dead_ends"] = sum(dropped.values())
    return CompiledProblem(name=name, domain_text=domain_text(), problem_text=text,
                           offset_s=lo, window=ci, configuration=ci, end_s=span, carried=carried,
                           scalarisation=sc, stats=stats,
                           candidates={(s, ci): kept[s] for s in SIDES},
                           config_starts={ci: span}, initial_runs=runs, initial_dirs=dirs)


def _prune_window(model: _Model, ci: int, start: dict[str, JointStart], opts: _Options,
                  lookahead: int = DEFAULT_DEPTH
                  ) -> tuple[dict[str, list[Candidate]], dict[str, int]]:
    """What window ``ci`` needs: the candidates every joint of which can reach its state from
    ``start`` with the window's options and from which the next ``lookahead`` configurations
    can be planned (``lookahead.filter_goals``), then only the turns, stops and lock angles
    that lead to a state of a kept candidate. Nothing a plan of the window could use is lost
    by the first step (a dropped candidate has a joint no offered action brings into its
    state in time). Returns the kept candidates and the dead ends dropped per side."""
    turns_to: dict[tuple[str, int], set[int]] = {}
    for _, j, a, b in opts.turn:
        turns_to.setdefault((j, a), set()).add(b)
    stops: dict[str, set[int]] = {}
    for j, a in opts.untrack:
        stops.setdefault(j, set()).add(a)

    def reachable(j: str, tgt: Target) -> bool:
        st = start[j]
        m, b = tgt
        if st.mode == A:
            if m == A:
                return True
            froms = stops.get(j, set())
        else:
            if m == A:
                return (j, st.angle) in opts.track
            froms = {st.angle}
        if m == K and (j, b) not in opts.lock:
            return False
        return any(b == a or b in turns_to.get((j, a), ()) for a in froms)

    kept: dict[str, list[Candidate]] = {}
    for side in SIDES:
        kept[side] = [c for c in model.cands[(side, ci)]
                      if all(reachable(j, t) for j, t in zip(SIDE_JOINTS[side], c.targets,
                                                              strict=True))]
    kept, dropped = filter_goals(model, ci, start, kept, lookahead)
    want: dict[str, set[int]] = {}
    for side in SIDES:
        for c in kept[side]:
            for j, (m, b) in zip(SIDE_JOINTS[side], c.targets, strict=True):
                if m != A:
                    want.setdefault(j, set()).add(b)  # type: ignore[arg-type]
    opts.turn = {k: d for k, d in opts.turn.items() if k[3] in want.get(k[1], ())}
    via = {(j, a) for _, j, a, _ in opts.turn}
    opts.untrack = {k: d for k, d in opts.untrack.items()
                    if k[1] in want.get(k[0], ()) or k in via}
    opts.lock = {(j, a) for j, a in opts.lock
                 if a in want.get(j, ()) or (start[j].mode == K and a == start[j].angle)}
    return kept, dropped


def compile_windows(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4, *,
                    plans: Sequence[list[Action]] | None = None,
                    model: _Model | None = None) -> list[CompiledProblem]:
    """One problem per transition, each starting from the states the first embedded plan
    (default: the built-in solver's) holds at the previous configuration's start."""
    model = model or _Model(inst, prefs, k, _default_plans(inst, prefs, plans))
    starts = plan_window_starts(model, 0)
    return [compile_window(inst, ci, starts[ci - 1], prefs, k, model=model)
            for ci in range(1, len(model.cfgs))]


def build_model(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4,
                plans: Sequence[list[Action]] | None = None) -> _Model:
    """The shared analysis (candidates, embedded plans); pass it to the compile functions to
    compile the horizon and the windows from one solver run."""
    return _Model(inst, prefs, k, _default_plans(inst, prefs, plans))


# ---------------------------------------------------------------------------------- plans back


def to_plan_actions(problem: CompiledProblem, up_plan_or_actions: object) -> list[Action]:
    """A planner's plan for ``problem`` as RULINGS §8 actions in horizon time: bookkeeping
    (``sc-``) dropped, ``sc-untrack`` turned into the carried autotrack it ends, times shifted
    by ``offset_s`` and rounded up to integers (a plan never runs faster than its physics).

    Accepts a UP ``TimeTriggeredPlan``, or ``(start, name, args, duration)`` tuples, or
    ``Action``s in problem time."""
    out = []
    for start, name, args, dur in _timed(up_plan_or_actions):
        s = math.ceil(start + problem.offset_s)
        d = math.ceil(dur)
        if name == "sc-untrack":
            # it starts in [0, 1) (the carry TIL) and lasts exactly until the intended stop;
            # an engine's epsilon start (LPG 0.0005, Aries 0.1) must not lengthen the rebuilt
            # autotrack by a second (its TO would no longer match)
            j, to = args
            t0, frm = problem.carried[j]
            end = problem.offset_s + math.floor(start) + round(dur)
            out.append(Action(t0, "autotrack", (j, angle_name(frm), to), end - t0))
            continue
        if name.startswith(BOOKKEEPING_PREFIX):
            continue
        out.append(Action(s, name, tuple(args), d))
    out.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return out


def _timed(plan: object) -> list[tuple[float, str, tuple[str, ...], float]]:
    items = []
    if hasattr(plan, "timed_actions"):
        for start, ai, dur in plan.timed_actions:  # type: ignore[attr-defined]
            items.append((float(start), ai.action.name.lower(),
                          tuple(str(p).lower() for p in ai.actual_parameters),
                          float(dur or 0)))
        return items
    for x in plan:  # type: ignore[attr-defined]
        if isinstance(x, Action):
            items.append((x.start, x.name, x.args, x.duration))
        else:
            s, n, a, d = x
            items.append((float(s), str(n).lower(), tuple(a), float(d)))
    return items


def write_compiled(out_dir: str | Path, horizon: CompiledProblem | None,
                   windows: Sequence[CompiledProblem] = ()) -> list[Path]:
    """``OUT/domain.pddl``, ``OUT/problem.pddl`` (horizon), ``OUT/windows/NNN/problem.pddl``;
    every file written atomically."""
    out = Path(out_dir)
    written = [out / "domain.pddl"]
    write_text(written[0], domain_text())
    if horizon is not None:
        written.append(out / "problem.pddl")
        write_text(written[-1], horizon.problem_text)
    for wp in windows:
        p = out / "windows" / f"{wp.window:03d}" / "problem.pddl"
        write_text(p, wp.problem_text)
        written.append(p)
    return written
