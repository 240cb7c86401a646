from __future__ import annotations

from pathlib import Path

import pytest

from sacoplan.energy.scenario import load_scenario
from sacoplan.energy.tc import read_synthetic_plan

FIG9 = Path(__file__).resolve().parents[2] / "instances" / "energy" / "figure9"


@pytest.fixture(scope="session")
def fig9_scenario():
    return load_scenario(FIG9 / "scenario.toml")


@pytest.fixture(scope="session")
def fig9_plan():
    return read_synthetic_plan(FIG9 / "synthetic-plan.txt")
