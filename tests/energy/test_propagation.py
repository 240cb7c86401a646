"""Φ, Ψ by eq. 3 and eq. 4, and the tightness of thresholds on generated scenarios."""

from __future__ import annotations

import math
import random

import pytest

from sacoplan.energy.model import Piece
from sacoplan.energy.propagation import (
    INFEASIBLE,
    consistent,
    forward,
    psi_bisection,
    psi_recursion,
)
from sacoplan.energy.scenario import scenario_from_dict
from sacoplan.energy.simulate import generate_day
from sacoplan.energy.thresholds import segment, thresholds


def random_pieces(rng: random.Random, n: int) -> list[Piece]:
    t, out = 0, []
    for _ in range(n):
        d = rng.randint(1, 50)
        out.append(Piece(t, t + d, rng.uniform(0, 0.3) * rng.choice([0, 1]), rng.uniform(0, 0.2)))
        t += d
    return out


def test_forward_saturates_at_emax():
    prof = forward([Piece(0, 100, 1.0, 0.0), Piece(100, 110, 0.0, 0.5)], 5.0, 10.0)
    assert prof.levels == (5.0, 10.0, 5.0)
    assert prof.minimum == 5.0


@pytest.mark.parametrize("seed", range(30))
def test_recursion_and_bisection_agree(seed):
    rng = random.Random(seed)
    pieces = random_pieces(rng, rng.randint(1, 15))
    e_end = rng.uniform(0, 8)
    a = psi_recursion(pieces, e_end, 0.0, 10.0)
    b = psi_bisection(pieces, e_end, 0.0, 10.0)
    if math.isinf(a):
        assert math.isinf(b)
    else:
        assert b == pytest.approx(a, abs=1e-6)
        assert consistent(pieces, a, 0.0, 10.0, e_end, tol=1e-7)


def test_infeasible_when_full_battery_is_not_enough():
    pieces = [Piece(0, 100, 0.0, 0.2)]
    assert psi_recursion(pieces, 0.0, 0.0, 10.0) == INFEASIBLE
    assert psi_bisection(pieces, 0.0, 0.0, 10.0) == INFEASIBLE


@pytest.fixture(scope="module")
def day():
    from sacoplan.energy.ground import plan_ground

    sc = scenario_from_dict(generate_day(3), "<day 3>")
    return sc, plan_ground(sc)


def test_thresholds_are_tight(day):
    """From θ(a) the next mandatory activity is reached with its threshold under M1 and the
    energy never drops below Emin; from θ(a) − ε it is not (when θ(a) > Emin)."""
    sc, g = day
    plan = g.synthetic
    th = thresholds(sc, plan, sc.m1)
    eps = 1e-3
    checked = tight = 0
    for i, (s, t) in enumerate(zip(plan, th, strict=True)):
        if math.isinf(t):
            continue
        j = next((k for k in range(i + 1, len(plan)) if plan[k].mandatory), None)
        req = sc.e_final if j is None else th[j]
        seg = segment(sc, plan, i, req, sc.m1)
        assert seg is not None
        emin, emax = sc.system.emin, sc.system.emax
        assert consistent(seg.pieces, t, emin, emax, req, tol=1e-7), s
        checked += 1
        if t > emin + eps:
            assert not consistent(seg.pieces, t - eps, emin, emax, req, tol=0.0), s
            tight += 1
    assert checked >= 10 and tight >= 3
    assert any(not s.mandatory for s in plan)


def test_optional_thresholds_written_rounded_up(day):
    sc, g = day
    opt = [(s, t) for s, t in zip(g.synthetic, g.thresholds, strict=True) if not s.mandatory]
    assert opt
    for s, t in opt:
        assert sc.system.emin <= s.threshold <= sc.system.emax
        assert s.threshold >= t - 1e-12
        assert s.threshold - t < 10 ** -sc.threshold_decimals + 1e-9
