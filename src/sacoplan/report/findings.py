"""Findings: the violations ``sacoplan validate`` prints, as Gantt marks and as table rows.

A violation with a joint is marked on that joint's row; a plan-wide one (SEGMENTS, SYNTAX) on
the events row. Every violation gets exactly one mark, so the count on the page is the
validator's count.
"""

from __future__ import annotations

import html
import textwrap
from dataclasses import dataclass

from sacoplan.report.axis import axis_time, mission_time
from sacoplan.report.planview import PlanView
from sacoplan.report.rows import EVENTS_ROW, JOINT_ROWS
from sacoplan.rules.ids import RULES
from sacoplan.validate.report import PlanViolation, ValidationReport


@dataclass(frozen=True)
class Finding:
    """One violation as the report lists it: numbered, with the rule's text and mission time."""

    number: int
    rule: str
    rule_text: str
    joint: str
    time: str  # DDD/HH:MM:SS
    time_s: int
    message: str
    line: int


def findings(report: ValidationReport) -> list[Finding]:
    """The validator's violations as numbered findings, in its order."""
    h0 = report.horizon_start_s
    return [Finding(i, v.rule, RULES[v.rule], v.joint or "-", mission_time(h0, v.time_s),
                    v.time_s, v.message, v.line)
            for i, v in enumerate(report.violations, start=1)]


def mark_row(v: PlanViolation) -> str:
    """The Gantt row a violation is marked on: its joint's, else the events row."""
    return v.joint if v.joint in JOINT_ROWS else EVENTS_ROW


def violation_marks(view: PlanView, report: ValidationReport) -> dict[str, list]:
    """Where each violation is marked on the Gantt chart, with its hover text."""
    marks: dict[str, list] = {"x": [], "y": [], "hover": []}
    for f, v in zip(findings(report), report.violations, strict=True):
        t = min(max(v.time_s, 0), view.horizon_s)
        marks["x"].append(axis_time(view.h0, t))
        marks["y"].append(mark_row(v))
        message = "<br>".join(textwrap.wrap(html.escape(v.message, quote=False), 90))
        where = f" (plan line {v.line})" if v.line else ""
        marks["hover"].append(f"<b>#{f.number} {v.rule}</b> {f.joint} at {f.time}{where}"
                              f"<br>{message}")
    return marks
