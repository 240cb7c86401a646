"""``sacoplan report``: one self-contained HTML page per plan, for a flight controller to
approve it or see what breaks: timeline, angles, tables with the planned states, score,
findings. Above ``validate`` in the data flow; only commands import it (docs/report.md).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import plotly.io as pio

from sacoplan.atomic import write_text
from sacoplan.instance import Instance
from sacoplan.plan.actions import Action
from sacoplan.report.angles import angles_figure
from sacoplan.report.axis import axis_epoch_ms, mission_time
from sacoplan.report.contributions import tier_shares
from sacoplan.report.findings import findings
from sacoplan.report.gantt import gantt_figure
from sacoplan.report.page import banner, findings_section, page, score_section
from sacoplan.report.planview import plan_view
from sacoplan.report.tables import tables_payload
from sacoplan.rules.preferences import DEFAULT, Preferences
from sacoplan.validate.report import ValidationReport

__all__ = ["render_report", "write_report"]


def _figure_json(fig) -> dict:
    return json.loads(pio.to_json(fig, validate=False))


def render_report(instance: Instance, actions: list[Action], report: ValidationReport, *,
                  prefs: Preferences = DEFAULT, plan_name: str = "plan") -> str:
    """The report page of ``actions`` on ``instance``; ``report`` is
    ``validate_plan(instance, actions, prefs)`` (valid or not: an invalid plan gets its
    findings marked). ``plan_name`` is how the page names the plan (a file, a planner)."""
    view = plan_view(instance, actions)
    gantt = gantt_figure(instance, view, report)
    angles = angles_figure(view, gantt.layout.xaxis.range,
                           tuple(sh.to_plotly_json() for sh in gantt.layout.shapes))
    n_joint = sum(a.joint is not None for a in actions)
    h0 = view.h0
    facts = [("plan", plan_name), ("instance", str(instance.path)),
             ("horizon", f"{mission_time(h0, 0)} – {mission_time(h0, view.horizon_s)}"),
             ("content", f"{len(instance.timeline.events)} events, "
                         f"{len(view.placement.configurations)} configurations, "
                         f"{n_joint} joint actions, {len(actions) - n_joint} segments"),
             ("score", ", ".join(f"{t}={v}" for t, v in zip(report.tiers, report.score,
                                                            strict=True)) or "–")]
    if not view.placement.from_plan:
        facts.append(("event times", "nominal (the plan's segments cannot place the events)"))
    payload = {"figures": {"gantt": _figure_json(gantt), "angles": _figure_json(angles)},
               "tables": tables_payload(instance, view, report),
               "axis": {"start_ms": axis_epoch_ms(h0)},
               "violations": len(report.violations), "valid": report.valid}
    return page(f"sacoplan report: {instance.name} — {plan_name}", facts,
                banner(report.valid, len(report.violations), len(report.rules())),
                findings_section(findings(report)),
                score_section(tier_shares(view, report, prefs)) if report.score else "",
                payload)


def write_report(path: str | os.PathLike[str], instance: Instance, actions: list[Action],
                 report: ValidationReport, *, prefs: Preferences = DEFAULT,
                 plan_name: str = "plan") -> int:
    """Write ``render_report(...)`` to ``path`` atomically; returns its size in bytes."""
    text = render_report(instance, actions, report, prefs=prefs, plan_name=plan_name)
    write_text(Path(path), text)
    return len(text.encode("utf-8"))
