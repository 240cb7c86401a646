"""The energy story as one self-contained HTML page (``energy plan|onboard|simulate --report``).

Like the plan report (docs/report.md), plotly.js is inlined once and the figures travel as
plotly JSON in one ``application/json`` block the page script draws, so the file opens offline
and what the tests read is what is drawn. (The plan report's helpers live in ``report/``, a
package of the same layer, which ``energy/`` may not import: docs/architecture.md.)

One story is one figure: energy over time on top (M1's prediction dashed, the actual trace,
Emin and Emax, nights shaded, each optional activity's threshold marked at its start), and
below it the rows of the activities (coloured by decision, the reason on hover), the pointing
modes, the payload states and the TCs sent, on the same time axis.
"""

from __future__ import annotations

import html
import json

import plotly.graph_objects as go
import plotly.io as pio
from plotly.offline import get_plotlyjs

from sacoplan.energy.story import EnergyStory
from sacoplan.energy.tc import format_number

DATA_ID = "sacoplan-energy-data"
STATUS_COLOURS = {"mandatory": "#1f4e9c", "accepted": "#2e9d44", "rejected": "#c0392b"}
ROWS = ("TCs sent", "payload", "pointing", "activities")  # bottom to top
MODE_COLOURS = {"Standby": "#9ecae1", "Mission": "#fdae6b", "Downlink": "#a1d99b",
                "maneuver": "#bdbdbd", "OFF": "#f0f0f0", "ON": "#fee391", "OFF_ON": "#fec44f",
                "ON_OFF": "#fe9929", "ACQUISITION": "#d95f0e", "DOWNLOAD": "#31a354",
                "REMOVE": "#756bb1"}
PREDICTED_COLOUR, ACTUAL_COLOUR = "#555555", "#08519c"


def _num(x: float | None) -> str:
    return "–" if x is None else format(x, ".4g")


def _bar_hover(bar) -> str:
    lines = [f"<b>{html.escape(bar.tc)}</b>", f"{bar.status}, {bar.start}–{bar.end}"]
    if bar.threshold is not None:
        lines.append(f"threshold θ = {format_number(bar.threshold)}")
    if bar.projected is not None:
        lines.append(f"projected at start: {_num(bar.projected)}")
    lines.append(f"reason: {html.escape(bar.reason)}")
    return "<br>".join(lines)


def _energy_traces(st: EnergyStory) -> list[go.Scatter]:
    span = [st.start, st.end]
    traces = [
        go.Scatter(x=list(st.predicted.times), y=list(st.predicted.levels), mode="lines",
                   name=st.predicted.name, meta="predicted", yaxis="y",
                   line={"color": PREDICTED_COLOUR, "dash": "dash"}),
        go.Scatter(x=list(st.actual.times), y=list(st.actual.levels), mode="lines",
                   name=st.actual.name, meta="actual", yaxis="y",
                   line={"color": ACTUAL_COLOUR, "width": 2}),
        go.Scatter(x=span, y=[st.emin, st.emin], mode="lines", name=f"Emin {st.emin:g}",
                   meta="emin", yaxis="y", line={"color": "#c0392b", "width": 1}),
        go.Scatter(x=span, y=[st.emax, st.emax], mode="lines", name=f"Emax {st.emax:g}",
                   meta="emax", yaxis="y", line={"color": "#2e9d44", "width": 1}),
    ]
    marked = [b for b in st.activities if b.threshold is not None]
    traces.append(go.Scatter(
        x=[b.start for b in marked], y=[b.threshold for b in marked], mode="markers",
        name="threshold θ (at the activity's start)", meta="thresholds", yaxis="y",
        marker={"symbol": "line-ew-open", "size": 16, "line": {"width": 3},
                "color": [STATUS_COLOURS[b.status] for b in marked]},
        hovertext=[_bar_hover(b) for b in marked], hoverinfo="text"))
    return traces


def _row_traces(st: EnergyStory) -> list[go.Bar | go.Scatter]:
    traces: list[go.Bar | go.Scatter] = []
    for status, colour in STATUS_COLOURS.items():
        bars = [b for b in st.activities if b.status == status]
        if not bars:
            continue
        traces.append(go.Bar(
            base=[b.start for b in bars], x=[max(b.end - b.start, 1) for b in bars],
            y=["activities"] * len(bars), orientation="h", yaxis="y2", meta="activities",
            name=f"activity: {status}", marker={"color": colour},
            text=[b.tc.split("+")[0].removeprefix("TC_CU_") + f" {b.tc.split(',')[1]}"
                  for b in bars], textposition="inside", insidetextanchor="middle",
            hovertext=[_bar_hover(b) for b in bars], hoverinfo="text"))
    for row in ("pointing", "payload"):
        spans = [s for s in st.spans if s.row == row]
        for state in dict.fromkeys(s.state for s in spans):
            mine = [s for s in spans if s.state == state]
            colour = MODE_COLOURS.get(state.split(" ")[0], "#dddddd")
            traces.append(go.Bar(
                base=[s.start for s in mine], x=[s.end - s.start for s in mine],
                y=[row] * len(mine), orientation="h", yaxis="y2", meta=row, name=state,
                marker={"color": colour, "line": {"color": "#666666", "width": 0.5}},
                legendgroup=row, showlegend=False, text=[state] * len(mine),
                textposition="inside", insidetextanchor="middle",
                hovertext=[f"{row}: {state}, {s.start:g}–{s.end:g}" for s in mine],
                hoverinfo="text"))
    traces.append(go.Scatter(
        x=[tc.time for tc in st.sent], y=["TCs sent"] * len(st.sent), mode="markers",
        yaxis="y2", meta="tcs", name="TC sent", showlegend=False,
        marker={"symbol": "line-ns-open", "size": 14, "color": "#333333",
                "line": {"width": 2}},
        hovertext=[str(tc) for tc in st.sent], hoverinfo="text"))
    return traces


def story_figure(st: EnergyStory) -> go.Figure:
    """The figure of one story: energy panel above, the rows below, one time axis."""
    fig = go.Figure(_energy_traces(st) + _row_traces(st))
    shapes = [{"type": "rect", "xref": "x", "yref": "paper", "x0": a, "x1": b, "y0": 0,
               "y1": 1, "fillcolor": "#1b2a49", "opacity": 0.12, "line": {"width": 0},
               "layer": "below"} for a, b in st.nights]
    low = min(st.emin, st.actual.minimum, st.predicted.minimum)
    pad = 0.05 * (st.emax - low)
    fig.update_layout(
        title={"text": html.escape(st.title), "x": 0.01, "y": 0.99, "yanchor": "top"},
        barmode="overlay", bargap=0.35, height=640, hovermode="closest",
        margin={"l": 90, "r": 20, "t": 60, "b": 40},
        uniformtext={"minsize": 9, "mode": "hide"},
        xaxis={"title": "time", "range": [st.start, st.end], "anchor": "y2"},
        yaxis={"title": "energy", "domain": [0.42, 1.0], "range": [low - pad, st.emax + pad]},
        yaxis2={"domain": [0.0, 0.34], "type": "category", "categoryorder": "array",
                "categoryarray": list(ROWS), "anchor": "x"},
        legend={"x": 1.01, "y": 1.0, "xanchor": "left", "yanchor": "top"},
        shapes=shapes,
        annotations=[{"x": (a + b) / 2, "y": 1.0, "xref": "x", "yref": "paper",
                      "text": "night", "showarrow": False, "yanchor": "bottom",
                      "font": {"size": 10, "color": "#1b2a49"}} for a, b in st.nights],
    )
    return fig


def gain_figure(robust_acq: list[float], hybrid_acq: list[float], robust_dl: list[float],
                hybrid_dl: list[float]) -> go.Figure:
    """``simulate``: how many more acquisitions and downloads the hybrid plan carried out than
    the robust one, run by run: the number of runs at each gain, side by side."""
    gains = {"acquisitions": [h - r for r, h in zip(robust_acq, hybrid_acq, strict=True)],
             "downloads": [h - r for r, h in zip(robust_dl, hybrid_dl, strict=True)]}
    every = [g for values in gains.values() for g in values] or [0]
    xs = list(range(int(min(every)), int(max(every)) + 1))
    fig = go.Figure([
        go.Bar(x=xs, y=[values.count(x) for x in xs], name=name, meta=f"gain-{name}",
               marker={"color": colour},
               hovertemplate="gain %{x}: %{y} runs<extra>" + name + "</extra>")
        for (name, values), colour in zip(gains.items(), ("#d95f0e", "#31a354"), strict=True)])
    fig.update_layout(title={"text": "hybrid plan's gain over the robust plan, per run",
                             "x": 0.01},
                      barmode="group", height=420,
                      xaxis={"title": "hybrid − robust (activities carried out in one run)",
                             "dtick": 1, "range": [xs[0] - 1, xs[-1] + 1]},
                      yaxis={"title": "runs"})
    return fig


def _figure_json(fig: go.Figure) -> dict:
    return json.loads(pio.to_json(fig, validate=False))


def _facts(facts: list[tuple[str, str]]) -> str:
    return "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in facts)


CSS = """body{font:14px system-ui,sans-serif;margin:1.2em 2em;color:#222}
h1{font-size:1.35em;margin:.2em 0}h2{font-size:1.1em;margin:1.2em 0 .3em}
dl.facts{display:grid;grid-template-columns:max-content auto;gap:.1em 1em;margin:.5em 0}
dt{color:#666}dd{margin:0}.note{color:#555;max-width:70em}.plot{width:100%}
p.bad{background:#fbe3e1;border-left:4px solid #c0392b;padding:.4em .8em}
p.ok{background:#e3f4e6;border-left:4px solid #2e9d44;padding:.4em .8em}
table.runs{border-collapse:collapse}table.runs td,table.runs th{padding:.15em .6em;
border-bottom:1px solid #ddd;text-align:right}"""

SCRIPT = """(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("DATA_ID").textContent);
  const config = { responsive: true, displaylogo: false };
  const drawn = data.figures.map((f) => Plotly.newPlot(f.id, f.figure.data, f.figure.layout,
                                                        config));
  Promise.all(drawn).then(() => { document.body.dataset.figures = "drawn"; });
})();""".replace("DATA_ID", DATA_ID)


NOTE = ("Top: energy over time, the ground's prediction under its conservative model M1 "
        "(dashed) and the actual profile's trace, on the TCs shown below; the night periods "
        "shaded; each optional activity's threshold θ marked at its start. Below: one bar per "
        "activity (blue mandatory, green optional accepted, red optional rejected; the "
        "decision, θ, the projection and the reason on hover), the pointing modes, the payload "
        "states and every TC sent. Drag to zoom, double-click to reset.")


def render_page(title: str, facts: list[tuple[str, str]],
                sections: list[tuple[str, str, go.Figure]]) -> str:
    """The whole page: a header of facts, then one section (heading, note, figure) each."""
    figures, body = [], []
    for k, (heading, note_html, fig) in enumerate(sections):
        fid = f"figure-{k}"
        figures.append({"id": fid, "figure": _figure_json(fig)})
        body.append(f'<section><h2>{html.escape(heading)}</h2>{note_html}'
                    f'<div id="{fid}" class="plot"></div></section>')
    payload = json.dumps({"figures": figures}, separators=(",", ":"), allow_nan=False)
    # a JSON string may hold "</script>"; "<\\/" is the same JSON and ends no element
    payload = payload.replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<style>{CSS}</style>
<script>{get_plotlyjs()}</script>
</head><body>
<header><h1>{html.escape(title)}</h1><dl class="facts">{_facts(facts)}</dl></header>
{''.join(body)}
<script type="application/json" id="{DATA_ID}">{payload}</script>
<script>{SCRIPT}</script>
</body></html>
"""


def story_section(st: EnergyStory, heading: str) -> tuple[str, str, go.Figure]:
    """A section of the page for one story, with its verdict on the actual trace."""
    if st.error:
        verdict = (f'<p class="bad">The actual trace breaks the model: '
                   f'{html.escape(st.error)}.</p>')
    else:
        verdict = (f'<p class="ok">The actual trace stays within [Emin, Emax] (minimum '
                   f'{st.actual.minimum:.4g}; M1 predicted {st.predicted.minimum:.4g}).</p>')
    return heading, f'{verdict}<p class="note">{NOTE}</p>', story_figure(st)
