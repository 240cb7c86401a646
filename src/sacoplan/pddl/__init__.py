"""PDDL 2.1 compilation of the ISS solar-array problem (docs/pddl.md).

Data flows one way: ``candidates`` (the planned states offered) and ``options`` (what a
joint may do) → ``facts`` / ``horizon`` / ``window`` (a UP ``Problem`` over ``domain``) →
``writer`` (PDDL 2.1 text) ; ``mapping`` reads a planner's plan back, ``complete`` adds the
bookkeeping to a §8 plan, ``val`` runs the reference validator.
"""

from sacoplan.pddl.candidates import CandidateObject, PlanningModel, build_model, plan_window_starts
from sacoplan.pddl.complete import complete_plan, plan_text
from sacoplan.pddl.horizon import compile_horizon
from sacoplan.pddl.mapping import to_plan_actions, track_start
from sacoplan.pddl.plans import JointStart
from sacoplan.pddl.problem import CompiledProblem, domain_text, write_compiled
from sacoplan.pddl.window import compile_window, compile_windows

__all__ = ["CandidateObject", "PlanningModel", "build_model", "plan_window_starts",
           "complete_plan", "plan_text", "compile_horizon", "to_plan_actions", "track_start",
           "JointStart", "CompiledProblem", "domain_text", "write_compiled",
           "compile_window", "compile_windows"]
