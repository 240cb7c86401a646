"""The records that say how to run one engine: ``EngineSpec`` and how it reads each kind of
problem (``Reading``: its engine profile's transforms). Registered by name in
``factory.ENGINES``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from sacoplan.planners.engines.problem import is_horizon, is_window

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem
    from sacoplan.planners.engines.profiles.transform import Transform


@dataclass(frozen=True)
class Reading:
    """How an engine reads one kind of problem (a window, or the whole horizon): its engine
    profile (``profiles/``). UP engines get the engines' reading of the compiled model
    (``profiles.reading.to_up_problem``: with ``metric``, the cost as UP action costs; without,
    none), built in the parent and pickled; the worker then applies ``transforms`` in order
    and maps the engine's plan back through them, and gives the engine's search ``guide``'s
    heuristic. LPG's ``transforms`` are applied in the parent before the text is written.
    An engine with no ``Reading`` for a problem gets it as written (UP engines: UP's
    ``PDDLReader`` of the text)."""

    metric: bool = False
    transforms: tuple[Transform, ...] = ()
    guide: SearchGuide | None = None


class SearchGuide(Protocol):
    """A search heuristic of our own for an engine that takes one (up-tamer's ``solve(...,
    heuristic=…)``), made for the problem the engine solves."""

    def heuristic(self, problem: Any) -> Callable[[Any], int | None]:
        """The heuristic for ``problem``: a search state's value, None for a dead end."""
        ...


@dataclass(frozen=True)
class EngineSpec:
    """How to run one engine.

    ``kind`` names its adapter in ``factory.ADAPTERS``: ``up-oneshot`` (a UP
    ``OneshotPlanner(name=up_name)``), ``up-anytime`` (a UP ``AnytimePlanner``, each plan kept
    as it comes), ``lpg`` (the LPG binary of up-lpg on our text), ``command`` (a command-line
    PDDL planner on the files as written: ``command``, or the user's ``--planner-cmd``).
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
    # window problems (and problems that are only text): the engine profile's reading; None:
    # the problem as written
    reading: Reading | None = None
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
    horizon_reading: Reading | None = None
    horizon_candidates: int | None = None
    horizon_params: tuple[tuple[str, object], ...] = ()
    # environment variables the engine process needs for a problem (Aries' planning horizon)
    environment: Callable[[EngineProblem], dict[str, str]] | None = None

    def reading_for(self, problem: object) -> Reading | None:
        """The reading of ``problem``: a horizon's (``horizon_reading``, else ``reading``), a
        window's, or — for a problem that is only text (``PddlText``: toys, benchmarks) —
        the window reading's metric without its transforms and guide, which find the
        model's facts in the problem and a text problem need not have them."""
        if is_horizon(problem):
            return self.horizon_reading or self.reading
        if is_window(problem) or self.reading is None:
            return self.reading
        return Reading(metric=self.reading.metric)

    def candidates_for(self, horizon: bool) -> int:
        """The optimizer candidates of a horizon problem (``horizon``) or of a window."""
        if horizon and self.horizon_candidates is not None:
            return self.horizon_candidates
        return self.candidates
