"""``CompiledProblem``: one compiled problem (the whole horizon or one window) as the UP object
model engines get, with what a caller needs to map a plan back to RULINGS §8; its PDDL text
comes from ``writer`` over the same objects, written once when first asked for."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any

import unified_planning.model as up_model

from sacoplan.atomic import write_output_set
from sacoplan.instance import Instance
from sacoplan.model.joints import K
from sacoplan.model.vocabulary import SIDES
from sacoplan.pddl.candidates import CandidateObject
from sacoplan.pddl.domain import LOCK_RUNS, build_domain
from sacoplan.pddl.facts import ProblemBuilder
from sacoplan.pddl.mapback import MAPBACK_FILE, mapback_of
from sacoplan.pddl.options import Options
from sacoplan.pddl.plans import JointStart
from sacoplan.pddl.weights import Scalarisation
from sacoplan.pddl.writer import domain_text as _domain_text
from sacoplan.pddl.writer import problem_text as _problem_text

__all__ = ["CompiledProblem", "domain_text", "write_compiled", "header", "problem_stats"]


def domain_text() -> str:
    """The domain file's text (``domains/iss-solar-arrays/domain.pddl``)."""
    return _domain_text(build_domain())


def _empty() -> Mapping[Any, Any]:
    return MappingProxyType({})


@dataclass(frozen=True)
class CompiledProblem:
    """One compiled PDDL problem (the horizon or one window) with what reading its plans back
    needs."""

    name: str
    up_problem: up_model.Problem
    header: tuple[str, ...]
    offset_s: int  # plan time 0 of this problem = this many seconds after the horizon start
    window: int | None  # window index, None for the horizon problem
    configuration: int | None  # the configuration this window leads into
    end_s: int  # plan time of the horizon end / of the window's configuration start
    scalarisation: Scalarisation
    stats: Mapping[str, int | float]
    candidates: Mapping[tuple[str, int], Sequence[CandidateObject]]
    config_starts: Mapping[int, int]  # configuration index -> plan time of its start
    # joint -> (absolute start, FROM angle) of the autotrack running at the problem's start
    # (a window's, or the horizon's for joints that start in Autotrack); ``sc-untrack``
    # stops it; in the horizon problem, one never stopped runs to the horizon end, where it
    # is at ``tracks_to_end[joint]``
    carried: Mapping[str, tuple[int, int]] = field(default_factory=_empty)
    tracks_to_end: Mapping[str, str] = field(default_factory=_empty)
    # (joint, FROM, TO) angle names -> the initial value of (autotrack-seconds J FROM TO) and
    # {duration: span object} for groundings with several durations (sc-autotrack-span)
    autotrack_initial: Mapping[tuple[str, str, str], int] = field(default_factory=_empty)
    autotrack_spans: Mapping[tuple[str, str, str], Mapping[int, str]] = field(
        default_factory=_empty)
    # a window's joint states at plan time 0 (its previous configuration's, checked)
    start: Mapping[str, JointStart] = field(default_factory=_empty)

    @property
    def is_window(self) -> bool:
        """Is this one window's problem (else the whole horizon)?"""
        return self.window is not None

    @property
    def domain_text(self) -> str:
        """The domain text every problem shares."""
        return domain_text()

    @cached_property
    def problem_text(self) -> str:
        """The problem's PDDL text, written once on first use."""
        return _problem_text(self.up_problem, build_domain(), list(self.header))


def header(inst: Instance, what: str, offset: int, sc: Scalarisation) -> tuple[str, ...]:
    """The comment lines at the top of a problem file: what it is, of which instance, its time
    offset and its metric."""
    from sacoplan.timefmt import format_seconds

    return (f"sacoplan compile: {inst.name}, {what}",
            f"offset_s {offset}: plan time 0 = {format_seconds(inst.horizon_start * 60 + offset)}"
            f" ({offset} s after the horizon start)",
            "tier weights " + " ".join(str(x) for x in sc.tier_weights),
            *sc.describe(),
            "plan-cost exact in doubles: " + ("yes" if sc.exact_below_2_53 else
                                               "no (exceeds 2^53; exact in rationals)"))


def problem_stats(b: ProblemBuilder, opts: Options, cands: Mapping[tuple[str, int],
                  Sequence[CandidateObject]]) -> dict[str, int | float]:
    """Sizes, and the number of ground actions the static facts allow (each §8 option, a
    choose per candidate, a check per candidate and joint — three lock-run variants for a
    locked one — the direction and phase bookkeeping)."""
    n_cands = sum(len(cs) for cs in cands.values())
    checks = sum(len(LOCK_RUNS) if m == K else 1
                 for cs in cands.values() for c in cs for m, _ in c.targets)
    movers = len({j for _, j, _, _ in opts.turn})
    events = b.count("event")
    spans = b.count("span")
    ground = (len(opts.turn) + len(opts.autotrack) + 2 * len(opts.lock) + len(opts.track)
              + len(opts.untrack) + events + n_cands + checks + 4 * movers + 2 * len(SIDES)
              + spans)
    return {"angles": b.count("angle"), "configurations": b.count("config"),
            "candidates": n_cands, "turns": len(opts.turn), "autotracks": len(opts.autotrack),
            "lock_angles": len(opts.lock), "untracks": len(opts.untrack), "spans": spans,
            "tracks": len(opts.track), "checks": checks, "ground_actions": ground,
            "timed_literals": sum(len(v) for v in b.problem.timed_effects.values())}


def write_compiled(out_dir: str | Path, horizon: CompiledProblem | None,
                   windows: Sequence[CompiledProblem] = (), plan_text: str | None = None,
                   *, instance: Instance) -> list[Path]:
    """``OUT/domain.pddl``, ``OUT/problem.pddl`` (horizon), ``OUT/plan.pddl`` (its complete
    plan, when given), ``OUT/windows/NNN/problem.pddl``, and beside each problem its
    ``mapback.json`` (``pddl.mapback``: how ``sacoplan validate --compiled`` reads a
    planner's plan of it back); written as one set (the previous set or this one, never a
    mix)."""
    domain = domain_text()
    files = {"domain.pddl": domain}

    def problem_files(folder: str, p: CompiledProblem) -> None:
        files[f"{folder}problem.pddl"] = p.problem_text
        files[f"{folder}{MAPBACK_FILE}"] = mapback_of(
            p, instance=instance.name,
            horizon_s=(instance.horizon_end - instance.horizon_start) * 60,
            configurations=len(instance.configurations), domain_text=domain,
            sarj_rate=instance.timeline.sarj_rate).dumps()

    if horizon is not None:
        problem_files("", horizon)
    if plan_text is not None:
        files["plan.pddl"] = plan_text
    for wp in windows:
        problem_files(f"windows/{wp.window:03d}/", wp)
    return write_output_set(Path(out_dir), files)
