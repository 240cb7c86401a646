"""The records that say how to run one engine: ``EngineSpec`` and, for UP engines, how the
problem is read (``UpReading``). Registered by name in ``factory.ENGINES``."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class UpReading:
    """How a UP engine gets the problem: ``sacoplan.pddl.up.to_up_problem(compiled,
    integer=…, metric=…)``, built in the parent; ``ground``: then grounded in the worker with
    constant action costs (``sacoplan.pddl.ground.ground_costs``)."""

    integer: bool
    metric: bool
    ground: bool = False
    # ground the whole-horizon problem only (Aries: the lifted easy-1 horizon timed out at
    # 100 s, 60 checks of one template; grounded it solves in 1.6 s)
    ground_horizon: bool = False
    # window problems: one timed literal closes the window instead of one per joint
    # (``to_up_problem``'s ``closed_end``; TAMER: easy-2 window 3 from 67 s of CPU with no
    # plan to 2.4 s)
    closed_end: bool = False
    # window problems: a stricter copy with fewer turns and stops (``pddl.narrow``; TAMER:
    # medium-1 window 7 from no plan in 90 s of CPU to 4 s)
    narrow: bool = False
    # window problems: the engine's search guided by our heuristic (``pddl.guide``; TAMER:
    # medium-2 window 12 from no plan in 300 s to a few seconds)
    guide: bool = False
    # horizon problems: a stricter copy in which no fact the checks need is changed both by
    # actions and by timed literals (``pddl.narrow.quiet_horizon``; Kairos, k = 1: easy-2's
    # horizon from no plan in 40 s to 3 s)
    quiet_horizon: bool = False


@dataclass(frozen=True)
class EngineSpec:
    """How to run one engine.

    ``kind`` names its adapter in ``factory.ADAPTERS``: ``up-oneshot`` (a UP
    ``OneshotPlanner(name=up_name)``), ``up-anytime`` (a UP ``AnytimePlanner``, each plan kept
    as it comes), ``lpg`` (the LPG binary of up-lpg on our text), ``command`` (a command-line
    PDDL planner on PATH, one of ``executables``, through UP's ``PDDLPlanner``).
    """

    name: str
    kind: str
    description: str
    module: str | None = None  # Python module that must be importable
    up_name: str | None = None  # the engine's name in UP's factory
    # a module whose ``register(environment)`` adds the engine to UP's factory (up-kairos)
    up_register: str | None = None
    # command-line planners: the command, ``{domain}`` ``{problem}`` [``{plan}``] replaced by
    # the run's files (``cmdline.command_argv``); None: the caller's ``--planner-cmd``
    command: str | None = None
    # UP engines: ``to_up_problem`` with these settings; None: UP's plain ``PDDLReader``
    reading: UpReading | None = None
    # another engine that gets a window this one finds no plan for (the window's outcome and
    # the solution's label say so)
    second: str | None = None
    # optimizer candidates per configuration and side in the problems this engine gets
    # (the compiler's k): a forward-search engine pays for every alternative goal state
    candidates: int = 4
    # UP engines: the engine's parameters (``params`` of UP's factory) unless the caller's
    # options say otherwise
    params: tuple[tuple[str, object], ...] = ()
    # whole-horizon problems: the reading, the candidates and more parameters when they
    # differ from ``reading``, ``candidates`` and ``params`` (windows keep those)
    horizon_reading: UpReading | None = None
    horizon_candidates: int | None = None
    horizon_params: tuple[tuple[str, object], ...] = ()

    def reading_for(self, horizon: bool) -> UpReading | None:
        """The reading of a horizon problem (``horizon``) or of a window problem."""
        return self.horizon_reading if horizon and self.horizon_reading else self.reading

    def candidates_for(self, horizon: bool) -> int:
        """The optimizer candidates of a horizon problem (``horizon``) or of a window."""
        if horizon and self.horizon_candidates is not None:
            return self.horizon_candidates
        return self.candidates
