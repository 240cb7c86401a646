"""What a validation finds: violations, the state judged in each configuration, and the score.

The report is the one object the CLI prints and the planners read, so it carries times both as
plan seconds (``time_s``, from the horizon start, as plan files count) and as absolute mission
time (``DDD/HH:MM:SS``, as flight controllers read timelines).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sacoplan.model.vocabulary import COLOUR_NAMES
from sacoplan.rules.ids import RULES
from sacoplan.timefmt import format_seconds


@dataclass(frozen=True)
class PlanViolation:
    """One broken rule: its id (``rules/ids.py``), the joint concerned (None for plan-wide
    rules such as segments), when (seconds from the horizon start) and what was expected."""

    rule: str
    joint: str | None
    time_s: int
    message: str
    line: int = 0  # plan-file line of the action concerned, 0 when none or built in memory

    def __post_init__(self) -> None:
        if self.rule not in RULES:  # a typo here would hide a rule from every report
            raise ValueError(f"unknown rule id {self.rule!r}")

    def __str__(self) -> str:
        return f"{self.rule} {self.joint or '-'} at {self.time_s} s: {self.message}"

    def as_dict(self, horizon_start_s: int) -> dict:
        """The JSON form, with the time as mission time too."""
        return {"rule": self.rule, "joint": self.joint,
                "time": format_seconds(horizon_start_s + self.time_s), "time_s": self.time_s,
                "message": self.message, "line": self.line}


@dataclass(frozen=True)
class JudgedJoint:
    """The state a joint holds when a configuration is judged (docs/rules.md)."""

    mode: str  # autotrack | park | lock (Lock or Latch)
    angle: int  # the fixed angle, or the autotrack angle at the judged instant
    at_s: int  # the judged instant: the configuration start, later in an Attitude Hold
    mode_cost: int  # MODE_COST, after the Park-Lock-Park rule (pref. 5)


@dataclass(frozen=True)
class JudgedConfiguration:
    """What the validator found in one configuration: each joint's state and cost, for reports."""

    index: int
    event: str  # e01, e02, ...
    start_s: int
    end_s: int
    joints: dict[str, JudgedJoint] = field(default_factory=dict)
    colours: dict[str, dict[str, int]] = field(default_factory=dict)  # array -> type -> colour

    def as_dict(self, horizon_start_s: int) -> dict:
        """The JSON form, with the start as mission time too."""
        return {
            "index": self.index, "event": self.event,
            "start": format_seconds(horizon_start_s + self.start_s), "start_s": self.start_s,
            "end_s": self.end_s,
            "joints": {j: {"mode": s.mode, "angle": s.angle, "at_s": s.at_s,
                           "mode_cost": s.mode_cost} for j, s in self.joints.items()},
            "colours": {a: {t: COLOUR_NAMES[c] for t, c in cs.items()}
                        for a, cs in self.colours.items()},
        }


@dataclass(frozen=True)
class ValidationReport:
    """The validator's verdict on a plan: violations, levels and score, and the
    per-configuration detail reports show."""

    violations: list[PlanViolation]
    levels: dict[str, int]
    score: tuple[int, ...]
    tiers: list[str]
    configurations: list[JudgedConfiguration]
    horizon_start_s: int  # absolute seconds of plan time 0
    seconds: float = 0.0  # how long validation took

    @property
    def valid(self) -> bool:
        """A plan is valid when it breaks no rule."""
        return not self.violations

    def rules(self) -> set[str]:
        """The rule ids broken, for tests and summaries."""
        return {v.rule for v in self.violations}

    def as_dict(self, *, with_configurations: bool = False) -> dict:
        """The JSON form ``validate --json`` writes."""
        out = {
            "valid": self.valid,
            "violations": [v.as_dict(self.horizon_start_s) for v in self.violations],
            "score": dict(self.levels),
            "score_vector": list(self.score),
            "tiers": list(self.tiers),
        }
        if with_configurations:
            out["configurations"] = [c.as_dict(self.horizon_start_s)
                                     for c in self.configurations]
        return out

    def text(self, limit: int | None = None) -> str:
        """Human report: one line per violation, then the score tier by tier."""
        lines = []
        shown = self.violations if limit is None else self.violations[:limit]
        for v in shown:
            where = f" (line {v.line})" if v.line and f"line {v.line}" not in v.message else ""
            lines.append(f"{v.rule:<17} {v.joint or '-':<10} "
                         f"{format_seconds(self.horizon_start_s + v.time_s)}  "
                         f"{v.message}{where}")
        if limit is not None and len(self.violations) > limit:
            lines.append(f"... and {len(self.violations) - limit} more")
        n = len(self.violations)
        lines.append("plan is valid" if self.valid else
                     f"plan is INVALID: {n} violation{'s' if n != 1 else ''} of "
                     f"{len(self.rules())} rule{'s' if len(self.rules()) != 1 else ''}")
        if not self.score:
            return "\n".join(lines)
        lines.append("score (most important tier first):")
        for i, (name, value) in enumerate(zip(self.tiers, self.score, strict=True), start=1):
            lines.append(f"  {i:>2}. {name}: {value}")
        return "\n".join(lines)
