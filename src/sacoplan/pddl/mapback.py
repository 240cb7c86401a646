"""``MapBack``: what reading a planner's plan of one compiled problem back needs, as a record
``sacoplan compile`` writes beside the problem (``mapback.json``), in the manner of UP's
``CompilerResult.map_back_action_instance``.

Why a file and not a recompilation: a planning engineer runs the planner they trust by hand on
``OUT/problem.pddl`` (or one window's) and asks days later whether its plan is safe; the
instance may be slow to compile, and the problem text alone does not say where a window sits
on the horizon's clock, which autotrack it carries in (its start and FROM angle are not
facts of the problem) or from which joint states it starts. The record also holds the
problem's vocabulary — the domain's action signatures and the problem's objects by type —
so that a plan naming anything else is refused line by line, and the digests of the two files,
so that a problem edited or recompiled since is noticed.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from sacoplan.model.joints import JOINTS, MODE_NAME, A, JointState, Mode
from sacoplan.rules import timing

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model as up_model

    from sacoplan.pddl.plans import JointStart
    from sacoplan.pddl.problem import CompiledProblem

__all__ = ["MAPBACK_FILE", "MAPBACK_FORMAT", "MapBack", "digest", "mapback_of"]

MAPBACK_FILE = "mapback.json"
MAPBACK_FORMAT = 1  # bumped when the record's meaning changes; an older file is refused


def digest(text: str) -> str:
    """The SHA-256 of a PDDL file's text, as the record names the files it belongs to."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _frozen(d: Mapping[Any, Any]) -> Mapping[Any, Any]:
    return MappingProxyType(dict(d))


@dataclass(frozen=True)
class MapBack:
    """One compiled problem's map back to RULINGS §8 and to the instance it came from."""

    problem: str  # the problem's name, ``(define (problem NAME)``
    instance: str  # the instance folder's name
    window: int | None  # window index; None: the whole horizon
    configuration: int | None  # the configuration a window leads into
    offset_s: int  # plan time 0 = this many seconds after the horizon start
    end_s: int  # plan time of the horizon end / of the window's configuration start
    horizon_s: int  # the instance's horizon, seconds (a different instance is refused)
    configurations: int  # the instance's configuration count (the same)
    problem_sha256: str
    domain_sha256: str
    # joint -> (absolute start, FROM angle) of the autotrack running at plan time 0
    carried: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    tracks_to_end: Mapping[str, str] = field(default_factory=dict)
    # a window's joint states at its start (``offset_s``), as the validator starts from them
    start_states: Mapping[str, JointState] = field(default_factory=dict)
    # the vocabulary: domain action -> parameter types; type -> names (objects and constants)
    actions: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    objects: Mapping[str, frozenset[str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("carried", "tracks_to_end", "start_states", "actions", "objects"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def is_window(self) -> bool:
        """Is this one window's problem (else the whole horizon)?"""
        return self.window is not None

    @property
    def span_s(self) -> tuple[int, int]:
        """The problem's span on the horizon's clock, seconds from the horizon start."""
        return self.offset_s, self.offset_s + self.end_s

    def type_of(self, name: str) -> str | None:
        """The type of object ``name`` in this problem, None when it has none."""
        for kind, names in self.objects.items():
            if name in names:
                return kind
        return None

    def to_json(self) -> dict[str, Any]:
        """The record as ``mapback.json`` holds it."""
        return {
            "format": MAPBACK_FORMAT, "problem": self.problem, "instance": self.instance,
            "window": self.window, "configuration": self.configuration,
            "offset_s": self.offset_s, "end_s": self.end_s, "horizon_s": self.horizon_s,
            "configurations": self.configurations, "problem_sha256": self.problem_sha256,
            "domain_sha256": self.domain_sha256,
            "carried": {j: list(v) for j, v in sorted(self.carried.items())},
            "tracks_to_end": dict(sorted(self.tracks_to_end.items())),
            "start_states": {j: [s.mode, s.angle] for j, s in self.start_states.items()},
            "actions": {a: list(p) for a, p in sorted(self.actions.items())},
            "objects": {t: sorted(n) for t, n in sorted(self.objects.items())},
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> MapBack:
        """The record of a ``mapback.json``; KeyError/TypeError/ValueError when it is not one
        (the caller names the file)."""
        if data.get("format") != MAPBACK_FORMAT:
            raise ValueError(f"format {data.get('format')!r}, this sacoplan reads format "
                             f"{MAPBACK_FORMAT}: compile the instance again")
        return cls(
            problem=str(data["problem"]), instance=str(data["instance"]),
            window=None if data["window"] is None else int(data["window"]),
            configuration=(None if data["configuration"] is None
                           else int(data["configuration"])),
            offset_s=int(data["offset_s"]), end_s=int(data["end_s"]),
            horizon_s=int(data["horizon_s"]), configurations=int(data["configurations"]),
            problem_sha256=str(data["problem_sha256"]),
            domain_sha256=str(data["domain_sha256"]),
            carried={j: (int(v[0]), int(v[1])) for j, v in data["carried"].items()},
            tracks_to_end={j: str(v) for j, v in data["tracks_to_end"].items()},
            start_states={j: JointState(str(v[0]), int(v[1]))
                          for j, v in data["start_states"].items()},
            actions={a: tuple(str(t) for t in p) for a, p in data["actions"].items()},
            objects={t: frozenset(str(n) for n in names)
                     for t, names in data["objects"].items()})

    def dumps(self) -> str:
        """``mapback.json``'s text."""
        return json.dumps(self.to_json(), indent=1) + "\n"


def _vocabulary(up_problem: up_model.Problem) -> tuple[dict[str, tuple[str, ...]],
                                                      dict[str, set[str]]]:
    actions = {a.name: tuple(str(p.type) for p in a.parameters) for a in up_problem.actions}
    objects: dict[str, set[str]] = {}
    for o in up_problem.all_objects:
        objects.setdefault(str(o.type), set()).add(o.name)
    return actions, objects


def start_states_at(start: Mapping[str, JointStart], offset_s: int, sarj_rate: int
                    ) -> dict[str, JointState]:
    """A window's joint starts as the states the validator starts from at ``offset_s``: an
    autotracking joint where tracking has taken it by then."""
    out = {}
    for j in JOINTS:
        st = start[j]
        mode, angle = Mode(st.mode), st.angle
        if mode == A:
            angle = timing.autotrack_end_angle(angle, offset_s - st.since,
                                               timing.rate(j, sarj_rate))
        out[j] = JointState(MODE_NAME[mode], angle)
    return out


def mapback_of(problem: CompiledProblem, *, instance: str, horizon_s: int,
               configurations: int, domain_text: str, sarj_rate: int) -> MapBack:
    """The record of ``problem`` and of the domain file holding ``domain_text``."""
    actions, objects = _vocabulary(problem.up_problem)
    return MapBack(
        problem=problem.name, instance=instance, window=problem.window,
        configuration=problem.configuration, offset_s=problem.offset_s,
        end_s=problem.end_s, horizon_s=horizon_s, configurations=configurations,
        problem_sha256=digest(problem.problem_text), domain_sha256=digest(domain_text),
        carried=dict(problem.carried), tracks_to_end=dict(problem.tracks_to_end),
        start_states=(start_states_at(problem.start, problem.offset_s, sarj_rate)
                      if problem.start else {}),
        actions=actions, objects={t: frozenset(n) for t, n in objects.items()})
