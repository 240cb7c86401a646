"""Window goals with look-ahead (``pddl/lookahead.py``) and the window model's timing facts:
autotracks start only at configuration starts or in an Attitude Hold (track-allowed), turns
end by the window's end, the window's configuration is chosen by ``sc-choose-last-*``.

The look-ahead is checked on hand-worked cases (a Docking between two states: reachable
only if the state is kept, or when the event allows turns) and on the bundled instances, where
the built-in plan — which exists, so its states are not dead ends — must never lose a state.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from types import SimpleNamespace

import pytest
from support import SMALL, load

from sacoplan.model.joints import BGA_RATE, SIDE_JOINTS, A, P, is_sarj
from sacoplan.pddl import build_model, compile_window, plan_window_starts, track_start
from sacoplan.pddl.lookahead import arrival_labels, filter_goals, viable
from sacoplan.pddl.plans import JointStart

PORT = SIDE_JOINTS["port"]


@dataclass(frozen=True)
class Cand:
    name: str
    targets: tuple


def _model(no_turn: list[tuple[int, int]], next_states: list[tuple]) -> SimpleNamespace:
    """Three configurations at 0, 1000 and 5000 s, horizon end 20000 s; configuration 2's
    port candidates are ``next_states``."""
    return SimpleNamespace(
        starts=[0, 1000, 5000], end=20000, rate=_rate, no_turn=no_turn,
        cands={("port", 2): [Cand(f"n{i}", s) for i, s in enumerate(next_states)]})


def _rate(joint: str) -> int:
    """The model's ``rate``: SARJ 9 deg/min here, BGAs their fixed rate."""
    return 9 if is_sarj(joint) else BGA_RATE


HERE = ((P, 100), (P, 10), (P, 20), (P, 30), (P, 40))
MOVED = ((P, 100), (P, 60), (P, 20), (P, 30), (P, 40))  # BGA 1 turned 50 degrees


def _labels(targets: tuple) -> list:
    start = {j: JointStart(P, a) for j, (_, a) in zip(PORT, targets, strict=True)}
    return arrival_labels(PORT, start, targets, 1000)


def test_a_docking_state_that_forces_a_turn_is_a_dead_end():
    """Configuration 1 is a Docking (no turns 1000-5000 s): from HERE only HERE itself can be
    reached by 5000 s; with the event allowing turns, the 50-degree BGA turn (167 s) fits."""
    docking = [(1000, 5000)]
    assert not viable(_model(docking, [MOVED]), "port", 1, _labels(HERE), depth=1)
    assert viable(_model(docking, [MOVED, HERE]), "port", 1, _labels(HERE), depth=1)
    assert viable(_model([], [MOVED]), "port", 1, _labels(HERE), depth=1)


def test_filter_goals_drops_dead_ends_but_never_empties_a_side():
    docking = [(1000, 5000)]
    model = _model(docking, [MOVED])
    start = {j: JointStart(P, a) for j, (_, a) in zip(PORT, HERE, strict=True)}
    kept, dropped = filter_goals(model, 1, start, {"port": [Cand("here", HERE),
                                                           Cand("moved", MOVED)]}, depth=1)
    assert [c.name for c in kept["port"]] == ["moved"] and dropped["port"] == 1
    # both dead ends (configuration 2 wants a third state): the window keeps them both
    model = _model(docking, [((P, 100), (P, 90), (P, 20), (P, 30), (P, 40))])
    kept, dropped = filter_goals(model, 1, start, {"port": [Cand("here", HERE),
                                                           Cand("moved", MOVED)]}, depth=1)
    assert len(kept["port"]) == 2 and dropped["port"] == 0


def test_an_autotrack_shorter_than_90_minutes_at_the_horizon_end_is_a_dead_end():
    """Tracking from 1000 s to a horizon end at 5000 s is 4000 s < 5400 s."""
    model = SimpleNamespace(starts=[0, 1000], end=5000, rate=_rate, no_turn=[], cands={})
    start = {j: JointStart(P, 0) for j in PORT}
    tracking = ((A, None),) + HERE[1:]
    assert not viable(model, "port", 1, arrival_labels(PORT, start, tracking, 1000), 3)
    assert viable(model, "port", 1, arrival_labels(PORT, start, HERE, 1000), 3)


@pytest.mark.parametrize("name", SMALL)
def test_the_builtin_plans_states_are_never_dropped(name):
    """The built-in plan reaches every configuration's state and goes on to the end, so none
    of its states is a dead end; compiled from its own states, each window keeps its next
    state. (medium-1 and medium-2 also have windows where dead ends are dropped.)"""
    inst = load(name)
    model = build_model(inst)
    starts = plan_window_starts(model)
    dropped = 0
    for ci in range(1, len(model.cfgs)):
        p = compile_window(inst, ci, starts[ci - 1], model=model)
        for side in ("port", "stbd"):
            plan_state = tuple(model.plan_states[0][ci][j] for j in SIDE_JOINTS[side])
            assert plan_state in {c.targets for c in p.candidates[(side, ci)]}, (ci, side)
        dropped += p.stats["candidates_dead_ends"]
    if name.startswith("medium"):
        assert dropped > 0


def _tils(text: str, fact: str) -> list[tuple[Fraction, bool]]:
    out = []
    for t, neg in re.findall(r"\(at ([\d.]+) (\(not )?\(" + re.escape(fact) + r"\)", text):
        out.append((Fraction(t), not neg))
    return sorted(out)


def test_autotracks_may_start_only_at_configuration_starts_or_in_attitude_holds():
    """track-allowed, read back from the horizon problem's text, holds from a tenth of a
    second before each configuration start to a tenth after (never on a whole second, where
    the autotrack starts) and through each Attitude Hold."""
    from sacoplan.pddl import compile_horizon

    inst = load("medium-2")
    text = compile_horizon(inst).problem_text
    tils = _tils(text, "track-allowed")
    assert all(t.denominator != 1 for t, _ in tils)
    allowed = set()
    on = -1 if "    (track-allowed)\n" in text else None
    for t, add in tils:
        if add:
            on = t
        else:
            allowed.add((on, t))
            on = None
    for c in inst.configurations:
        t = c.start_s
        assert any(lo < t < hi for lo, hi in allowed), t
        assert not any(lo < t - 1 < hi or lo < t + 1 < hi for lo, hi in allowed) or (
            c.event.name.kind == "Attitude Hold" or any(
                d.event.name.kind == "Attitude Hold" and d.end_s == t
                for d in inst.configurations))
        inside = (t + c.end_s) // 2
        is_hold = c.event.name.kind == "Attitude Hold"
        assert any(lo <= inside < hi for lo, hi in allowed) == is_hold, (c.index, c.event)


def test_a_window_tracks_only_from_its_end_and_closes_moves_there():
    inst = load("medium-1")
    model = build_model(inst)
    starts = plan_window_starts(model)
    tenth = Fraction(1, 10)
    for ci in range(1, len(model.cfgs)):
        p = compile_window(inst, ci, starts[ci - 1], model=model)
        span = p.end_s
        # windows have no autotrack action: sc-track is the one starting at the window's end
        assert "track-allowed" not in p.problem_text
        # no joint acts past the window's end: (released J) goes at its configuration start
        for j in ("sarj-port", "bga-s4"):
            assert _tils(p.problem_text, f"released {j}") == [(tenth, True),
                                                              (span + tenth, False)]
        assert track_start(p, span - 0.05) == track_start(p, 10) == p.offset_s + span
