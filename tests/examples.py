"""The in-memory instances and plans the validator's, the rules' and the solver's tests share,
built once here (as unified-planning's ``test/examples``): tiny timelines and tables with
chosen cells, so that each rule can be broken on its own."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.configurations import build_configurations, resolve_tables
from sacoplan.model.headers import HeaderRow
from sacoplan.model.joints import JOINTS, JointState, is_sarj
from sacoplan.model.timeline import Event, ThrusterRow, Timeline
from sacoplan.model.vocabulary import ARRAYS, RED, TABLE_TYPES, YELLOW, EventName
from sacoplan.model.windows import scheduled
from sacoplan.parse.initial_state import default_initial_state
from sacoplan.plan.actions import Action, angle_name
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules import timing
from sacoplan.validate import validate_plan

H0 = 170 * 1440 + 6 * 60  # 170/06:00, absolute minutes
RATE = 10  # SARJ deg/min in the hand-built instances
COVERED: set[str] = set()  # rule ids some mutant was rejected for (``rejects``)


# ---------------------------------------------------------------------------- building blocks

def ev(n: int, kind: str, params: tuple[str, ...] = (), *, start: int | None = None,
       stop: int | None = None, latest: int | None = None, contingency: bool = False) -> Event:
    """An event; times in minutes from the horizon start."""
    return Event(number=n, name=EventName(kind, params),
                 start=None if start is None else H0 + start,
                 stop=None if stop is None else H0 + stop,
                 latest_start=None if latest is None else H0 + latest, solar_beta=0, yaw=0.0,
                 pitch=0.0, roll=0.0, attitude="XVV", frame="LVLH", contingency=contingency,
                 sarj_rate=RATE)


def cells(*marks: tuple[int, int, int]) -> np.ndarray:
    c = np.zeros((360, 360), dtype=np.uint8)
    for a, b, colour in marks:
        c[a, b] = colour
    return c


def make_instance(events: list[Event], overrides: dict | None = None,
                  initial: dict[str, JointState] | None = None) -> Instance:
    """``overrides``: {(array, type, event kind or None): cells}; None replaces the default
    (all green, wildcard) table, an event kind adds a more specific header row."""
    timeline = Timeline(events=events, thrusters=[ThrusterRow(i + 1, ax, H0, None, "ISS-SM")
                                                  for i, ax in enumerate("RPY")])
    timeline = scheduled(timeline)
    tables = {"green.png": ReducedTable.from_cells(cells())}
    default = {(a, t): "green.png" for a in ARRAYS for t in TABLE_TYPES}
    extra = []
    for (array, ttype, kind), c in (overrides or {}).items():
        name = f"{ttype}_{array}_{kind or 'any'}.png"
        tables[name] = ReducedTable.from_cells(c)
        if kind is None:
            default[(array, ttype)] = name
        else:
            extra.append((array, ttype, name, EventName(kind, None)))
    headers = [HeaderRow(i + 2, a, t, f) for i, ((a, t), f) in enumerate(default.items())]
    headers += [HeaderRow(len(headers) + i + 2, a, t, f, event=e)
                for i, (a, t, f, e) in enumerate(extra)]
    configs, unresolved = resolve_tables(build_configurations(timeline), headers)
    assert not unresolved
    state = default_initial_state()
    state.update(initial or {})
    return Instance(path=Path("memory"), timeline=timeline, headers=headers,
                    configurations=configs, tables=tables, initial_state=state)


def act(start: int, name: str, *args: str, d: int) -> Action:
    return Action(start, name, tuple(args), d)


def turn(j: str, t: int, frm: int, to: int, positive: bool = True) -> Action:
    d = timing.turn_seconds(timing.distance(frm, to, positive), timing.rate(j, RATE))
    return act(t, "turn-pos" if positive else "turn-neg", j, angle_name(frm), angle_name(to),
               d=d)


def track(j: str, t: int, frm: int, d: int, rate: int = RATE) -> Action:
    to = timing.autotrack_end_angle(frm, d, timing.rate(j, rate))
    return act(t, "autotrack", j, angle_name(frm), angle_name(to), d=d)


def lock(j: str, t: int, a: int, d: int = 1200) -> Action:
    return act(t, "lock" if is_sarj(j) else "latch", j, angle_name(a), d=d)


def unlock(j: str, t: int, a: int, d: int = 1200) -> Action:
    return act(t, "unlock" if is_sarj(j) else "unlatch", j, angle_name(a), d=d)


def segments(inst: Instance, starts: list[int] | None = None) -> list[Action]:
    tl = inst.timeline
    if starts is None:
        starts = [(b - tl.horizon_start) * 60 for b in tl.nominal_boundaries()[:-1]]
    ends = starts[1:] + [(tl.horizon_end - tl.horizon_start) * 60]
    return [act(s, "segment", e.id, d=t - s) for e, s, t in zip(tl.events, starts, ends,
                                                                  strict=True)]


def all_autotrack(inst: Instance) -> list[Action]:
    horizon = (inst.horizon_end - inst.horizon_start) * 60
    return [track(j, 0, 0, horizon, inst.timeline.sarj_rate) for j in JOINTS] + segments(inst)


def replace(plan: list[Action], match, **changes) -> list[Action]:
    """The plan with the one action ``match`` selects changed."""
    hits = [i for i, a in enumerate(plan) if match(a)]
    assert len(hits) == 1, hits
    out = list(plan)
    out[hits[0]] = dataclasses.replace(out[hits[0]], **changes)
    return out


def is_(name: str, joint: str, start: int | None = None):
    return lambda a: a.name == name and a.args[0] == joint and (start is None
                                                               or a.start == start)


def rejects(inst: Instance, plan: list[Action], rule: str) -> set[str]:
    rules = validate_plan(inst, plan).rules()
    assert rule in rules, f"expected {rule}, got {sorted(rules)}"
    COVERED.add(rule)
    return rules


def valid(inst: Instance, plan: list[Action]) -> None:
    rep = validate_plan(inst, plan)
    assert rep.valid, "\n" + rep.text()


# --------------------------------------------------------------- base instance: all green

# minutes: e01 AH 0-240, e02 docking 240-270, e03 AH 270-480, e04 undocking 480-510,
# e05 water dump (flexible, pinned at 510), e06 maneuver (flexible, latest 600),
# e07 AH (flexible, latest 640), e08 reboost 660-690, e09 prop purge 690-900, e10 AH 900-1080
EVENTS = [
    ev(1, "Attitude Hold", start=0, stop=240),
    ev(2, "Docking", ("Soyuz", "SM"), start=240, stop=270),
    ev(3, "Attitude Hold", start=270, stop=480),
    ev(4, "Undocking", ("Progress",), start=480, stop=510),
    ev(5, "Water Dump", ("Lab",), latest=510),
    ev(6, "Maneuver", ("attitude",), latest=600),
    ev(7, "Attitude Hold", latest=640),
    ev(8, "Reboost", start=660, stop=690),
    ev(9, "Prop Purge", ("DC1",), start=690, stop=900),
    ev(10, "Attitude Hold", start=900, stop=1080),
]
HORIZON = 1080 * 60


def busy_plan(inst: Instance) -> list[Action]:
    """Turns, locks, latches, autotracks on the port side; the starboard side autotracks."""
    plan = [
        track("sarj-port", 0, 0, 5400),  # -> a180
        turn("sarj-port", 6000, 180, 270),  # 540 s
        lock("sarj-port", 6600, 270),
        unlock("sarj-port", 20000, 270),
        turn("sarj-port", 22000, 270, 200, positive=False),  # 420 s
        track("sarj-port", 23000, 200, 6000),  # -> a120, across the undocking start
        turn("sarj-port", 53900, 120, 150),  # runs into the Attitude Hold e10: allowed
        track("bga-p1", 0, 0, 5400),  # -> a180
        turn("bga-p1", 7000, 180, 90, positive=False),  # after the SARJ turn ends (6540)
        lock("bga-p1", 8000, 90),
        track("bga-p2", 0, 0, 5400),
        turn("bga-p2", 12000, 180, 200),  # 67 s
        lock("bga-p2", 42000, 200),
    ]
    busy = {a.args[0] for a in plan}
    plan += [track(j, 0, 0, HORIZON) for j in JOINTS if j not in busy]
    return plan + segments(inst)


def _coloured(events: list[Event]) -> Instance:
    overrides = {
        ("P1", "P", None): cells((10, 20, RED)),
        ("P1", "S", None): cells((11, 20, RED)),
        ("P1", "L", "Water Dump"): cells((30, 40, RED), (30, 60, YELLOW), (70, 80, YELLOW)),
        ("P1", "E", "Water Dump"): cells((90, 100, RED)),
    }
    parked = {j: JointState("park", 0) for j in JOINTS}
    return make_instance(events, overrides, parked)


def place(inst: Instance, alpha: int, beta: int, *, lock_sarj: bool = False,
          latch_bga: bool = False, track_bga: bool = False) -> list[Action]:
    """Turn sarj-port to alpha, then bga-p1 to beta, in e01; lock/latch/autotrack for e02."""
    plan = []
    t = 600
    if alpha:
        plan.append(turn("sarj-port", t, 0, alpha))
        t = plan[-1].end
    if beta:
        plan.append(turn("bga-p1", t, 0, beta))
        t = plan[-1].end
    if lock_sarj:
        plan.append(lock("sarj-port", t, alpha))
    if latch_bga:
        plan.append(lock("bga-p1", t, beta))
    if track_bga:
        plan.append(track("bga-p1", 18000, beta, 5400))
    return plan + segments(inst)
