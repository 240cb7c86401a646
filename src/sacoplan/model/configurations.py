"""Configurations: the intervals over which event, attitude, thrusters and contingency are
constant (spec §2.2), and the table of each type that applies to each array in each of them.

Configurations are cut at every event start and every thruster change, on the nominal times
(flexible events at their latest start). Thruster changes are fixed times; a flexible event
boundary is kept between the thruster changes around it (see docs/decisions.md).
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

from sacoplan.errors import InputError
from sacoplan.model.headers import Context, HeaderRow
from sacoplan.model.timeline import Event, Timeline
from sacoplan.model.vocabulary import ARRAYS, AXES, TABLE_TYPES
from sacoplan.timefmt import format_minutes


@dataclass(frozen=True)
class Configuration:
    """One interval of constant event, attitude, thrusters and contingency, and the table of
    each (array, type) that applies in it (attached by ``resolve_tables``)."""

    index: int
    event: Event
    start: int  # absolute minutes (nominal, or as the plan placed the event, rounded down)
    end: int
    context: Context
    tables: dict[tuple[str, str], HeaderRow] = field(default_factory=dict)
    start_s: int = 0  # seconds from the horizon start: what plans and the validator use
    end_s: int = 0

    @property
    def thrusters(self) -> tuple[str, str, str]:
        """Roll, pitch and yaw thruster values, in the order header rows match them."""
        c = self.context
        return (c.roll_thruster, c.pitch_thruster, c.yaw_thruster)

    def table(self, array: str, ttype: str) -> HeaderRow:
        """The header row that applies to ``array`` for ``ttype`` (attached by
        ``resolve_tables``)."""
        return self.tables[(array, ttype)]


@dataclass(frozen=True)
class Unresolved:
    """An (array, table type) of a configuration that no header row, or several equally specific
    ones, cover: an input error, or a finding of ``inspect``."""

    configuration: int
    array: str
    type: str
    time: str
    reason: str  # "no table" | "ambiguous"
    candidates: tuple[int, ...]  # header-file rows

    def message(self, headers_file: str) -> str:
        """The one-line error naming the array, type, time and candidate header rows (RULINGS
        §2)."""
        rows = ", ".join(str(r) for r in self.candidates) or "none"
        what = ("no table applies" if self.reason == "no table"
                else "two or more equally specific tables apply")
        return (f"{headers_file}: array {self.array}, type {self.type}, at {self.time}: {what} "
                f"(candidate rows: {rows})")

    def as_dict(self) -> dict[str, object]:
        """The JSON form ``inspect --json`` writes."""
        return {"configuration": self.configuration, "array": self.array, "type": self.type,
                "time": self.time, "reason": self.reason, "candidate_rows": list(self.candidates)}


def thruster_state(timeline: Timeline, t: int) -> dict[str, str]:
    """The thruster value of each axis at absolute minute ``t``."""
    state: dict[str, str] = {}
    for row in timeline.thrusters:
        if row.start <= t and (row.stop is None or t < row.stop):
            state[row.axis] = row.value  # later rows override earlier ones
    missing = [a for a in AXES if a not in state]
    if missing:
        raise InputError(f"no thruster row covers axis {', '.join(missing)} at "
                         f"{format_minutes(t)}", file=timeline.source,
                         where="thruster table")
    return state


def _runs_past(stop: int | None, c: int) -> bool:
    """Is a thruster row that stops at ``stop`` (None: at the next row) still on at ``c``?"""
    return stop is None or c < stop


def _thruster_states(timeline: Timeline, cuts: list[int]) -> list[dict[str, str]]:
    """``thruster_state`` at each of ``cuts`` (every row's start and stop, sorted), in one
    sweep: the state only changes there, and a configuration per cut scanning every row was
    quadratic in the horizon (docs/scale.md)."""
    rows = timeline.thrusters
    starting: dict[int, list[int]] = {}
    stopping: dict[int, list[int]] = {}
    for i, r in enumerate(rows):
        starting.setdefault(r.start, []).append(i)
        if r.stop is not None:
            stopping.setdefault(r.stop, []).append(i)
    active: set[int] = set()
    out = []
    for c in cuts:
        active.difference_update(stopping.get(c, ()))
        active.update(i for i in starting.get(c, ()) if _runs_past(rows[i].stop, c))
        state: dict[str, str] = {}
        for i in sorted(active):  # later rows override earlier ones
            state[rows[i].axis] = rows[i].value
        out.append(state)
    return out


def build_configurations(timeline: Timeline,
                         event_starts_s: list[int] | None = None) -> list[Configuration]:
    """Cut the horizon into configurations.

    ``event_starts_s``: each event's start in seconds from the horizon start as a plan placed
    it (default: the nominal times). Thruster changes stay at their fixed times.
    """
    h0 = timeline.horizon_start * 60
    end = (timeline.horizon_end - timeline.horizon_start) * 60
    if event_starts_s is None:
        event_starts_s = [(b - timeline.horizon_start) * 60
                          for b in timeline.nominal_boundaries()[:-1]]
    bounds = list(event_starts_s) + [end]
    cuts = sorted({r.start for r in timeline.thrusters} | {r.stop for r in timeline.thrusters
                                                         if r.stop is not None})
    cuts_s = [c * 60 - h0 for c in cuts]
    states = _thruster_states(timeline, cuts)
    configs: list[Configuration] = []
    for i, ev in enumerate(timeline.events):
        lo, hi = bounds[i], min(bounds[i + 1], end)
        # the cuts strictly inside (lo, hi): sorted, so a bisection, not a scan of them all
        inside = cuts_s[bisect.bisect_right(cuts_s, lo):bisect.bisect_left(cuts_s, hi)]
        points = [lo] + inside + [hi]
        for a, b in zip(points, points[1:], strict=False):
            t = (h0 + a) // 60
            k = bisect.bisect_right(cuts, t) - 1  # the thruster rows are constant from cuts[k]
            th = states[k] if k >= 0 and len(states[k]) == len(AXES) else None
            if th is None:
                th = thruster_state(timeline, t)  # which says what is missing
            ctx = Context(solar_beta=ev.solar_beta, attitude=ev.attitude, frame=ev.frame,
                          roll=ev.roll, pitch=ev.pitch, yaw=ev.yaw, event=ev.name,
                          roll_thruster=th["R"], pitch_thruster=th["P"], yaw_thruster=th["Y"],
                          contingency=ev.contingency)
            if configs and configs[-1].event is ev and configs[-1].context == ctx:
                # a thruster row that changes nothing
                configs[-1] = replace(configs[-1], end=(h0 + b) // 60, end_s=b)
                continue
            configs.append(Configuration(index=len(configs), event=ev, start=(h0 + a) // 60,
                                         end=(h0 + b) // 60, context=ctx, start_s=a, end_s=b))
    return configs


def resolve_tables(configs: list[Configuration], headers: Sequence[HeaderRow], *,
                   resolved: Iterable[Configuration] = ()
                   ) -> tuple[list[Configuration], list[Unresolved]]:
    """The configurations with the applicable table of each (array, type) attached, and what
    could not be resolved.

    ``resolved``: configurations already resolved against the same ``headers`` (the
    instance's, when a plan moves its events): their choices are reused rather than matched
    again, which made validating a year-long plan cost contexts × header rows.
    """
    by_key: dict[tuple[str, str], list[HeaderRow]] = {}
    for h in headers:
        by_key.setdefault((h.array, h.type), []).append(h)
    # the rows that may match a context with a given solar beta: those of that beta and those
    # that name none, in file order (a year's contexts × every row was 11 s of its load)
    by_beta: dict[tuple[str, str, int], list[HeaderRow]] = {}

    def rows_for(array: str, ttype: str, beta: int) -> list[HeaderRow]:
        got = by_beta.get((array, ttype, beta))
        if got is None:
            got = by_beta[array, ttype, beta] = [
                h for h in by_key.get((array, ttype), [])
                if h.solar_beta is None or h.solar_beta == beta]
        return got
    # choices per context (one hash of the context per configuration, not one per table)
    memo: dict[Context, dict[tuple[str, str], HeaderRow | tuple[str, tuple[int, ...]]]] = {}
    for cfg in resolved:
        memo.setdefault(cfg.context, {}).update(cfg.tables)
    unresolved: list[Unresolved] = []
    out: list[Configuration] = []
    # per context, what every configuration of it gets: its tables and its misses (a year has
    # few contexts and thousands of configurations)
    Misses = list[tuple[str, str, str, tuple[int, ...]]]
    per_context: dict[Context, tuple[dict[tuple[str, str], HeaderRow], Misses]] = {}
    for cfg in configs:
        got = per_context.get(cfg.context)
        if got is None:
            found: dict[tuple[str, str], HeaderRow] = {}
            misses: list[tuple[str, str, str, tuple[int, ...]]] = []
            choices = memo.setdefault(cfg.context, {})
            for array in ARRAYS:
                for ttype in TABLE_TYPES:
                    choice = choices.get((array, ttype))
                    if choice is None:
                        choice = choices[(array, ttype)] = _choose(
                            rows_for(array, ttype, cfg.context.solar_beta), cfg.context,
                            by_key.get((array, ttype), []))
                    if isinstance(choice, HeaderRow):
                        found[(array, ttype)] = choice
                    else:
                        misses.append((array, ttype, *choice))
            got = per_context[cfg.context] = (found, misses)
        found, misses = got
        for array, ttype, reason, rows in misses:
            unresolved.append(Unresolved(cfg.index, array, ttype, format_minutes(cfg.start),
                                         reason, rows))
        out.append(replace(cfg, tables={**cfg.tables, **found}))
    return out, unresolved


def _choose(rows: list[HeaderRow], ctx: Context, every: list[HeaderRow]
            ) -> HeaderRow | tuple[str, tuple[int, ...]]:
    """``rows``: those of ``every`` (the array's and type's, for the message) that may match."""
    matching = [h for h in rows if h.matches(ctx)]
    if not matching:
        return ("no table", tuple(h.row for h in every[:10]))
    best = max(h.specificity for h in matching)
    top = [h for h in matching if h.specificity == best]
    if len(top) > 1:
        return ("ambiguous", tuple(h.row for h in top))
    return top[0]
