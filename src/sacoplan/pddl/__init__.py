"""PDDL 2.1 compilation of the ISS solar-array problem (docs/pddl.md)."""

from sacoplan.pddl.compile import (
    CompiledProblem,
    compile_horizon,
    compile_window,
    compile_windows,
    domain_text,
    to_plan_actions,
    write_compiled,
)
from sacoplan.pddl.up import engine_env, to_up_problem

__all__ = ["CompiledProblem", "compile_horizon", "compile_window", "compile_windows",
           "domain_text", "to_plan_actions", "write_compiled", "to_up_problem", "engine_env"]
