"""Any planner's plan of a problem ``sacoplan compile`` wrote, judged by the flight rules
(``sacoplan validate --compiled DIR``).

``DIR`` is the folder ``compile`` wrote (its horizon ``problem.pddl``) or one window folder
``DIR/windows/NNN``; beside each problem lies its ``mapback.json`` (``pddl.mapback``). The
plan is read back to RULINGS §8 (``pddl.readback``) and judged exactly as a plan file: a
horizon plan over the horizon; a window plan over the window's span, from the window's
initial states to the configuration it leads into (``replan.cut.span_instance``), the
autotracks it carries in or leaves running judged for their angles, their minimum duration
left to the plans before and after it (docs/planners.md, "Bring your own planner").
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

from sacoplan.errors import InputError
from sacoplan.instance import Instance
from sacoplan.pddl.mapback import MAPBACK_FILE, MapBack, digest
from sacoplan.pddl.readback import ReadBack
from sacoplan.plan.actions import Action, angle_name
from sacoplan.replan.cut import cut_plan, span_instance
from sacoplan.rules import timing
from sacoplan.rules.preferences import DEFAULT, Preferences
from sacoplan.solve.segments import nominal_event_starts, segment_actions
from sacoplan.validate import ValidationReport, validate_plan

__all__ = ["CompiledFiles", "CompiledJudgement", "find_compiled", "judge_read_back"]


@dataclass(frozen=True)
class CompiledFiles:
    """A compiled problem's files and its map-back record, checked to belong together."""

    folder: Path
    domain: Path
    problem: Path
    mapback: MapBack


def _read(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"no {what} here: --compiled takes the folder `sacoplan compile` "
                         "wrote, or one of its windows/NNN folders", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {what} ({exc})", file=str(path)) from None


def find_compiled(folder: str | Path) -> CompiledFiles:
    """The problem, domain and ``mapback.json`` of ``folder``, refused (with the file named)
    when one is missing, unreadable, or changed since ``sacoplan compile`` wrote them."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError("--compiled takes a folder `sacoplan compile` wrote", file=str(root))
    problem = root / "problem.pddl"
    problem_text = _read(problem, "problem.pddl")
    record = root / MAPBACK_FILE
    try:
        mb = MapBack.from_json(json.loads(_read(record, MAPBACK_FILE)))
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        raise InputError(f"not a sacoplan map-back record ({type(exc).__name__}: {exc})",
                         file=str(record)) from None
    domain = root / "domain.pddl"
    if mb.is_window and not domain.exists():
        domain = root.parent.parent / "domain.pddl"
    domain_text = _read(domain, "domain.pddl")
    if digest(problem_text) != mb.problem_sha256:
        raise InputError(f"changed since `sacoplan compile` wrote it ({MAPBACK_FILE} "
                         "belongs to another text): compile again", file=str(problem))
    if digest(domain_text) != mb.domain_sha256:
        raise InputError(f"is not the domain {problem.name} was compiled with: compile "
                         "again", file=str(domain))
    return CompiledFiles(root, domain, problem, mb)


def check_instance(inst: Instance, files: CompiledFiles) -> None:
    """Refuse an instance other than the one ``files`` were compiled from."""
    mb = files.mapback
    horizon_s = (inst.horizon_end - inst.horizon_start) * 60
    if (len(inst.configurations), horizon_s) != (mb.configurations, mb.horizon_s):
        raise InputError(f"was compiled from instance {mb.instance} ({mb.configurations} "
                         f"configurations, {mb.horizon_s} s), not from {inst.name} "
                         f"({len(inst.configurations)} configurations, {horizon_s} s)",
                         file=str(files.folder / MAPBACK_FILE))


@dataclass(frozen=True)
class CompiledJudgement:
    """A compiled problem's plan judged: its §8 actions on the horizon's clock, the report
    (over the horizon, or the window's span, whose plan time 0 is the span's start) and the
    span judged (seconds from the horizon start)."""

    actions: tuple[Action, ...]
    report: ValidationReport
    span_s: tuple[int, int]
    window: int | None


def _open_to(tracks: dict[str, tuple[int, int]], end_s: int, sarj_rate: int
             ) -> list[Action]:
    """The autotracks a window plan leaves running, as actions to ``end_s``."""
    out = []
    for j, (t0, frm) in sorted(tracks.items()):
        d = end_s - t0
        to = timing.autotrack_end_angle(frm, d, timing.rate(j, sarj_rate))
        out.append(Action(t0, "autotrack", (j, angle_name(frm), angle_name(to)), d))
    return out


def judge_read_back(inst: Instance, files: CompiledFiles, plan: ReadBack,
                    prefs: Preferences = DEFAULT) -> CompiledJudgement:
    """Judge ``plan`` (read back from ``files``' problem) against the flight rules."""
    check_instance(inst, files)
    mb = files.mapback
    if not mb.is_window:
        report = validate_plan(inst, list(plan.actions), prefs)
        return CompiledJudgement(plan.actions, report, mb.span_s, None)
    lo, hi = mb.span_s
    span = span_instance(inst, lo, hi, dict(mb.start_states))
    end = hi + 60
    running = _open_to(plan.open_tracks, end, inst.timeline.sarj_rate)
    actions, carried_in = cut_plan([*plan.actions, *running], lo, span.initial_state)
    if not any(a.name == "segment" for a in actions):  # a window fixes its events' times
        actions += segment_actions(span, nominal_event_starts(span))
    report = validate_plan(span, actions, prefs)
    open_at = {a.joint: a.start - lo for a in running}
    # an autotrack carried in or left running is only part of one: its minimum duration is
    # judged with the plans before and after the window (RULINGS §5)
    kept = [v for v in report.violations
            if not (v.rule == "AUTOTRACK-MIN" and v.joint is not None
                    and ((v.time_s == 0 and v.joint in carried_in)
                         or open_at.get(v.joint) == v.time_s))]
    return CompiledJudgement(plan.actions, replace(report, violations=kept), mb.span_s,
                             mb.window)
