"""The rule book (``rules/``) as the validator applies it: the colour and lock/latch rules of
RULINGS §3-4 reported whole (rule, joint, message) for every mode of an array, who is named,
the timing helpers of §5, and the preferences file of §6.

Hand-built tables (test_validate's ``coloured`` instance): e01 Attitude Hold 0-300 min,
e02 Water Dump 300-600 min, every joint parked at a000. Array P1: power red at (10, 20) and
shadowing red at (11, 20) everywhere; during the water dump loads red at (30, 40), yellow at
(30, 60) and (70, 80), environment red at (90, 100).
"""

from __future__ import annotations

import examples as tv  # the shared in-memory instances (tests/examples.py)
import numpy as np
import pytest
from examples import cells, lock, track, turn

from sacoplan.errors import InputError
from sacoplan.model.joints import A, K, P
from sacoplan.model.vocabulary import RED, YELLOW
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules import timing
from sacoplan.rules.colours import ArrayTables, array_options, colours, judge
from sacoplan.rules.preferences import (
    LEVELS,
    Preferences,
    array_colour_levels,
    read_preferences,
)
from sacoplan.validate import validate_plan

WD = "configuration 1 (e02 Water Dump (Lab))"


def _events(contingency: bool = False):
    return [tv.ev(1, "Attitude Hold", start=0, stop=300),
            tv.ev(2, "Water Dump", ("Lab",), start=300, stop=600, contingency=contingency)]


@pytest.fixture(scope="module")
def coloured():
    return tv._coloured(_events())


def found(inst, plan) -> list[tuple[str, str | None, int, str]]:
    return [(v.rule, v.joint, v.time_s, v.message) for v in validate_plan(inst, plan).violations]


def states(sarj: str, bga: str) -> str:
    return f" (sarj-port {sarj}, bga-p1 {bga})"


# ------------------------------------------------------------- both joints fixed: the cell

@pytest.mark.parametrize("kw,rule,joint,text,state", [
    (dict(alpha=10, beta=20), "COLOUR-POWER", "bga-p1", "power is red",
     states("parked at a010", "parked at a020")),
    (dict(alpha=11, beta=20), "COLOUR-SHADOW", "bga-p1", "shadowing is red",
     states("parked at a011", "parked at a020")),
    (dict(alpha=30, beta=40, lock_sarj=True, latch_bga=True), "COLOUR-LOADS", "bga-p1",
     "loads is red", states("locked at a030", "latched at a040")),
    (dict(alpha=50, beta=40), "LOADS-LOCK", "sarj-port",
     "SARJ must be locked (loads at cell 50,40: column has red=True, cell green, row has "
     "red=False)", states("parked at a050", "parked at a040")),
    (dict(alpha=30, beta=50), "LOADS-LATCH", "bga-p1", "BGA must be latched (loads row 30 has "
     "red)", states("parked at a030", "parked at a050")),
    (dict(alpha=30, beta=60, latch_bga=True), "LOADS-LOCK-LATCH", "sarj-port",
     "SARJ must be locked (loads at cell 30,60: column has red=False, cell yellow, row has "
     "red=True)", states("parked at a030", "latched at a060")),
])
def test_fixed_joints_read_the_cell(coloured, kw, rule, joint, text, state):
    assert found(coloured, tv.place(coloured, **kw)) == [
        (rule, joint, 18000, f"array P1 in {WD}: {text}{state}")]


# ------------------------------------------------------------ one joint or both autotracking

def test_bga_autotracking_sweeps_the_row(coloured):
    plan = tv.place(coloured, alpha=70, beta=0, track_bga=True)
    assert found(coloured, plan) == [
        ("AUTOTRACK-LOADS", "bga-p1", 18000, f"array P1 in {WD}: autotrack sweeps yellow loads "
         f"in row 70{states('parked at a070', 'autotracking')}")]
    plan = tv.place(coloured, alpha=90, beta=0, track_bga=True)
    assert found(coloured, plan) == [
        ("AUTOTRACK-ENV", "bga-p1", 18000, f"array P1 in {WD}: autotrack sweeps red environment "
         f"in row 90{states('parked at a090', 'autotracking')}")]


def test_sarj_autotracking_sweeps_the_column_and_is_named(coloured):
    # only the SARJ autotracks: the sweep rules name it; the colour rules name the BGA
    plan = [turn("bga-p1", 600, 0, 80), track("sarj-port", 18000, 0, 5400)]
    assert found(coloured, plan + tv.segments(coloured)) == [
        ("AUTOTRACK-LOADS", "sarj-port", 18000, f"array P1 in {WD}: autotrack sweeps yellow "
         f"loads in column 80{states('autotracking', 'parked at a080')}")]
    plan = [turn("bga-p1", 600, 0, 40), track("sarj-port", 18000, 0, 5400)]
    s = states("autotracking", "parked at a040")
    assert found(coloured, plan + tv.segments(coloured)) == [
        ("AUTOTRACK-LOADS", "sarj-port", 18000,
         f"array P1 in {WD}: autotrack sweeps red loads in column 40{s}"),
        ("COLOUR-LOADS", "bga-p1", 18000, f"array P1 in {WD}: loads is red{s}")]


def test_both_autotracking_sweep_the_whole_table(coloured):
    plan = [track("sarj-port", 18000, 0, 5400), track("bga-p1", 18000, 0, 5400)]
    s = states("autotracking", "autotracking")
    assert found(coloured, plan + tv.segments(coloured)) == [
        ("AUTOTRACK-ENV", "bga-p1", 18000,
         f"array P1 in {WD}: autotrack sweeps red environment in the whole table{s}"),
        ("AUTOTRACK-LOADS", "bga-p1", 18000,
         f"array P1 in {WD}: autotrack sweeps red loads in the whole table{s}"),
        ("COLOUR-LOADS", "bga-p1", 18000, f"array P1 in {WD}: loads is red{s}"),
        ("COLOUR-POWER", "bga-p1", 18000, f"array P1 in {WD}: power is red{s}"),
        ("COLOUR-SHADOW", "bga-p1", 18000, f"array P1 in {WD}: shadowing is red{s}"),
    ]


def test_contingency_allows_yellow_loads_not_red():
    inst = tv._coloured(_events(contingency=True))
    plan = tv.place(inst, alpha=30, beta=0, track_bga=True)
    s = states("parked at a030", "autotracking")
    assert found(inst, plan) == [
        ("AUTOTRACK-LOADS", "bga-p1", 18000, f"array P1 in {WD}: autotrack sweeps red loads in "
         f"row 30 (contingency allows yellow){s}"),
        ("COLOUR-LOADS", "bga-p1", 18000, f"array P1 in {WD}: loads is red{s}")]


def test_colours_by_mode():
    # RULINGS §3: fixed/fixed the cell, SARJ autotracking the column's worst, BGA
    # autotracking the row's worst, both the table's worst
    c = np.zeros((360, 360), dtype=np.uint8)
    c[5, 7] = YELLOW
    c[200, 300] = RED
    t = ReducedTable.from_cells(c)
    green = ReducedTable.from_cells(np.zeros((360, 360), dtype=np.uint8))
    tabs = ArrayTables(P=t, L=green, S=green, E=green)
    assert colours(tabs, P, 5, K, 7) == {"P": YELLOW, "L": 0, "S": 0, "E": 0}
    assert colours(tabs, A, 0, P, 7)["P"] == YELLOW
    assert colours(tabs, A, 0, P, 300)["P"] == RED
    assert colours(tabs, P, 200, A, 0)["P"] == RED
    assert colours(tabs, K, 5, A, 0)["P"] == YELLOW
    assert colours(tabs, A, 1, A, 1)["P"] == RED
    assert colours(tabs, P, 1, P, 1)["P"] == 0
    v, cols = judge(tabs, False, P, 200, P, 300)
    assert [(x.rule, x.text) for x in v] == [("COLOUR-POWER", "power is red")]
    assert cols == {"P": RED, "L": 0, "S": 0, "E": 0}


def test_memoised_judging_tells_apart_fixed_angles():
    # three configurations with the same four tables for P1 (power red at (10, 20)): the
    # state (a010, a020) reached in e03 is judged on its own, not as e01's (a000, a000)
    events = [tv.ev(1, "Attitude Hold", start=0, stop=300),
              tv.ev(2, "Water Dump", ("Lab",), start=300, stop=600),
              tv.ev(3, "Attitude Hold", start=600, stop=900)]
    inst = tv.make_instance(events, {("P1", "P", None): cells((10, 20, RED))},
                            {j: tv.JointState("park", 0) for j in tv.JOINTS})
    plan = [turn("sarj-port", 600, 0, 10), turn("bga-p1", 20000, 0, 20)] + tv.segments(inst)
    assert [(v.rule, v.joint, v.time_s) for v in validate_plan(inst, plan).violations] == [
        ("COLOUR-POWER", "bga-p1", 36000)]


def test_array_options_hand_worked():
    # the optimizer's form of RULINGS §3-4 on chosen cells: power red (1, 2); loads red (3, 4),
    # yellow (5, 6) and (3, 7); environment red (8, 9); shadowing red (10, 11)
    def table(*marks):
        return ReducedTable.from_cells(cells(*marks))

    tabs = ArrayTables(P=table((1, 2, RED)), L=table((3, 4, RED), (5, 6, YELLOW), (3, 7, YELLOW)),
                       S=table((10, 11, RED)), E=table((8, 9, RED)))
    o = array_options(tabs, contingency=False)
    # both fixed: the cell; P, L, S not red, E may be
    assert [bool(o.ff_legal[a, b]) for a, b in ((1, 2), (3, 4), (10, 11), (8, 9), (5, 6),
                                                 (0, 0))] == [False, False, False, True, True,
                                                              True]
    # lock where the loads column has red; lock and latch for a yellow cell in a red row
    assert [int(o.ff_need_sarj[a, b]) for a, b in ((0, 4), (3, 7), (5, 6), (0, 0))] == [K, K, P,
                                                                                      P]
    assert [int(o.ff_need_bga[a, b]) for a, b in ((3, 0), (3, 200), (5, 6), (0, 0))] == [K, K, P,
                                                                                       P]
    # SARJ autotracking over BGA column b: the column must be green in L, no red in P, S, E
    assert [bool(o.af_legal[b]) for b in (2, 4, 6, 9, 11, 0)] == [False] * 5 + [True]
    # BGA autotracking under SARJ row a
    assert [bool(o.fa_legal[a]) for a in (1, 3, 5, 8, 10, 0)] == [False] * 5 + [True]
    assert not o.aa_legal
    assert o.ff_colours[:, 3, 7].tolist() == [0, YELLOW, 0, 0]
    c = array_options(tabs, contingency=True)  # yellow loads and red environment allowed
    assert [bool(c.af_legal[b]) for b in (2, 4, 6, 9, 11, 0)] == [False, False, True, True,
                                                                   False, True]
    assert [bool(c.fa_legal[a]) for a in (1, 3, 5, 8, 10, 0)] == [False, False, True, True,
                                                                   False, True]
    green = table()
    soft = ArrayTables(P=green, L=table((5, 6, YELLOW)), S=green, E=table((8, 9, RED)))
    assert not array_options(soft, contingency=False).aa_legal
    assert array_options(soft, contingency=True).aa_legal


def test_colour_levels_and_rank():
    # RULINGS §6: rank = 1 + 12 P + 6 L + 3 S + E (green 0, yellow 1, red 2; only E red)
    assert array_colour_levels(0, 0, 0, 0) == {
        "yellow-power": 0, "yellow-loads": 0, "yellow-shadow": 0, "red-environment": 0,
        "yellow-environment": 0, "rank-sum": 1}
    assert array_colour_levels(1, 1, 1, 2) == {
        "yellow-power": 1, "yellow-loads": 1, "yellow-shadow": 1, "red-environment": 1,
        "yellow-environment": 0, "rank-sum": 24}
    assert array_colour_levels(0, 1, 0, 1)["rank-sum"] == 8
    assert array_colour_levels(0, 0, 1, 1)["yellow-environment"] == 1
    assert array_colour_levels(0, 0, 1, 1)["rank-sum"] == 5


# ------------------------------------------------------- which locks the loads rules require

def _three(first_kind: str, last_kind: str, loads: np.ndarray, start: dict):
    events = [tv.ev(1, first_kind, start=0, stop=300),
              tv.ev(2, "Attitude Hold", start=300, stop=600),
              tv.ev(3, last_kind, start=600, stop=900)]
    overrides = {("P1", "L", k): loads for k in {first_kind, last_kind} - {"Attitude Hold"}}
    parked = {j: tv.JointState("park", 0) for j in tv.JOINTS}
    return tv.make_instance(events, overrides, parked | start)


def mode_costs(inst, plan, joint):
    rep = validate_plan(inst, plan + tv.segments(inst))
    assert rep.valid, rep.text()
    return [c.joints[joint].mode_cost for c in rep.configurations]


def test_a_lock_required_first_then_kept_counts_as_park():
    # loads column 0 red in the water dump e01: the SARJ (bga-p1 at a000) must lock; it stays
    # locked through e02 (not required there) and unlocks during e02
    inst = _three("Water Dump", "Attitude Hold", cells((100, 0, RED)),
                  {"sarj-port": tv.JointState("lock", 0)})
    assert mode_costs(inst, [tv.unlock("sarj-port", 20000, 0)], "sarj-port") == [2, 1, 1]


def test_a_lock_kept_into_a_required_one_counts_as_park():
    inst = _three("Attitude Hold", "Water Dump", cells((100, 0, RED)), {})
    assert mode_costs(inst, [lock("sarj-port", 600, 0)], "sarj-port") == [1, 1, 2]


def test_a_latch_required_in_the_middle_is_the_only_one_that_costs():
    events = [tv.ev(1, "Attitude Hold", start=0, stop=300),
              tv.ev(2, "Water Dump", ("Lab",), start=300, stop=600),
              tv.ev(3, "Attitude Hold", start=600, stop=900)]
    loads = {("P1", "L", "Water Dump"): cells((0, 100, RED))}  # row 0 red: latch the BGA
    start = {j: tv.JointState("park", 0) for j in tv.JOINTS}
    inst = tv.make_instance(events, loads, start | {"bga-p1": tv.JointState("lock", 40)})
    assert mode_costs(inst, [], "bga-p1") == [1, 2, 1]
    # under an autotracking SARJ the BGA only needs to be fixed (docs/rules.md): its latch
    # is never required, so it costs Park throughout
    plan = [track("sarj-port", 0, 0, 54000)]
    inst = tv.make_instance(events, loads, start | {"bga-p1": tv.JointState("lock", 40),
                                                     "sarj-port": tv.JointState("autotrack", 0)})
    assert mode_costs(inst, plan, "bga-p1") == [1, 1, 1]


# ------------------------------------------------------------------------ timing (RULINGS §5)

def test_timing_helpers():
    assert timing.rate("sarj-port", 12) == 12 and timing.rate("bga-p1", 12) == 18
    assert timing.distance(10, 10, False) == 0 and timing.distance(10, 10, True) == 0
    assert timing.distance(0, 90, False) == 270 and timing.distance(0, 90, True) == 90
    assert timing.distance(350, 10, True) == 20 and timing.distance(10, 350, False) == 20
    assert timing.shortest(350, 10) == (20, True)
    assert timing.shortest(10, 350) == (20, False)
    assert timing.shortest(0, 180) == (180, True)  # a tie goes positive
    assert timing.shortest(0, 181) == (179, False)
    assert timing.turn_seconds(1, 18) == 4 and timing.turn_seconds(90, 10) == 540
    assert timing.autotrack_end_angle(0, 1, 30) == 1  # half a degree rounds up
    assert timing.autotrack_end_angle(359, 120, 10) == 19
    assert timing.LOCK_SECONDS == 1200 and timing.AUTOTRACK_MIN_SECONDS == 5400


# ------------------------------------------------------------------ preferences (RULINGS §6)

def _prefs(tmp_path, text: str):
    f = tmp_path / "prefs.toml"
    f.write_text(text, encoding="utf-8")
    return f, read_preferences(f)


def _error(tmp_path, text: str) -> tuple[str, InputError]:
    f = tmp_path / "prefs.toml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as exc:
        read_preferences(f)
    return str(f), exc.value


ALL = ", ".join(LEVELS)


@pytest.mark.parametrize("text,message", [
    ("[weights]\nbogus = 1\n", f"unknown level 'bogus' in [weights] (levels: {ALL})"),
    ("[weights]\nmode = -1\n", "weight of 'mode' must be an integer 0-1000000"),
    # the file's schema (parse/toml_schema.py) names the key and the type it expected
    ('[weights]\nmode = "x"\n', "key 'weights.mode': expected an integer, got a string 'x'"),
    ('order = ["mode", "bogus"]\n', f"unknown level 'bogus' in order entry 2 (levels: {ALL})"),
    ('order = [["mode", "bogus"]]\n', f"unknown level 'bogus' in order entry 1 (levels: {ALL})"),
    ('order = ["mode", ["lock-cycles", "mode"]]\n', "level 'mode' appears twice in order"),
])
def test_preferences_file_errors_name_the_file(tmp_path, text, message):
    path, exc = _error(tmp_path, text)
    assert exc.file == path
    assert str(exc) == f"{path}: {message}"


def test_preferences_file_not_found_or_not_toml(tmp_path):
    missing = tmp_path / "none.toml"
    with pytest.raises(InputError) as exc:
        read_preferences(missing)
    assert exc.value.file == str(missing) and str(exc.value) == f"{missing}: file not found"
    path, err = _error(tmp_path, "order = [\n")
    assert err.file == path and str(err).startswith(f"{path}: not valid TOML (")


def test_preferences_weights_alone_keep_the_default_order(tmp_path):
    _, prefs = _prefs(tmp_path, "[weights]\nmode = 3\nlock-cycles = 0\n")
    names = prefs.tier_names()
    assert len(names) == len(LEVELS)
    assert names[LEVELS.index("mode")] == "3·mode"
    assert names[LEVELS.index("lock-cycles")] == "0·lock-cycles"
    assert prefs.score({"mode": 2, "lock-cycles": 5})[LEVELS.index("mode")] == 6
    assert prefs.weights("mode") == [3 if n == "mode" else 0 for n in LEVELS]


def test_preferences_tiers_sum_their_levels(tmp_path):
    _, prefs = _prefs(tmp_path, 'order = [["mode", "lock-cycles"], "turn-distance"]\n'
                                "[weights]\nlock-cycles = 10\n")
    assert prefs.tier_names() == ["mode + 10·lock-cycles", "turn-distance"]
    assert prefs.weights("lock-cycles") == [10, 0]
    assert prefs.weights("rank-sum") == [0, 0]
    assert prefs.score({"mode": 4, "lock-cycles": 2, "turn-distance": 7}) == (24, 7)
    assert prefs.score({}) == (0, 0)
    assert Preferences().score({"mode": 1})[LEVELS.index("mode")] == 1
