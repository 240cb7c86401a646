"""The child process of ``run_engine``: ``python -m sacoplan.planners.engines.worker WORKDIR``.

Reads ``WORKDIR/job.json`` (engine, seconds left, options), lets the engine's adapter run it
on the input the parent wrote (``factory.adapter_for(spec.kind).solve``) and writes
``WORKDIR/result.json``. The parent kills this process (and whatever it spawned) at the
deadline, so nothing here needs to trust an engine's own timeout. Kept free of sacoplan's
heavier imports so it starts fast.
"""

from __future__ import annotations

import io
import json
import os
import sys
import time
import traceback
import warnings
from contextlib import redirect_stdout
from pathlib import Path

from sacoplan.planners.engines.adapter import JOB_FILE
from sacoplan.planners.engines.factory import ENGINES, adapter_for
from sacoplan.planners.engines.result import EngineOutcome, write_result
from sacoplan.planners.engines.status import EngineStatus

_T0 = time.monotonic()


def run_job(workdir: Path) -> EngineOutcome:
    """Run the job in ``workdir`` with the time its parent left it."""
    job = json.loads((workdir / JOB_FILE).read_text(encoding="utf-8"))
    spec = ENGINES[job["engine"]]
    seconds = float(job["deadline_in"]) - (time.monotonic() - _T0)
    return adapter_for(spec.kind).solve(spec, workdir, seconds, job.get("options") or {})


def _die_with_parent() -> None:
    """Linux: SIGKILL this worker when sacoplan dies, so an engine that ignores timeouts
    (TAMER) cannot outlive a killed or interrupted sacoplan."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGKILL))  # PDEATHSIG
    except (OSError, AttributeError):
        pass


def main(argv: list[str]) -> int:
    """The worker process: run one job, write its outcome, exit; killed with its parent."""
    _die_with_parent()
    workdir = Path(argv[1])
    warnings.simplefilter("ignore")
    chatter = io.StringIO()  # engines print to stdout; keep it for the log only
    try:
        with redirect_stdout(chatter):
            result = run_job(workdir)
    except Exception as exc:  # an engine's crash is a status for the parent, not a traceback
        msg = f"{type(exc).__name__}: {exc}".strip()
        result = EngineOutcome(EngineStatus.ERROR, (),
                               msg.splitlines()[0][:400] if msg else type(exc).__name__)
        (workdir / "traceback.txt").write_text(traceback.format_exc(), encoding="utf-8")
    (workdir / "engine-output.txt").write_text(chatter.getvalue(), encoding="utf-8")
    write_result(workdir, result)
    # no engine binary outlives the worker
    from sacoplan.planners.engines.proc import kill_tree

    kill_tree(os.getpid(), include_self=False)
    return 0


if __name__ == "__main__":
    code = main(sys.argv)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)  # an anytime engine's thread may still be inside its gRPC call
