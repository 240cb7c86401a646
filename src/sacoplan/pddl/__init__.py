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

__all__ = ["CompiledProblem", "compile_horizon", "compile_window", "compile_windows",
           "domain_text", "to_plan_actions", "write_compiled"]
