"""Is the live state legal now? The rule book (``rules.colours.judge``) on the configuration in
progress at the re-plan start, and the no-turn events on the turns running at ``--at``.

The state judged is the one the joints hold at rest at the re-plan start (a turning joint where
its turn ends): the same state the validator judges at the cut instance's first configuration,
so "legal now" and "a re-plan can be valid from here" say the same thing.
"""

from __future__ import annotations

from collections.abc import Sequence

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import MODE_CODE, bga_of, sarj_of
from sacoplan.model.vocabulary import SIDES
from sacoplan.replan.cut import RunningTurn
from sacoplan.rules.colours import judge
from sacoplan.rules.ids import NO_TURN_RULE
from sacoplan.timefmt import format_seconds
from sacoplan.validate.report import PlanViolation


def state_violations(cut: Instance) -> list[PlanViolation]:
    """The cut instance's initial state judged in its first configuration (time 0)."""
    cfg = cut.configurations[0]
    out = []
    st = cut.initial_state
    where = f"configuration {cfg.index} ({cfg.event.id} {cfg.event.name})"
    for side, arrays in SIDES.items():
        s = st[sarj_of(side)]
        for array in arrays:
            b = st[bga_of(array)]
            viols, _ = judge(cut.array_tables(cfg, array), cfg.context.contingency,
                             MODE_CODE[s.mode], s.angle, MODE_CODE[b.mode], b.angle)
            for v in viols:
                joint = sarj_of(side) if v.rule in ("LOADS-LOCK", "LOADS-LOCK-LATCH") \
                    else bga_of(array)
                out.append(PlanViolation(
                    v.rule, joint, 0,
                    f"array {array} in {where}: {v.text} ({sarj_of(side)} {s.mode} "
                    f"a{s.angle:03d}, {bga_of(array)} {b.mode} a{b.angle:03d})"))
    return out


def turn_violations(configs: Sequence[Configuration], turns: list[RunningTurn], h0_s: int
                    ) -> list[PlanViolation]:
    """Running turns that overlap a Docking, Undocking, Reboost or Maneuver (``configs``: the
    original instance's, at the times the events really took; ``h0_s``: its horizon start in
    absolute seconds, for the message)."""
    out = []
    for t in turns:
        for c in configs:
            if c.event.no_turn and c.start_s < t.end_s and c.end_s > t.start_s:
                out.append(PlanViolation(
                    NO_TURN_RULE[c.event.name.kind], t.joint, 0,
                    f"{t.joint} is turning to a{t.to:03d} until "
                    f"{format_seconds(h0_s + t.end_s)} during {c.event.id} {c.event.name} "
                    f"({format_seconds(h0_s + c.start_s)}-{format_seconds(h0_s + c.end_s)}): "
                    "no joint turns then"))
    return out
