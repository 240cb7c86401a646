"""Engines by name, as UP's ``engines/factory.py`` registers its engines
(``DEFAULT_ENGINES = {"tamer": ("up_tamer.engine", "EngineImpl"), …}``).

Two registries: ``ADAPTERS`` maps a kind of engine to its adapter class (module, class name),
imported only when used; ``ENGINES`` maps each engine sacoplan offers to its ``EngineSpec``,
whose ``kind`` names the adapter. Adding an engine of a known kind is one ``EngineSpec``;
adding a kind is one adapter class and one line here.
"""

from __future__ import annotations

import importlib
from functools import cache

from sacoplan.planners.engines.adapter import EngineAdapter
from sacoplan.planners.engines.profiles import aries, kairos, lpg, popf, tamer, tempest
from sacoplan.planners.engines.spec import EngineSpec

ADAPTERS: dict[str, tuple[str, str]] = {
    "up-oneshot": ("sacoplan.planners.engines.up_oneshot", "UpOneshotAdapter"),
    "up-anytime": ("sacoplan.planners.engines.up_anytime", "UpAnytimeAdapter"),
    "lpg": ("sacoplan.planners.engines.lpg", "LpgAdapter"),
    "command": ("sacoplan.planners.engines.cmdline", "CommandLineAdapter"),
}

ENGINES: dict[str, EngineSpec] = {
    spec.name: spec for spec in (
        # TAMER: its problems' changes and why in ``profiles.tamer``; one optimizer candidate
        # per side (easy-1 window 1, no metric: 19 s with k = 4, 3.9 s with k = 1; its forward
        # search tries the alternative goal candidates one after the other)
        EngineSpec("tamer", "up-oneshot",
                   "TAMER (up-tamer): temporal forward search; ignores timeouts",
                   module="up_tamer", up_name="tamer",
                   reading=tamer.WINDOWS, horizon_reading=tamer.HORIZONS,
                   candidates=1,
                   # greedy best-first (weight 1: f = h): easy-2 window 3 2.6 s of CPU
                   # against 17 s with TAMER's default weight; medium-1 window 1 28 s
                   params=(("weight", 1.0),)),
        # Aries: its problems' changes and why in ``profiles.aries`` (grounded, no metric);
        # one candidate per side (medium-1 window 1, loaded machine: 12 s with k = 1, 30 s
        # with 2, 50 s with 4 — a satisficing engine gains nothing from more goal states)
        EngineSpec("aries", "up-oneshot", "Aries (up-aries): constraint-based temporal planner",
                   module="up_aries", up_name="aries",
                   reading=aries.SATISFICING, environment=aries.planning_horizon,
                   candidates=1),
        # the same engine optimising the metric: the grounded problem has constant action
        # costs (``profiles.ground``), and its anytime mode improves on its first plan
        EngineSpec("aries-anytime", "up-anytime", "Aries optimising the metric (grounded, "
                   "constant action costs; anytime: stops 5 s after its last improvement)",
                   module="up_aries", up_name="aries",
                   reading=aries.METRIC, environment=aries.planning_horizon,
                   # with the metric, Aries' search now and then finds no first plan
                   # (medium-1 window 12: no plan in 20 s once in two runs; then measured
                   # against the lifted reading); the second is Aries without the metric
                   # (grounded too since issue 9's engines session)
                   second="aries"),
        # LPG: horizons padded, plans read in PDDL 2.1's time (``profiles.lpg``)
        EngineSpec("lpg", "lpg", "LPG-td (binary of up-lpg): local search, metric-aware",
                   module="up_lpg", horizon_reading=lpg.HORIZONS),
        # Kairos: windows as written, horizons the quiet copy without the metric
        # (``profiles.kairos``); on horizons one candidate per side and Kairos' "goals"
        # search (easy-2: 3.0 s; as written no plan in 40 s; the default search took 16 s at
        # k = 0 and longer the longer its timeout: its phases share it)
        EngineSpec("kairos", "up-oneshot", "Kairos (up-kairos / kairos-planner): temporal and "
                   "numeric planner, anytime with a metric", module="up_kairos",
                   up_name="kairos", up_register="up_kairos",
                   horizon_reading=kairos.HORIZONS,
                   horizon_candidates=1, horizon_params=(("search", "goals"),)),
        # TemPEST: SMT-based (z3); grounded, satisficing, one candidate per side, registered
        # by its profile (up-tempest names no engine); no plan of easy-2 window 1 in 100 s
        EngineSpec("tempest", "up-oneshot", "TemPEST (up-tempest): SMT-based temporal "
                   "planner (grounded, satisficing)", module="tempest", up_name="tempest",
                   up_register="sacoplan.planners.engines.profiles.tempest",
                   reading=tempest.READING, candidates=1),
        # OPTIC with -N: without it, its MILP mode calls easy-2's first window unsolvable
        # (../shared/peers/README.md); with it every window of easy-1 and easy-2 is solved in
        # under 0.2 s and VAL accepts each plan
        EngineSpec("optic", "command", "OPTIC (optic-clp -N on PATH) on the compiled files",
                   command="optic-clp -N {domain} {problem}"),
        # POPF on a copy whose every deleted fact its grounder knows (profiles/popf.py:
        # as written it segfaults on the first window of easy-1 and easy-2)
        EngineSpec("popf", "command", "POPF (popf on PATH) on the compiled files, its "
                   "profile's copy", command="popf {domain} {problem}",
                   reading=popf.PROFILE, horizon_reading=popf.PROFILE),
        # any planner binary: ``sacoplan solve --planner-cmd 'CMD {domain} {problem}'``
        EngineSpec("command", "command", "the planner command given with --planner-cmd"),
    )
}
# engines the portfolio tries, best first (measured: docs/planners.md)
PORTFOLIO_ORDER = ("aries-anytime", "lpg", "aries", "tamer", "kairos", "optic", "popf")


@cache
def adapter_for(kind: str) -> EngineAdapter:
    """The adapter of a kind of engine (KeyError for a kind not in ``ADAPTERS``)."""
    module, cls = ADAPTERS[kind]
    return getattr(importlib.import_module(module), cls)()


def unavailable_reason(name: str) -> str | None:
    """Why engine ``name`` cannot run here (unknown, or not installed); None when it can."""
    spec = ENGINES.get(name)
    if spec is None:
        return f"unknown engine {name!r} (known: {', '.join(ENGINES)})"
    return adapter_for(spec.kind).unavailable(spec)


def available_engines() -> list[str]:
    """Registered engines that are installed here."""
    return [name for name in ENGINES if unavailable_reason(name) is None]
