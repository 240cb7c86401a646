"""The long-horizon generator (issue 11): ``--weeks N`` is deterministic and gives an instance
the toolkit loads, in which no state held through a no-turn event becomes illegal after it."""

from __future__ import annotations

from pathlib import Path

import generate_instances
import numpy as np

from sacoplan.instance import load_instance
from sacoplan.model.vocabulary import SIDES
from sacoplan.rules.colours import array_options


def _files(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_scale_1w_is_deterministic_loads_and_keeps_no_turn_states_legal(tmp_path: Path) -> None:
    for run in ("a", "b"):
        assert generate_instances.main(["--weeks", "1", "--out", str(tmp_path / run)]) == 0
    a, b = _files(tmp_path / "a" / "scale-1w"), _files(tmp_path / "b" / "scale-1w")
    assert a == b and any(k.startswith("tables/") for k in a)
    inst = load_instance(tmp_path / "a" / "scale-1w")
    assert inst.horizon_end - inst.horizon_start == 7 * 1440
    cfgs = inst.configurations
    handovers = 0
    for here, after in zip(cfgs, cfgs[1:], strict=False):
        if not here.event.no_turn or after.event.no_turn:
            continue
        handovers += 1
        for side in SIDES:
            for array in SIDES[side]:
                o1, o2 = (array_options(inst.array_tables(c, array), c.context.contingency)
                          for c in (here, after))
                # both joints fixed: legal through the no-turn event => legal after it
                assert not np.any(o1.ff_legal & ~o2.ff_legal), (here.event.id, array)
    assert handovers >= 3  # an undocking, a reboost and a docking every week
