"""The plan report in a real browser: Debian's headless Chromium driven by Playwright, the
network off. It must draw without a console error or a request leaving the file, show one
Gantt row per joint and a bar per event, one mark per violation, the planned state on the
tables, and a screenshot that is not blank.

Marked ``browser`` (``pytest -m "not browser"`` leaves it out); one Chromium serves the
module. Skipped where Chromium or Playwright is missing, except under CI, which installs
both (.ci/run) and must not pass by skipping.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from offline_page import OfflinePage
from support import load
from test_report import broken_medium1, fixed_state_at, plan

from sacoplan.model.joints import JOINTS
from sacoplan.report import write_report
from sacoplan.report.rows import gantt_rows
from sacoplan.rules.preferences import DEFAULT
from sacoplan.validate import validate_plan

DRAWN = ("document.body.dataset.figures === 'drawn' && "
         "(document.body.dataset.tables || '').startsWith('drawn')")
VIOLATION_RGB = (208, 0, 0)  # the marks' colour, #d00000 (gantt.py)

pytestmark = pytest.mark.browser

def _write(tmp_path, name, acts):
    inst = load(name)
    rep = validate_plan(inst, acts, DEFAULT)
    out = tmp_path / f"{name}.html"
    write_report(out, inst, acts, rep, plan_name=name)
    return inst, rep, out


def _axis_ms(inst, plan_s: int) -> float:
    from datetime import UTC, datetime

    from sacoplan.report.axis import axis_time

    t = datetime.fromisoformat(axis_time(inst.horizon_start * 60, plan_s)).replace(tzinfo=UTC)
    return t.timestamp() * 1000


def _not_blank(img: np.ndarray) -> None:
    grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    assert grey.std() > 20, "the screenshot is flat"
    assert (grey < 200).mean() > 0.05, "the screenshot is mostly white"


def _red_pixels(img: np.ndarray) -> int:
    b, g, r = VIOLATION_RGB[2], VIOLATION_RGB[1], VIOLATION_RGB[0]
    near = np.abs(img.astype(int) - np.array([b, g, r])).sum(axis=2) < 40
    return int(near.sum())


GANTT_COUNTS = """() => {
  // counted in the drawn SVG of the main plot (not the range slider's copy); a trace's
  // group carries its trace through d3's __data__
  const gd = document.getElementById('gantt');
  const idx = (m) => gd.data.findIndex((t) => t.meta === m);
  const main = gd.querySelector('.cartesianlayer');
  const drawn = (m) => [...main.querySelectorAll('.trace')]
    .filter((g) => g.__data__ && g.__data__[0] && g.__data__[0].trace.meta === m)
    .reduce((n, g) => n + g.querySelectorAll('.point').length, 0);
  const ticks = [...gd.querySelectorAll('.yaxislayer-above .ytick text')]
    .map((t) => t.textContent);
  return {ticks, eventBars: drawn('events'), eventData: gd.data[idx('events')].base.length,
          marksData: gd.data[idx('violations')].x.length, marksDrawn: drawn('violations')};
}"""


def test_valid_plan_draws_offline_with_a_row_per_joint(browser, tmp_path) -> None:
    inst, rep, out = _write(tmp_path, "easy-1", plan("easy-1"))
    o = OfflinePage(browser, out, DRAWN)
    try:
        counts = o.js(GANTT_COUNTS)
        flexible = any(not e.fixed for e in inst.timeline.events)
        assert sorted(counts["ticks"]) == sorted(gantt_rows(flexible))
        assert set(JOINTS) <= set(counts["ticks"])
        assert counts["eventBars"] == counts["eventData"] == len(inst.timeline.events)
        assert counts["marksData"] == counts["marksDrawn"] == 0 == len(rep.violations)
        img = o.screenshot("#timeline", tmp_path / "easy-1-timeline.png")
        _not_blank(img)
        assert _red_pixels(img) == 0
        _not_blank(o.screenshot("#tables", tmp_path / "easy-1-tables.png"))
        assert o.errors == [] and o.requests == []
    finally:
        o.close()


def test_broken_plan_marks_each_violation_and_the_tables_mark_the_plan(browser,
                                                                       tmp_path) -> None:
    acts = broken_medium1()
    inst, rep, out = _write(tmp_path, "medium-1", acts)
    o = OfflinePage(browser, out, DRAWN)
    try:
        counts = o.js(GANTT_COUNTS)
        assert counts["eventBars"] == len(inst.timeline.events)
        assert counts["marksData"] == counts["marksDrawn"] == len(rep.violations) > 0
        assert o.page.locator("table.findings tbody tr").count() == len(rep.violations)
        # a finding's time zooms the timeline to it
        last = rep.violations[-1]
        o.page.locator("table.findings tbody tr a.goto").last.click()
        o.page.wait_for_function("""(t) => {
          const ax = document.getElementById('gantt')._fullLayout.xaxis;
          const [lo, hi] = ax.range.map((v) => ax.r2l(v));
          return hi - lo <= 3 * 3600 * 1000 && lo < t && t < hi;
        }""", arg=_axis_ms(inst, last.time_s), timeout=10_000)
        img = o.screenshot("#timeline", tmp_path / "medium-1-timeline.png")
        _not_blank(img)
        assert _red_pixels(img) > 0, "the violation marks show"
        # a configuration where port joints are all fixed: the marker sits on the plan
        cfg = next(c for c in inst.configurations
                   if all(fixed_state_at(acts, j, c.start_s, inst.initial_state[j])[0]
                          != "autotrack" for j in ("sarj-port", "bga-p1")))
        o.page.select_option("#config-select", str(cfg.index))
        o.page.wait_for_function(
            f"document.body.dataset.tables === 'drawn:{cfg.index}:all'", timeout=60_000)
        marker = o.js("""() => {
          const gd = document.querySelector('.array-plot[data-array="P1"]');
          const t = gd.data.filter((t) => t.meta === 'planned-state');
          return {n: t.length, x: t.map((t) => t.x[0]), y: t.map((t) => t.y[0]),
                  tables: gd.data.filter((t) => t.meta === 'table').length,
                  rows: gd.data.find((t) => t.meta === 'table').z.length};
        }""")
        sarj = fixed_state_at(acts, "sarj-port", cfg.start_s, inst.initial_state["sarj-port"])
        bga = fixed_state_at(acts, "bga-p1", cfg.start_s, inst.initial_state["bga-p1"])
        assert marker["tables"] == 4 and marker["rows"] == 360
        assert marker["x"] == [bga[1]] * 4 and marker["y"] == [sarj[1]] * 4
        _not_blank(o.screenshot('.array-plot[data-array="P1"]', tmp_path / "p1.png"))
        assert o.errors == [] and o.requests == []
    finally:
        o.close()


def test_hard1_report_opens(browser, tmp_path) -> None:
    """Four weeks, 189 events, 2,000+ tables: drawn, and the last configuration's tables
    inflate on demand."""
    from test_report import _first_per_event

    from sacoplan.plan.actions import Action

    inst = load("hard-1")
    starts = [c.start_s for c in _first_per_event(inst)]
    ends = starts[1:] + [(inst.horizon_end - inst.horizon_start) * 60]
    acts = [Action(s, "segment", (e.id,), t - s)
            for e, s, t in zip(inst.timeline.events, starts, ends, strict=True)]
    _, rep, out = _write(tmp_path, "hard-1", acts)
    o = OfflinePage(browser, out, DRAWN)
    try:
        counts = o.js(GANTT_COUNTS)
        assert counts["eventData"] == len(inst.timeline.events)
        assert counts["marksData"] == len(rep.violations)
        last = len(inst.configurations) - 1
        o.page.select_option("#config-select", str(last))
        o.page.wait_for_function(f"document.body.dataset.tables === 'drawn:{last}:all'",
                                 timeout=60_000)
        assert o.page.locator(".array-plot").count() == 8
        assert o.errors == [] and o.requests == []
    finally:
        o.close()
