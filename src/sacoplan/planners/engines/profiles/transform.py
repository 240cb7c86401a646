"""A change one engine needs, as a problem → problem transform over the UP objects, in the
manner of UP's compilers (``unified_planning/engines/mixins/compiler.py``): the problem in, a
new problem out, and a ``CompilerResult`` whose ``map_back_action_instance`` turns an action
instance of the new problem into one of the problem it was given. An engine's ``Reading``
(``spec.py``) lists its transforms; ``apply_transforms`` runs them in order and
``map_plan_back`` takes a plan back through them in reverse.

Why not UP's compiler engines themselves: those are engines of UP's factory, chosen by a
``CompilationKind`` and a ``ProblemKind``; these are changes to *our* model that only make
sense for it (they find its facts by the domain's handles, ``sacoplan.pddl.domain``) and for
one engine, with the measured reason in each module.

Nothing here imports UP at module level: the engine worker imports the profiles through
``factory.ENGINES``, and an engine that is not a UP engine (LPG) must not load UP.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    import unified_planning.model
    from unified_planning.engines.results import CompilerResult
    from unified_planning.plans import Plan


class TransformError(ValueError):
    """A transform found nothing to change where it expected something (the fluent it works
    on is not in the problem, or not where the model puts it): a renamed fluent or a
    different model, which must fail loudly rather than switch an engine's treatment off."""


class Transform(ABC):
    """One change of an engine's copy of a problem. Subclasses are frozen dataclasses (they
    are part of the ``EngineSpec`` records) and say in their docstring why, measured."""

    @property
    def name(self) -> str:
        """The transform's name in messages and in ``CompilerResult.engine_name``."""
        return type(self).__name__

    @abstractmethod
    def compile(self, problem: unified_planning.model.Problem) -> CompilerResult:
        """A new problem (``problem`` is left as it is) and the map of its action instances
        back to ``problem``'s; ``TransformError`` when ``problem`` lacks what it changes."""


def apply_transforms(transforms: Sequence[Transform], problem: unified_planning.model.Problem
                     ) -> tuple[unified_planning.model.Problem, list[CompilerResult]]:
    """``problem`` through ``transforms`` in order: the last problem and every result."""
    results = []
    for t in transforms:
        res = t.compile(problem)
        results.append(res)
        problem = res.problem
    return problem, results


def map_plan_back(plan: Plan, results: Sequence[CompilerResult]) -> Plan:
    """A plan of the last transformed problem as a plan of the first one given."""
    for res in reversed(results):
        plan = plan.replace_action_instances(res.map_back_action_instance)
    return plan


def same_actions(problem: unified_planning.model.Problem, new: unified_planning.model.Problem,
                 transform: Transform) -> CompilerResult:
    """The result of a transform whose new problem has ``problem``'s actions by name (their
    conditions or effects changed, none added, renamed or split): an action instance maps
    back to the action of the same name with the same parameters (UP's ``replace_action``)."""
    from functools import partial

    from unified_planning.engines.compilers.utils import replace_action
    from unified_planning.engines.results import CompilerResult

    back = {a: problem.action(a.name) for a in new.actions}
    return CompilerResult(new, partial(replace_action, map=back), transform.name)


def require(found: object, transform: Transform, what: str) -> None:
    """``TransformError`` naming ``transform`` and ``what`` it expected, unless ``found``."""
    if not found:
        raise TransformError(f"{transform.name}: {what}")
