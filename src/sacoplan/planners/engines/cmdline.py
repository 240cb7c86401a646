"""Any command-line PDDL 2.1 planner, run on the very files ``sacoplan compile`` writes.

``sacoplan solve --planner-cmd 'CMD … {domain} {problem} [{plan}]'`` and the named profiles
(``--planner optic``: ``optic-clp -N {domain} {problem}``; ``popf``) run here. Why the files
as written and not UP's ``PDDLPlanner``: that path parsed our text with ``PDDLReader`` and
wrote it again with ``PDDLWriter``, so the planner got another problem than a user running it
by hand (OPTIC reported ``INTERNAL_ERROR`` on easy-2's first window through it, and solved the
written file in 0.1 s); here the planner reads what the user would give it, so what sacoplan
measures is what the user gets, and its plan needs no renaming.

Where the plan is read: ``{plan}`` when the command names it — or, as some planners write,
the highest of the numbered ``{plan}.1``, ``{plan}.2``, … — else standard output. Several
plans (an anytime planner's improving ones) are read by the shared rule of ``planlines``: the
last *complete* one. The planner is stopped at the time the worker has (its process tree
killed), and a plan it was writing then does not count: on standard output the block cut off
at the end, in numbered files the last one unless it ends with a newline.
"""

from __future__ import annotations

import re
import shlex
import shutil
import signal
import subprocess
import time
from pathlib import Path
from typing import TYPE_CHECKING

from sacoplan.planners.engines.adapter import DOMAIN_FILE, PROBLEM_FILE, EngineAdapter
from sacoplan.planners.engines.planlines import last_complete_plan
from sacoplan.planners.engines.proc import kill_tree
from sacoplan.planners.engines.result import EngineOutcome
from sacoplan.planners.engines.spec import EngineSpec
from sacoplan.planners.engines.status import EngineStatus

if TYPE_CHECKING:  # pragma: no cover
    from sacoplan.planners.engines.problem import EngineProblem

__all__ = ["CommandLineAdapter", "command_argv", "command_template", "PLAN_FILE",
           "PLACEHOLDERS"]

# seconds kept back from the worker's time for it to read the plan and write its result
RESULT_MARGIN_S = 0.3
PLAN_FILE = "plan.txt"  # what {plan} names, in the run's folder
STDOUT_FILE = "planner-stdout.txt"
STDERR_FILE = "planner-stderr.txt"
PLACEHOLDERS = ("{domain}", "{problem}", "{plan}")
_UNSOLVABLE = re.compile(r"unsolvable|no solution|no plan (?:exists|found|will)",
                         re.IGNORECASE)


def command_template(spec: EngineSpec, options: dict) -> str:
    """The command line to run: the user's (``options["command"]``) or the profile's."""
    return str(options.get("command") or spec.command or "")


def command_argv(template: str, folder: Path) -> list[str]:
    """``template`` split as a shell would (no shell runs it) with the placeholders replaced by
    the run's files; ValueError when it cannot be split or names neither file."""
    words = shlex.split(template)
    if not words:
        raise ValueError("the planner command is empty")
    if "{domain}" not in template or "{problem}" not in template:
        raise ValueError("the planner command must name {domain} and {problem} (the files "
                         f"to read), got {template!r}")
    files = {"{domain}": folder / DOMAIN_FILE, "{problem}": folder / PROBLEM_FILE,
             "{plan}": folder / PLAN_FILE}
    out = []
    for w in words:
        for key, path in files.items():
            w = w.replace(key, str(path))
        out.append(w)
    return out


def executable_problem(template: str) -> str | None:
    """Why ``template``'s program cannot be run here (not on PATH, not executable), or None."""
    try:
        words = shlex.split(template)
    except ValueError as exc:
        return f"cannot split the command ({exc})"
    if not words:
        return "the planner command is empty"
    exe = words[0]
    if shutil.which(exe) is None:
        return f"{exe} is not on PATH (nor an executable file)"
    return None


def _numbered(plan: Path) -> list[Path]:
    found = []
    for p in plan.parent.glob(plan.name + ".*"):
        suffix = p.name[len(plan.name) + 1:]
        if suffix.isdigit():
            found.append((int(suffix), p))
    return [p for _, p in sorted(found)]


def _plan_text(folder: Path, names_plan: bool, ended: bool) -> tuple[str, bool, str]:
    """The output the plan is read from, whether it is whole, and where it came from."""
    if names_plan:
        plan = folder / PLAN_FILE
        numbered = _numbered(plan)
        if numbered:
            last = numbered[-1].read_text(errors="replace")
            if ended or last.endswith("\n") or len(numbered) == 1:
                return last, ended or last.endswith("\n"), numbered[-1].name
            return numbered[-2].read_text(errors="replace"), True, numbered[-2].name
        if plan.exists():
            return plan.read_text(errors="replace"), ended, PLAN_FILE
        return "", ended, PLAN_FILE
    return (folder / STDOUT_FILE).read_text(errors="replace"), ended, "standard output"


def _tail(folder: Path) -> str:
    lines: list[str] = []
    for name in (STDERR_FILE, STDOUT_FILE):
        try:
            text = (folder / name).read_text(errors="replace")
        except OSError:
            continue
        lines += [ln.strip() for ln in text.splitlines() if ln.strip()][-2:]
    return " | ".join(lines)[-300:]


def run_command(template: str, folder: Path, seconds: float) -> EngineOutcome:
    """Run the planner command on ``folder``'s files for at most ``seconds``; its plan as
    plan lines."""
    try:
        argv = command_argv(template, folder)
    except ValueError as exc:
        return EngineOutcome(EngineStatus.ERROR, (), str(exc))
    t0 = time.monotonic()
    with open(folder / STDOUT_FILE, "wb") as out, open(folder / STDERR_FILE, "wb") as err:
        try:
            child = subprocess.Popen(argv, cwd=folder, stdin=subprocess.DEVNULL, stdout=out,
                                     stderr=err, start_new_session=True)
        except OSError as exc:
            return EngineOutcome(EngineStatus.ERROR, (), f"{argv[0]}: cannot run ({exc})")
        try:
            rc = child.wait(timeout=max(0.5, seconds - RESULT_MARGIN_S))
            ended = True
        except subprocess.TimeoutExpired:
            kill_tree(child.pid)
            rc = child.wait()
            ended = False
    kill_tree(child.pid, include_self=False)
    took = time.monotonic() - t0
    text, whole, where = _plan_text(folder, "{plan}" in template, ended)
    plan = last_complete_plan(text, ended=whole)
    exe = Path(argv[0]).name
    if plan:
        how = "exited 0" if ended and rc == 0 else (f"exited {rc}" if ended else
                                                    f"stopped after {took:.0f} s")
        return EngineOutcome(EngineStatus.SOLVED, tuple(p.text() for p in plan),
                             f"{exe}: plan from {where} ({how})")
    if not ended:
        return EngineOutcome(EngineStatus.TIMEOUT, (),
                             f"{exe}: no complete plan in {took:.0f} s")
    tail = _tail(folder)
    if rc < 0:
        try:
            sig = signal.Signals(-rc).name
        except ValueError:
            sig = str(-rc)
        return EngineOutcome(EngineStatus.ERROR, (), f"{exe}: killed by signal {sig}"
                             + (f" ({tail})" if tail else ""))
    chatter = (folder / STDOUT_FILE).read_text(errors="replace")[-20000:]
    if _UNSOLVABLE.search(chatter):
        return EngineOutcome(EngineStatus.UNSOLVABLE, (), f"{exe}: says no plan exists "
                             f"(exit {rc}): {tail}")
    return EngineOutcome(EngineStatus.ERROR, (), f"{exe}: exited {rc} without a plan in "
                         f"{where}" + (f": {tail}" if tail else ""))


class CommandLineAdapter(EngineAdapter):
    """A planner binary on the PDDL files as written (``write_inputs``: the text a user gets
    from ``sacoplan compile``, or a profile's copy of it)."""

    def write_inputs(self, spec: EngineSpec, problem: EngineProblem, workdir: Path
                     ) -> dict[str, str]:
        """The files as written; with a profile's transforms (POPF), the copy they make,
        written by the model's writer. A problem that is only text gets no transforms."""
        reading = spec.reading_for(problem)
        source = getattr(problem, "up_problem", None)
        if reading is None or not reading.transforms or source is None:
            return super().write_inputs(spec, problem, workdir)
        from sacoplan.pddl.writer import domain_text, problem_text
        from sacoplan.planners.engines.profiles.popf import domain_of
        from sacoplan.planners.engines.profiles.transform import apply_transforms

        changed, _ = apply_transforms(reading.transforms, source)
        domain = domain_of(changed)
        (workdir / DOMAIN_FILE).write_text(domain_text(domain), encoding="utf-8")
        (workdir / PROBLEM_FILE).write_text(
            problem_text(changed, domain, list(getattr(problem, "header", ()))),
            encoding="utf-8")
        return {}

    def unavailable(self, spec: EngineSpec) -> str | None:
        """A profile needs its program on PATH; ``--planner-cmd`` names its own."""
        if spec.command:
            return executable_problem(spec.command)
        return super().unavailable(spec)

    def solve(self, spec: EngineSpec, workdir: Path, seconds: float, options: dict
              ) -> EngineOutcome:
        """Run the command on the written files."""
        template = command_template(spec, options)
        why = executable_problem(template)
        if why is not None:
            return EngineOutcome(EngineStatus.UNAVAILABLE, (), why)
        return run_command(template, workdir, seconds)
