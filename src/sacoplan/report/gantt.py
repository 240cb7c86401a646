"""Timeline Gantt: the events as the plan places them, and every joint's states and moves.

Bars go on plotly's date axis (``axis``), so the four weeks of hard-1 zoom down to seconds
with the range slider. Short moves (a 4 s turn) would vanish at full scale, so every turn
also gets a marker; violations are marked where and when they happen (``findings``).
"""

from __future__ import annotations

import plotly.graph_objects as go

from sacoplan.instance import Instance
from sacoplan.model.joints import TURN_POS, A, P, lock_word
from sacoplan.model.vocabulary import ATTITUDE_HOLD
from sacoplan.plan.actions import angle_name
from sacoplan.report.axis import axis_time, date_axis, duration_text, mission_time
from sacoplan.report.findings import violation_marks
from sacoplan.report.planview import PlanView, turns
from sacoplan.report.rows import EVENTS_ROW, JOINT_ROWS, WINDOWS_ROW, gantt_rows
from sacoplan.validate.report import ValidationReport

COLOURS = {
    "autotrack": "#3a9d23", "park": "#4a78b5", "lock": "#5b2a86", "turn": "#f08c00",
    "lock action": "#b07cd8", "hold": "#d9dee5", "event": "#8fa3bf", "no-turn": "#4d4d4d",
    "window": "#f2f2f2", "no-turn shade": "rgba(60,60,60,0.16)",
    "contingency shade": "rgba(255,140,0,0.16)",
}
DARK = {COLOURS["no-turn"], COLOURS["lock"]}
DAY_S = 86400
# rows sit at integers, bars 0.6 high: a violation mark sits on its row's top edge, outside
# every bar, so hovering it shows the violation rather than the bar underneath
MARK_LIFT = 0.36


class _Bars:
    """One bar trace being filled: rows, starts, lengths, hover texts."""

    def __init__(self, name: str, colour: str, width: float = 0.6) -> None:
        self.name, self.colour, self.width = name, colour, width
        self.rows: list[str] = []
        self.starts: list[str] = []
        self.lengths_ms: list[int] = []
        self.hovers: list[str] = []
        self.texts: list[str] = []
        self.bar_colours: list[str] = []  # per bar, when they differ
        self.text_colours: list[str] = []

    def add(self, h0: int, row: str, start: int, end: int, hover: str, text: str = "",
            colour: str | None = None) -> None:
        if colour is not None:
            self.bar_colours.append(colour)
            self.text_colours.append("white" if colour in DARK else "#1b1f24")
        self.rows.append(row)
        self.starts.append(axis_time(h0, start))
        self.lengths_ms.append((end - start) * 1000)
        self.hovers.append(hover)
        self.texts.append(text)

    def trace(self, level: dict[str, int], pattern: dict | None = None, **extra) -> go.Bar:
        marker = {"color": self.bar_colours or self.colour,
                  "line": {"width": 0.5, "color": "white"}}
        if pattern:
            marker["pattern"] = pattern
        return go.Bar(name=self.name, orientation="h", y=[level[r] for r in self.rows],
                      base=self.starts, x=self.lengths_ms, customdata=self.hovers,
                      text=self.texts,
                      hovertemplate="%{customdata}<extra></extra>", width=self.width,
                      marker=marker, **extra)


def _span(h0: int, start: int, end: int) -> str:
    return f"{mission_time(h0, start)} – {mission_time(h0, end)} ({duration_text(end - start)})"


def event_bars(inst: Instance, view: PlanView) -> tuple[_Bars, _Bars, list[dict]]:
    """One bar per event (no-turn events dark), the flexible start windows, and the shaded
    periods (no-turn events, contingency) as shapes behind every row."""
    h0, pl = view.h0, view.placement
    events = _Bars("events", COLOURS["event"], width=0.8)
    windows = _Bars("flexible start window", COLOURS["window"], width=0.5)
    shapes: list[dict] = []
    hs = inst.horizon_start
    for i, e in enumerate(inst.timeline.events):
        start, end = pl.starts[i], pl.ends[i]
        notes = [f"{e.attitude}/{e.frame}, solar beta {e.solar_beta}°"]
        if e.fixed:
            notes.append("fixed")
        else:
            lo, hi = inst.timeline.windows[i]
            notes.append(f"flexible: may start {mission_time(h0, (lo - hs) * 60)} – "
                         f"{mission_time(h0, (hi - hs) * 60)}")
            if hi > lo:
                windows.add(h0, WINDOWS_ROW, (lo - hs) * 60, (hi - hs) * 60,
                            f"{e.id} {e.name}: start window "
                            f"{_span(h0, (lo - hs) * 60, (hi - hs) * 60)}<br>the plan starts it "
                            f"at {mission_time(h0, start)}")
        if e.no_turn:
            notes.append("<b>no turns</b>")
        if e.contingency:
            notes.append("<b>contingency</b>")
        kind = "no-turn" if e.no_turn else ("hold" if e.name.kind == ATTITUDE_HOLD else "event")
        events.add(h0, EVENTS_ROW, start, end,
                   f"<b>{e.id} {e.name}</b><br>{_span(h0, start, end)}<br>" + "<br>".join(notes),
                   f"{e.id} {e.name}", colour=COLOURS[kind])
        for flag, shade, label in ((e.no_turn, "no-turn shade", "no-turn event"),
                                   (e.contingency, "contingency shade", "contingency")):
            if flag:
                shapes.append({"type": "rect", "xref": "x", "yref": "paper",
                               "x0": axis_time(h0, start), "x1": axis_time(h0, end),
                               "y0": 0, "y1": 1, "fillcolor": COLOURS[shade],
                               "line": {"width": 0}, "layer": "below", "name": label,
                               "legendgroup": label,
                               "showlegend": not any(s["name"] == label for s in shapes)})
    return events, windows, shapes


def joint_bars(view: PlanView) -> tuple[list[_Bars], dict]:
    """Rests (autotrack, park, lock/latch) and moves (turns, lock/latch actions) per joint,
    and one marker per turn so that turns of seconds show at any zoom."""
    h0, end_s = view.h0, view.horizon_s
    kinds = {k: _Bars(label, COLOURS[k]) for k, label in (
        ("autotrack", "autotrack"), ("park", "park"), ("lock", "locked / latched"),
        ("turn", "turn"), ("lock action", "lock/latch, unlock/unlatch"))}
    marks: dict[str, list[object]] = {"x": [], "y": [], "symbol": [], "hover": []}
    for joint in JOINT_ROWS:
        tl = view.timelines[joint]
        for r in tl.rests:
            lo, hi = r.start, min(r.end, end_s)
            if hi <= lo or lo >= end_s:
                continue
            if r.mode == A:
                text = (f"<b>{joint} autotracking</b> {angle_name(r.angle)} → "
                        f"{angle_name(r.angle_at(hi))} at {r.rate}°/min")
                kind = "autotrack"
            elif r.mode == P:
                text, kind = f"<b>{joint} parked</b> at {angle_name(r.angle)}", "park"
            else:  # K: locked (SARJ) or latched (BGA)
                text = f"<b>{joint} {lock_word(joint)}ed</b> at {angle_name(r.angle)}"
                kind = "lock"
            kinds[kind].add(h0, joint, lo, hi, f"{text}<br>{_span(h0, lo, hi)}")
        for m, frm, deg in turns(tl):
            a = m.action
            text = (f"<b>{a.name} {joint}</b> {angle_name(frm)} → {a.args[2]} ({deg}°)"
                    f"<br>{_span(h0, m.start, m.end)}" + _line(a.line))
            kinds["turn"].add(h0, joint, m.start, max(m.end, m.start + 1), text)
            marks["x"].append(axis_time(h0, (m.start + m.end) / 2))
            marks["y"].append(joint)
            marks["symbol"].append("triangle-right" if a.name == TURN_POS
                                   else "triangle-left")
            marks["hover"].append(text)
        for m in tl.moves:
            a = m.action
            if not a.name.startswith("turn"):
                text = (f"<b>{a.name} {joint}</b> at {a.args[1]}<br>{_span(h0, m.start, m.end)}"
                        + _line(a.line))
                kinds["lock action"].add(h0, joint, m.start, m.end, text)
    return list(kinds.values()), marks


def _line(line: int) -> str:
    return f"<br>plan line {line}" if line else ""


def gantt_figure(inst: Instance, view: PlanView, report: ValidationReport) -> go.Figure:
    """The Gantt chart: events, windows and each joint's states and turns, violations marked."""
    events, windows, shapes = event_bars(inst, view)
    bars, turn_marks = joint_bars(view)
    rows = gantt_rows(bool(windows.rows))
    level = {r: len(rows) - 1 - i for i, r in enumerate(rows)}  # top row highest
    fig = go.Figure()
    # names as annotations where they fit (report.js), so the range slider stays clean
    fig.add_trace(events.trace(level, textposition="none", meta="events", showlegend=False,
                               textfont={"color": events.text_colours}))
    if windows.rows:
        fig.add_trace(windows.trace(level, meta="windows", pattern={
            "shape": "/", "fgcolor": "#6b6b6b", "bgcolor": "#f2f2f2", "size": 6}))
    for b in bars:
        fig.add_trace(b.trace(level, meta="joint-bars", legendgroup=b.name))
    fig.add_trace(go.Scatter(
        name="turn (marker)", x=turn_marks["x"],
        y=[level[r] for r in turn_marks["y"]], mode="markers",
        marker={"symbol": turn_marks["symbol"], "size": 8, "color": COLOURS["turn"],
                "line": {"width": 0.5, "color": "#6b3d00"}},
        customdata=turn_marks["hover"], hovertemplate="%{customdata}<extra></extra>",
        legendgroup="turn", showlegend=False, meta="turn-marks"))
    marks = violation_marks(view, report)
    fig.add_trace(go.Scatter(
        name=f"violation ({len(marks['x'])})", x=marks["x"],
        y=[level[r] + MARK_LIFT for r in marks["y"]], mode="markers",
        marker={"symbol": "x", "size": 12, "color": "#d00000",
                "line": {"width": 1.5, "color": "#5a0000"}},
        customdata=marks["hover"], hovertemplate="%{customdata}<extra></extra>",
        meta="violations", visible=True if marks["x"] else "legendonly"))
    span = min(view.horizon_s, 3 * DAY_S)
    fig.update_layout(
        barmode="overlay", height=140 + 34 * len(rows), margin={"l": 90, "r": 20, "t": 30,
                                                                  "b": 30},
        shapes=shapes, hovermode="closest",
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom", "x": 0},
        plot_bgcolor="white",
        xaxis=date_axis(range=[axis_time(view.h0, 0), axis_time(view.h0, span)],
                        rangeslider={"visible": True, "thickness": 0.07},
                        rangeselector={"buttons": [
                            {"count": 6, "label": "6 h", "step": "hour", "stepmode": "backward"},
                            {"count": 1, "label": "1 d", "step": "day", "stepmode": "backward"},
                            {"count": 3, "label": "3 d", "step": "day", "stepmode": "backward"},
                            {"count": 7, "label": "1 w", "step": "day", "stepmode": "backward"},
                            {"step": "all", "label": "all"}], "y": 1.0, "yanchor": "bottom",
                            "x": 1, "xanchor": "right"},
                        showgrid=True, gridcolor="#eeeeee"),
        yaxis={"type": "linear", "tickvals": [level[r] for r in rows], "ticktext": rows,
               "range": [-0.6, len(rows) - 0.4], "fixedrange": True, "showgrid": False,
               "zeroline": False},
    )
    return fig
