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
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import A, K, P, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import SIDES, TABLE_TYPES
from sacoplan.optimize.keys import KeyCodec
from sacoplan.optimize.side import SideOptimum, optimize_side, state_index
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.horizon import Candidate, CandidateFn
from sacoplan.solve.restrict import keeps_stuck, stuck_message, stuck_on, stuck_tables
from sacoplan.solve.transition import JointLabel
from sacoplan.timefmt import format_minutes


def make_candidate_fn(inst: Instance, prefs: Preferences, k: int) -> CandidateFn:
    """``candidates(cfg, side, labels)``: the optimizer's states for one configuration and
    side (``optimizer_candidates``), then the guide state (``candidates.guides``, set by the
    solver from the per-joint paths of ``solve.bounds``: optimal states chosen for turn
    distance and direction over the whole horizon). Every list passes through ``finish``."""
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
    guided: dict[tuple[int, str], Candidate | None] = {}

    def optimizer_candidates(cfg: Configuration, side: str, labels: list[JointLabel] | None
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

    def guide(cfg: Configuration, side: str) -> Candidate | None:
        """The optimal side state nearest the guide paths' states (None without guides)."""
        paths = candidates.guides  # type: ignore[attr-defined]
        joints = [sarj_of(side), *side_bgas(side)]
        if not paths or any(j not in paths for j in joints):
            return None
        at = (cfg.index, side)
        if at not in guided:
            opt = optimum(cfg, side)
            states = [paths[j][cfg.index] for j in joints]
            current = [a for _, a in states]
            mode, angle = states[0]
            sarj = (P if mode == K else mode, angle)
            s = state_index(sarj[0], sarj[1], opt.n)
            ch = opt.choose(current, sarj=sarj if opt.side_keys[s] == opt.key else None)
            targets = (Target(*ch.sarj),) + tuple(Target(*b) for b in ch.bgas)
            guided[at] = Candidate(targets, tuple(ch.levels.items()))
        return guided[at]

    def finish(cfg: Configuration, side: str, out: list[Candidate]) -> list[Candidate]:
        """The one place every candidate list passes: a stuck joint keeps its state."""
        stuck = stuck_on(inst, cfg, side)
        return [c for c in out if keeps_stuck(stuck, c.targets)] if stuck else out

    def candidates(cfg: Configuration, side: str, labels: list[JointLabel] | None
                   ) -> list[Candidate]:
        out = optimizer_candidates(cfg, side, labels)
        g = guide(cfg, side)
        if g is not None and all(c.targets != g.targets for c in out):
            out = out + [g]
        return finish(cfg, side, out)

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
    candidates.guides = None  # type: ignore[attr-defined]
    return candidates
