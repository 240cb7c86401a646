"""The report page: sections in the order a controller reads them, plotly.js inlined once.

Figures travel as plotly JSON in one ``application/json`` block (``sacoplan-report-data``)
that report.js draws; tests read the same block, so what is tested is what is drawn.
"""

from __future__ import annotations

import html
import json
from importlib import resources

from plotly.offline import get_plotlyjs

from sacoplan.report.contributions import TierShare
from sacoplan.report.findings import Finding

DATA_ID = "sacoplan-report-data"
SHOWN = 6  # contributors listed per tier before "and N more"


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _asset(name: str) -> str:
    return resources.files("sacoplan.report").joinpath(name).read_text(encoding="utf-8")


def data_block(payload: dict) -> str:
    """The report's data as an inline JSON block the page script reads (no fetch, works offline)."""
    text = json.dumps(payload, separators=(",", ":"), allow_nan=False)
    # a JSON string may hold "</script>"; "<\/" is the same JSON and ends no element
    return (f'<script type="application/json" id="{DATA_ID}">'
            + text.replace("</", "<\\/") + "</script>")


def banner(valid: bool, n_violations: int, n_rules: int) -> str:
    """The verdict at the top of the page."""
    if valid:
        return '<p class="banner ok">VALID: the plan breaks no flight rule.</p>'
    return (f'<p class="banner bad">INVALID: {n_violations} violation'
            f'{"s" if n_violations != 1 else ""} of {n_rules} rule'
            f'{"s" if n_rules != 1 else ""} (see <a href="#findings">Findings</a>).</p>')


def findings_section(rows: list[Finding]) -> str:
    """The findings table, or the sentence that there are none."""
    if not rows:
        return ('<section id="findings"><h2>Findings</h2><p>No violations: every rule of '
                'docs/rules.md holds.</p></section>')
    body = "".join(
        f'<tr data-time-s="{f.time_s}" data-row="{_esc(f.joint)}"><td>{f.number}</td>'
        f'<td class="nw" title="{_esc(f.rule_text)}"><code>{_esc(f.rule)}</code></td>'
        f'<td class="nw">{_esc(f.joint)}</td><td class="t"><a href="#timeline" class="goto">'
        f'{_esc(f.time)}</a></td><td>{_esc(f.message)}</td>'
        f'<td>{f.line or ""}</td></tr>' for f in rows)
    return (f'<section id="findings"><h2>Findings ({len(rows)})</h2>'
            '<p class="note">The list <code>sacoplan validate</code> prints, in time order; '
            'each is a red ✕ on the timeline. Click a time to zoom the timeline there.</p>'
            '<div class="findings-wrap"><table class="findings"><thead><tr><th>#</th>'
            '<th>rule</th><th>joint</th>'
            '<th>time</th><th>what</th><th>plan line</th></tr></thead>'
            f'<tbody>{body}</tbody></table></div></section>')


def _shares(pairs: tuple[tuple[str, int], ...]) -> str:
    if not pairs:
        return "–"
    shown = ", ".join(f"{_esc(k)}&nbsp;<b>{v}</b>" for k, v in pairs[:SHOWN])
    more = len(pairs) - SHOWN
    return shown + (f", <span class='more'>and {more} more</span>" if more > 0 else "")


def score_section(shares: list[TierShare]) -> str:
    """The score table, tier by tier with its contributors."""
    body = "".join(
        f"<tr><td>{s.rank}</td><td><code>{_esc(s.name)}</code></td>"
        f"<td class='num'>{s.value}</td><td>{_shares(s.by_unit)}</td>"
        f"<td>{_shares(s.by_configuration)}</td></tr>" for s in shares)
    return ('<section id="score"><h2>Score</h2>'
            '<p class="note">Tiers in preference order (lower is better; the first tier '
            'that differs decides). Each is split by array or joint and by configuration, '
            'largest first.</p>'
            '<table class="score"><thead><tr><th>#</th><th>tier</th><th>value</th>'
            '<th>by array / joint</th><th>by configuration</th></tr></thead>'
            f'<tbody>{body}</tbody></table></section>')


def page(title: str, facts: list[tuple[str, str]], banner_html: str, findings_html: str,
         score_html: str, payload: dict) -> str:
    """The whole self-contained HTML page."""
    facts_html = "".join(f"<dt>{_esc(k)}</dt><dd>{_esc(v)}</dd>" for k, v in facts)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{_esc(title)}</title>
<style>{_asset("report.css")}</style>
<script>{get_plotlyjs()}</script>
</head><body>
<header><h1>{_esc(title)}</h1><dl class="facts">{facts_html}</dl>{banner_html}
<nav><a href="#findings">Findings</a> · <a href="#timeline">Timeline</a> ·
<a href="#angles">Angles</a> · <a href="#tables">Tables</a> · <a href="#score">Score</a></nav>
</header>
{findings_html}
<section id="timeline"><h2>Timeline</h2>
<p class="note">Events as the plan places them (light: Attitude Hold; dark: no-turn
events, also shaded grey behind every row; orange shade: contingency), flexible start windows
(hatched: earliest to latest start), and each joint's states and moves. Drag to zoom, use
the slider or the buttons (6 h … all); double-click resets. Hover for times (DDD/HH:MM:SS),
angles and durations.</p>
<div id="gantt" class="plot"></div></section>
<section id="angles"><h2>Angles</h2>
<p class="note">Each joint's angle over time (ramps: autotrack; steep strokes: turns); the
time axis follows the timeline's zoom.</p>
<div id="angle-plot" class="plot"></div></section>
<section id="tables"><h2>Tables</h2>
<p class="note">The four tables that apply to each array in the chosen configuration (green,
yellow, red; row = SARJ angle, column = BGA angle). ◯ marks the planned (SARJ, BGA) state;
a dashed line is what an autotracking joint sweeps.</p>
<div class="controls"><button id="config-prev" type="button">◀</button>
<select id="config-select" aria-label="configuration"></select>
<button id="config-next" type="button">▶</button>
<select id="side-select" aria-label="side"><option value="all">both sides</option>
<option value="port">port (P1-P4)</option><option value="stbd">starboard (S1-S4)</option>
</select><span id="tables-status"></span></div>
<div id="tables-plots"></div></section>
{score_html}
{data_block(payload)}
<script>{_asset("report.js")}</script>
</body></html>
"""
