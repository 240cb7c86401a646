"""Validator: the SEGMENTS rule (RULINGS §8), each way a plan's segments can be wrong, as
complete records; and what stands in when they are too broken to place the events.

The base instance of test_validate (times in minutes from 170/06:00): fixed e01 AH 0-240,
e02 Docking 240-270, e03 AH 270-480, e04 Undocking 480-510; e05 Water Dump pinned at 510;
flexible e06 Maneuver (511-600) and e07 AH (512-640); fixed e08 Reboost 660-690, e09 Prop
Purge 690-900, e10 AH 900-1080. The plan is all-autotrack: lines 1-10 the autotracks, lines
11-20 the segments e01 ... e10.
"""

from __future__ import annotations

import dataclasses

import examples as tv  # the shared in-memory instances (tests/examples.py)
import numpy as np
import pytest

from sacoplan.instance import Instance
from sacoplan.model.configurations import build_configurations, resolve_tables
from sacoplan.model.headers import HeaderRow
from sacoplan.model.joints import JOINTS, JointState
from sacoplan.model.timeline import ThrusterRow, Timeline
from sacoplan.model.vocabulary import ARRAYS, RED, TABLE_TYPES, EventName
from sacoplan.model.windows import scheduled
from sacoplan.plan.actions import Action
from sacoplan.reduce.tables import ReducedTable
from sacoplan.validate import validate_plan
from sacoplan.validate.segments import place_events

NOMINAL = [0, 14400, 16200, 28800, 30600, 36000, 38400, 39600, 41400, 54000]
HORIZON = 64800


@pytest.fixture(scope="module")
def base():
    return tv.make_instance(tv.EVENTS)


def plan_with(inst, starts=None, ends=None, extra=(), first=()) -> list[Action]:
    """All-autotrack with segments at ``starts`` (ends: the next start, or ``ends``)."""
    tracks = [a for a in tv.all_autotrack(inst) if a.name != "segment"]
    segs = tv.segments(inst, starts)
    if ends is not None:
        segs = [dataclasses.replace(s, duration=e - s.start) for s, e in zip(segs, ends,
                                                                             strict=True)]
    plan = list(first) + tracks + segs + list(extra)
    return [dataclasses.replace(a, line=i) for i, a in enumerate(plan, start=1)]


def records(inst, plan):
    rep = validate_plan(inst, plan)
    return [(v.rule, v.joint, v.time_s, v.line, v.message) for v in rep.violations], rep


def config_starts(rep) -> list[int]:
    return [c.start_s for c in rep.configurations]


def test_nominal_segments_place_the_events(base):
    recs, rep = records(base, plan_with(base))
    assert recs == [] and config_starts(rep) == NOMINAL
    placement = place_events(base, plan_with(base), [])
    assert placement.from_plan and placement.starts == NOMINAL
    assert placement.ends == NOMINAL[1:] + [HORIZON]


def test_unknown_event(base):
    # listed first: the segments after it are still read
    bad = Action(0, "segment", ("e11",), 60)
    recs, rep = records(base, plan_with(base, first=[bad]))
    assert recs == [("SEGMENTS", None, 0, 1,
                     "segment e11: no such event (the timeline has e01 ... e10)")]
    assert config_starts(rep) == NOMINAL


def test_missing_event_lets_the_nominal_times_stand_in(base):
    plan = [a for a in plan_with(base) if a.args != ("e03",)]
    recs, rep = records(base, plan)
    assert recs == [("SEGMENTS", None, 16200, 0,
                     "event e03 (Attitude Hold) has no segment: every event appears exactly "
                     "once")]
    placement = place_events(base, plan, [])
    assert not placement.from_plan and placement.starts == NOMINAL
    assert placement.ends == NOMINAL[1:] + [HORIZON]
    assert [c.start_s for c in placement.configurations] == NOMINAL


def test_event_twice(base):
    plan = plan_with(base, extra=[Action(0, "segment", ("e03",), 60)])
    recs, _ = records(base, plan)
    assert recs == [("SEGMENTS", None, 0, 21,
                     "event e03 (Attitude Hold) has 2 segments (lines 13, 21)")]
    assert not place_events(base, plan, []).from_plan


def test_first_event_not_at_zero(base):
    starts = [60] + NOMINAL[1:]
    recs, rep = records(base, plan_with(base, starts))
    assert recs == [
        ("SEGMENTS", None, 60, 11,
         "event e01 (Attitude Hold) starts at 60 s: the first event starts the horizon (0)"),
        ("SEGMENTS", None, 60, 11,
         "event e01 (Attitude Hold) is fixed at 170/06:00:00 (0 s), the plan starts it at 60 s"),
    ]
    assert config_starts(rep) == NOMINAL  # not placeable: the nominal times stand in
    assert not place_events(base, plan_with(base, starts), []).from_plan


def test_gap_and_overlap(base):
    ends = NOMINAL[1:] + [HORIZON]
    gap = list(ends)
    gap[0] = 14000  # e01 ends early; e02 still starts at 14400
    recs, rep = records(base, plan_with(base, ends=gap))
    assert recs == [
        ("SEGMENTS", None, 14000, 11,
         "event e01 (Attitude Hold) is fixed to stop at 170/10:00:00 (14400 s), the plan ends "
         "it at 14000 s"),
        ("SEGMENTS", None, 14400, 12,
         "gap: event e02 (Docking (Soyuz, SM)) starts at 14400 s but e01 ends at 14000 s "
         "(segments tile the horizon in timeline order)")]
    assert config_starts(rep) == NOMINAL  # the starts are the plan's, and nominal
    over = list(ends)
    over[2] = 29200  # e03 runs 400 s into e04
    recs, _ = records(base, plan_with(base, ends=over))
    assert recs == [
        ("SEGMENTS", None, 28800, 14,
         "overlap: event e04 (Undocking (Progress)) starts at 28800 s but e03 ends at 29200 s "
         "(segments tile the horizon in timeline order)"),
        ("SEGMENTS", None, 29200, 13,
         "event e03 (Attitude Hold) is fixed to stop at 170/14:00:00 (28800 s), the plan ends "
         "it at 29200 s")]


def test_shortest_event(base):
    starts = list(NOMINAL)
    starts[6] = 36030  # e06 at 36000 lasts 30 s
    recs, _ = records(base, plan_with(base, starts))
    assert recs == [("SEGMENTS", None, 36000, 16,
                     "event e06 (Maneuver (attitude)) lasts 30 s, at least 60 s")]
    starts[6] = 36060  # 60 s is enough
    assert records(base, plan_with(base, starts))[0] == []


def test_fixed_start(base):
    starts = list(NOMINAL)
    starts[7] = 39000
    recs, _ = records(base, plan_with(base, starts, ends=starts[1:] + [HORIZON]))
    assert recs == [("SEGMENTS", None, 39000, 18,
                     "event e08 (Reboost) is fixed at 170/17:00:00 (39600 s), the plan starts "
                     "it at 39000 s")]


def test_flexible_window(base):
    late = list(NOMINAL)
    late[5] = 36060  # e06 latest start 600 min = 36000 s
    recs, rep = records(base, plan_with(base, late))
    assert recs == [("SEGMENTS", None, 36060, 16,
                     "event e06 (Maneuver (attitude)) must start by 170/16:00:00 (36000 s), the "
                     "plan starts it at 36060 s")]
    assert config_starts(rep) == late  # placed where the plan says, though late
    early = list(NOMINAL)
    early[5], early[6] = 30660, 30690  # e07 cannot start before 512 min = 30720 s
    recs, _ = records(base, plan_with(base, early))
    assert recs == [
        ("SEGMENTS", None, 30660, 16, "event e06 (Maneuver (attitude)) lasts 30 s, at least 60 s"),
        ("SEGMENTS", None, 30690, 17,
         "event e07 (Attitude Hold) cannot start before 170/14:32:00 (30720 s), the plan starts "
         "it at 30690 s")]


def test_last_segment_must_reach_the_horizon_end(base):
    ends = NOMINAL[1:] + [64000]
    recs, _ = records(base, plan_with(base, ends=ends))
    assert recs == [
        ("SEGMENTS", None, 64000, 20,
         "event e10 (Attitude Hold) is fixed to stop at 171/00:00:00 (64800 s), the plan ends "
         "it at 64000 s"),
        ("SEGMENTS", None, 64000, 20, "the last segment ends at 64000 s, the horizon at 64800 s")]


def test_events_out_of_order_let_the_nominal_times_stand_in(base):
    starts = list(NOMINAL)
    starts[6] = 36000  # e06 and e07 both at 36000 s: e06 lasts 0 s
    recs, rep = records(base, plan_with(base, starts))
    assert recs == [("SEGMENTS", None, 36000, 16,
                     "event e06 (Maneuver (attitude)) lasts 0 s, at least 60 s")]
    assert config_starts(rep) == NOMINAL
    placement = place_events(base, plan_with(base, starts), [])
    assert not placement.from_plan and placement.ends == NOMINAL[1:] + [HORIZON]


def test_last_event_at_the_horizon_end(base):
    starts = NOMINAL[:-1] + [HORIZON]
    recs, rep = records(base, plan_with(base, starts))
    assert ("SEGMENTS", None, HORIZON, 20,
            "the last event starts at or after the horizon end") in recs
    assert config_starts(rep) == NOMINAL


# -------------------------------------------------- tables that the plan's times leave open

def _thruster_instance() -> Instance:
    """e01 AH 0-100 min, e02 Water Dump pinned at 100, e03 Maneuver flexible (latest 300),
    e04 AH 400-600; the roll thruster changes from ISS-SM to ISS-CMG at 200 min.

    Arrays P1 and P2 have power tables for the maneuver only under ISS-CMG (nominally the
    maneuver starts at 300, after the change). Under ISS-SM, P1 has none and P2 two equally
    specific ones. P3's power table is red at (0, 0) for the maneuver.
    """
    events = [tv.ev(1, "Attitude Hold", start=0, stop=100),
              tv.ev(2, "Water Dump", ("Lab",), latest=100),
              tv.ev(3, "Maneuver", ("attitude",), latest=300),
              tv.ev(4, "Attitude Hold", start=400, stop=600)]
    thrusters = [ThrusterRow(1, "R", tv.H0, tv.H0 + 200, "ISS-SM"),
                 ThrusterRow(2, "R", tv.H0 + 200, None, "ISS-CMG"),
                 ThrusterRow(3, "P", tv.H0, None, "ISS-SM"),
                 ThrusterRow(4, "Y", tv.H0, None, "ISS-SM")]
    timeline = Timeline(events=events, thrusters=thrusters)
    timeline = scheduled(timeline)
    red = np.zeros((360, 360), dtype=np.uint8)
    red[0, 0] = RED
    tables = {"green.png": ReducedTable.from_cells(np.zeros((360, 360), dtype=np.uint8)),
              "red.png": ReducedTable.from_cells(red)}
    man = EventName("Maneuver", None)
    rows = []
    for a in ARRAYS:
        for t in TABLE_TYPES:
            if a in ("P1", "P2") and t == "P":
                for kind in ("Attitude Hold", "Water Dump"):
                    rows.append(dict(array=a, type=t, file="green.png",
                                     event=EventName(kind, None)))
                rows.append(dict(array=a, type=t, file="green.png", event=man,
                                 roll_thruster="ISS-CMG"))
                if a == "P2":
                    rows.append(dict(array=a, type=t, file="green.png", event=man,
                                     roll_thruster="ISS-SM"))
                    rows.append(dict(array=a, type=t, file="red.png", event=man,
                                     roll_thruster="ISS-SM"))
            elif a == "P3" and t == "P":
                rows.append(dict(array=a, type=t, file="green.png"))
                rows.append(dict(array=a, type=t, file="red.png", event=man))
            else:
                rows.append(dict(array=a, type=t, file="green.png"))
    headers = [HeaderRow(i + 2, **r) for i, r in enumerate(rows)]
    configs, unresolved = resolve_tables(build_configurations(timeline), headers)
    assert not unresolved
    parked = {j: JointState("park", 0) for j in JOINTS}
    return Instance(path=tv.Path("memory"), timeline=timeline, headers=headers,
                    configurations=configs, tables=tables, initial_state=parked)


def test_tables_left_open_by_the_plans_times():
    inst = _thruster_instance()
    nominal = [0, 6000, 18000, 24000]
    base = tv.segments(inst, nominal)
    rows = {h.array: [] for h in inst.headers}
    for h in inst.headers:
        if h.type == "P" and h.event is not None and h.event.kind == "Maneuver":
            rows[h.array].append(h.row)
    # nominally: P3 is red in the maneuver's configuration (18000-24000 s), nothing else
    rep = validate_plan(inst, base)
    assert [(v.rule, v.joint, v.time_s) for v in rep.violations] == [
        ("COLOUR-POWER", "bga-p3", 18000)]
    # the maneuver moved to 9000 s: from 9000 to 12000 s the roll thruster is ISS-SM
    moved = tv.segments(inst, [0, 6000, 9000, 24000])
    rep = validate_plan(inst, moved)
    got = [(v.rule, v.joint, v.time_s, v.message) for v in rep.violations]
    sm_rows = ", ".join(str(r) for r in rows["P2"][1:])
    p1_rows = ", ".join(str(h.row) for h in inst.headers
                        if h.array == "P1" and h.type == "P")
    assert got == [
        ("COLOUR-POWER", "bga-p3", 9000,
         "array P3 in configuration 2 (e03 Maneuver (attitude)): power is red (sarj-port "
         "parked at a000, bga-p3 parked at a000)"),
        ("SEGMENTS", None, 9000,
         f"at the times this plan places the events, array P1 has no P table (configuration 2, "
         f"header rows {p1_rows})"),
        ("SEGMENTS", None, 9000,
         f"at the times this plan places the events, array P2 has an ambiguous P table "
         f"(configuration 2, header rows {sm_rows})"),
        ("COLOUR-POWER", "bga-p3", 12000,
         "array P3 in configuration 3 (e03 Maneuver (attitude)): power is red (sarj-port "
         "parked at a000, bga-p3 parked at a000)"),
    ]
    placement = place_events(inst, moved, [])
    assert placement.unresolved == {(2, "P1"), (2, "P2")}
