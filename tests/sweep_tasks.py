"""Tasks for test_sweep's Dask cluster: top-level (the workers import this module by name, it is
on their PYTHONPATH), so they run on a real worker like the sweep's own task."""

from __future__ import annotations

import os
import time
from pathlib import Path


def square_blocking_once(flag_dir: str, item: int) -> int:
    """``item ** 2``; item 0, the first time, records its worker's pid and waits until the test
    has killed that worker (the test then creates ``go``, so the re-run does not wait)."""
    d = Path(flag_dir)
    if item == 0:
        with open(d / "attempts", "a") as fh:
            fh.write(f"{os.getpid()}\n")
        if not (d / "go").exists():
            (d / "pid.tmp").write_text(str(os.getpid()))
            os.replace(d / "pid.tmp", d / "pid")
            while not (d / "go").exists():
                time.sleep(0.05)
    return item * item


class CountsUnpickling:
    """Shared input that appends a line to ``log`` each time it is unpickled."""

    def __init__(self, log: str):
        self.log = log

    def __getstate__(self) -> dict:
        return {"log": self.log}

    def __setstate__(self, state: dict) -> None:
        self.log = state["log"]
        with open(self.log, "a") as fh:
            fh.write(f"{os.getpid()}\n")


def log_of(shared: CountsUnpickling, item: int) -> tuple[str, int]:
    return shared.log, os.getpid()


def square_waits_once(flag_dir: str, item: int) -> int:
    """``item ** 2``; item 0, the first time, writes its task key and waits for ``go``, so the
    test can cancel that task on the cluster while it runs."""
    from distributed import get_worker

    d = Path(flag_dir)
    if item == 0:
        with open(d / "attempts", "a") as fh:
            fh.write(f"{os.getpid()}\n")
        if not (d / "key").exists():
            (d / "key.tmp").write_text(str(get_worker().get_current_task()))
            os.replace(d / "key.tmp", d / "key")
            while not (d / "go").exists():
                time.sleep(0.05)
    return item * item
