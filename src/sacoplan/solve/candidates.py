"""Candidate planned states per configuration and side, from the exact optimizer.

Configurations that share their tables and contingency have the same optimum, so optima are
memoised by that signature (a four-week horizon repeats a few dozen contexts). Candidates mix
the k best states overall (nearest the joints' current angles among ties) with the best state
for each of the k best distinct SARJ states, so that the horizon search sees different SARJ
angles, not only different BGA tie-breaks.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import A, K, P, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import SIDES, TABLE_TYPES
from sacoplan.optimize.keys import KeyCodec
from sacoplan.optimize.side import SideOptimum, optimize_side, state_index
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.bounds import OptimumFn
from sacoplan.solve.horizon import Candidate
from sacoplan.solve.restrict import keeps_stuck, stuck_message, stuck_on, stuck_tables
from sacoplan.solve.transition import JointLabel
from sacoplan.timefmt import format_minutes


@dataclass(frozen=True, eq=False)  # compared and hashed by identity, as the function it was
class CandidateSource:
    """A solve's candidate lists, callable as a ``CandidateFn``, with the memoised optima they
    come from (``optimum``, which the bounds read too) and the guide paths whose states join
    them (``guides``, None until the bounds exist: ``with_guides`` gives the source with them)."""

    optimum: OptimumFn
    _listed: Callable[[Configuration, str, list[JointLabel] | None], list[Candidate]]
    _inst: Instance
    guides: Mapping[str, list[Target]] | None = None
    more_guides: tuple[Mapping[str, list[Target]], ...] = ()  # further guide paths
    extra: Mapping[tuple[int, str], list[Candidate]] | None = None  # (configuration, side)
    _guided: dict[tuple[int, str, int], Candidate | None] = field(default_factory=dict,
                                                                   repr=False)

    def with_guides(self, guides: Mapping[str, list[Target]] | None,
                    *more: Mapping[str, list[Target]] | None) -> CandidateSource:
        """The same optima and lists, plus each side's guide state (the bounds' per-joint
        paths: optimal states chosen for turn distance and direction over the horizon), one
        per guide map given (``solve.guides``: paths whose side states are optimal as a
        whole)."""
        return replace(self, guides=guides, more_guides=tuple(m for m in more if m),
                       _guided={})

    def with_extra(self, extra: Mapping[tuple[int, str], list[Candidate]]
                   ) -> CandidateSource:
        """The same source, plus given states per (configuration index, side): the coupled
        optima of the no-turn pairs (``solve.tighten``), which the optimizer's lists rarely
        hold."""
        return replace(self, extra=extra)

    def __call__(self, cfg: Configuration, side: str, labels: list[JointLabel] | None
                 ) -> list[Candidate]:
        out = self._listed(cfg, side, labels)
        added = [g for g in (self._guide(cfg, side, paths, n) for n, paths in
                             enumerate((self.guides, *self.more_guides))) if g is not None]
        if self.extra:
            added += self.extra.get((cfg.index, side), [])
        for g in added:
            if all(c.targets != g.targets for c in out):
                out = out + [g]
        # the one place every candidate list passes: a stuck joint keeps its state
        stuck = stuck_on(self._inst, cfg, side)
        return [c for c in out if keeps_stuck(stuck, c.targets)] if stuck else out

    def _guide(self, cfg: Configuration, side: str,
               paths: Mapping[str, list[Target]] | None, number: int = 0
               ) -> Candidate | None:
        """The optimal side state nearest the guide paths' states (None without guides)."""
        joints = [sarj_of(side), *side_bgas(side)]
        if not paths or any(j not in paths for j in joints):
            return None
        at = (cfg.index, side, number)
        if at not in self._guided:
            opt = self.optimum(cfg, side)
            states = [paths[j][cfg.index] for j in joints]
            current = [a for _, a in states]
            mode, angle = states[0]
            sarj = Target(P if mode == K else mode, angle)
            s = state_index(sarj[0], sarj[1], opt.n)
            ch = opt.choose(current, sarj=sarj if opt.side_keys[s] == opt.key else None)
            targets = (Target(*ch.sarj),) + tuple(Target(*b) for b in ch.bgas)
            self._guided[at] = Candidate(targets, tuple(ch.levels.items()))
        return self._guided[at]


def make_candidate_fn(inst: Instance, prefs: Preferences, k: int) -> CandidateSource:
    """The candidate source of one solve: for one configuration and side, the optimizer's
    states (``optimizer_candidates``), then the guide state once the solver gives the source
    its guides (``CandidateSource.with_guides``)."""
    codec = KeyCodec.build(prefs)
    memo: dict[tuple, SideOptimum] = {}
    # by configuration object too (kept, so that its id stays its own): the bounds, the lists
    # and the guides ask each configuration's optimum again and again, and its signature
    # (twenty table files, the stuck joints) cost more than the lookup
    by_cfg: dict[tuple[int, str], tuple[Configuration, SideOptimum]] = {}

    def optimum(cfg: Configuration, side: str) -> SideOptimum:
        hit = by_cfg.get((id(cfg), side))
        if hit is not None and hit[0] is cfg:
            return hit[1]
        opt = signed_optimum(cfg, side)
        by_cfg[id(cfg), side] = (cfg, opt)
        return opt

    def signed_optimum(cfg: Configuration, side: str) -> SideOptimum:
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

    def optimizer_candidates(cfg: Configuration, side: str, labels: list[JointLabel] | None
                             ) -> list[Candidate]:
        opt = optimum(cfg, side)
        stuck = stuck_on(inst, cfg, side)
        if stuck and not opt.feasible:
            raise PlanningError(stuck_message(cfg, side, stuck, opt.infeasible))
        if opt.infeasible is not None:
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

    return CandidateSource(optimum, optimizer_candidates, inst)
