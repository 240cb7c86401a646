"""Where the plan puts the events (``segment`` actions), and the configurations that follow.

A plan states the times it chose for flexible events with one ``segment`` per event (RULINGS
§8). The validator checks the tiling (SEGMENTS) and then rebuilds the configurations at those
times, so the tables, the no-turn events and the configuration starts are the plan's, not the
nominal ones. When the segments are too broken to place the events (an event missing, twice,
or out of order), the nominal times stand in, so the other rules can still be checked.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration, build_configurations, resolve_tables
from sacoplan.plan.actions import Action
from sacoplan.timefmt import format_seconds
from sacoplan.validate.report import PlanViolation

MIN_EVENT_SECONDS = 60


@dataclass
class Placement:
    """Each event's [start, end) in plan seconds, and the configurations at those times."""

    starts: list[int]
    ends: list[int]
    configurations: Sequence[Configuration]
    from_plan: bool  # False: the nominal times stood in
    unresolved: set[tuple[int, str]]  # (configuration index, array) without tables


def place_events(inst: Instance, actions: list[Action],
                 out: list[PlanViolation]) -> Placement:
    """Where the plan's segments place the events, checking them against the timeline's windows."""
    tl = inst.timeline
    h0 = inst.horizon_start * 60
    horizon = inst.horizon_end * 60 - h0
    nominal = [(b - inst.horizon_start) * 60 for b in tl.nominal_boundaries()[:-1]]
    ids = {e.id: i for i, e in enumerate(tl.events)}
    segs: dict[int, list[Action]] = {}
    for a in actions:
        if a.name != "segment":
            continue
        i = ids.get(a.args[0])
        if i is None:
            out.append(PlanViolation("SEGMENTS", None, a.start,
                                     f"segment {a.args[0]}: no such event (the timeline has "
                                     f"e01 ... {tl.events[-1].id})", a.line))
            continue
        segs.setdefault(i, []).append(a)
    usable = True
    for i, e in enumerate(tl.events):
        got = segs.get(i, [])
        if not got:
            out.append(PlanViolation("SEGMENTS", None, nominal[i],
                                     f"event {e.id} ({e.name}) has no segment: every event "
                                     "appears exactly once"))
            usable = False
        elif len(got) > 1:
            out.append(PlanViolation("SEGMENTS", None, got[1].start,
                                     f"event {e.id} ({e.name}) has {len(got)} segments "
                                     f"(lines {', '.join(str(a.line) for a in got)})",
                                     got[1].line))
            usable = False
    if not usable:
        return _placement(inst, nominal, horizon, from_plan=False)

    seq = [segs[i][0] for i in range(len(tl.events))]
    starts = [a.start for a in seq]
    for i, (e, a) in enumerate(zip(tl.events, seq, strict=True)):
        name = f"event {e.id} ({e.name})"
        if i == 0 and a.start != 0:
            out.append(PlanViolation("SEGMENTS", None, a.start,
                                     f"{name} starts at {a.start} s: the first event starts "
                                     "the horizon (0)", a.line))
        if i > 0 and a.start != seq[i - 1].end:
            kind = "gap" if a.start > seq[i - 1].end else "overlap"
            out.append(PlanViolation(
                "SEGMENTS", None, a.start,
                f"{kind}: {name} starts at {a.start} s but {seq[i - 1].args[0]} ends at "
                f"{seq[i - 1].end} s (segments tile the horizon in timeline order)", a.line))
        if a.duration < MIN_EVENT_SECONDS:
            out.append(PlanViolation("SEGMENTS", None, a.start,
                                     f"{name} lasts {a.duration} s, at least "
                                     f"{MIN_EVENT_SECONDS} s", a.line))
        if e.start is not None:  # fixed
            want = (e.start - inst.horizon_start) * 60
            if a.start != want:
                out.append(PlanViolation(
                    "SEGMENTS", None, a.start,
                    f"{name} is fixed at {format_seconds(h0 + want)} ({want} s), the plan "
                    f"starts it at {a.start} s", a.line))
            if e.stop is not None:
                want_end = (e.stop - inst.horizon_start) * 60
                if a.end != want_end:
                    out.append(PlanViolation(
                        "SEGMENTS", None, a.end,
                        f"{name} is fixed to stop at {format_seconds(h0 + want_end)} "
                        f"({want_end} s), the plan ends it at {a.end} s", a.line))
        else:
            lo, hi = tl.windows[i] if tl.windows else (inst.horizon_start, e.nominal_start)
            lo_s, hi_s = (lo - inst.horizon_start) * 60, (hi - inst.horizon_start) * 60
            if a.start > hi_s:
                out.append(PlanViolation(
                    "SEGMENTS", None, a.start,
                    f"{name} must start by {format_seconds(h0 + hi_s)} ({hi_s} s), the plan "
                    f"starts it at {a.start} s", a.line))
            elif a.start < lo_s:
                out.append(PlanViolation(
                    "SEGMENTS", None, a.start,
                    f"{name} cannot start before {format_seconds(h0 + lo_s)} ({lo_s} s), the "
                    f"plan starts it at {a.start} s", a.line))
    if seq[-1].end != horizon:
        out.append(PlanViolation("SEGMENTS", None, seq[-1].end,
                                 f"the last segment ends at {seq[-1].end} s, the horizon at "
                                 f"{horizon} s", seq[-1].line))
    ordered = starts[0] == 0 and all(b > a for a, b in zip(starts, starts[1:], strict=False))
    if not ordered or starts[-1] >= horizon:
        if ordered:
            out.append(PlanViolation("SEGMENTS", None, starts[-1],
                                     "the last event starts at or after the horizon end",
                                     seq[-1].line))
        return _placement(inst, nominal, horizon, from_plan=False)
    return _placement(inst, starts, horizon, from_plan=True, out=out)


def _placement(inst: Instance, starts: list[int], horizon: int, *, from_plan: bool,
               out: list[PlanViolation] | None = None) -> Placement:
    ends = starts[1:] + [horizon]
    nominal = [(b - inst.horizon_start) * 60 for b in inst.timeline.nominal_boundaries()[:-1]]
    unresolved: set[tuple[int, str]] = set()
    configs: Sequence[Configuration]
    if starts == nominal and inst.configurations:
        configs = inst.configurations
        unresolved = {(u.configuration, u.array) for u in inst.unresolved}
    else:
        configs, missing = resolve_tables(build_configurations(inst.timeline,
                                                               event_starts_s=starts),
                                          inst.headers, resolved=inst.configurations)
        for u in missing:
            unresolved.add((u.configuration, u.array))
            if out is not None:
                out.append(PlanViolation(
                    "SEGMENTS", None, configs[u.configuration].start_s,
                    f"at the times this plan places the events, array {u.array} has "
                    f"{'no' if u.reason == 'no table' else 'an ambiguous'} {u.type} table "
                    f"(configuration {u.configuration}, header rows "
                    f"{', '.join(map(str, u.candidates)) or 'none'})"))
    return Placement(starts, ends, configs, from_plan, unresolved)
