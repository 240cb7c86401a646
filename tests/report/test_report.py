"""The plan report without a browser: the figure JSON and tables the page embeds, checked
against the plan's own actions, the validator and the instance (docs/report.md)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from support import INSTANCES, load

from sacoplan.cli import main
from sacoplan.model.joints import JOINTS, bga_of, sarj_of
from sacoplan.model.vocabulary import SIDES
from sacoplan.plan.actions import Action, format_plan, parse_plan
from sacoplan.report import render_report
from sacoplan.report.angles import path, pieces
from sacoplan.report.axis import axis_time, plan_seconds
from sacoplan.report.contributions import tier_shares
from sacoplan.report.page import DATA_ID
from sacoplan.report.planview import plan_view
from sacoplan.report.rows import EVENTS_ROW, JOINT_ROWS
from sacoplan.report.tables import decode_cells, encode_cells
from sacoplan.rules.preferences import DEFAULT, read_preferences
from sacoplan.solve.solver import solve
from sacoplan.validate import validate_plan

_plans: dict[str, list[Action]] = {}


def plan(name: str) -> list[Action]:
    """The built-in plan of a bundled instance, as a plan file reads back."""
    if name not in _plans:
        _plans[name] = parse_plan(format_plan(solve(load(name), DEFAULT).actions))
    return _plans[name]


def uncoupled_plan(name: str) -> list[Action]:
    """The built-in plan without the coupled pass (``solve(..., couple=False)``): the default
    plan of the small instances is proven optimal and turns no joint; this one turns."""
    key = f"{name}/uncoupled"
    if key not in _plans:
        _plans[key] = parse_plan(format_plan(solve(load(name), DEFAULT, couple=False).actions))
    return _plans[key]


def broken_medium1() -> list[Action]:
    """medium-1's uncoupled plan with its SARJ turn before the docking deleted and one BGA turn
    moved into the undocking (e04, a no-turn event): FROM-ANGLE, NO-TURN-UNDOCKING and more.
    (The first BGA that turns: the solver carries joints by autotrack in Attitude Holds.)"""
    acts = uncoupled_plan("medium-1")
    sarj_turn = next(a for a in acts if a.name.startswith("turn") and a.joint == "sarj-stbd")
    e04 = next(a for a in acts if a.name == "segment" and a.args == ("e04",))
    bga_turn = next(a for a in acts if a.name.startswith("turn") and a.joint.startswith("bga"))
    moved = Action(e04.start + 600, bga_turn.name, bga_turn.args, bga_turn.duration)
    return [moved if a is bga_turn else a for a in acts if a is not sarj_turn]


def embedded(page: str) -> dict:
    m = re.search(rf'<script type="application/json" id="{DATA_ID}">(.*?)</script>', page,
                  re.S)
    assert m, "the page embeds its data block"
    return json.loads(m.group(1))


def row_names(fig: dict, ys: list[float]) -> list[str]:
    """The Gantt row each y lies on (a violation mark sits on its row's top edge)."""
    axis = fig["layout"]["yaxis"]
    name = dict(zip(axis["tickvals"], axis["ticktext"], strict=True))
    return [name[round(y)] for y in ys]


def trace(fig: dict, meta: str) -> dict:
    (t,) = [t for t in fig["data"] if t.get("meta") == meta]
    return t


def report_of(name: str, acts: list[Action]):
    inst = load(name)
    rep = validate_plan(inst, acts, DEFAULT)
    return inst, rep, render_report(inst, acts, rep, plan_name=f"{name} test plan")


def fixed_state_at(acts: list[Action], joint: str, t: int, initial) -> tuple[str, int]:
    """(mode, angle) of a joint at instant t, straight from the plan's actions: what the
    report must mark, worked out without the validator's simulation."""
    mode, angle = initial.mode, initial.angle
    for a in sorted((a for a in acts if a.joint == joint), key=lambda a: a.start):
        if a.name == "autotrack" and a.start <= t < a.end:
            return "autotrack", angle
        if a.end > t:
            break
        if a.name.startswith("turn") or a.name == "autotrack":
            mode, angle = "park", a.to_angle
        elif a.name in ("lock", "latch"):
            mode = "lock"
        else:
            mode = "park"
    return mode, angle


def test_gantt_has_one_row_per_joint_and_a_bar_per_event_at_the_plans_times() -> None:
    acts = plan("medium-1")
    inst, _, page = report_of("medium-1", acts)
    gantt = embedded(page)["figures"]["gantt"]
    rows = gantt["layout"]["yaxis"]["ticktext"]
    assert sorted(r for r in rows if r in JOINTS) == sorted(JOINTS)
    assert len(rows) == len(set(rows)) and rows[0] == EVENTS_ROW
    events = trace(gantt, "events")
    assert len(events["base"]) == len(inst.timeline.events)
    assert [t.split()[0] for t in events["text"]] == [e.id for e in inst.timeline.events]
    h0 = inst.horizon_start * 60
    segments = sorted((a for a in acts if a.name == "segment"), key=lambda a: a.start)
    assert [plan_seconds(h0, b) for b in events["base"]] == [a.start for a in segments]
    assert [x / 1000 for x in events["x"]] == [a.duration for a in segments]


def test_each_joint_row_covers_the_horizon_once() -> None:
    """A valid plan's rests and moves tile each joint's row from 0 to the horizon end."""
    inst, _, page = report_of("medium-1", plan("medium-1"))
    gantt = embedded(page)["figures"]["gantt"]
    h0 = inst.horizon_start * 60
    horizon = (inst.horizon_end - inst.horizon_start) * 60
    spans: dict[str, list[tuple[float, float]]] = {j: [] for j in JOINTS}
    for t in gantt["data"]:
        if t.get("meta") != "joint-bars":
            continue
        for row, base, x in zip(row_names(gantt, t["y"]), t["base"], t["x"], strict=True):
            start = plan_seconds(h0, base)
            spans[row].append((start, start + x / 1000))
    for joint, ss in spans.items():
        ss.sort()
        assert ss[0][0] == 0 and ss[-1][1] == horizon, joint
        for (_, end), (start, _) in zip(ss, ss[1:], strict=False):
            assert start == end, (joint, end, start)  # no gap, no overlap


def test_turn_bars_say_from_and_to_as_the_plan_does() -> None:
    acts = plan("medium-1")
    inst, _, page = report_of("medium-1", acts)
    gantt = embedded(page)["figures"]["gantt"]
    turns = trace(gantt, "turn-marks")
    want = sorted((a.joint, a.args[2]) for a in acts if a.name.startswith("turn"))
    got = sorted((y, re.search(r"→ (a\d{3})", h).group(1))
                 for y, h in zip(row_names(gantt, turns["y"]), turns["customdata"],
                                 strict=True))
    assert got == want


def test_a_broken_plan_marks_every_violation_at_its_joint_and_time() -> None:
    acts = broken_medium1()
    inst, rep, page = report_of("medium-1", acts)
    assert not rep.valid and {"NO-TURN-UNDOCKING", "FROM-ANGLE"} <= rep.rules()
    data = embedded(page)
    marks = trace(data["figures"]["gantt"], "violations")
    assert len(marks["x"]) == len(rep.violations) == data["violations"]
    h0 = inst.horizon_start * 60
    for v, x, y, hover in zip(rep.violations, marks["x"],
                              row_names(data["figures"]["gantt"], marks["y"]),
                              marks["customdata"], strict=True):
        assert plan_seconds(h0, x) == v.time_s
        assert y == (v.joint or EVENTS_ROW)
        assert v.rule in hover
    # the findings table: one row per violation, the validator's rule ids in its order
    rows = re.findall(r'<tr data-time-s="(\d+)"[^>]*>.*?<code>([A-Z-]+)</code>', page)
    assert [(int(t), r) for t, r in rows] == [(v.time_s, v.rule) for v in rep.violations]
    assert "INVALID: " in page
    # each finding is listed under the configuration it falls in, once
    listed = [f for c in data["tables"]["configurations"] for f in c["findings"]]
    assert sorted(listed) == sorted(f"#{k} {v.rule} {v.joint or '-'}"
                                    for k, v in enumerate(rep.violations, start=1))


def test_tables_carry_the_applicable_tables_exactly() -> None:
    inst, rep, page = report_of("medium-1", plan("medium-1"))
    tables = embedded(page)["tables"]
    assert len(tables["configurations"]) == len(inst.configurations)
    for cfg, entry in zip(inst.configurations, tables["configurations"], strict=True):
        for array, e in entry["arrays"].items():
            assert e["tables"] == {t: cfg.table(array, t).file for t in "PLSE"}
    for name, f in tables["files"].items():
        cells = decode_cells(f["cells"], f["rows"], f["cols"])
        assert np.array_equal(cells, inst.tables[name].cells), name
    used = {cfg.table(a, t).file for cfg in inst.configurations for a, t in cfg.tables}
    assert set(tables["files"]) == used


def test_packing_keeps_odd_widths() -> None:
    rng = np.random.default_rng(7)
    cells = rng.integers(0, 3, size=(5, 7), dtype=np.uint8)
    assert np.array_equal(decode_cells(encode_cells(cells), 5, 7), cells)


@pytest.mark.parametrize("name", ["medium-1", "medium-2"])
def test_planned_state_is_the_plans_state_at_each_configuration_start(name: str) -> None:
    acts = plan(name)
    inst, _, page = report_of(name, acts)
    checked = 0
    for cfg, entry in zip(inst.configurations, embedded(page)["tables"]["configurations"],
                          strict=True):
        for side, arrays in SIDES.items():
            for array in arrays:
                e = entry["arrays"][array]
                for key, joint in (("sarj", sarj_of(side)), ("bga", bga_of(array))):
                    mode, angle = fixed_state_at(acts, joint, cfg.start_s,
                                                 inst.initial_state[joint])
                    assert e[key]["joint"] == joint
                    assert e[key]["mode"] == mode, (cfg.index, joint)
                    if mode != "autotrack":
                        assert e[key]["angle"] == angle, (cfg.index, joint)
                        checked += 1
    assert checked > 50


def test_angle_path_wraps_at_360_without_a_stroke_across() -> None:
    # autotrack from 350° by 36° over 120 s: 350 + 36 t / 120 = 360 at t = 33.3 s
    ts, ys = path([(0, 120, 350.0, 36.0)])
    assert ys == [350.0, 360.0, None, 0.0, 26.0]
    assert ts[1] == ts[2] == ts[3] == pytest.approx(120 * 10 / 36)
    # a negative turn from 10° by 20° over 40 s crosses 0° at 20 s
    ts, ys = path([(0, 40, 10.0, -20.0)])
    assert ys == [10.0, 0.0, None, 360.0, 350.0] and ts[1] == pytest.approx(20)
    # a parked stretch is flat
    assert path([(0, 50, 90.0, 0.0)]) == ([0, 50], [90.0, 90.0])


def test_angle_panels_pass_through_the_judged_fixed_angles() -> None:
    inst = load("medium-1")
    acts = plan("medium-1")
    rep = validate_plan(inst, acts, DEFAULT)
    view = plan_view(inst, acts)
    for joint in JOINTS:
        ts, ys = path(pieces(view.timelines[joint], view.horizon_s))
        for jc in rep.configurations:
            s = jc.joints[joint]
            if s.mode == "autotrack":
                continue
            i = max(k for k, t in enumerate(ts) if t <= s.at_s and ys[k] is not None)
            assert ys[i] % 360 == s.angle % 360, (joint, jc.index)


def test_score_shares_add_up_to_every_tier(tmp_path) -> None:
    inst = load("medium-1")
    acts = plan("medium-1")
    prefs_file = tmp_path / "p.toml"
    prefs_file.write_text('order = [["yellow-power", "rank-sum"], "mode", "turn-distance"]\n'
                          "[weights]\nrank-sum = 3\n")
    for prefs in (DEFAULT, read_preferences(prefs_file)):
        rep = validate_plan(inst, acts, prefs)
        shares = tier_shares(plan_view(inst, acts), rep, prefs)
        assert [s.value for s in shares] == list(rep.score)
        for s in shares:
            assert s.total == s.value == sum(v for _, v in s.by_configuration), s.name
    rep = validate_plan(inst, acts, DEFAULT)
    turn_tier = next(s for s in tier_shares(plan_view(inst, acts), rep, DEFAULT)
                     if s.name == "turn-distance")
    want = {j: degrees_turned(acts, j) for j in JOINTS}
    assert dict(turn_tier.by_unit) == {j: d for j, d in want.items() if d}


def degrees_turned(acts: list[Action], joint: str) -> int:
    """Degrees a joint turns, read off the plan file's FROM and TO angles."""
    from sacoplan.rules.timing import distance

    return sum(distance(a.from_angle, a.to_angle, a.name == "turn-pos")
               for a in acts if a.joint == joint and a.name.startswith("turn"))


def test_report_cli_exit_codes_and_files(tmp_path, capsys) -> None:
    good = tmp_path / "good.pddl"
    good.write_text(format_plan(plan("medium-1")))
    bad = tmp_path / "bad.pddl"
    bad.write_text(format_plan(broken_medium1()))
    med = str(INSTANCES / "medium-1")
    assert main(["report", med, str(good), "-o", str(tmp_path / "good.html")]) == 0
    assert main(["report", med, str(bad), "-o", str(tmp_path / "bad.html"), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is False and out["bytes"] == (tmp_path / "bad.html").stat().st_size
    assert len(out["violations"]) == embedded((tmp_path / "bad.html").read_text())["violations"]
    unreadable = tmp_path / "unreadable.pddl"
    unreadable.write_text("0: (turn-pos sarj-port a000 a400) [10]\n")
    assert main(["report", med, str(unreadable), "-o", str(tmp_path / "x.html")]) == 2
    assert main(["report", str(tmp_path / "nowhere"), str(good), "-o",
                 str(tmp_path / "y.html")]) == 2
    assert not (tmp_path / "x.html").exists() and not (tmp_path / "y.html").exists()
    err = capsys.readouterr().err
    assert "line 1" in err and "nowhere" in err


def test_page_is_self_contained() -> None:
    _, _, page = report_of("easy-1", plan("easy-1"))
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=", page)
    assert page.count("<script") == 3  # plotly.js, the data, report.js
    assert "VALID: " in page


def test_solve_writes_the_report_unless_told_not_to(tmp_path, capsys) -> None:
    easy = str(INSTANCES / "easy-1")
    assert main(["solve", easy, "-o", str(tmp_path / "a"), "--quiet"]) == 0
    data = embedded((tmp_path / "a" / "report.html").read_text())
    assert data["valid"] is True and data["violations"] == 0
    assert main(["solve", easy, "-o", str(tmp_path / "b"), "--quiet", "--no-report"]) == 0
    assert not (tmp_path / "b" / "report.html").exists()
    assert "report.html" in capsys.readouterr().err


def test_hard1_report_of_an_unfinished_plan_stays_small() -> None:
    """hard-1 (189 configurations, 2,000+ applicable tables) with a plan of segments only:
    every table is embedded once, and the page stays a few megabytes."""
    inst = load("hard-1")
    h0 = inst.horizon_start * 60
    acts = [Action(s, "segment", (e.id,), t - s) for e, s, t in zip(
        inst.timeline.events,
        [c.start_s for c in _first_per_event(inst)],
        [c.start_s for c in _first_per_event(inst)][1:]
        + [(inst.horizon_end - inst.horizon_start) * 60], strict=True)]
    rep = validate_plan(inst, acts, DEFAULT)
    page = render_report(inst, acts, rep)
    data = embedded(page)
    used = {cfg.table(a, t).file for cfg in inst.configurations for a, t in cfg.tables}
    assert set(data["tables"]["files"]) == used and len(used) > 2000
    assert len(page.encode()) < 12_000_000, len(page)
    assert len(trace(data["figures"]["gantt"], "violations")["x"]) == len(rep.violations)
    assert axis_time(h0, 0).startswith("2024-06-18")  # day 170 -> %j = 170


def _first_per_event(inst):
    seen, out = set(), []
    for c in inst.configurations:
        if c.event.number not in seen:
            seen.add(c.event.number)
            out.append(c)
    return out


def test_rows_put_each_side_together() -> None:
    assert JOINT_ROWS[:5] == ("sarj-port", "bga-p1", "bga-p2", "bga-p3", "bga-p4")
    assert sorted(JOINT_ROWS) == sorted(JOINTS)
