"""The per-configuration optimizer against an independent brute force, and hand-worked cases.

The brute force below re-reads RULINGS §3–4 and §6 from their text (it does not call the rule
book's ``array_options``) and enumerates every side state explicitly on tiny tables.
"""

from __future__ import annotations

import heapq
import itertools
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from sacoplan.errors import InputError, PlanningError
from sacoplan.optimize import (
    INF,
    InfeasibleConfiguration,
    KeyCodec,
    optimize_configuration,
    optimize_side,
    state_index,
)
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules.colours import ArrayTables, judge
from sacoplan.rules.preferences import DEFAULT, LEVELS, Preferences

G, Y, R = 0, 1, 2
AUTO, PARK, LOCK = 0, 1, 2

# --- independent re-implementation of RULINGS §3, §4 and §6 -------------------------------


def read_colour(tab: np.ndarray, sarj: tuple, bga: tuple) -> int:
    """§3: fixed/fixed the cell; SARJ autotracking the column; BGA autotracking the row;
    both the whole table (worst = max, red > yellow > green)."""
    (sm, a), (bm, b) = sarj, bga
    if sm == AUTO and bm == AUTO:
        return int(tab.max())
    if sm == AUTO:
        return int(tab[:, b].max())
    if bm == AUTO:
        return int(tab[a, :].max())
    return int(tab[a, b])


def array_state(tabs: dict, contingency: bool, sarj: tuple, bga: tuple):
    """§4 for one array: None if illegal, else its (P, L, S, E) colours."""
    c = {t: read_colour(tabs[t], sarj, bga) for t in "PLSE"}
    if R in (c["P"], c["L"], c["S"]):
        return None
    L, E = tabs["L"], tabs["E"]
    (sm, a), (bm, b) = sarj, bga
    if sm == AUTO or bm == AUTO:
        if sm == AUTO and bm == AUTO:
            swept_l, swept_e = L, E
        elif sm == AUTO:
            swept_l, swept_e = L[:, b], E[:, b]
        else:
            swept_l, swept_e = L[a, :], E[a, :]
        if contingency:
            if (swept_l == R).any():
                return None
        else:
            if (swept_l != G).any() or (swept_e == R).any():
                return None
        # the other (fixed) joint only needs to be fixed: Park suffices
    else:
        col_red = bool((L[:, b] == R).any())
        row_red = bool((L[a, :] == R).any())
        if (col_red or (L[a, b] == Y and row_red)) and sm != LOCK:
            return None
        if row_red and bm != LOCK:
            return None
    return (c["P"], c["L"], c["S"], c["E"])


def colour_levels(p: int, l: int, s: int, e: int) -> dict[str, int]:  # noqa: E741
    """§6.1: fewer yellow P, L, S, red E, yellow E, then the rank 1 + 12P + 6L + 3S + E."""
    return {"yellow-power": int(p == Y), "yellow-loads": int(l == Y),
            "yellow-shadow": int(s == Y), "red-environment": int(e == R),
            "yellow-environment": int(e == Y), "rank-sum": 1 + 12 * p + 6 * l + 3 * s + e}


def states(n: int, literal: bool = False) -> list[tuple]:
    """Every distinct joint state (autotrack has no angle); ``literal``: every mode × angle,
    autotrack at each angle too (3n states, the same optimum, each state n-fold)."""
    if literal:
        return [(m, a) for m in (AUTO, PARK, LOCK) for a in range(n)]
    return [(AUTO, None)] + [(m, a) for m in (PARK, LOCK) for a in range(n)]


def add(a: tuple, b: tuple) -> tuple:
    return tuple(x + y for x, y in zip(a, b, strict=True))


def brute_force(side: list[dict], contingency: bool, prefs: Preferences, keep: int = 0,
                literal: bool = False):
    """Enumerate every (SARJ state, 4 BGA states); the tier vector of each legal one.

    Returns (best score or None, best score per SARJ state, the ``keep`` smallest scores).
    A tier is a weighted sum of levels, so a state's score is the sum of its joints' and
    arrays' scores (prefs.score of each part's levels).
    """
    n = side[0]["P"].shape[0]
    per_sarj = {}
    smallest: list = []
    for sarj in states(n, literal):
        options = []
        for tabs in side:
            opts = []
            for bga in states(n, literal):
                c = array_state(tabs, contingency, sarj, bga)
                if c is not None:
                    lv = colour_levels(*c)
                    lv["mode"] = bga[0]
                    opts.append(prefs.score(lv))
            options.append(opts)
        base = prefs.score({"mode": sarj[0]})
        best = None
        for combo in itertools.product(*options):
            total = base
            for sc in combo:
                total = add(total, sc)
            if best is None or total < best:
                best = total
            if keep:
                if len(smallest) < keep:
                    heapq.heappush(smallest, tuple(-x for x in total))
                else:
                    heapq.heappushpop(smallest, tuple(-x for x in total))
        per_sarj[(sarj[0], None) if sarj[0] == AUTO else sarj] = best
    found = [v for v in per_sarj.values() if v is not None]
    return (min(found) if found else None, per_sarj,
            sorted(tuple(-x for x in s) for s in smallest))


# --- helpers ------------------------------------------------------------------------------


def to_tables(side: list[dict]) -> list[ArrayTables]:
    return [ArrayTables(*(ReducedTable.from_cells(np.asarray(t[x], dtype=np.uint8))
                          for x in "PLSE")) for t in side]


def green_side(n: int) -> list[dict]:
    return [{t: np.zeros((n, n), np.uint8) for t in "PLSE"} for _ in range(4)]


MODE_FIRST = Preferences(tiers=((("mode", 1),),) + tuple(((n, 1),) for n in LEVELS
                                                      if n != "mode"))
MERGED = Preferences(tiers=((("yellow-power", 3), ("yellow-loads", 2), ("mode", 1)),
                            (("rank-sum", 2), ("red-environment", 5)),
                            (("yellow-shadow", 1),), (("turn-distance", 1),)))
PREFS = [DEFAULT, MODE_FIRST, MERGED]


@st.composite
def sides(draw, n_min: int = 3, n_max: int = 3):
    n = draw(st.integers(n_min, n_max))
    # mostly green so that feasible sides are common, but every colour occurs
    mix = draw(st.sampled_from([(G, G, G, G, Y, Y, R), (G, G, Y, R), (G,) * 8 + (Y, R)]))
    colour = st.sampled_from(mix)
    side = []
    for _ in range(4):
        tabs = {}
        for t in "PLSE":
            cells = draw(st.lists(colour, min_size=n * n, max_size=n * n))
            tabs[t] = np.array(cells, dtype=np.uint8).reshape(n, n)
        side.append(tabs)
    return side


def check_against_brute_force(side, contingency: bool, prefs: Preferences) -> bool:
    """All the optimizer's answers against the brute force; returns feasibility."""
    n = side[0]["P"].shape[0]
    k = 6
    best, per_sarj, smallest = brute_force(side, contingency, prefs, keep=k)
    tables = to_tables(side)
    opt = optimize_side(tables, contingency, prefs)
    assert opt.feasible == (best is not None)
    # per-SARJ-state keys agree with the brute force with that SARJ state imposed
    for sarj, b in per_sarj.items():
        key = int(opt.side_keys[state_index(sarj[0], sarj[1], n)])
        if b is None:
            assert key >= INF
        else:
            assert opt.codec.decode(key) == b
    if best is None:
        with pytest.raises(PlanningError):
            opt.choose()
        assert opt.infeasible is not None and opt.infeasible.message()
        return False
    assert opt.codec.decode(opt.key) == best
    current = [1, 0, n - 1, None, 2]
    for choice in (opt.best, opt.choose(current)):
        assert choice.score == best
        assert choice.key == opt.key
        sm, a = choice.sarj
        for t, (bm, b), tabs in zip(tables, choice.bgas, side, strict=True):
            violations, _ = judge(t, contingency, sm, a or 0, bm, b or 0)
            assert violations == []
            assert array_state(tabs, contingency, choice.sarj, (bm, b)) is not None
    alternatives = opt.k_best(k, current)
    assert [c.score for c in alternatives] == smallest
    seen = {(c.sarj, c.bgas) for c in alternatives}
    assert len(seen) == len(alternatives)
    order = [(c.key, c.distance) for c in alternatives]
    assert order == sorted(order)
    # bga_keys: each option's key is its array's own score under that SARJ state
    for sarj in ((AUTO, None), (PARK, n - 1), (LOCK, 0)):
        for i in range(4):
            keys = opt.bga_keys(sarj[0], sarj[1], i)
            for bga in states(n):
                key = keys.autotrack if bga[0] == AUTO else int(keys.get(bga[0])[bga[1]])
                c = array_state(side[i], contingency, sarj, bga)
                if c is None:
                    assert key >= INF
                else:
                    lv = colour_levels(*c)
                    lv["mode"] = bga[0]
                    assert opt.codec.decode(key) == prefs.score(lv)
    return True


FAST = settings(max_examples=120, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FAST
@given(side=sides(), contingency=st.booleans(), prefs=st.sampled_from(PREFS))
def test_brute_force_n3(side, contingency, prefs):
    event("feasible" if check_against_brute_force(side, contingency, prefs) else "infeasible")


@settings(max_examples=15, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(side=sides(4, 5), contingency=st.booleans(), prefs=st.sampled_from(PREFS))
def test_brute_force_n4_n5(side, contingency, prefs):
    event("feasible" if check_against_brute_force(side, contingency, prefs) else "infeasible")


@settings(max_examples=10, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(side=sides(), contingency=st.booleans())
def test_brute_force_literal_n3(side, contingency):
    """Every SARJ mode × angle and BGA mode × angle, n^5·3^5 states, autotrack angles too."""
    best, per_sarj, _ = brute_force(side, contingency, DEFAULT, literal=True)
    opt = optimize_side(to_tables(side), contingency, DEFAULT)
    assert opt.feasible == (best is not None)
    if best is not None:
        assert opt.score == best
    for (m, a), b in per_sarj.items():
        key = int(opt.side_keys[state_index(m, a, 3)])
        assert (key >= INF) if b is None else (opt.codec.decode(key) == b)


# --- hand-worked cases --------------------------------------------------------------------


def test_all_green_autotracks_everything():
    opt = optimize_side(to_tables(green_side(4)), False, DEFAULT)
    best = opt.best
    assert best.sarj == (AUTO, None)
    assert best.bgas == ((AUTO, None),) * 4
    assert best.levels["rank-sum"] == 4 and best.levels["mode"] == 0
    assert best.score == (0, 0, 0, 0, 0, 4, 0, 0, 0, 0)
    assert opt.sarj_keys.autotrack == opt.key


def test_red_loads_column_forces_lock():
    n = 4
    side = green_side(n)
    side[0]["P"][:, :] = R
    side[0]["P"][:, 2] = G  # the array can only live with its BGA at column 2...
    side[0]["L"][0, 2] = R  # ...whose loads column has red: a fixed SARJ must lock
    opt = optimize_side(to_tables(side), False, DEFAULT)
    for alpha in range(n):
        assert opt.bga_keys(PARK, alpha, 0).park[2] >= INF
        assert opt.bga_keys(PARK, alpha, 0).lock[2] >= INF
    assert (opt.sarj_keys.park >= INF).all() and opt.sarj_keys.autotrack >= INF
    best = opt.best
    assert best.sarj == (LOCK, 1)  # row 0 has red: the BGA would have to latch there
    assert best.bgas == ((PARK, 2),) + ((AUTO, None),) * 3
    assert best.levels["mode"] == 3
    assert opt.choose([3, 0, 0, 0, 0]).sarj == (LOCK, 3)  # the tie nearest the current angle


def test_yellow_loads_cell_in_red_row_forces_lock_and_latch():
    n = 3
    side = green_side(n)
    side[1]["P"][:, :] = R
    side[1]["P"][1, 2] = G
    side[1]["L"][1, 0] = R
    side[1]["L"][1, 2] = Y
    best = optimize_side(to_tables(side), False, DEFAULT).best
    assert best.sarj == (LOCK, 1)
    assert best.bgas[1] == (LOCK, 2)
    assert best.levels["mode"] == 4 and best.levels["yellow-loads"] == 1


def test_contingency_relaxes_autotrack_rules():
    n = 3
    side = green_side(n)
    for tabs in side:
        tabs["L"][0, 0] = Y
        tabs["E"][2, 2] = R
    nominal = optimize_side(to_tables(side), False, MODE_FIRST)
    contingency = optimize_side(to_tables(side), True, MODE_FIRST)
    for i in range(4):
        assert nominal.bga_keys(AUTO, None, i).autotrack >= INF
        assert contingency.bga_keys(AUTO, None, i).autotrack < INF
    assert nominal.best.levels["mode"] > 0
    best = contingency.best  # sweeping yellow loads and red environment is allowed now
    assert best.sarj == (AUTO, None) and best.levels["mode"] == 0
    assert best.levels["yellow-loads"] == 4 and best.levels["red-environment"] == 4
    # by default colour outranks mode: the fixed states that read green still win
    assert optimize_side(to_tables(side), True, DEFAULT).best.levels["yellow-loads"] == 0


def test_reordered_preferences_trade_colour_for_mode():
    n = 3
    side = green_side(n)
    side[0]["P"][:, :] = Y
    side[0]["P"][0, 0] = G
    default = optimize_side(to_tables(side), False, DEFAULT).best
    assert default.levels["yellow-power"] == 0
    assert default.sarj[0] != AUTO and default.bgas[0] == (PARK, 0)
    mode_first = optimize_side(to_tables(side), False, MODE_FIRST).best
    assert mode_first.levels["mode"] == 0 and mode_first.levels["yellow-power"] == 1


def test_k_best_distinct_and_ordered():
    side = green_side(5)
    side[2]["S"][3, :] = Y
    opt = optimize_side(to_tables(side), False, DEFAULT)
    alts = opt.k_best(40, [2, 1, 1, 1, 1])
    assert len(alts) == 40 and alts[0].score == opt.score
    assert len({(a.sarj, a.bgas) for a in alts}) == 40
    assert [(a.key, a.distance) for a in alts] == sorted((a.key, a.distance) for a in alts)
    per = opt.k_best(8, per_sarj=True)
    assert len({a.sarj for a in per}) == 8
    assert [a.key for a in per] == sorted(a.key for a in per)


def test_infeasible_array_names_the_table():
    side = green_side(3)
    side[2]["S"][:, :] = R
    opt = optimize_side(to_tables(side), False, DEFAULT, names=("P1", "P2", "P3", "P4"),
                        side="port")
    assert not opt.feasible
    blame = opt.infeasible.arrays_without_state
    assert [b.array for b in blame] == ["P3"]
    assert "shadowing" in blame[0].reasons[0]
    msg = opt.infeasible.message()
    assert "P3" in msg and "port" in msg
    with pytest.raises(PlanningError, match="P3"):
        opt.k_best(3)


def test_infeasible_sarj_conflict():
    side = green_side(3)
    for i, row in ((0, 0), (1, 2)):
        side[i]["P"][:, :] = R
        side[i]["P"][row, 1] = G  # array i only lives with the SARJ fixed at this row
    opt = optimize_side(to_tables(side), False, DEFAULT, names=("S1", "S2", "S3", "S4"))
    assert not opt.feasible and opt.infeasible.arrays_without_state == ()
    assert "parked at 0" in opt.infeasible.allowed["S1"]
    assert "no SARJ state serves all four" in opt.infeasible.message()


def _fake_instance(port: list[dict], stbd: list[dict], contingency: bool = False):
    tables = dict(zip(("P1", "P2", "P3", "P4"), to_tables(port), strict=True))
    tables.update(zip(("S1", "S2", "S3", "S4"), to_tables(stbd), strict=True))
    cfg = SimpleNamespace(index=4, start=100 * 1440 + 12 * 60 + 5,
                          context=SimpleNamespace(contingency=contingency),
                          event=SimpleNamespace(id="e05", name="Reboost"))
    inst = SimpleNamespace(array_tables=lambda c, a: tables[a])
    return inst, cfg


def test_optimize_configuration_adds_sides_and_breaks_ties():
    stbd = green_side(4)
    stbd[0]["P"][:, :] = Y
    stbd[0]["P"][:, 3] = G
    inst, cfg = _fake_instance(green_side(4), stbd)
    opt = optimize_configuration(inst, cfg, DEFAULT)
    assert opt.feasible and opt.event == "e05" and opt.time == "100/12:05"
    assert opt.levels["rank-sum"] == 8
    assert opt.score == tuple(map(sum, zip(opt.sides["port"].score, opt.sides["stbd"].score,
                                           strict=True)))
    choice = opt.choose({"bga-s1": 3})
    assert choice["stbd"].bgas[0] == (PARK, 3)
    assert choice["port"].sarj == (AUTO, None)


def test_optimize_configuration_raises_planning_error():
    stbd = green_side(3)
    stbd[3]["P"][:, :] = R
    inst, cfg = _fake_instance(green_side(3), stbd)
    with pytest.raises(InfeasibleConfiguration) as exc:
        optimize_configuration(inst, cfg, DEFAULT)
    assert exc.value.exit_code == 1
    msg = str(exc.value)
    for word in ("e05", "100/12:05", "stbd", "S4", "power"):
        assert word in msg
    report = optimize_configuration(inst, cfg, DEFAULT, strict=False)
    assert not report.feasible and report.sides["port"].feasible


def test_key_overflow_is_a_clear_error():
    huge = Preferences(tiers=tuple(((n, 10**6),) for n in LEVELS))
    with pytest.raises(InputError, match="too large"):
        KeyCodec.build(huge)


def test_codec_orders_like_preferences():
    codec = KeyCodec.build(MERGED)
    a = {"yellow-power": 1, "rank-sum": 20, "mode": 0}
    b = {"yellow-power": 0, "yellow-loads": 2, "rank-sum": 4, "mode": 3}
    assert (codec.encode(a) < codec.encode(b)) == (MERGED.score(a) < MERGED.score(b))
    assert codec.decode(codec.encode(b)) == MERGED.score(b)


def test_fast_minima_match_option_keys():
    """The per-SARJ-state minima taken without the (2n+1)² array equal the full ones."""
    rng = np.random.default_rng(7)
    n = 24
    side = [{t: rng.choice([G] * 10 + [Y, R], size=(n, n)).astype(np.uint8) for t in "PLSE"}
            for _ in range(4)]
    for contingency in (False, True):
        opt = optimize_side(to_tables(side), contingency, MERGED)
        for i in range(4):
            full = opt.option_keys(i, np.arange(2 * n + 1)).min(axis=1)
            assert (opt.best_bga[i] == full).all()



def _layout_distances(n: int, current: int | None) -> np.ndarray:
    """Each layout state's distance from ``current`` (autotrack and unknown: 0), computed
    directly: the reference the optimizer's distance rows are checked against."""
    d = np.zeros(2 * n + 1, dtype=np.int64)
    if current is not None:
        diff = np.abs(np.arange(n) - current)
        d[1:n + 1] = d[n + 1:] = np.minimum(diff, n - diff)
    return d

def test_tie_distances_match_the_full_option_rows():
    """The tie distances read off the byte codes equal those of the full option rows: per
    SARJ state, the least distance among the options keyed best and the first such option."""
    rng = np.random.default_rng(11)
    n = 24
    side = [{t: rng.choice([G] * 8 + [Y, Y, R], size=(n, n)).astype(np.uint8) for t in "PLSE"}
            for _ in range(4)]
    for contingency in (False, True):
        for prefs in PREFS:
            opt = optimize_side(to_tables(side), contingency, prefs)
            states = np.flatnonzero(opt.side_keys < INF)
            for _ in range(5):
                cur = [None if rng.random() < 0.3 else int(rng.integers(n)) for _ in range(5)]
                total, picks = opt._tie_distances_uncached(states, cur)
                want = np.zeros(len(states), dtype=np.int64)
                want += [min(abs(a - cur[0]), n - abs(a - cur[0])) if cur[0] is not None
                         and s > 0 else 0 for s in states
                         for a in [(s - 1) % n]]
                for i in range(4):
                    keys = opt.option_keys(i, states)
                    d = _layout_distances(n, cur[1 + i])
                    dist = np.where(keys == keys.min(axis=1, keepdims=True), d,
                                    np.iinfo(np.int64).max)
                    assert (picks[i] == dist.argmin(axis=1)).all()
                    want += dist.min(axis=1)
                assert (total == want).all()


def _array_data_from_options(t, contingency, codec):
    """``side_reference.array_data`` spelled through ``rules.colours.array_options`` (every
    state judged, then keyed): the reference for the fused one-lookup form."""
    from sacoplan.model.joints import K
    from sacoplan.optimize.keys import INF
    from sacoplan.optimize.side import ILLEGAL, NEEDS_LOCK
    from sacoplan.rules.colours import array_options

    o = array_options(t, contingency)
    keys = codec.colour_table
    rank = np.searchsorted(np.unique(keys), keys).astype(np.uint8)
    c = o.ff_colours.astype(np.int64)
    code = rank[((c[0] * 3 + c[1]) * 3 + c[2]) * 3 + c[3]]
    code[~o.ff_legal] = ILLEGAL
    code[np.asarray(o.ff_need_sarj) == K] |= NEEDS_LOCK

    def masked(legal, colours):
        return np.where(legal, codec.colour_keys(colours), INF).astype(np.int64)

    return (code, np.asarray(o.ff_need_bga)[:, 0] == K, masked(o.af_legal, o.af_colours),
            masked(o.fa_legal, o.fa_colours),
            int(codec.colour_keys(o.aa_colours)) if o.aa_legal else INF)


@pytest.mark.parametrize("seed", range(6))
def test_array_data_agrees_with_array_options(seed: int) -> None:
    from side_reference import array_data

    from sacoplan.optimize.keys import KeyCodec

    rng = np.random.default_rng(seed)
    prefs = [DEFAULT, Preferences(tiers=((("rank-sum", 1),), (("mode", 1),)))][seed % 2]
    codec = KeyCodec.build(prefs)
    for _ in range(8):
        n = int(rng.integers(2, 30))
        p_red = float(rng.choice([0.0, 0.05, 0.3]))

        t = ArrayTables(*(ReducedTable.from_cells(
            rng.choice(3, size=(n, n), p=[0.7 - p_red, 0.3, p_red]).astype(np.uint8))
            for _ in range(4)))
        for contingency in (False, True):
            a = array_data(t, contingency, codec)
            code, latch, af, fa, aa = _array_data_from_options(t, contingency, codec)
            assert (a.ff_code == code).all()
            assert (a.bga_latch == latch).all() and (a.af == af).all() and (a.fa == fa).all()
            assert a.aa == aa


@pytest.mark.parametrize("seed", range(4))
def test_optimal_options_match_the_option_rows(seed: int) -> None:
    """``optimal_options`` reads the byte codes; the reference is every option's key."""
    from sacoplan.optimize.keys import INF

    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(3, 25))
    tables = [ArrayTables(*(ReducedTable.from_cells(
        rng.choice(3, size=(n, n), p=[0.6, 0.3, 0.1]).astype(np.uint8)) for _ in range(4)))
        for _ in range(4)]
    opt = optimize_side(tables, bool(seed % 2), DEFAULT)
    legal = np.flatnonzero(opt.side_keys < INF)
    for states in (legal, legal[:1], np.flatnonzero(opt.side_keys == opt.key),
                   np.arange(2 * n + 1)):
        for i in range(4):
            keys = opt.option_keys(i, states)
            best = keys.min(axis=1, keepdims=True)
            ref = ((keys == best) & (best < INF)).any(axis=0)
            assert (opt.optimal_options(i, states) == ref).all()


def test_colours_of_agrees_with_the_rule_books_colours() -> None:
    from sacoplan.model.joints import A, K, P
    from sacoplan.optimize.codes import colours_of
    from sacoplan.rules.colours import colours

    rng = np.random.default_rng(7)
    n = 9
    t = ArrayTables(*(ReducedTable.from_cells(
        rng.choice(3, size=(n, n)).astype(np.uint8)) for _ in range(4)))
    for sm, bm in itertools.product((A, P, K), repeat=2):
        for alpha, beta in itertools.product(range(n), repeat=2):
            c = colours(t, sm, alpha, bm, beta)
            assert colours_of(t, sm, alpha, bm, beta) == (c["P"], c["L"], c["S"], c["E"])


@pytest.mark.parametrize("seed", range(4))
def test_nearest_first_keeps_the_k_least_of_every_state(seed: int) -> None:
    """``k_best`` judges distances for a bounded batch of the tied states only; the reference
    judges every state: the ``k`` least by (key, distance, state) and their picks agree, and
    ``k_best`` per SARJ lists exactly those states."""
    from sacoplan.optimize.keys import INF

    rng = np.random.default_rng(300 + seed)
    n = int(rng.integers(40, 90))
    # mostly green: many SARJ states tie on the key, as on the bundled instances (the
    # greener, the nearer the distances come to the SARJ's own, which is the bound)
    greens = [25, 400][seed % 2]
    side = [{t: rng.choice([G] * greens + [Y], size=(n, n)).astype(np.uint8)
             for t in "PLSE"} for _ in range(4)]
    opt = optimize_side(to_tables(side), seed >= 2, [DEFAULT, MERGED][seed // 2])
    pruned = 0
    for tied in (True, False):
        states = np.flatnonzero(opt.side_keys == opt.key if tied else opt.side_keys < INF)
        for _ in range(10):
            cur = [None if rng.random() < 0.1 else int(rng.integers(n)) for _ in range(5)]
            k = int(rng.choice([1, 2, 6, 20]))
            total, picks = opt._tie_distances_uncached(states, cur)
            keys = opt.side_keys[states]
            want = np.lexsort((states, total, keys))[:k]
            for batch in (1, 3, None):  # small batches: many a stop is put to the test
                got_states, got_total, got_picks = opt._nearest_first(states, cur, k, batch)
                pruned += len(got_states) < len(states)
                got = np.lexsort((got_states, got_total, opt.side_keys[got_states]))[:k]
                assert list(got_states[got]) == list(states[want])
                assert list(got_total[got]) == list(total[want])
                for i in range(4):
                    assert list(got_picks[i][got]) == list(picks[i][want])
            if not tied:
                listed = opt.k_best(k, cur, per_sarj=True)
                assert [(c.key, c.distance) for c in listed] == [
                    (int(keys[j]), int(total[j])) for j in want]
    assert pruned  # the batches stopped early somewhere: the bound was put to the test


def _random_side(rng, n: int, p_red: float) -> list[ArrayTables]:
    return [ArrayTables(*(ReducedTable.from_cells(
        rng.choice(3, size=(n, n), p=[0.7 - p_red, 0.3, p_red]).astype(np.uint8))
        for _ in range(4))) for _ in range(4)]


@pytest.mark.parametrize("seed", range(6))
def test_side_arrays_equal_array_data_and_best_option_keys(seed: int) -> None:
    """The four arrays at once (``cv2.LUT`` codes, one swept lookup, one block reduction)
    equal the per-array references, with and without shared cells, lock bits or none."""
    from side_reference import array_data, best_option_keys

    from sacoplan.optimize.codes import array_cells, side_arrays

    rng = np.random.default_rng(400 + seed)
    prefs = [DEFAULT, MERGED, Preferences(tiers=((("rank-sum", 1),), (("mode", 1),)))][seed % 3]
    codec = KeyCodec.build(prefs)
    for _ in range(4):
        n = int(rng.integers(1, 40))
        tables = _random_side(rng, n, float(rng.choice([0.0, 0.02, 0.3])))
        for contingency in (False, True):
            for cells in ([None] * 4, [array_cells(t) for t in tables]):
                arrays, block, best = side_arrays(tables, contingency, codec, cells)
                for i, t in enumerate(tables):
                    ref = array_data(t, contingency, codec)
                    got = arrays[i]
                    assert (got.ff_code == ref.ff_code).all() and (block[i] == ref.ff_code).all()
                    assert (got.ff_table == ref.ff_table).all()
                    assert (got.bga_latch == ref.bga_latch).all()
                    assert (got.af == ref.af).all() and (got.fa == ref.fa).all()
                    assert got.aa == ref.aa
                    assert (best[i] == best_option_keys(n, ref, codec)).all()


@pytest.mark.parametrize("seed", range(4))
def test_batched_option_reads_equal_the_per_bga_ones(seed: int) -> None:
    """``_option_rows`` (the four BGAs' option keys under one SARJ state) and
    ``optimal_options_all`` equal ``option_keys`` and ``optimal_options`` BGA by BGA."""
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(2, 25))
    opt = optimize_side(_random_side(rng, n, [0.05, 0.2][seed % 2]), seed >= 2,
                        [DEFAULT, MERGED][seed % 2])
    every = np.arange(2 * n + 1)
    for s in every:
        want = np.stack([opt.option_keys(i, np.array([s]))[0] for i in range(4)])
        assert (opt._option_rows(int(s)) == want).all()
    legal = np.flatnonzero(opt.side_keys < INF)
    for states in (legal, legal[:1], legal[1:], np.flatnonzero(opt.side_keys == opt.key),
                   every, every[::-1]):
        got = opt.optimal_options_all(states)
        for i in range(4):
            assert (got[i] == opt.optimal_options(i, states)).all()


@pytest.mark.parametrize("seed", range(4))
def test_tie_distances_in_any_order_of_states(seed: int) -> None:
    """``_nearest_first`` hands the states over in (key, distance) order, the autotracking
    SARJ anywhere among them: each row's distance and picks are the same in any order."""
    rng = np.random.default_rng(600 + seed)
    n = int(rng.integers(3, 30))
    opt = optimize_side(_random_side(rng, n, 0.05), bool(seed % 2), DEFAULT)
    legal = np.flatnonzero(opt.side_keys < INF)
    for _ in range(6):
        cur = [None if rng.random() < 0.3 else int(rng.integers(n)) for _ in range(5)]
        total, picks = opt._tie_distances_uncached(legal, cur)
        perm = rng.permutation(len(legal))
        total_p, picks_p = opt._tie_distances_uncached(legal[perm], cur)
        assert (total_p == total[perm]).all()
        for i in range(4):
            assert (picks_p[i] == picks[i][perm]).all()


def test_memoised_choices_equal_fresh_ones_and_own_their_levels() -> None:
    """``k_best``'s memoised ranked states and choices give what a fresh optimum gives, each
    choice with a levels dict of its own."""
    rng = np.random.default_rng(700)
    n = 30
    tables = _random_side(rng, n, 0.03)
    opt = optimize_side(tables, False, DEFAULT)
    currents = [[None if rng.random() < 0.2 else int(rng.integers(n)) for _ in range(5)]
                for _ in range(5)]
    for cur in currents + currents[::-1]:
        for per_sarj in (False, True):
            got = opt.k_best(6, cur, per_sarj=per_sarj)
            fresh = optimize_side(tables, False, DEFAULT).k_best(6, cur, per_sarj=per_sarj)
            assert got == fresh
    a, b = opt.k_best(3, currents[0]), opt.k_best(3, currents[0])
    assert a == b and all(x.levels is not y.levels for x, y in zip(a, b, strict=True))


def test_tie_distances_of_wide_tables() -> None:
    """Past n = 510 a distance no longer fits a byte: the uint16 form agrees with the full
    option rows."""
    rng = np.random.default_rng(800)
    n = 520
    opt = optimize_side(_random_side(rng, n, 0.001), False, DEFAULT)
    states = np.flatnonzero(opt.side_keys < INF)[:40]
    cur = [3, 500, None, 260, 17]
    total, picks = opt._tie_distances_uncached(states, cur)
    want = np.array([0 if s == 0 else min(abs((s - 1) % n - 3), n - abs((s - 1) % n - 3))
                     for s in states], dtype=np.int64)
    for i in range(4):
        keys = opt.option_keys(i, states)
        d = _layout_distances(n, cur[1 + i])
        dist = np.where(keys == keys.min(axis=1, keepdims=True), d, np.iinfo(np.int64).max)
        assert (picks[i] == dist.argmin(axis=1)).all()
        want += dist.min(axis=1)
    assert (total == want).all()


def test_score_and_key_equals_score_and_encode() -> None:
    rng = np.random.default_rng(5)
    for prefs in PREFS:
        codec = KeyCodec.build(prefs)
        for _ in range(50):
            levels = {name: int(rng.integers(0, 5)) for name in
                      ("yellow-power", "yellow-loads", "yellow-shadow", "red-environment",
                       "yellow-environment", "rank-sum", "mode")}
            for _ in range(2):  # computed, then memoised
                assert codec.score_and_key(levels) == (prefs.score(levels),
                                                       codec.encode(levels))


@pytest.mark.parametrize("prefs", [*PREFS, Preferences(tiers=((("rank-sum", 1),), (("mode", 1),)))])
def test_ff_codes_equal_the_np_unique_form(prefs: Preferences) -> None:
    """``_ff_codes`` ranks the colour keys without ``np.unique`` (whose first call imports
    numpy.ma): the same codes and key table as the ``np.unique`` form."""
    from sacoplan.model.vocabulary import RED
    from sacoplan.optimize.codes import ILLEGAL, NEEDS_LOCK, _ff_codes
    from sacoplan.optimize.keys import INF
    codec = KeyCodec.build(prefs)
    keys = codec.colour_table
    distinct = np.unique(keys)
    rank = np.searchsorted(distinct, keys).astype(np.uint8)
    combos = np.arange(81)
    rank[(combos // 27 == RED) | (combos // 9 % 3 == RED) | (combos // 3 % 3 == RED)] = ILLEGAL
    table = np.full(256, INF, dtype=np.int64)
    table[:len(distinct)] = distinct
    table[NEEDS_LOCK:NEEDS_LOCK + len(distinct)] = distinct
    got_rank, got_table = _ff_codes(codec)
    assert got_rank.dtype == rank.dtype and (got_rank == rank).all()
    assert got_table.dtype == table.dtype and (got_table == table).all()
