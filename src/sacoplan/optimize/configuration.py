"""Both sides of one configuration: the per-configuration optimum the solver builds on.

The two sides share nothing (RULINGS §6: "the two sides add up"), so each is optimised alone
and their scores are added tier by tier.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, replace

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import bga_of, sarj_of
from sacoplan.model.vocabulary import SIDES
from sacoplan.optimize.keys import KeyCodec
from sacoplan.optimize.report import ConfigInfeasibility, InfeasibleConfiguration
from sacoplan.optimize.side import SideChoice, SideOptimum, optimize_side
from sacoplan.rules.preferences import CONFIG_LEVELS, DEFAULT, Preferences
from sacoplan.timefmt import format_minutes


@dataclass
class ConfigOptimum:
    """The optimum of one configuration, both sides, with where it is for messages."""

    configuration: int
    event: str  # event id (e01, ...)
    time: str  # DDD/HH:MM of the configuration start
    sides: dict[str, SideOptimum]  # "port", "stbd"
    seconds: float  # time spent optimising

    @property
    def feasible(self) -> bool:
        """Does every side have a legal state?"""
        return all(s.feasible for s in self.sides.values())

    @property
    def levels(self) -> dict[str, int]:
        """The configuration-level preference levels of the optimum, both sides added."""
        return {n: sum(s.levels[n] for s in self.sides.values()) for n in CONFIG_LEVELS}

    @property
    def score(self) -> tuple[int, ...]:
        """The optimum's score, both sides added tier by tier."""
        return tuple(map(sum, zip(*(s.score for s in self.sides.values()), strict=True)))

    def choose(self, current: Mapping[str, int | None] | None = None) -> dict[str, SideChoice]:
        """An optimal state of each side; ties go to the state nearest ``current`` (angles by
        joint name: ``sarj-port``, ``bga-p1``, ...; missing joints do not count)."""
        cur = current or {}
        out = {}
        for side, opt in self.sides.items():
            joints = [sarj_of(side)] + [bga_of(a) for a in SIDES[side]]
            out[side] = opt.choose([cur.get(j) for j in joints])
        return out


def optimize_configuration(instance: Instance, cfg: Configuration,
                           prefs: Preferences = DEFAULT, *, strict: bool = True,
                           codec: KeyCodec | None = None) -> ConfigOptimum:
    """Exact best state of both sides of ``cfg``.

    ``strict``: raise ``InfeasibleConfiguration`` (a ``PlanningError``, exit code 1) naming
    the configuration, side, arrays and tables when a side has no legal state; otherwise
    return the optimum with the side's ``infeasible`` report filled in.
    """
    t0 = time.perf_counter()
    codec = codec or KeyCodec.build(prefs)
    contingency = bool(cfg.context.contingency)
    when = format_minutes(cfg.start)
    where = f"configuration {cfg.index} ({cfg.event.id} {cfg.event.name}, {when})"
    sides = {}
    for side, arrays in SIDES.items():
        opt = optimize_side([instance.array_tables(cfg, a) for a in arrays], contingency,
                            prefs, codec=codec, names=arrays, side=side)
        if opt.infeasible is not None:
            opt = replace(opt, infeasible=replace(opt.infeasible, where=where))
        sides[side] = opt
    bad = tuple(s.infeasible for s in sides.values() if s.infeasible is not None)
    if bad and strict:
        raise InfeasibleConfiguration(ConfigInfeasibility(
            configuration=cfg.index, event=cfg.event.id, event_name=str(cfg.event.name),
            time=when, sides=bad))
    return ConfigOptimum(configuration=cfg.index, event=cfg.event.id, time=when, sides=sides,
                         seconds=time.perf_counter() - t0)
