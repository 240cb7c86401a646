"""``OUT/sweep.html``: a sweep's rows as one self-contained page, plotly.js inlined as the plan
report has it (docs/sweep.md, "The page").

Two figures and a table: every variant × score tier as a heatmap of the re-plan's delta
(coloured per tier, so a tier of thousands of degrees does not wash out one of yellow counts;
infeasible and rejected variants marked across their row); for variants that vary a time
(``--insert-each``, ``--stuck-each``) their start on a mission-time axis against the verdict;
and one table row per variant with the ``sacoplan whatif`` command that reproduces it. A
click on a variant's mark in either figure goes to its row. Figures travel as plotly JSON in
one inline block (``sacoplan-sweep-data``), so what tests read is what is drawn.
"""

from __future__ import annotations

import html
import json
import shlex
from collections.abc import Sequence
from dataclasses import dataclass

import plotly.graph_objects as go
import plotly.io as pio
from plotly.offline import get_plotlyjs

from sacoplan.model.joints import JOINTS
from sacoplan.report.axis import axis_time, date_axis
from sacoplan.report.page import data_block
from sacoplan.sweep.rows import FEASIBLE, INFEASIBLE, REJECTED, VariantRow
from sacoplan.sweep.variants import Variant, variant_start
from sacoplan.timefmt import format_minutes
from sacoplan.whatif import StuckJoint

DATA_ID = "sacoplan-sweep-data"
LEVELS = ("no valid plan", "does not apply", "worse", "equal", "better")  # the time axis's y
BREAKS, HOLDS, NEITHER = "#c62828", "#2e7d32", "#757575"  # baseline plan breaks / holds / -
ROW_PX = 22


@dataclass(frozen=True)
class SweepFacts:
    """What the page says about the sweep as a whole, and how to call whatif again."""

    instance_name: str
    instance_arg: str  # the instance folder as the user named it
    plan_arg: str | None  # --plan as given, None for the built-in baseline
    tiers: tuple[str, ...]
    baseline: tuple[int, ...]
    baseline_valid: bool
    where: str


def whatif_command(facts: SweepFacts, row: VariantRow) -> str:
    """The ``sacoplan whatif`` command line that re-runs one variant."""
    plan = f" --plan {shlex.quote(facts.plan_arg)}" if facts.plan_arg else ""
    return f"sacoplan whatif {shlex.quote(facts.instance_arg)}{plan} {row.changes}"


def level(row: VariantRow) -> str:
    """The verdict a controller reads: no plan, not applicable, else the score's verdict."""
    if row.status == INFEASIBLE:
        return LEVELS[0]
    if row.status == REJECTED:
        return LEVELS[1]
    return row.verdict


def _plan_text(row: VariantRow) -> str:
    return {None: "-", True: "baseline plan still valid", False: "baseline plan breaks"}[
        row.plan_valid]


def heatmap_figure(rows: Sequence[VariantRow], tiers: Sequence[str]) -> go.Figure:
    """Variants (top to bottom in sweep order) × tiers; colour = delta over the tier's largest
    |delta| (red worse, green better), text = the delta itself; a row with no re-plan is
    crossed (infeasible, dark red) or ringed (rejected, grey) in every column."""
    tiers = list(tiers)
    labels = [f"{i + 1}. {r.name}" for i, r in enumerate(rows)]
    scale = [max([abs(r.delta[k]) for r in rows if r.status == FEASIBLE] + [1])
             for k in range(len(tiers))]
    z: list[list[float | None]] = []
    text: list[list[str]] = []
    hover: list[list[str]] = []
    for r in rows:
        if r.status == FEASIBLE:
            z.append([d / s for d, s in zip(r.delta, scale, strict=True)])
            text.append([f"{d:+d}" if d else "0" for d in r.delta])
            hover.append([f"{r.name}<br>{t}: {b} → {n} ({d:+d})<br>{_plan_text(r)}"
                          for t, b, n, d in zip(tiers, r.baseline, r.score, r.delta,
                                                strict=True)])
        else:
            z.append([None] * len(tiers))
            text.append([""] * len(tiers))
            hover.append([f"{r.name}<br>{level(r)}"] * len(tiers))
    fig = go.Figure(go.Heatmap(
        z=z, x=tiers, y=labels, text=text, texttemplate="%{text}", hovertext=hover,
        hoverinfo="text", zmin=-1, zmax=1, zmid=0, xgap=1, ygap=1, meta="deltas",
        customdata=[[r.id] * len(tiers) for r in rows],
        colorscale=[[0, "#1b7837"], [0.5, "#f7f7f7"], [1, "#b2182b"]],
        colorbar={"title": {"text": "delta / tier's largest"}, "len": 0.6}))
    for status, symbol, colour, name in ((INFEASIBLE, "x", "#7f0000", "no valid plan"),
                                         (REJECTED, "circle-open", NEITHER, "does not apply")):
        marked = [(labels[i], r) for i, r in enumerate(rows) if r.status == status]
        fig.add_trace(go.Scatter(
            x=[t for _ in marked for t in tiers], y=[lab for lab, _ in marked for _ in tiers],
            mode="markers", name=name, meta=status,
            marker={"symbol": symbol, "size": 12, "color": colour},
            customdata=[r.id for _, r in marked for _ in tiers],
            hovertext=[f"{r.name}<br>{name}: {r.failure}" for _, r in marked for _ in tiers],
            hoverinfo="text"))
    fig.update_layout(
        height=max(260, 140 + ROW_PX * len(rows)), margin={"l": 10, "r": 10, "t": 30, "b": 10},
        xaxis={"side": "top", "type": "category", "tickangle": -30},
        yaxis={"autorange": "reversed", "type": "category", "automargin": True},
        legend={"orientation": "h", "y": -0.02, "yanchor": "top"}, plot_bgcolor="white")
    return fig


def timeline_figure(rows: Sequence[VariantRow], starts: dict[str, int],
                    joints: dict[str, int]) -> go.Figure | None:
    """Each variant with a start (``starts``: id -> absolute minutes) as one mark: x its
    start, y its verdict (``LEVELS``), colour whether the baseline plan survives it. Marks of
    variants at one start and verdict (a stuck-each's ten joints) are spread a little by
    ``joints`` (id -> joint index). None when no variant has a start."""
    timed = [r for r in rows if r.id in starts]
    if not timed:
        return None
    h0 = min(starts.values()) * 60
    fig = go.Figure()
    for name, colour, want in (("baseline plan still valid", HOLDS, True),
                               ("baseline plan breaks", BREAKS, False),
                               ("not judged", NEITHER, None)):
        mine = [r for r in timed if r.plan_valid is want]
        if not mine:
            continue
        fig.add_trace(go.Scatter(
            x=[axis_time(h0, starts[r.id] * 60 - h0) for r in mine],
            y=[LEVELS.index(level(r)) + 0.07 * (joints.get(r.id, 4.5) - 4.5) for r in mine],
            mode="markers", name=name, meta="variants",
            marker={"color": colour, "size": 9, "line": {"width": 1, "color": "white"}},
            customdata=[r.id for r in mine],
            hovertext=[f"{r.name}<br>{format_minutes(starts[r.id])}: {level(r)}<br>"
                       f"{name}" for r in mine], hoverinfo="text"))
    fig.update_layout(
        height=360, margin={"l": 10, "r": 10, "t": 20, "b": 10}, plot_bgcolor="white",
        xaxis=date_axis(title={"text": "variant start (mission time)"}, showgrid=True,
                        gridcolor="#eee"),
        yaxis={"tickvals": list(range(len(LEVELS))), "ticktext": list(LEVELS),
               "range": [-0.6, len(LEVELS) - 0.4], "automargin": True},
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom"})
    return fig


def _figure_json(fig: go.Figure) -> dict:
    return json.loads(pio.to_json(fig, validate=False))


def _table(facts: SweepFacts, rows: Sequence[VariantRow], starts: dict[str, int]) -> str:
    esc = html.escape
    body = []
    for i, r in enumerate(rows, start=1):
        when = format_minutes(starts[r.id]) if r.id in starts else ""
        delta = " ".join(f"{d:+d}" if d else "0" for d in r.delta) if r.delta else (
            esc(r.failure))
        body.append(
            f'<tr id="v-{r.id}" data-status="{r.status}"><td><a href="#v-{r.id}">{i}</a></td>'
            f"<td>{esc(r.name)}</td><td>{esc(when)}</td><td>{esc(level(r))}</td>"
            f"<td>{esc(_plan_text(r))}</td><td class=\"delta\">{delta}</td>"
            f"<td><code>{esc(whatif_command(facts, r))}</code></td></tr>")
    return ("<table><thead><tr><th>#</th><th>variant</th><th>start</th><th>verdict</th>"
            "<th>baseline plan</th><th>delta (most important tier first)</th>"
            "<th>reproduce</th></tr></thead><tbody>" + "".join(body) + "</tbody></table>")


_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:0 1.5em 2em;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em}
dl.facts{display:grid;grid-template-columns:max-content auto;gap:.1em 1em}
dt{color:#666}dd{margin:0}.note{color:#555;max-width:70em}
table{border-collapse:collapse;font-size:13px}td,th{border-bottom:1px solid #ddd;
padding:.2em .5em;text-align:left;vertical-align:top}code{font-size:12px}
tr:target{background:#fff3c4}tr[data-status=infeasible] td:nth-child(4){color:#7f0000;
font-weight:bold}.delta{font-family:monospace;white-space:nowrap}
"""

_JS = """
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("%s").textContent);
  const config = {responsive: true, displaylogo: false};
  const jobs = [];
  for (const [id, fig] of Object.entries(data.figures)) {
    const gd = document.getElementById(id);
    jobs.push(Plotly.newPlot(gd, fig.data, fig.layout, config).then(() => {
      gd.on("plotly_click", (ev) => {
        const p = ev.points && ev.points[0];
        if (p && p.customdata) location.hash = "v-" + p.customdata;
      });
    }));
  }
  Promise.all(jobs).then(() => { document.body.dataset.figures = "drawn"; },
                         (err) => { document.body.dataset.figures = "failed"; throw err; });
})();
"""


def render_sweep_page(facts: SweepFacts, rows: Sequence[VariantRow],
                      variants: Sequence[Variant]) -> str:
    """The whole page; ``variants`` (the sweep's, by id) give the starts of timed ones."""
    by_id = {v.id: v for v in variants}
    starts = {r.id: t for r in rows if r.id in by_id
              and (t := variant_start(by_id[r.id])) is not None}
    joints = {}
    for r in rows:
        v = by_id.get(r.id)
        stuck = [c for c in v.changes if isinstance(c, StuckJoint)] if v else []
        if stuck:
            joints[r.id] = JOINTS.index(stuck[0].joint)
    figures = {"heatmap": _figure_json(heatmap_figure(rows, facts.tiers))}
    timeline = timeline_figure(rows, starts, joints)
    if timeline is not None:
        figures["timeline"] = _figure_json(timeline)
    counts = {s: sum(level(r) == s for r in rows) for s in LEVELS}
    breaks = sum(r.plan_valid is False for r in rows)
    summary = (f"{len(rows)} variants: " + ", ".join(f"{n} {s}" for s, n in counts.items() if n)
               + f"; the baseline plan breaks under {breaks}")
    facts_rows = [("instance", facts.instance_name),
                  ("baseline", (facts.plan_arg or "the built-in plan")
                   + ("" if facts.baseline_valid else " (INVALID on the unchanged instance)")),
                  ("baseline score", ", ".join(f"{t}={v}" for t, v in
                                               zip(facts.tiers, facts.baseline, strict=True))),
                  ("ran on", facts.where), ("variants", summary)]
    dl = "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in facts_rows)
    title = f"sacoplan sweep: {facts.instance_name}"
    time_section = ("" if timeline is None else
                    '<section id="over-time"><h2>Over time</h2><p class="note">Each variant '
                    "that varies a time (an inserted event's start, a joint's failure) at that"
                    " time, against its verdict: no valid plan, does not apply (the change "
                    "does not fit the timeline there), or the re-plan's score worse, equal or "
                    "better than the baseline's. Red: the baseline plan breaks under it. "
                    "Click a mark for its row.</p><div id=\"timeline\"></div></section>")
    payload = {"figures": figures, "variants": len(rows),
               "timed": len(starts), "infeasible": counts[LEVELS[0]]}
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title><style>{_CSS}</style>
<script>{get_plotlyjs()}</script>
</head><body>
<header><h1>{html.escape(title)}</h1><dl class="facts">{dl}</dl></header>
<section id="deltas"><h2>Score deltas</h2><p class="note">Each variant's re-plan against the
baseline plan, tier by tier (most important left): the number is re-plan − baseline, the colour
that delta over the largest in its tier (red worse, green better). ✕: no valid plan under the
change; ◯: the change does not apply. An inserted event adds configurations, which the
counting tiers (the colour counts, rank-sum, mode) count in the re-plan and not in the
baseline. Click a cell for the variant's row.</p>
<div id="heatmap"></div></section>
{time_section}
<section id="variants"><h2>Variants</h2><p class="note">Each row's command re-runs the variant
with <code>sacoplan whatif</code> (its violations, the re-plan, the state changes).</p>
{_table(facts, rows, starts)}</section>
{data_block(payload).replace('id="sacoplan-report-data"', f'id="{DATA_ID}"')}
<script>{_JS % DATA_ID}</script>
</body></html>
"""
