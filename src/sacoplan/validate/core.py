"""``validate_plan``: simulate, check, score — the one entry point for the CLI and planners."""

from __future__ import annotations

import time

from sacoplan.collector import collector_paused
from sacoplan.errors import InputError
from sacoplan.instance import Instance
from sacoplan.plan.actions import Action, parse_plan
from sacoplan.rules.preferences import DEFAULT, Preferences
from sacoplan.validate.checks import (
    check_autotrack_start,
    check_no_turn,
    check_sarj_before_bga,
    check_stuck,
    judge_configurations,
)
from sacoplan.validate.report import JudgedConfiguration, PlanViolation, ValidationReport
from sacoplan.validate.score import score_levels
from sacoplan.validate.segments import place_events
from sacoplan.validate.simulate import simulate, well_formed


def validate_plan(instance: Instance, actions: list[Action],
                  prefs: Preferences = DEFAULT) -> ValidationReport:
    """Check ``actions`` against every rule of docs/rules.md and score them.

    Never raises on a bad plan: everything wrong is a violation in the report (an action that
    could not come from a plan file is a SYNTAX violation and is left out of the simulation).
    """
    t0 = time.perf_counter()
    with collector_paused():  # no cycles made: see collector.py
        levels, configs, out = _judge(instance, actions)
    return ValidationReport(violations=out, levels=levels, score=prefs.score(levels),
                            tiers=prefs.tier_names(), configurations=configs,
                            horizon_start_s=instance.horizon_start * 60,
                            seconds=time.perf_counter() - t0)


def _judge(instance: Instance, actions: list[Action]
           ) -> tuple[dict[str, int], list[JudgedConfiguration], list[PlanViolation]]:
    """Levels, per-configuration scores and the sorted violations of ``actions``."""
    out: list[PlanViolation] = []
    kept = []
    for a in actions:
        why = well_formed(a)
        if why is None:
            kept.append(a)
        else:
            out.append(PlanViolation("SYNTAX", None, max(a.start, 0),
                                     f"({a.name} {' '.join(a.args)}): {why}", a.line))
    placement = place_events(instance, kept, out)
    timelines = simulate(kept, instance.initial_state, instance.timeline.sarj_rate, out)
    judged = judge_configurations(instance, placement, timelines, out)
    check_no_turn(instance, placement, timelines, out)
    check_sarj_before_bga(placement, timelines, out)
    check_autotrack_start(placement, kept, out)
    check_stuck(instance, timelines, out)
    levels, configs = score_levels(placement, timelines, judged)
    out.sort(key=lambda v: (v.time_s, v.rule, v.joint or ""))
    return levels, configs, out


def validate_plan_text(instance: Instance, text: str, source: str = "plan",
                       prefs: Preferences = DEFAULT) -> ValidationReport:
    """As ``validate_plan`` on a plan file's text; an unreadable line is a SYNTAX violation
    (the CLI instead stops with exit 2, naming the line)."""
    try:
        actions = parse_plan(text, source)
    except InputError as exc:
        line = int(exc.where.split()[-1]) if exc.where and exc.where.startswith("line ") else 0
        return ValidationReport(
            violations=[PlanViolation("SYNTAX", None, 0, str(exc), line)],
            levels={}, score=(), tiers=prefs.tier_names(), configurations=[],
            horizon_start_s=instance.horizon_start * 60)
    return validate_plan(instance, actions, prefs)
