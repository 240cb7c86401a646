"""Table header rows (spec §2.3) and how they match a configuration (RULINGS §2).

A field of ``None`` is a wildcard. Specificity counts the fields that are not wildcards, an
event with parameters counting one more than the bare name, so a header naming
``Docking (Soyuz, SM)`` beats one naming ``Docking``, which beats one leaving the event blank.
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.model.vocabulary import EventName

ANGLE_TOLERANCE = 0.05  # YPR is given to one decimal


@dataclass(frozen=True)
class Context:
    """Everything a table header can be conditioned on, at one instant."""

    solar_beta: int
    attitude: str
    frame: str
    roll: float
    pitch: float
    yaw: float
    event: EventName
    roll_thruster: str
    pitch_thruster: str
    yaw_thruster: str
    contingency: bool


@dataclass(frozen=True)
class HeaderRow:
    """One row of the header file: the context in which a table applies, and its PNG."""

    row: int  # spreadsheet row number, for messages
    array: str
    type: str
    file: str
    solar_beta: int | None = None
    attitude: str | None = None
    frame: str | None = None
    roll: float | None = None
    pitch: float | None = None
    yaw: float | None = None
    event: EventName | None = None
    roll_thruster: str | None = None
    pitch_thruster: str | None = None
    yaw_thruster: str | None = None
    contingency: bool | None = None

    @property
    def specificity(self) -> int:
        """How many fields are given (not wildcards): the most specific matching row wins."""
        fields = (self.solar_beta, self.attitude, self.frame, self.roll, self.pitch, self.yaw,
                  self.event, self.roll_thruster, self.pitch_thruster, self.yaw_thruster,
                  self.contingency)
        score = sum(f is not None for f in fields)
        if self.event is not None and self.event.params:
            score += 1
        return score

    def matches(self, ctx: Context) -> bool:
        """Does this row apply in ``ctx`` (blank fields match anything, angles within a
        tolerance)?"""
        def angle_ok(mine: float | None, theirs: float) -> bool:
            return mine is None or abs(mine - theirs) <= ANGLE_TOLERANCE

        return (
            (self.solar_beta is None or self.solar_beta == ctx.solar_beta)
            and (self.attitude is None or self.attitude == ctx.attitude)
            and (self.frame is None or self.frame == ctx.frame)
            and angle_ok(self.roll, ctx.roll)
            and angle_ok(self.pitch, ctx.pitch)
            and angle_ok(self.yaw, ctx.yaw)
            and (self.event is None or self.event.matches(ctx.event))
            and (self.roll_thruster is None or self.roll_thruster == ctx.roll_thruster)
            and (self.pitch_thruster is None or self.pitch_thruster == ctx.pitch_thruster)
            and (self.yaw_thruster is None or self.yaw_thruster == ctx.yaw_thruster)
            and (self.contingency is None or self.contingency == ctx.contingency)
        )
