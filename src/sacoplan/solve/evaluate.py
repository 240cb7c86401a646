"""Judge one side's planned state in one configuration with the rule book, and give its
configuration-level preference levels (colour per array, mode per joint).

The solver uses this for states the optimizer did not propose (a state carried over from the
previous configuration, the initial state), so that every state it plans is judged by the same
rules as the validator's.
"""

from __future__ import annotations

from functools import cache

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import Target
from sacoplan.model.vocabulary import SIDES
from sacoplan.rules.colours import judge
from sacoplan.rules.preferences import CONFIG_LEVELS, MODE_COST, array_colour_levels
from sacoplan.solve.restrict import keeps_stuck, stuck_on


def side_levels(inst: Instance, cfg: Configuration, side: str,
                targets: list[Target]) -> dict[str, int] | None:
    """Levels of the side state ``targets`` (SARJ first), or None if it breaks a rule (a
    failed joint not parked where it failed included)."""
    if not keeps_stuck(stuck_on(inst, cfg, side), targets):
        return None
    sarj = targets[0]
    levels = dict.fromkeys(CONFIG_LEVELS, 0)
    levels["mode"] = MODE_COST[sarj.mode]
    contingency = cfg.context.contingency
    for array, bga in zip(SIDES[side], targets[1:], strict=True):
        tables = inst.array_tables(cfg, array)
        violations, colours = judge(tables, contingency, sarj.mode, sarj.angle or 0, bga.mode,
                                    bga.angle or 0)
        if violations:
            return None
        for k, v in _colour_levels(colours["P"], colours["L"], colours["S"], colours["E"]):
            levels[k] += v
        levels["mode"] += MODE_COST[bga.mode]
    return levels


@cache
def _colour_levels(p: int, l: int, s: int, e: int) -> tuple[tuple[str, int], ...]:  # noqa: E741
    """``array_colour_levels`` as items, memoised (81 colour combinations; a solve judges
    thousands of carried states, four arrays each)."""
    return tuple(array_colour_levels(p, l, s, e).items())
