"""Loading an instance for a command, and keeping it out of the garbage collector's passes."""

from __future__ import annotations

import gc
from pathlib import Path
from typing import Any

from sacoplan.instance import Instance, load_instance


def load_for_command(path: Path, **options: Any) -> Instance:
    """The instance at ``path``, moved to the collector's permanent generation.

    A command holds its instance until it exits, and the instance is cycle-free, yet every
    full collection walked its millions of objects again: at 52 weeks most of a validation's
    time after the solve was one such pass (docs/scale.md). ``gc.freeze`` is process-wide, so
    it is done here, where the process is a command, not in the library's ``load_instance``.
    """
    instance = load_instance(path, **options)
    gc.freeze()
    return instance
