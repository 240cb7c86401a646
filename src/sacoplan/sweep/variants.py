"""The variants a sweep re-plans: each a tuple of ``whatif`` change records with a stable id.

The id is a hash of the variant's name and changes, so the same sweep asked again (``--resume``)
finds the rows it already has whatever order the variants are made or finish in.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from sacoplan.errors import InputError
from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS
from sacoplan.plan.actions import Action
from sacoplan.timefmt import format_minutes
from sacoplan.validate.simulate import simulate
from sacoplan.whatif import (
    Change,
    InsertEvent,
    MoveEvent,
    StuckJoint,
    changes_from_table,
    parse_insert,
    read_preferences_change,
)
from sacoplan.whatif.changes import format_duration, parse_duration


@dataclass(frozen=True)
class Variant:
    """A named list of what-if changes, with an id stable across runs (``--resume`` finds
    finished rows by it)."""

    id: str
    name: str
    changes: tuple[Change, ...]

    @property
    def text(self) -> str:
        """The changes as ``sacoplan whatif`` arguments."""
        return " ".join(c.text() for c in self.changes)


def variant(name: str, changes: Sequence[Change]) -> Variant:
    """A variant whose id is a digest of its name and changes, so that re-running a sweep names
    it the same."""
    changes = tuple(changes)
    text = " ".join(c.text() for c in changes)
    digest = hashlib.sha1(f"{name}\n{text}".encode()).hexdigest()[:12]
    return Variant(digest, name, changes)


def stuck_each(instance: Instance, plan: Sequence[Action], report) -> list[Variant]:
    """Every joint stuck from each configuration's start on, at the angle the plan has it at
    then (``report``: the plan's ``ValidationReport``, for where it placed the configurations;
    an autotracking joint fails where tracking has taken it)."""
    timelines = simulate(list(plan), instance.initial_state, instance.timeline.sarj_rate, [])
    for tl in timelines.values():
        tl.freeze()
    h0 = instance.horizon_start
    out = []
    for cfg in report.configurations:
        at = h0 + math.ceil(cfg.start_s / 60)  # a whole minute, not before the start
        at_s = (at - h0) * 60
        for joint in JOINTS:
            rest = timelines[joint].rest_at(at_s)
            angle = rest.angle_at(at_s) % 360 if rest is not None else cfg.joints[joint].angle
            name = (f"{joint} stuck at a{angle:03d} from configuration {cfg.index} "
                    f"({cfg.event}, {format_minutes(at)})")
            out.append(variant(name, [StuckJoint(joint, angle, at)]))
    return out


def move_each(instance: Instance) -> list[Variant]:
    """Every flexible event pinned at the earliest and at the latest start its window allows
    (an event whose neighbours leave it one start has nothing to vary)."""
    out = []
    for e, (lo, hi) in zip(instance.timeline.events, instance.timeline.windows, strict=True):
        if e.fixed or lo == hi:
            continue
        for word, t in (("earliest", lo), ("latest", hi)):
            out.append(variant(f"{e.id} {e.name} at its {word} start {format_minutes(t)}",
                               [MoveEvent(e.id, t)]))
    return out


def parse_insert_each(text: str, where: str = "--insert-each") -> InsertEvent:
    """``KIND+DURATION[,key=value...]``: the event ``insert_each`` places, at no time yet."""
    kind, plus, rest = text.partition("+")
    if not plus:
        raise InputError(f"{text!r}: expected KIND+DURATION[,key=value...]", where=where)
    return parse_insert(f"{kind}@000/00:00+{rest}", where=where)


def insert_each(instance: Instance, event: InsertEvent, step_minutes: int) -> list[Variant]:
    """``event`` inserted at every ``step_minutes`` of the horizon from its start, one variant
    each (where it does not fit, in another event than an Attitude Hold or past the horizon
    end, the row says so: rejected)."""
    if step_minutes < 1:
        raise InputError("the step is at least 1 minute", where="--step")
    out = []
    for t in range(instance.horizon_start, instance.horizon_end, step_minutes):
        ch = replace(event, start=t)
        out.append(variant(f"{ch.kind} at {format_minutes(t)} for "
                           f"{format_duration(ch.minutes)}", [ch]))
    return out


def parse_step(text: str) -> int:
    """``--step``: a duration as ``--insert`` reads one (``1h``, ``30m``, ``90``)."""
    return parse_duration(text, where="--step")


def variant_start(v: Variant) -> int | None:
    """The time a generated variant varies (absolute minutes): an insert's start or a
    failure's; None for a variant that has neither."""
    for ch in v.changes:
        if isinstance(ch, InsertEvent):
            return ch.start
        if isinstance(ch, StuckJoint) and ch.at is not None:
            return ch.at
    return None


def preference_variants(paths: Iterable[str]) -> list[Variant]:
    """One variant per preference file: the same instance scored another way."""
    out = []
    for p in paths:
        change = read_preferences_change(p)
        out.append(variant(f"preferences {p}", [change]))
    return out


def read_variants(path: str | Path) -> list[Variant]:
    """A TOML file of ``[[variant]]`` tables, each with the changes of ``sacoplan whatif``
    (docs/whatif.md) and an optional ``name``."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=str(path)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not TOML: {exc}", file=str(path)) from None
    tables = data.get("variant")
    extra = sorted(set(data) - {"variant"})
    if extra:
        raise InputError(f"unknown key(s) {', '.join(extra)} (expected [[variant]] tables)",
                         file=str(path))
    if not isinstance(tables, list) or not tables:
        raise InputError("no [[variant]] table", file=str(path))
    out = []
    for n, table in enumerate(tables, start=1):
        where = f"[[variant]] {n}"
        changes = changes_from_table(table, source=str(path), where=where, base=path.parent)
        if not changes:
            raise InputError("a variant without changes", file=str(path), where=where)
        name = table.get("name", "")
        if not isinstance(name, str):
            raise InputError("name must be a string", file=str(path), where=where)
        out.append(variant(name or " ".join(c.text() for c in changes), changes))
    return out


def unique(variants: Iterable[Variant]) -> list[Variant]:
    """The variants without repeats (the same name and changes asked twice), in order."""
    seen: set[str] = set()
    out = []
    for v in variants:
        if v.id not in seen:
            seen.add(v.id)
            out.append(v)
    return out
