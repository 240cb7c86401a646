"""The exact per-configuration optimizer (docs/optimizer.md).

``optimize_side`` finds the best state of one SARJ and its four BGAs over every angle and mode
at once; ``optimize_configuration`` does both sides of a configuration of an instance.
"""

from sacoplan.optimize.configuration import ConfigOptimum, optimize_configuration
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.optimize.report import (
    ArrayBlame,
    ConfigInfeasibility,
    InfeasibleConfiguration,
    SideInfeasibility,
)
from sacoplan.optimize.side import (
    ModeKeys,
    SideChoice,
    SideOptimum,
    format_state,
    optimize_side,
    state_index,
    state_of,
)

__all__ = [
    "INF", "ArrayBlame", "ConfigInfeasibility", "ConfigOptimum", "InfeasibleConfiguration",
    "KeyCodec", "ModeKeys", "SideChoice", "SideInfeasibility", "SideOptimum", "format_state",
    "optimize_configuration", "optimize_side", "state_index", "state_of",
]
