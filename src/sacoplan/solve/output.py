"""Write a solution: ``plan.pddl`` (RULINGS §8), ``plan.json`` and ``summary.txt``.

All are rendered first and written as one set (``atomic.write_output_set``), so an interrupted
run leaves either the previous outputs or the new ones, never a mix.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from sacoplan.atomic import write_output_set
from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS, MODE_NAME
from sacoplan.plan.actions import Action, format_plan
from sacoplan.solve.bounds import bounds_text
from sacoplan.timefmt import format_seconds


def plan_header(inst: Instance, planner: str, score: tuple[int, ...],
                tiers: list[str]) -> list[str]:
    """The comment lines at the top of plan.pddl."""
    return [f"sacoplan plan for {inst.name} ({planner})",
            f"horizon {format_seconds(inst.horizon_start * 60)} = time 0, "
            f"{(inst.horizon_end - inst.horizon_start) * 60} s",
            "score " + ", ".join(f"{t}={v}" for t, v in zip(tiers, score, strict=True))]


def summary_text(inst: Instance, planner: str, actions: list[Action], report, seconds: float,
                 states: list[list], bounds: list | None = None) -> str:
    """The text of summary.txt: the plan, its score and bounds, and the planned states."""
    h0 = inst.horizon_start * 60
    n_seg = sum(a.name == "segment" for a in actions)
    lines = [f"instance   {inst.name}", f"planner    {planner}",
             f"solved in  {seconds:.2f} s",
             f"actions    {len(actions) - n_seg} joint actions, {n_seg} segments",
             f"valid      {report.valid}", "score      (most important tier first)"]
    for tier, value in zip(report.tiers, report.score, strict=True):
        lines.append(f"  {tier:<40} {value}")
    if bounds:
        lines.extend(bounds_text(bounds))
    lines.append("")
    lines.append("planned states at each configuration start "
                 "(A autotrack, P@a park, L@a lock/latch)")
    lines.append(f"{'time':<13} {'event':<34} " + " ".join(f"{j[-4:]:>6}" for j in JOINTS))
    for cfg, row in zip(inst.configurations, states, strict=True):
        cells = [("A" if m == 0 else f"{MODE_NAME[m][0].upper()}@{a}") for m, a in row]
        lines.append(f"{format_seconds(h0 + cfg.start_s):<13} "
                     f"{(cfg.event.id + ' ' + str(cfg.event.name))[:34]:<34} "
                     + " ".join(f"{c:>6}" for c in cells))
    return "\n".join(lines) + "\n"


def solution_data(inst: Instance, planner: str, actions: list[Action], report, seconds: float,
                  bounds: list | None = None) -> dict:
    """plan.json's content (also what ``solve --json`` prints)."""
    data = {"instance": inst.name, "planner": planner, "seconds": round(seconds, 3),
            "valid": report.valid, "score": dict(report.levels),
            "score_vector": list(report.score), "tiers": list(report.tiers)}
    if bounds:
        data["bounds"] = [b.as_dict() for b in bounds]
    data["actions"] = [{"start": a.start, "action": a.name, "args": list(a.args),
                        "duration": a.duration} for a in sorted(
                            actions, key=lambda a: (a.start, a.name != "segment", a.args))]
    return data


def judged_states(inst: Instance, report) -> list[list[tuple[int, int]]]:
    """Planned (mode, angle) of every joint (JOINTS order) at each configuration start, as the
    validator judged them: the ``states`` of ``write_solution``."""
    from sacoplan.model.joints import MODE_CODE

    rows = []
    for cfg in report.configurations:
        rows.append([(MODE_CODE.get(cfg.joints[j].mode, 0), cfg.joints[j].angle)
                     if j in cfg.joints else (0, 0) for j in JOINTS])
    while len(rows) < len(inst.configurations):
        rows.append([(0, 0)] * len(JOINTS))
    return rows


def write_solution(out: Path, inst: Instance, planner: str, actions: list[Action], report,
                   seconds: float, states: list[list],
                   extra: Mapping[str, bytes | str] | None = None,
                   bounds: list | None = None) -> list[Path]:
    """OUT/plan.pddl, plan.json, summary.txt and any ``extra`` files (name -> content), as one
    set; returns the paths written. ``bounds``: the plan's tiers against their lower bounds
    (``solve.bounds``), shown in summary.txt and plan.json."""
    header = plan_header(inst, planner, report.score, report.tiers)
    plan_text = format_plan(actions, header)
    data = solution_data(inst, planner, actions, report, seconds, bounds)
    summary = summary_text(inst, planner, actions, report, seconds, states, bounds)
    files = {"plan.pddl": plan_text, "plan.json": json.dumps(data, indent=1) + "\n",
             "summary.txt": summary, **(extra or {})}
    return write_output_set(out, files)
