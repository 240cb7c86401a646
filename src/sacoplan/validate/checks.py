"""The rules that look at several joints or at the configurations: colours and lock/latch
(through ``rules.colours.judge``), IN-POSITION, the no-turn events and SARJ-before-BGA.

Which states are judged (docs/rules.md "When states are judged"): in every configuration, the
state each joint holds at its start — in an Attitude Hold, a joint still finishing a transition
is judged in the state that transition leaves it in. Everything between (the transition into
the next configuration: a SARJ at its new angle while its BGAs still turn, a joint parked
before it latches) is not judged: the spec judges only the end states of turns.

A joint moving when a configuration starts breaks IN-POSITION (except in an Attitude Hold);
the state it reaches is then the one judged, so the score is still defined.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import JOINTS, A, K, bga_of, is_sarj, sarj_of, side_of
from sacoplan.model.vocabulary import ATTITUDE_HOLD, NO_TURN_KINDS, SIDES, TABLE_TYPES
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules.colours import ArrayTables, judge, required_fixed_modes
from sacoplan.rules.ids import NO_TURN_RULE
from sacoplan.validate.report import PlanViolation
from sacoplan.validate.segments import Placement
from sacoplan.validate.simulate import JointTimeline, Rest, at_line

_SARJ_RULES = ("LOADS-LOCK", "LOADS-LOCK-LATCH")


@dataclass
class Judged:
    """What the score needs from the judging: per configuration, each joint's judged rest,
    each array's colours, and which joints the loads rules require locked/latched."""

    rests: list[dict[str, Rest]] = field(default_factory=list)
    instants: list[dict[str, int]] = field(default_factory=list)
    colours: list[dict[str, dict[str, int]]] = field(default_factory=list)
    required_lock: set[tuple[int, str]] = field(default_factory=set)


class _Judge:
    """``rules.colours.judge`` with memos: configurations share tables, plans share states."""

    def __init__(self, tables: dict[str, ReducedTable]) -> None:
        self._tables = tables
        self._arrays: dict[tuple[str, ...], ArrayTables] = {}
        self._memo: dict[tuple, tuple] = {}

    def tables(self, cfg: Configuration, array: str) -> tuple[tuple[str, ...], ArrayTables]:
        tb = cfg.tables  # read directly: this runs for every array of every configuration
        files = tuple([tb[array, t].file for t in TABLE_TYPES])
        tabs = self._arrays.get(files)
        if tabs is None:
            tabs = self._arrays[files] = ArrayTables(*(self._tables[f] for f in files))
        return files, tabs

    def __call__(self, files: tuple[str, ...], tabs: ArrayTables, contingency: bool,
                 sarj: Rest, bga: Rest) -> tuple:
        key = (files, contingency, sarj.key(), bga.key())
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = judge(tabs, contingency, sarj.mode, sarj.angle % 360,
                                          bga.mode, bga.angle % 360)
        return hit


def judge_configurations(inst: Instance, placement: Placement,
                         timelines: dict[str, JointTimeline],
                         out: list[PlanViolation]) -> Judged:
    """The rules judged per configuration (colours, modes, loads locks) on the states the
    simulation found."""
    configs = placement.configurations
    jd = _Judge(inst.tables)
    result = Judged()
    for c in configs:
        ah = c.event.name.kind == ATTITUDE_HOLD
        where = f"configuration {c.index} ({c.event.id} {c.event.name})"
        at: dict[str, int] = {}
        rests: dict[str, Rest] = {}
        for j in JOINTS:
            m = timelines[j].moving_at(c.start_s)
            at[j] = c.start_s
            if m is not None:
                if not ah:
                    out.append(PlanViolation(
                        "IN-POSITION", j, c.start_s,
                        f"{where} starts while {j} is still in {m.action.name} "
                        f"({m.start}-{m.end} s{at_line(m.action)}); only an Attitude Hold "
                        "lets a transition run on", m.action.line))
                at[j] = m.end
            r = timelines[j].rest_at(at[j])
            assert r is not None, (j, at[j])  # every instant is a rest or inside a move
            rests[j] = r
        result.rests.append(rests)
        result.instants.append(at)
        colours: dict[str, dict[str, int]] = {}
        for side, arrays in SIDES.items():
            sarj = sarj_of(side)
            for array in arrays:
                bga = bga_of(array)
                if (c.index, array) in placement.unresolved:
                    continue
                files, tabs = jd.tables(c, array)
                rs, rb = rests[sarj], rests[bga]
                viols, cols = jd(files, tabs, c.context.contingency, rs, rb)
                colours[array] = cols
                _report(out, viols, where, array, sarj, bga, rs, rb, max(at[sarj], at[bga]))
                if rs.mode != A and rb.mode != A:
                    need_s, need_b = required_fixed_modes(tabs.L, rs.angle, rb.angle)
                    if need_s == K:
                        result.required_lock.add((c.index, sarj))
                    if need_b == K:
                        result.required_lock.add((c.index, bga))
        result.colours.append(colours)
    return result


def _report(out: list[PlanViolation], viols: list, where: str, array: str, sarj: str,
            bga: str, rs: Rest, rb: Rest, t: int) -> None:
    for v in viols:
        if v.rule in _SARJ_RULES:
            joint = sarj
        elif v.rule.startswith("AUTOTRACK-") and rs.mode == A and rb.mode != A:
            joint = sarj
        else:
            joint = bga
        out.append(PlanViolation(
            v.rule, joint, t,
            f"array {array} in {where}: {v.text} ({sarj} {rs.describe(sarj)}, "
            f"{bga} {rb.describe(bga)})"))


def check_no_turn(inst: Instance, placement: Placement, timelines: dict[str, JointTimeline],
                  out: list[PlanViolation]) -> None:
    """No turn overlaps a Docking, Undocking, Reboost or Maneuver as the plan places it."""
    spans = [(placement.starts[i], placement.ends[i], e)
             for i, e in enumerate(inst.timeline.events) if e.name.kind in NO_TURN_KINDS]
    if not spans:
        return
    # events follow one another, so their spans are in order and disjoint: the spans a turn
    # may overlap start at a bisection (moves × no-turn events was quadratic in the horizon)
    ordered = all(a[1] <= b[0] for a, b in zip(spans, spans[1:], strict=False))
    ends = [hi for _, hi, _ in spans]
    for j, tl in timelines.items():
        for m in tl.moves:
            if not m.action.name.startswith("turn"):
                continue
            first = bisect.bisect_right(ends, m.start) if ordered else 0
            for lo, hi, e in spans[first:]:
                if ordered and lo >= m.end:
                    break
                if m.start < hi and m.end > lo:
                    out.append(PlanViolation(
                        NO_TURN_RULE[e.name.kind], j, max(m.start, lo),
                        f"{m.action.name} ({m.start}-{m.end} s) overlaps {e.id} {e.name} "
                        f"({lo}-{hi} s): no joint turns then", m.action.line))


def check_sarj_before_bga(placement: Placement, timelines: dict[str, JointTimeline],
                          out: list[PlanViolation]) -> None:
    """Per side and per transition (the turns leading into one configuration start: those
    starting after the previous configuration's start), SARJ turns end before BGA turns start.
    """
    starts = [c.start_s for c in placement.configurations]

    def target(t: int) -> int:
        return bisect.bisect_right(starts, t)  # first configuration starting after t

    groups: dict[tuple[str, int], tuple[list, list]] = {}
    for j, tl in timelines.items():
        for m in tl.moves:
            if m.action.name.startswith("turn") and m.end > m.start:
                g = groups.setdefault((side_of(j), target(m.start)), ([], []))
                g[0 if is_sarj(j) else 1].append((j, m))
    for (_side, tgt), (sarj_turns, bga_turns) in sorted(groups.items()):
        if not sarj_turns or not bga_turns:
            continue
        into = (f"the transition into configuration {tgt} at {starts[tgt]} s"
                if tgt < len(starts) else "the transition after the last configuration starts")
        last_sarj = max(sarj_turns, key=lambda x: x[1].end)
        for j, m in bga_turns:
            if m.start < last_sarj[1].end:
                out.append(PlanViolation(
                    "SARJ-BEFORE-BGA", j, m.start,
                    f"{m.action.name} starts at {m.start} s before {last_sarj[0]}'s "
                    f"{last_sarj[1].action.name} ends at {last_sarj[1].end} s"
                    f"{at_line(last_sarj[1].action)} in {into}", m.action.line))



def check_autotrack_start(placement: Placement, actions: list, out: list[PlanViolation]) -> None:
    """An autotrack starts at 0, at a configuration start, or inside an Attitude Hold (whose
    transitions may run on, RULINGS §5); anywhere else the joint would autotrack through the
    rest of a configuration that planned it fixed (docs/decisions.md)."""
    configs = placement.configurations
    starts = [c.start_s for c in configs]
    for a in actions:
        if a.name != "autotrack" or a.start <= 0:
            continue
        i = bisect.bisect_right(starts, a.start) - 1
        if i < 0 or i >= len(configs) or configs[i].start_s == a.start:
            continue
        c = configs[i]
        if c.event.name.kind == ATTITUDE_HOLD:
            continue
        out.append(PlanViolation(
            "AUTOTRACK-START", a.args[0], a.start,
            f"autotrack starts at {a.start} s inside configuration {c.index} ({c.event.id} "
            f"{c.event.name}, {c.start_s}-{c.end_s} s): start it when the configuration that "
            f"plans it starts{at_line(a)}", a.line))


def check_stuck(inst: Instance, timelines: dict[str, JointTimeline],
                out: list[PlanViolation]) -> None:
    """A failed joint (``Instance.restrictions``) is fixed at its angle at the failure, and
    no turn or autotrack on it runs at or after it (``JOINT-STUCK``); lock/latch and unlock at
    that angle stay possible."""
    for f in inst.restrictions:
        tl = timelines[f.joint]
        actions = sorted(list(tl.turns) + list(tl.autotracks), key=lambda a: a.start)
        late = [a for a in actions if a.end > f.from_s or a.start >= f.from_s]
        for a in late:
            out.append(PlanViolation(
                "JOINT-STUCK", f.joint, max(a.start, f.from_s),
                f"{a.name} ({a.start}-{a.end} s{at_line(a)}) moves {f.joint}, which is stuck "
                f"at a{f.angle:03d} from {f.from_s} s", a.line))
        if late and late[0].start <= f.from_s:
            continue  # already reported: the joint is in that action at the failure
        r = tl.rest_at(f.from_s)
        if tl.moving_at(f.from_s) is None and r is not None and (r.mode == A
                                                                  or r.angle != f.angle):
            out.append(PlanViolation(
                "JOINT-STUCK", f.joint, f.from_s,
                f"{f.joint} is {r.describe(f.joint)} when it fails at {f.from_s} s; it is "
                f"stuck at a{f.angle:03d}"))
