"""Candidate planned states per configuration and side, from the exact optimizer.

Configurations that share their tables and contingency have the same optimum, so optima are
memoised by that signature (a four-week horizon repeats a few dozen contexts). Candidates mix
the k best states overall (nearest the joints' current angles among ties) with the best state
for each of the k best distinct SARJ states, so that the horizon search sees different SARJ
angles, not only different BGA tie-breaks.
"""

from __future__ import annotations

from dataclasses import replace

from sacoplan.errors import PlanningError
from sacoplan.model.configurations import Configuration
from sacoplan.model.instance import Instance
from sacoplan.model.vocabulary import SIDES, TABLE_TYPES
from sacoplan.optimize.keys import KeyCodec
from sacoplan.optimize.side import SideOptimum, optimize_side
from sacoplan.rules.colours import A
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.horizon import Candidate, CandidateFn
from sacoplan.solve.restrict import keeps_stuck, stuck_message, stuck_on, stuck_tables
from sacoplan.solve.transition import JointLabel, Target
from sacoplan.timefmt import format_minutes


def make_candidate_fn(inst: Instance, prefs: Preferences, k: int) -> CandidateFn:
    codec = KeyCodec.build(prefs)
    memo: dict[tuple, SideOptimum] = {}

    def optimum(cfg: Configuration, side: str) -> SideOptimum:
        stuck = stuck_on(inst, cfg, side)
        sig = (side, cfg.context.contingency,
               tuple(cfg.table(a, t).file for a in SIDES[side] for t in TABLE_TYPES), stuck)
        opt = memo.get(sig)
        if opt is None:
            tables = [inst.array_tables(cfg, a) for a in SIDES[side]]
            if stuck:
                tables = stuck_tables(tables, stuck)
            opt = optimize_side(tables, cfg.context.contingency, prefs, codec=codec,
                                names=SIDES[side], side=side)
            memo[sig] = opt
        return opt

    listed: dict[tuple, list[Candidate]] = {}

    def candidates(cfg: Configuration, side: str, labels: list[JointLabel] | None
                   ) -> list[Candidate]:
        opt = optimum(cfg, side)
        stuck = stuck_on(inst, cfg, side)
        if stuck and not opt.feasible:
            raise PlanningError(stuck_message(cfg, side, stuck, opt.infeasible))
        if not opt.feasible:
            where = f"configuration {cfg.index} ({cfg.event.id} {cfg.event.name}, " \
                    f"{format_minutes(cfg.start)})"
            raise PlanningError(replace(opt.infeasible, where=where).message())
        current = [None if lab.mode == A else lab.angle for lab in labels] if labels else None
        key = (id(opt), tuple(current) if current else None)
        if key not in listed:
            listed[key] = _list(opt, current)
            if stuck:  # the optimizer saw tables that allow nothing else; make sure
                listed[key] = [c for c in listed[key] if keeps_stuck(stuck, c.targets)]
        return listed[key]

    def _list(opt: SideOptimum, current: list[int | None] | None) -> list[Candidate]:
        choices = opt.k_best(k, current) + opt.k_best(k, current, per_sarj=True)
        out, seen = [], set()
        for ch in sorted(choices, key=lambda c: (c.key, c.distance)):
            targets = (Target(*ch.sarj),) + tuple(Target(*b) for b in ch.bgas)
            if targets not in seen:
                seen.add(targets)
                out.append(Candidate(targets, tuple(ch.levels.items())))
        return out

    candidates.optimum = optimum  # type: ignore[attr-defined]
    return candidates
