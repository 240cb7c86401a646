"""Whole-horizon optimality: tiny instances solved by an independent brute force.

The instances are built in memory: 3 × 3 to 5 × 5 tables, 2–3 configurations of fixed
events (no Attitude Hold, so no autotrack may start inside one; every L row and column holds
yellow, so no joint may autotrack in a configuration either), the port side parked at 0 at
the start and the starboard side all green (it autotracks through the horizon). The brute
force enumerates every legal port side state of every configuration (judged by the rule book
one array at a time), every sequence of them and every turn direction of every joint in every
transition; the timeline leaves hours per transition, so any such plan can be scheduled. Its
best plan is then written out as actions and validated by ``validate_plan``, which must give
the score the brute force computed. The solver must reach that score, and every bound the
solver reports must be at most the optimum on every tier of the chain it claims.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import numpy as np
import pytest
from bounds_reference import edge_keys, joint_path, stage_costs

from sacoplan.instance import Instance
from sacoplan.model.configurations import build_configurations, resolve_tables
from sacoplan.model.headers import HeaderRow
from sacoplan.model.joints import JOINTS, A, JointState, K, P, is_sarj
from sacoplan.model.timeline import Event, ThrusterRow, Timeline
from sacoplan.model.vocabulary import ARRAYS, GREEN, RED, SIDES, TABLE_TYPES, YELLOW, EventName
from sacoplan.model.windows import scheduled
from sacoplan.parse.initial_state import default_initial_state
from sacoplan.plan.actions import Action, angle_name
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules import timing
from sacoplan.rules.colours import judge, required_fixed_modes
from sacoplan.rules.preferences import (
    CONFIG_LEVELS,
    DEFAULT,
    LEVELS,
    MODE_COST,
    Preferences,
    array_colour_levels,
)
from sacoplan.solve.bounds import (
    PlanCodec,
    edge_column,
    joint_paths,
    stage_costs_many,
    state_arrays,
)
from sacoplan.solve.solver import solve
from sacoplan.validate import validate_plan

H0 = 200 * 1440
RATE = 10
EVENT_MIN = 240
KINDS = [("Prop Purge", ("SM",)), ("Water Dump", ("Lab",)), ("Prop Purge", ("DC1",)),
         ("Water Dump", ("Orbiter",))]
PORT = ["sarj-port", "bga-p1", "bga-p2", "bga-p3", "bga-p4"]


# ---------------------------------------------------------------------- tiny instances

def _event(i: int, kinds: list = KINDS) -> Event:
    kind, params = kinds[i]
    return Event(number=i + 1, name=EventName(kind, params), start=H0 + i * EVENT_MIN,
                 stop=H0 + (i + 1) * EVENT_MIN, latest_start=None, solar_beta=0, yaw=0.0,
                 pitch=0.0, roll=0.0, attitude="XVV", frame="LVLH", contingency=False,
                 sarj_rate=RATE)


def _random_tables(rng: random.Random, n: int, first: bool) -> dict[str, np.ndarray]:
    """P, L, S, E of one port array in one configuration. The first configuration must let
    the initial state (everything parked at 0) stand: no red there, L yellow on the diagonal
    only. Elsewhere red cells are frequent, so few states are legal."""
    if first:
        L = np.zeros((n, n), dtype=np.uint8)
        np.fill_diagonal(L, YELLOW)
        return {"P": np.zeros((n, n), np.uint8), "L": L, "S": np.zeros((n, n), np.uint8),
                "E": np.zeros((n, n), np.uint8)}

    def pick(weights: tuple[float, float, float]) -> np.ndarray:
        return np.array(rng.choices([GREEN, YELLOW, RED], weights, k=n * n),
                        dtype=np.uint8).reshape(n, n)

    L = pick((0.6, 0.2, 0.2))
    np.fill_diagonal(L, np.maximum(np.diag(L), YELLOW))  # no row or column all green in L
    return {"P": pick((0.6, 0.25, 0.15)), "L": L, "S": pick((0.7, 0.2, 0.1)),
            "E": pick((0.5, 0.3, 0.2))}


def tiny_instance(seed: int, n: int = 3, configs: int = 3, kinds: list = KINDS) -> Instance:
    rng = random.Random(seed)
    events = [_event(i, kinds) for i in range(configs)]
    timeline = Timeline(events=events, thrusters=[ThrusterRow(i + 1, ax, H0, None, "ISS-SM")
                                                  for i, ax in enumerate("RPY")])
    timeline = scheduled(timeline)
    green = np.zeros((n, n), dtype=np.uint8)
    tables = {"green.png": ReducedTable.from_cells(green)}
    headers = [HeaderRow(i + 2, a, t, "green.png")
               for i, (a, t) in enumerate(itertools.product(ARRAYS, TABLE_TYPES))]
    for ci, e in enumerate(events):
        for array in SIDES["port"]:
            for ttype, cells in _random_tables(rng, n, ci == 0).items():
                name = f"{ttype}_{array}_{ci}.png"
                tables[name] = ReducedTable.from_cells(cells)
                headers.append(HeaderRow(len(headers) + 2, array, ttype, name,
                                         event=e.name))
    cfgs, unresolved = resolve_tables(build_configurations(timeline), headers)
    assert not unresolved
    state = default_initial_state()
    state.update({j: JointState("park", 0) for j in PORT})
    return Instance(path=Path(f"tiny-{seed}"), timeline=timeline, headers=headers,
                    configurations=cfgs, tables=tables, initial_state=state)


# ---------------------------------------------------------------------- the brute force

def _legal_side_states(inst: Instance, ci: int, n: int) -> list[tuple[dict, tuple]]:
    """(configuration levels without the Park–Lock–Park rule, state) for every legal port
    side state: ((sarj mode, angle), (bga mode, angle) × 4); autotrack included."""
    cfg = inst.configurations[ci]
    joint_states = [(A, 0)] + [(m, a) for m in (P, K) for a in range(n)]
    per_array = []
    for array in SIDES["port"]:
        tabs = inst.array_tables(cfg, array)
        ok = {}
        for s in joint_states:
            for b in joint_states:
                viols, cols = judge(tabs, False, s[0], s[1], b[0], b[1])
                if not viols:
                    ok[(s, b)] = array_colour_levels(cols["P"], cols["L"], cols["S"],
                                                     cols["E"])
        per_array.append(ok)
    out = []
    for s in joint_states:
        options = [[(b, lv) for (s2, b), lv in ok.items() if s2 == s] for ok in per_array]
        for combo in itertools.product(*options):
            levels = dict.fromkeys(CONFIG_LEVELS, 0)
            for _, lv in combo:
                for k, v in lv.items():
                    levels[k] += v
            levels["mode"] = MODE_COST[s[0]] + sum(MODE_COST[b[0]] for b, _ in combo)
            out.append((levels, (s, *[b for b, _ in combo])))
    return out


def _required(inst: Instance, ci: int, state: tuple) -> set[int]:
    """Joints (0 = SARJ, 1.. = BGAs) whose lock the loads rules require in configuration ci."""
    cfg = inst.configurations[ci]
    s = state[0]
    need = set()
    for i, (array, b) in enumerate(zip(SIDES["port"], state[1:], strict=True)):
        if s[0] != A and b[0] != A:
            ns, nb = required_fixed_modes(inst.array_tables(cfg, array).L, s[1], b[1])
            need |= ({0} if ns == K else set()) | ({1 + i} if nb == K else set())
    return need


def _joint_motion(seq: list[tuple[int, int]], prefs: Preferences):
    """Best (score of the plan levels, levels, directions) of one joint's state sequence over
    every turn direction of every transition that changes its angle."""
    moves = [i for i in range(1, len(seq)) if seq[i][1] != seq[i - 1][1]]
    best = None
    for dirs in itertools.product((1, -1), repeat=len(moves)):
        dc = td = 0
        last = 0
        for i, d in zip(moves, dirs, strict=True):
            td += timing.distance(seq[i - 1][1], seq[i][1], d > 0)
            dc += int(last != 0 and d != last)
            last = d
        lc = sum(1 for i in range(1, len(seq)) if seq[i][0] == K
                 and (seq[i - 1][0] != K or seq[i - 1][1] != seq[i][1]))
        levels = {"direction-changes": dc, "turn-distance": td, "lock-cycles": lc}
        key = prefs.score(levels)
        if best is None or key < best[0]:
            best = (key, levels, dict(zip(moves, dirs, strict=True)))
    return best


def brute_force(inst: Instance, prefs: Preferences, n: int, keep=None):
    """The best score over every whole-horizon plan of the port side (starboard: all
    autotrack), its levels and one best plan (states per configuration, turn directions).
    ``keep(seq)``: only state sequences it accepts (a no-turn event's constraint)."""
    m = len(inst.configurations)
    init = tuple((P, 0) for _ in PORT)
    stages = [_legal_side_states(inst, ci, n) for ci in range(1, m)]
    first = [x for x in _legal_side_states(inst, 0, n) if x[1] == init]
    assert first, "the initial state must be legal in the first configuration"
    required: dict[int, dict] = {}
    motion: dict[tuple, tuple] = {}
    best = None
    stbd = {k: 0 for k in LEVELS}
    stbd.update(_stbd_levels(inst))
    for combo in itertools.product(first, *stages):
        seq = [c[1] for c in combo]
        if keep is not None and not keep(seq):
            continue
        levels = dict(stbd)
        for ci, (lv, st) in enumerate(combo):
            for k, v in lv.items():
                levels[k] += v
            if ci not in required:
                required[ci] = {}
            req = required[ci].get(st)
            if req is None:
                req = required[ci][st] = _required(inst, ci, st)
            for j in range(5):
                if st[j][0] == K and j not in req:
                    held = any(0 <= cj < m and seq[cj][j] == st[j] for cj in (ci - 1, ci + 1))
                    if held:
                        levels["mode"] -= 1  # Park–Lock–Park: the held lock counts as Park
        dirs = []
        for j in range(5):
            js = tuple(s[j] for s in seq)
            hit = motion.get(js)
            if hit is None:
                hit = motion[js] = _joint_motion(list(js), prefs)
            _, lv, d = hit
            dirs.append(d)
            for k, v in lv.items():
                levels[k] += v
        score = prefs.score(levels)
        if best is None or score < best[0]:
            best = (score, levels, seq, dirs)
    return best


def _stbd_levels(inst: Instance) -> dict[str, int]:
    """Starboard autotracks everything on all-green tables: rank 1 per array."""
    return {"rank-sum": 4 * len(inst.configurations)}


def plan_actions(inst: Instance, seq: list[tuple], dirs: list[dict]) -> list[Action]:
    """The brute force's plan as actions: per transition, unlocks, the SARJ turn, then the
    BGA turns, then locks, early in the configuration before (hours to spare)."""
    starts = [c.start_s for c in inst.configurations]
    end = (inst.horizon_end - inst.horizon_start) * 60
    acts = [Action(s, "segment", (e.id,), t - s)
            for e, s, t in zip(inst.timeline.events, starts, starts[1:] + [end], strict=True)]
    acts += [Action(0, "autotrack", (j, "a000", angle_name(
        timing.autotrack_end_angle(0, end, timing.rate(j, RATE)))), end)
        for j in JOINTS if j not in PORT]
    for i in range(1, len(seq)):
        t0 = starts[i - 1] + 60
        turn_at = t0 + 1200
        sarj_end = turn_at
        for j, joint in enumerate(PORT):
            (m0, a0), (m1, a1) = seq[i - 1][j], seq[i][j]
            if (m0, a0) == (m1, a1):
                continue
            sarj = is_sarj(joint)
            if m0 == K:
                acts.append(Action(t0, "unlock" if sarj else "unlatch", (joint, angle_name(a0)),
                                   1200))
            t = turn_at if sarj else sarj_end + 10
            if a0 != a1:
                positive = dirs[j][i] > 0
                d = timing.turn_seconds(timing.distance(a0, a1, positive),
                                        timing.rate(joint, RATE))
                acts.append(Action(t, "turn-pos" if positive else "turn-neg",
                                   (joint, angle_name(a0), angle_name(a1)), d))
                t += d
                if sarj:
                    sarj_end = t
            if m1 == K:
                acts.append(Action(max(t, turn_at), "lock" if sarj else "latch",
                                   (joint, angle_name(a1)), 1200))
    acts.sort(key=lambda a: (a.start, a.name != "segment", a.args))
    return acts


# ---------------------------------------------------------------------- the tests

# (seed, angles per table, configurations)
CASES = [(s, 3, 3) for s in (0, 1, 2, 3, 4, 5, 6, 8, 9)] + [(10, 4, 2), (11, 4, 2),
                                                             (12, 5, 2)]


@pytest.mark.parametrize(("seed", "n", "m"), CASES)
def test_solver_reaches_the_brute_force_optimum_and_bounds_stay_below(seed: int, n: int,
                                                                      m: int) -> None:
    inst = tiny_instance(seed, n=n, configs=m)
    score, levels, seq, dirs = brute_force(inst, DEFAULT, n)
    report = validate_plan(inst, plan_actions(inst, seq, dirs), DEFAULT)
    assert not report.violations, report.violations[:3]
    assert report.score == score, "the validator scores the brute force's plan as it did"
    sol = solve(inst, DEFAULT)
    assert sol.score == score
    _check_bounds(sol.bounds, score)


def test_a_latch_held_through_a_configuration_that_does_not_need_it_is_found() -> None:
    """Seed 8 over four configurations: the optimum keeps bga-p1 latched at 2 from
    configuration 1 to 3 through configuration 2, whose loads rules do not ask for the latch
    (the held latch scores as the park, Park–Lock–Park), one lock cycle fewer than
    unlatching and latching again. The solver reaches it (the DP scores a lock held on as
    the park and offers parked candidates locked where the previous state is), its plan is
    valid, and the bounds stay below."""
    inst = tiny_instance(8, n=3, configs=4)
    score, levels, seq, dirs = brute_force(inst, DEFAULT, 3)
    held = [(ci, j) for ci in range(1, 3) for j in range(5)
            if seq[ci][j][0] == K and j not in _required(inst, ci, seq[ci])
            and (seq[ci - 1][j] == seq[ci][j] or seq[ci + 1][j] == seq[ci][j])]
    assert held, "the optimum holds a lock it does not need (else this tests nothing)"
    report = validate_plan(inst, plan_actions(inst, seq, dirs), DEFAULT)
    assert not report.violations and report.score == score
    sol = solve(inst, DEFAULT)
    assert not sol.report.violations and sol.score == score
    _check_bounds(sol.bounds, score)


def _check_bounds(bounds, optimum: tuple[int, ...]) -> None:
    """Each bound is valid for plans that meet the tiers above it: along the chain of tiers
    the optimum meets, it never exceeds the optimum; a tier marked optimal is."""
    for b, opt in zip(bounds, optimum, strict=True):
        if b.bound is not None:
            assert b.bound <= opt, (b, opt)
        if b.optimal:
            assert b.value == opt
        if b.bound != opt:
            break  # below a tier whose bound is not met, bounds are not comparable


@pytest.mark.parametrize("seed", [3, 4])
def test_other_preferences_optimum_reached_and_bounds_below(seed: int) -> None:
    prefs = Preferences(tiers=(
        (("yellow-power", 1), ("yellow-loads", 1), ("yellow-shadow", 1)),
        (("rank-sum", 1),), (("mode", 1),), (("turn-distance", 1),),
        (("direction-changes", 1),), (("lock-cycles", 1),)))
    inst = tiny_instance(seed, n=3, configs=3)
    score, *_ = brute_force(inst, prefs, 3)
    sol = solve(inst, prefs)
    assert sol.score == score  # turns go the shorter way first under this order
    _check_bounds(sol.bounds, score)


# ---------------------------------------------------------------------- the relaxation itself

def _dense_path_key(initial, stages, rides, codec) -> int:
    """The per-joint relaxation by every pair of states (``edge_keys``), no transforms."""
    pm, pa = state_arrays([initial])
    cost = np.full((1, 3), 1 << 60, dtype=np.int64)
    cost[0, 1 if initial[0] == A else 0] = 0
    for stage, ride in zip(stages, rides, strict=True):
        new = np.full((len(stage), 3), 1 << 60, dtype=np.int64)
        for y, st in enumerate(stage):
            edge = edge_keys(pm, pa, st, ride, codec)  # (3, nx, 3)
            tot = np.where(edge < 1 << 60, cost.T[:, :, None] + edge, 1 << 60)
            new[y] = tot.min(axis=(0, 1))
        cost = new
        pm, pa = state_arrays(stage)
    return int(cost.min())


@pytest.mark.parametrize("seed", range(25))
def test_joint_path_transforms_agree_with_every_pair(seed: int) -> None:
    rng = random.Random(seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 6)
    assert codec is not None
    initial = rng.choice([(A, None), (P, rng.randrange(360)), (K, rng.randrange(360))])
    stages = []
    for _ in range(rng.randint(1, 5)):
        k = rng.randint(1, 6)
        st = {(rng.choice([P, K]), rng.choice([rng.randrange(360), rng.randrange(5)]))
              for _ in range(k)}
        if rng.random() < 0.3:
            st.add((A, None))
        stages.append(sorted(st, key=lambda s: (s[0], -1 if s[1] is None else s[1])))
    rides = [rng.random() < 0.3 for _ in stages]
    key, path = joint_path(initial, stages, rides, codec)
    assert key == _dense_path_key(initial, stages, rides, codec)
    assert len(path) == len(stages) and all(p in s for p, s in zip(path, stages, strict=True))


def _random_states(rng: random.Random, most: int) -> list:
    st = {(rng.choice([P, K]), rng.choice([rng.randrange(360), rng.randrange(5)]))
          for _ in range(rng.randint(1, most))}
    if rng.random() < 0.3:
        st.add((A, None))
    return sorted(st, key=lambda s: (s[0], -1 if s[1] is None else s[1]))


@pytest.mark.parametrize("seed", range(10))
def test_stage_costs_equal_every_pair_state_by_state(seed: int) -> None:
    """The whole (ny, 3) array of one stage, not only its least key: the path's backtrack
    and the guides read every entry. Previous costs include "no way" (INF) entries and
    previous states with a repeated angle (the transforms' slower branch)."""
    rng = random.Random(seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 6)
    assert codec is not None
    for _ in range(20):
        xs = _random_states(rng, 30)
        if rng.random() < 0.3:
            xs = xs + [xs[0]]  # the same state twice
        ys = _random_states(rng, 30)
        pm, pa = state_arrays(xs)
        ym, ya = state_arrays(ys)
        cost = np.array([[rng.choice([1 << 60, rng.randrange(10 ** 6)]) for _ in range(3)]
                         for _ in xs], dtype=np.int64)
        ride = rng.random() < 0.4
        dense = np.full((len(ys), 3), 1 << 60, dtype=np.int64)
        for y, st in enumerate(ys):
            edge = edge_keys(pm, pa, st, ride, codec)
            tot = np.where(edge < 1 << 60, cost.T[:, :, None] + edge, 1 << 60)
            dense[y] = tot.min(axis=(0, 1))
        assert (stage_costs(cost, pm, pa, ym, ya, ride, codec) == dense).all()


@pytest.mark.parametrize("seed", range(5))
def test_edge_column_is_a_column_of_edge_keys(seed: int) -> None:
    rng = random.Random(seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 6)
    assert codec is not None
    for _ in range(40):
        pm, pa = state_arrays(_random_states(rng, 30))
        y = rng.choice(_random_states(rng, 3))
        ride = rng.random() < 0.4
        full = edge_keys(pm, pa, y, ride, codec)
        for e in range(3):
            assert (edge_column(pm, pa, y, ride, codec, e) == full[:, :, e]).all()


def test_stage_costs_of_a_hand_worked_case() -> None:
    """Parked at 10 with no motion yet; next at 350 or 30: the shorter way to 350 is 20°
    negative (no change counted for a first motion), to 30 it is 20° positive."""
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 3)
    assert codec is not None
    cost = np.array([[0, 1 << 60, 1 << 60]], dtype=np.int64)
    pm, pa = state_arrays([(P, 10)])
    ym, ya = state_arrays([(P, 350), (P, 30), (K, 10)])
    new = stage_costs(cost, pm, pa, ym, ya, False, codec)
    td, lc = codec.coef["turn-distance"], codec.coef["lock-cycles"]
    assert new[0, 2] == 20 * td  # negative, last direction -1
    assert new[1, 1] == 20 * td  # positive
    assert new[2, 0] == lc  # lock in place: keeps "no motion yet"
    assert new[0, 1] == 340 * td  # the long way round, positive


# ---------------------------------------------------------------------- the command

def test_solve_shows_value_bound_gap_per_tier_and_exact_keeps_a_valid_plan(tmp_path,
                                                                            capsys) -> None:
    import json

    from support import INSTANCES

    from sacoplan.cli import main

    out = tmp_path / "out"
    assert main(["solve", str(INSTANCES / "easy-1"), "-o", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    data = json.loads((out / "plan.json").read_text())
    assert printed == data
    assert [b["tier"] for b in data["bounds"]] == data["tiers"]
    for b, v in zip(data["bounds"], data["score_vector"], strict=True):
        assert b["value"] == v and b["gap"] == v - b["bound"] >= 0
    summary = (out / "summary.txt").read_text()
    assert "bounds" in summary and "optimal" in summary
    ex = tmp_path / "exact"
    assert main(["solve", str(INSTANCES / "easy-1"), "-o", str(ex), "--exact",
                 "--time-limit", "30", "--quiet"]) == 0
    exact = json.loads((ex / "plan.json").read_text())
    assert exact["valid"] and exact["planner"] == "builtin-exact"
    assert exact["score_vector"] <= data["score_vector"]
    assert main(["solve", str(INSTANCES / "easy-1"), "-o", str(ex), "--time-limit", "3"]) == 2


@pytest.mark.parametrize("seed", range(6))
def test_stage_costs_many_equal_stage_costs_joint_by_joint(seed: int) -> None:
    """Several joints' stages in one set of numpy calls give each joint's ``stage_costs``
    exactly (INF entries, a repeated previous state, joints with one state or no fixed one)."""
    rng = random.Random(50 + seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 6)
    assert codec is not None
    for _ in range(15):
        joints = rng.randint(1, 6)
        per = []
        for _ in range(joints):
            xs = _random_states(rng, 30) if rng.random() < 0.8 else [(A, None)]
            if rng.random() < 0.2:
                xs = xs + [xs[0]]  # the same state twice
            ys = _random_states(rng, 30)
            cost = np.array([[rng.choice([1 << 60, rng.randrange(10 ** 6)])
                              for _ in range(3)] for _ in xs], dtype=np.int64)
            per.append((xs, ys, cost))
        _many_equals_each(per, rng.random() < 0.4, codec)


def _many_equals_each(per: list, ride: bool, codec) -> None:
    """``stage_costs_many`` over the joints ``per`` = [(xs, ys, cost)] in step gives each
    joint's ``stage_costs``."""
    joints = len(per)
    pm, pa = state_arrays([x for xs, _, _ in per for x in xs])
    ym, ya = state_arrays([y for _, ys, _ in per for y in ys])
    jx = np.repeat(np.arange(joints), [len(xs) for xs, _, _ in per])
    jy = np.repeat(np.arange(joints), [len(ys) for _, ys, _ in per])
    cost = np.concatenate([c for _, _, c in per])
    many = stage_costs_many(cost, pm, pa, jx, ym, ya, jy, joints, ride, codec)
    at = 0
    for xs, ys, c in per:
        one = stage_costs(c, *state_arrays(xs), *state_arrays(ys), ride, codec)
        assert (many[at:at + len(ys)] == one).all()
        at += len(ys)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("turn", [1 << 48, 1 << 51, 1 << 53])
def test_stage_costs_many_with_keys_near_inf(seed: int, turn: int) -> None:
    """Finite keys close to INF and large coefficients (unmasked turns up to 2^52 a degree,
    masked past it): the same numbers as ``stage_costs`` joint by joint."""
    from sacoplan.solve.bounds import PlanCodec
    rng = random.Random(70 + seed)
    coef = {"direction-changes": 1 << 52, "turn-distance": turn, "lock-cycles": 1 << 50}
    codec = PlanCodec((0,), ((1 << 60) - 5,), (1,), coef)
    for _ in range(15):
        joints = rng.randint(1, 5)
        per = []
        for _ in range(joints):
            xs = _random_states(rng, 20)
            ys = _random_states(rng, 20)
            cost = np.array([[rng.choice([1 << 60, rng.randrange(1 << 59, (1 << 60) - 1),
                                          rng.randrange(10 ** 6)]) for _ in range(3)]
                             for _ in xs], dtype=np.int64)
            per.append((xs, ys, cost))
        _many_equals_each(per, rng.random() < 0.4, codec)


@pytest.mark.parametrize("seed", range(6))
def test_joint_paths_equal_joint_path(seed: int) -> None:
    rng = random.Random(80 + seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 8)
    assert codec is not None
    n_stages = rng.randint(0, 6)
    rides = [rng.random() < 0.3 for _ in range(n_stages)]
    initials, stages = [], []
    for _ in range(rng.randint(1, 5)):
        initials.append(rng.choice([(A, None), (P, rng.randrange(360)),
                                    (K, rng.randrange(5))]))
        stages.append([_random_states(rng, 8) for _ in range(n_stages)])
    many = joint_paths(initials, stages, rides, codec)
    for (key, path_of), initial, st in zip(many, initials, stages, strict=True):
        assert (key, path_of()) == joint_path(initial, st, rides, codec)


@pytest.mark.parametrize("seed", range(8))
def test_joint_paths_backtrack_in_step_equals_joint_by_joint(seed: int) -> None:
    """All joints' backtracks in one set of calls (``_backtrack_many``) give the sequences
    ``joint_path`` gives joint by joint, ties included: states on a few angles near 0, so
    that several (direction, state) pairs often share a least key; long horizons; the
    ride allowed or not; autotrack states among the fixed ones."""
    rng = random.Random(300 + seed)
    codec = PlanCodec.build(DEFAULT, [7, 8, 9], 40)
    assert codec is not None

    def states() -> list:
        st = {(rng.choice([P, K]), rng.choice([0, 1, 2, 180, 359, rng.randrange(360)]))
              for _ in range(rng.randint(1, 7))}
        if rng.random() < 0.25:
            st.add((A, None))
        if rng.random() < 0.05:
            st = {(A, None)}
        return sorted(st, key=lambda s: (s[0], -1 if s[1] is None else s[1]))

    for _ in range(4):
        n_stages = rng.randint(1, 30)
        rides = [rng.random() < 0.4 for _ in range(n_stages)]
        initials = [rng.choice([(A, None), (P, rng.choice([0, 1, 359])), (K, 0)])
                    for _ in range(rng.randint(1, 6))]
        stages = [[states() for _ in range(n_stages)] for _ in initials]
        many = joint_paths(initials, stages, rides, codec)
        for (key, path_of), initial, st in zip(many, initials, stages, strict=True):
            assert (key, path_of()) == joint_path(initial, st, rides, codec)


@pytest.mark.parametrize("seed", range(4))
def test_side_projections_equal_the_list_form(seed: int) -> None:
    """The projections read off masks over the layout equal the per-BGA lists of states
    through ``with_locks``."""
    from bounds_reference import side_projections_by_lists

    from sacoplan.optimize.side import optimize_side
    from sacoplan.rules.colours import ArrayTables
    from sacoplan.solve.bounds import side_projections

    rng = np.random.default_rng(900 + seed)
    for _ in range(5):
        n = int(rng.integers(2, 40))
        p_red = float(rng.choice([0.0, 0.05, 0.2]))
        tables = [ArrayTables(*(ReducedTable.from_cells(
            rng.choice(3, size=(n, n), p=[0.8 - p_red, 0.2, p_red]).astype(np.uint8))
            for _ in range(4))) for _ in range(4)]
        opt = optimize_side(tables, bool(rng.integers(2)), DEFAULT)
        if opt.feasible:
            assert side_projections(opt) == side_projections_by_lists(opt)

