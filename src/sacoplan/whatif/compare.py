"""A plan before and after a change: the score tier by tier, and the configurations and
joints whose planned state differs.

Configurations are matched by event and by their order within the event (a move shifts their
times, a cancel renames the event, neither changes how many an event has unless a thruster
change moves across it), so "configuration 9 (e10)" means the same thing on both sides. An
inserted event keeps every other event's id, and its configurations are compared by time.
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.timefmt import format_seconds
from sacoplan.validate.report import JudgedConfiguration, JudgedJoint, ValidationReport


@dataclass(frozen=True)
class StateChange:
    """A joint whose planned state at a configuration start differs between the two plans."""

    configuration: int  # index in the changed instance
    event: str
    start_s: int  # in the changed instance
    joint: str
    before: str  # "park@120", "autotrack", "lock@0"; "-" when the configuration is new
    after: str

    def as_dict(self, horizon_start_s: int) -> dict:
        """The JSON form, with the start as mission time too."""
        return {"configuration": self.configuration, "event": self.event,
                "start": format_seconds(horizon_start_s + self.start_s),
                "start_s": self.start_s, "joint": self.joint, "before": self.before,
                "after": self.after}


def _state(j: JudgedJoint) -> str:
    return "autotrack" if j.mode == "autotrack" else f"{j.mode}@{j.angle}"


def _keyed(report: ValidationReport) -> dict[tuple[str, int], JudgedConfiguration]:
    out: dict[tuple[str, int], JudgedConfiguration] = {}
    seen: dict[str, int] = {}
    for c in report.configurations:
        k = seen.get(c.event, 0)
        seen[c.event] = k + 1
        out[(c.event, k)] = c
    return out


def _covering(report: ValidationReport, start_s: int) -> JudgedConfiguration | None:
    """The configuration of ``report`` in progress at ``start_s`` (None past its end)."""
    found = None
    for c in report.configurations:
        if c.start_s <= start_s:
            found = c
    return found


def state_changes(before: ValidationReport, after: ValidationReport) -> list[StateChange]:
    """Joint states that differ between two ``ValidationReport``s' judged configurations.
    An autotracking joint is one state whatever its angle (its angle is where tracking took
    it, not a choice). A configuration of an event the ``before`` plan does not have (an
    inserted one, or the part of a hold after it) is compared with the ``before``
    configuration in progress at its start: what was planned for that instant."""
    old = _keyed(before)
    events = {c.event for c in before.configurations}
    out = []
    seen: dict[str, int] = {}
    for c in after.configurations:
        k = seen.get(c.event, 0)
        seen[c.event] = k + 1
        prev = old.get((c.event, k)) if c.event in events else _covering(before, c.start_s)
        for joint, j in c.joints.items():
            now = _state(j)
            was = _state(prev.joints[joint]) if prev is not None and joint in prev.joints \
                else "-"
            if now != was:
                out.append(StateChange(c.index, c.event, c.start_s, joint, was, now))
    return out


@dataclass(frozen=True)
class ScoreComparison:
    """The original and re-planned scores tier by tier, and which is better."""

    tiers: tuple[str, ...]
    original: tuple[int, ...]
    new: tuple[int, ...]

    @property
    def delta(self) -> tuple[int, ...]:
        """New minus original, per tier (negative is better)."""
        return tuple(n - o for o, n in zip(self.original, self.new, strict=True))

    @property
    def verdict(self) -> str:
        """better / worse / equal, comparing the vectors as the solver does."""
        if self.new == self.original:
            return "equal"
        return "better" if self.new < self.original else "worse"

    def as_dict(self) -> dict:
        """The JSON form ``whatif --json`` writes."""
        return {"tiers": list(self.tiers), "original": list(self.original),
                "new": list(self.new), "delta": list(self.delta), "verdict": self.verdict}

    def text(self) -> str:
        """The comparison as the table ``whatif`` prints."""
        w = max(len(t) for t in self.tiers)
        lines = [f"  {'tier':<{w + 4}} {'original':>9} {'new':>9} {'change':>8}"]
        for i, (t, o, n, d) in enumerate(zip(self.tiers, self.original, self.new, self.delta,
                                              strict=True), start=1):
            lines.append(f"  {i:>2}. {t:<{w}} {o:>9} {n:>9} {d:>+8}" if d else
                         f"  {i:>2}. {t:<{w}} {o:>9} {n:>9} {'':>8}")
        return "\n".join(lines)


def compare_scores(original: ValidationReport, new: ValidationReport) -> ScoreComparison:
    """Two ``ValidationReport``s scored with the same preferences."""
    if list(original.tiers) != list(new.tiers):
        raise ValueError("scores under different preferences do not compare tier by tier")
    return ScoreComparison(tuple(new.tiers), tuple(original.score), tuple(new.score))
