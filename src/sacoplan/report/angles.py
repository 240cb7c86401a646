"""Angle over time, one panel per joint: autotrack ramps, turns and fixed stretches.

The path is the validator's simulation (``JointTimeline``) drawn piece by piece; an angle
passing 360° wraps to 0° with a gap in the line rather than a stroke across the panel.
"""

from __future__ import annotations

import math

import plotly.graph_objects as go
from plotly.subplots import make_subplots

from sacoplan.model.joints import TURN_POS, A, is_sarj
from sacoplan.report.axis import axis_time, date_axis
from sacoplan.report.planview import PlanView, turns
from sacoplan.report.rows import JOINT_ROWS
from sacoplan.validate.simulate import JointTimeline

Piece = tuple[float, float, float, float]  # start s, end s, start angle, degrees moved


def pieces(tl: JointTimeline, horizon_s: int) -> list[Piece]:
    """The joint's motion as linear pieces over [0, horizon_s], in time order."""
    out: list[Piece] = []
    for r in tl.rests:
        if r.end <= r.start:
            continue
        delta = r.rate * (r.end - r.start) / 60 if r.mode == A else 0.0
        out.append((r.start, r.end, float(r.angle), delta))
    for m, frm, deg in turns(tl):
        out.append((m.start, m.end, float(frm), deg if m.action.name == TURN_POS else -deg))
    for m in tl.moves:
        a = m.action
        if not a.name.startswith("turn"):
            before = tl.rest_at(m.start)
            angle = float(before.angle_at(m.start)) if before else float(a.from_angle)
            out.append((m.start, m.end, angle, 0.0))
    out.sort(key=lambda p: (p[0], p[1]))
    clipped = []
    for t0, t1, a0, d in out:
        if t0 >= horizon_s:
            continue
        if t1 > horizon_s:
            d = d * (horizon_s - t0) / (t1 - t0)
            t1 = horizon_s
        clipped.append((t0, t1, a0, d))
    return clipped


def path(ps: list[Piece]) -> tuple[list[float], list[float | None]]:
    """Times and displayed angles (0-360), with None where the angle wraps."""
    ts: list[float] = []
    ys: list[float | None] = []

    def point(t: float, y: float | None) -> None:
        if y is not None and ts and ys[-1] is not None and ts[-1] == t and ys[-1] == y:
            return
        ts.append(t)
        ys.append(None if y is None else round(y, 2))

    for t0, t1, a0, d in ps:
        a0 = a0 % 360
        if d < 0 and a0 == 0:
            a0 = 360.0
        point(t0, a0)
        if d:
            lo, hi = sorted((a0, a0 + d))
            first, last = math.floor(lo / 360) + 1, math.ceil(hi / 360) - 1
            ks = range(first, last + 1) if d > 0 else range(last, first - 1, -1)
            for k in ks:
                tc = t0 + (k * 360 - a0) / d * (t1 - t0)
                point(tc, 360.0 if d > 0 else 0.0)
                point(tc, None)
                point(tc, 0.0 if d > 0 else 360.0)
        end = (a0 + d) % 360
        if d > 0 and end == 0:
            end = 360.0
        point(t1, end)
    return ts, ys


def angles_figure(view: PlanView, x_range=None, shapes: tuple = ()) -> go.Figure:
    """``x_range``: the initial time range, the Gantt's (report.js keeps them together);
    ``shapes``: the Gantt's shaded periods (no-turn events, contingency)."""
    fig = make_subplots(rows=len(JOINT_ROWS), cols=1, shared_xaxes=True,
                        vertical_spacing=0.012)
    for row, joint in enumerate(JOINT_ROWS, start=1):
        ts, ys = path(pieces(view.timelines[joint], view.horizon_s))
        fig.add_trace(go.Scatter(
            name=joint, x=[axis_time(view.h0, t) for t in ts], y=ys, mode="lines",
            line={"width": 1.5, "color": "#1f3b73" if is_sarj(joint) else "#0f7f7a"},
            connectgaps=False, showlegend=False, meta=joint,
            hovertemplate=f"{joint} %{{y:.0f}}°<extra>%{{x}}</extra>"), row=row, col=1)
        fig.update_yaxes(title={"text": joint, "font": {"size": 11}}, range=[-5, 365],
                         tickvals=[0, 90, 180, 270, 360], tickfont={"size": 9},
                         fixedrange=True, gridcolor="#eeeeee", row=row, col=1)
    fig.update_xaxes(**date_axis(showgrid=True, gridcolor="#eeeeee",
                                 range=list(x_range) if x_range else None))
    fig.update_layout(height=70 * len(JOINT_ROWS) + 60, hovermode="closest",
                      shapes=[{**sh, "showlegend": False} for sh in shapes],
                      margin={"l": 90, "r": 20, "t": 20, "b": 30}, plot_bgcolor="white")
    return fig
