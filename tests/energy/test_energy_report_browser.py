"""The energy report in a real browser, as the plan report is tested
(tests/report/test_report_browser.py):
Debian's headless Chromium driven by Playwright, the network off. Each page must draw without
a console error or a request leaving the file; the Figure 9 pages show one bar per activity,
one marker per threshold, the TCs of Figures 9b and 10 on the TC row, and a screenshot that
is not blank; the simulate page counts every run once per histogram.

Marked ``browser``; skipped where Chromium or Playwright is missing, except under CI.
"""

from __future__ import annotations

import cv2
import pytest
from conftest import FIG9
from offline_page import OfflinePage
from test_figure9 import FIG9B, FIG10

from sacoplan.cli import main

SCENARIO, PLAN = str(FIG9 / "scenario.toml"), str(FIG9 / "synthetic-plan.txt")

pytestmark = pytest.mark.browser

# per figure, counted in the drawn SVG: a trace's group carries its trace through __data__
COUNTS = """(id) => {
  const gd = document.getElementById(id);
  const main = gd.querySelector('.cartesianlayer');
  const drawn = (m) => [...main.querySelectorAll('.trace')]
    .filter((g) => g.__data__ && g.__data__[0] && g.__data__[0].trace.meta === m)
    .reduce((n, g) => n + g.querySelectorAll('.point').length, 0);
  const data = (m) => gd.data.filter((t) => t.meta === m)
    .reduce((n, t) => n + (t.x ? t.x.length : 0), 0);
  const texts = (m) => gd.data.filter((t) => t.meta === m).flatMap((t) => t.hovertext);
  return {bars: drawn('activities'), barData: data('activities'),
          thresholds: drawn('thresholds'), thresholdData: data('thresholds'),
          thresholdY: gd.data.find((t) => t.meta === 'thresholds').y,
          tcs: drawn('tcs'), tcTexts: texts('tcs'), activityTexts: texts('activities'),
          nights: gd.layout.shapes.length};
}"""


def _not_blank(path) -> None:
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    assert img is not None
    assert img.std() > 20, "the screenshot is flat"
    assert (img < 200).mean() > 0.03, "the screenshot is mostly white"


def _write(args: list[str], out) -> None:
    assert main(args + ["--report", str(out)]) == 0
    assert out.stat().st_size > 1_000_000  # plotly.js inlined


def test_plan_report_draws_figure_9b_and_10(browser, tmp_path, capsys) -> None:
    out = tmp_path / "plan.html"
    _write(["energy", "plan", SCENARIO], out)
    o = OfflinePage(browser, out)
    try:
        full = o.page.evaluate(COUNTS, "figure-0")
        run = o.page.evaluate(COUNTS, "figure-1")
        for counts in (full, run):
            assert counts["bars"] == counts["barData"] == 4  # one bar per activity
            # one marker per threshold: the two optional activities, at θ = 5.2 and 0
            assert counts["thresholds"] == counts["thresholdData"] == 2
            assert sorted(counts["thresholdY"]) == [0, 5.2]
            assert counts["nights"] == 1
        # Figure 9b's TCs on the fully instantiated plan's row, Figure 10's on the run's
        assert sorted(full["tcTexts"]) == sorted(FIG9B) and full["tcs"] == len(FIG9B)
        sent = [ln.removeprefix("SEND ") for ln in FIG10 if ln.startswith("SEND")]
        assert sorted(run["tcTexts"]) == sorted([*sent, "TC_CU_RM(730,2)"])
        rejected = [t for t in run["activityTexts"] if "rejected" in t]
        assert len(rejected) == 2 and any("reason: threshold" in t for t in rejected)
        o.page.locator("#figure-1").screenshot(path=str(tmp_path / "run.png"))
        _not_blank(tmp_path / "run.png")
        assert o.errors == [] and o.requests == []
    finally:
        o.close()


def test_onboard_report_opens_offline(browser, tmp_path, capsys) -> None:
    out = tmp_path / "onboard.html"
    _write(["energy", "onboard", PLAN, "--scenario", SCENARIO, "--latency", "30"], out)
    o = OfflinePage(browser, out)
    try:
        counts = o.page.evaluate(COUNTS, "figure-0")
        assert counts["bars"] == 4 and counts["thresholds"] == 2
        sent = [ln.removeprefix("SEND ") for ln in FIG10 if ln.startswith("SEND")]
        assert sorted(counts["tcTexts"]) == sorted([*sent, "TC_CU_RM(730,2)"])
        assert counts["tcs"] == len(sent) + 1
        assert o.errors == [] and o.requests == []
    finally:
        o.close()


def test_simulate_report_counts_every_run(browser, tmp_path, capsys) -> None:
    out = tmp_path / "simulate.html"
    _write(["energy", "simulate", "--scenario", SCENARIO, "--runs", "6", "--workers", "1"], out)
    o = OfflinePage(browser, out)
    try:
        totals = o.page.evaluate("""() => {
          const gd = document.getElementById('figure-0');
          return gd.data.map((t) => t.y.reduce((a, b) => a + b, 0));
        }""")
        assert totals == [6, 6]
        o.page.locator("#figure-0").screenshot(path=str(tmp_path / "gain.png"))
        _not_blank(tmp_path / "gain.png")
        assert o.errors == [] and o.requests == []
    finally:
        o.close()
