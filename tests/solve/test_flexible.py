"""The built-in solver chooses flexible event times when the nominal ones leave a transition
too little time (a hand-worked case on an in-memory instance)."""

from __future__ import annotations

import numpy as np
import pytest
from examples import ev, make_instance

from sacoplan.errors import PlanningError
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.candidates import make_candidate_fn
from sacoplan.solve.horizon import solve_side
from sacoplan.solve.solver import solve
from sacoplan.validate import validate_plan

# minutes: e01 Attitude Hold from 0, e02 Water Dump flexible (latest start 597),
# e03 Prop Purge fixed 600-900. P1's power is red except SARJ rows 0-10 during the dump and
# except rows 175-185 during the purge: the port SARJ must turn at least 165 deg (over 18 min
# at 9 deg/min) after the dump starts and before the purge does — impossible in the 3 minutes
# the nominal (latest) start of the dump leaves.
EVENTS = [
    ev(1, "Attitude Hold", latest=0),
    ev(2, "Water Dump", ("Lab",), latest=597),
    ev(3, "Prop Purge", ("DC1",), start=600, stop=900),
]


@pytest.fixture(scope="module")
def inst():
    dump = np.full((360, 360), 2, dtype=np.uint8)
    dump[0:11, :] = 0
    purge = np.full((360, 360), 2, dtype=np.uint8)
    purge[175:186, :] = 0
    return make_instance(EVENTS, {("P1", "P", "Water Dump"): dump,
                                  ("P1", "P", "Prop Purge"): purge})


def test_nominal_times_leave_no_plan(inst) -> None:
    fn = make_candidate_fn(inst, DEFAULT, 6)
    with pytest.raises(PlanningError, match="port side at e03"):
        solve_side(inst, "port", inst.configurations, DEFAULT, fn)


def test_solver_moves_the_flexible_event_earlier_and_the_plan_is_valid(inst) -> None:
    sol = solve(inst, DEFAULT)
    seg = next(a for a in sol.actions if a.name == "segment" and a.args[0] == "e02")
    assert seg.start < 597 * 60
    report = validate_plan(inst, sol.actions, DEFAULT)
    assert report.valid, report.text(limit=5)
    e03 = next(c for c in report.configurations if c.event == "e03")
    sarj = e03.joints["sarj-port"]
    assert sarj.mode != "autotrack" and 175 <= sarj.angle <= 185
