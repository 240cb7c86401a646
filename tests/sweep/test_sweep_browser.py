"""``OUT/sweep.html`` in a real browser (headless Chromium through Playwright, offline), as the
plan report is tested: drawn without a console error or a request leaving the file, one
heatmap row per variant with the infeasible and rejected ones marked, one mark per timed
variant on the time axis, a click on a mark going to the variant's row, and each row's
whatif command giving that row again. Screenshots are saved beside the test's files.

Marked ``browser``; skipped where Chromium or Playwright is missing, except under CI.
"""

from __future__ import annotations

import json
import shlex

import cv2
import numpy as np
import pytest
from offline_page import OfflinePage
from support import INSTANCES

from sacoplan.cli import main
from sacoplan.sweep.page import BREAKS, DATA_ID, HOLDS, LEVELS, NEITHER, whatif_command
from sacoplan.sweep.rows import FEASIBLE, INFEASIBLE, REJECTED, read_rows

pytestmark = pytest.mark.browser

VARIANTS = """\
[[variant]]
name = "P2 BGA fails at a040 from the start"
stuck = "bga-p2=40"
"""


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """medium-1: one infeasible failure and a 30-minute maneuver every 4 hours (some in
    Attitude Holds, some not: rejected)."""
    d = tmp_path_factory.mktemp("sweep-page")
    (d / "v.toml").write_text(VARIANTS)
    out = d / "out"
    code = main(["sweep", str(INSTANCES / "medium-1"), "--variants", str(d / "v.toml"),
                 "--insert-each", "Maneuver (debris-avoidance)+30m", "--step", "4h",
                 "-o", str(out), "--workers", "2"])
    assert code == 1  # the P2 failure has no valid plan
    rows = read_rows(out / "sweep.csv")
    doc = json.loads((out / "sweep.json").read_text())
    order = [r["id"] for r in doc["rows"]]
    rows.sort(key=lambda r: order.index(r.id))
    return out, rows


def _shot(p, selector: str, path) -> np.ndarray:
    p.page.locator(selector).screenshot(path=str(path))
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert img is not None
    return img


def _pixels(img: np.ndarray, colour: str) -> int:
    """Pixels within a small distance of ``#rrggbb`` (anti-aliasing aside)."""
    rgb = [int(colour[i:i + 2], 16) for i in (1, 3, 5)]
    return int((np.abs(img.astype(int) - np.array(rgb[::-1])).sum(axis=2) < 30).sum())


COUNTS = """() => {
  const heat = document.getElementById('heatmap');
  const time = document.getElementById('timeline');
  const drawn = (gd, meta) => [...gd.querySelectorAll('.cartesianlayer .trace')]
    .filter((g) => g.__data__ && g.__data__[0] && g.__data__[0].trace.meta === meta)
    .reduce((n, g) => n + g.querySelectorAll('.point').length, 0);
  const byMeta = (gd, m) => gd.data.filter((t) => t.meta === m);
  return {
    heatRows: byMeta(heat, 'deltas')[0].y.length,
    heatIds: byMeta(heat, 'deltas')[0].customdata.map((r) => r[0]),
    infeasibleIds: byMeta(heat, 'infeasible').flatMap((t) => t.customdata),
    rejectedIds: byMeta(heat, 'rejected').flatMap((t) => t.customdata),
    infeasibleDrawn: drawn(heat, 'infeasible'),
    timeIds: byMeta(time, 'variants').flatMap((t) => t.customdata),
    timeDrawn: drawn(time, 'variants'),
    tableIds: [...document.querySelectorAll('#variants tbody tr')].map((tr) => tr.id),
    commands: [...document.querySelectorAll('#variants tbody tr code')]
      .map((c) => c.textContent),
  };
}"""


def test_sweep_page_draws_offline_with_one_mark_per_variant(browser, swept,  # noqa: F811
                                                             tmp_path):
    out, rows = swept
    timed = [r for r in rows if r.name.startswith("Maneuver (debris-avoidance) at ")]
    infeasible = [r for r in rows if r.status == INFEASIBLE]
    rejected = [r for r in rows if r.status == REJECTED]
    assert infeasible and rejected and any(r.status == FEASIBLE for r in timed)
    p = OfflinePage(browser, out / "sweep.html")
    try:
        c = p.js(COUNTS)
        tiers = len(rows[0].tiers)
        assert c["heatRows"] == len(rows) and c["heatIds"] == [r.id for r in rows]
        assert sorted(set(c["infeasibleIds"])) == sorted(r.id for r in infeasible)
        assert len(c["infeasibleIds"]) == c["infeasibleDrawn"] == tiers * len(infeasible)
        assert sorted(set(c["rejectedIds"])) == sorted(r.id for r in rejected)
        # the time axis: exactly one drawn mark per timed variant
        assert sorted(c["timeIds"]) == sorted(r.id for r in timed)
        assert c["timeDrawn"] == len(timed)
        assert c["tableIds"] == [f"v-{r.id}" for r in rows]
        # a real click on a mark goes to its variant's row
        mark = p.page.locator("#timeline .cartesianlayer .trace .point").first
        p.page.locator("#timeline").scroll_into_view_if_needed()
        box = mark.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        p.page.mouse.move(x - 5, y - 5)
        p.page.mouse.move(x, y)  # plotly picks the point on hover, then reads it at the click
        p.page.wait_for_selector("#timeline .hoverlayer .hovertext", timeout=10_000)
        p.page.mouse.click(x, y)
        p.page.wait_for_function("location.hash.startsWith('#v-')", timeout=10_000)
        hashed = p.js("location.hash")[3:]
        assert hashed in {r.id for r in timed}
        assert p.js("(id) => document.getElementById(id).matches(':target')", f"v-{hashed}")
        heat = _shot(p, "#deltas", tmp_path / "sweep-heatmap.png")
        assert _pixels(heat, "#7f0000") > 0, "the infeasible crosses show"
        assert _pixels(heat, "#b2182b") > 0, "the worst deltas show red"
        time_axis = _shot(p, "#over-time", tmp_path / "sweep-time.png")
        for r in timed:  # each kind of mark present in the drawing, in its colour
            colour = {True: HOLDS, False: BREAKS, None: NEITHER}[r.plan_valid]
            assert _pixels(time_axis, colour) > 0, (r.name, colour)
        assert p.errors == [] and p.requests == []
        data = json.loads(p.page.locator(f"#{DATA_ID}").text_content())
        assert data["variants"] == len(rows) and data["timed"] == len(timed)
    finally:
        p.close()
    # the screenshots are kept where a person can look at them
    for f in tmp_path.glob("sweep-*.png"):
        (out / f.name).write_bytes(f.read_bytes())


def test_each_rows_command_reproduces_it(swept, capsys):
    """The page's command of a feasible insert, of the infeasible failure and of a rejected
    insert, run as whatif: the same verdict on the baseline plan and the same re-plan
    score, no plan, and bad input."""
    out, rows = swept
    html = (out / "sweep.html").read_text()
    from sacoplan.sweep.page import SweepFacts

    facts = SweepFacts("medium-1", str(INSTANCES / "medium-1"), None, (), (), True, "")
    feasible = next(r for r in rows if r.status == FEASIBLE and r.changes.startswith("--insert"))
    for r in (feasible, next(r for r in rows if r.status == INFEASIBLE),
              next(r for r in rows if r.status == REJECTED)):
        command = whatif_command(facts, r)
        assert command.replace("'", "&#x27;") in html
        argv = shlex.split(command)[1:]
        capsys.readouterr()
        code = main([*argv, "--json"])
        if r.status == REJECTED:
            assert code == 2
            continue
        data = json.loads(capsys.readouterr().out)
        assert data["given_plan"]["valid"] == r.plan_valid
        if r.status == FEASIBLE:
            assert tuple(data["score"]["new"]) == r.score
            assert code == (0 if r.plan_valid else 1)
        else:
            assert code == 1 and not data["feasible"]
    assert LEVELS[0] in html
