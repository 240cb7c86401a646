"""The bounds of a whole horizon: both sides' optima and per-joint paths assembled into a
lower bound per score tier (``horizon_bounds``), and a plan's score against it.

Why: the solver, the exact search and the summary judge plans against these; the sides can be
computed apart (``side_bounds``, ``solve.split``) and combined (``combine_bounds``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import MODE_CODE, A, K, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import SIDES
from sacoplan.optimize.keys import INF, KeyCodec
from sacoplan.optimize.side import SideOptimum, array_cells, optimize_side
from sacoplan.rules.colours import required_fixed_modes
from sacoplan.rules.preferences import CONFIG_LEVELS, PLAN_LEVELS, Preferences
from sacoplan.solve.bounds.codec import PlanCodec
from sacoplan.solve.bounds.paths import joint_paths
from sacoplan.solve.bounds.project import side_projections
from sacoplan.solve.bounds.relax import ride_possible
from sacoplan.solve.evaluate import side_levels

OptimumFn = Callable[[Configuration, str], SideOptimum]


@dataclass(frozen=True)
class TierBound:
    """One tier of a plan against its lower bound (``bound`` None: no valid bound known)."""

    tier: str
    value: int
    bound: int | None
    optimal: bool  # value meets the bound on this tier and on every tier above

    @property
    def gap(self) -> int | None:
        """Value minus bound: how far the plan may be from optimal on this tier."""
        return None if self.bound is None else self.value - self.bound

    def as_dict(self) -> dict:
        """The JSON form plan.json writes."""
        return {"tier": self.tier, "value": self.value, "bound": self.bound, "gap": self.gap,
                "optimal": self.optimal}


@dataclass
class HorizonBounds:
    """What the bounds of one instance need, computed once: the optima, their projections,
    and the per-joint paths for the lexicographic plan tiers."""

    prefs: Preferences
    config_levels: dict[str, int]  # Σ over configurations and sides of the optimum's levels
    plan_tiers: list[int]  # tiers made of plan levels only, when all config tiers precede
    plan_bound: list[int] | None  # lexicographic per-joint bound on those tiers (summed)
    guides: dict[str, list[Target]]  # joint -> a least relaxed state per configuration
    _stages: dict[str, list[list[Target]]]
    _rides: list[bool]
    _initial: dict[str, Target]
    _single: dict[int, int]
    _optimum: OptimumFn
    _inst: Instance
    config_extra: tuple[int, ...] | None = None  # raise of the configuration bound (tighten)
    _lazy_sides: tuple[str, ...] = ()  # sides whose ``_stages`` are recomputed when asked

    def stages(self) -> dict[str, list[list[Target]]]:
        """Each joint's projections per configuration from configuration 1 on (the sides
        computed in another process recomputed here, on the first call)."""
        if self._lazy_sides:
            have = dict(self._stages)
            for side in self._lazy_sides:
                have.update({j: s[1:] for j, s in
                             side_stages(self._inst, self._optimum, side)[1].items()})
            self._stages.clear()
            for j in [j for side in SIDES for j in (sarj_of(side), *side_bgas(side))]:
                if j in have:
                    self._stages[j] = have[j]
            self._lazy_sides = ()
        return self._stages

    def evaluate(self, score: tuple[int, ...] | list[int]) -> list[TierBound]:
        """Each tier of a plan's score against its bound, in preference order."""
        prefs = self.prefs
        names = prefs.tier_names()
        cfg_part = prefs.score({k: v for k, v in self.config_levels.items()
                                if k in CONFIG_LEVELS})
        if self.config_extra:
            cfg_part = tuple(a + b for a, b in zip(cfg_part, self.config_extra, strict=True))
        out: list[TierBound] = []
        tight = True
        config_tight = True
        for t, (tier, value) in enumerate(zip(prefs.tiers, score, strict=True)):
            has_cfg = any(n in CONFIG_LEVELS for n, _ in tier)
            if t in self.plan_tiers:
                j = self.plan_tiers.index(t)
                if not config_tight:
                    bound = 0  # the plan's states need not be optimal ones: no path bound
                elif tight and self.plan_bound is not None:
                    bound = self.plan_bound[j]
                else:
                    bound = self._single_plan_tier(t)
            elif tight or not has_cfg:
                bound = cfg_part[t]  # plan levels in a mixed tier counted 0
            else:
                bound = self._single_config_tier(t)
            tight = tight and value == bound
            if has_cfg:
                config_tight = config_tight and value == bound
            out.append(TierBound(names[t], int(value), bound, tight))
        return out

    def _single_config_tier(self, t: int) -> int:
        """Σ over configurations of the least config part of tier t alone (valid whatever
        the tiers above do). ``evaluate`` asks this for every tier with configuration levels
        after the first one the plan misses, so they are computed together, in one pass
        over the side optima sharing each array's cells (``array_cells``)."""
        if t not in self._single:
            later = [u for u in range(t, len(self.prefs.tiers)) if u not in self._single
                     and u not in self.plan_tiers
                     and any(n in CONFIG_LEVELS for n, _ in self.prefs.tiers[u])]
            if t not in later:
                later.insert(0, t)
            ones = [Preferences(tiers=(self.prefs.tiers[u],)) for u in later]
            codecs = [KeyCodec.build(one) for one in ones]
            memo: dict[int, list[int]] = {}
            totals = [0] * len(later)
            for cfg in self._inst.configurations:
                for side in SIDES:
                    opt = self._optimum(cfg, side)
                    hit = memo.get(id(opt))
                    if hit is None:
                        cells = [array_cells(x) for x in opt.tables]
                        hit = memo[id(opt)] = [
                            optimize_side(opt.tables, opt.contingency, one, codec=codec,
                                          names=opt.names, side=side, cells=cells).score[0]
                            for one, codec in zip(ones, codecs, strict=True)]
                    totals = [a + b for a, b in zip(totals, hit, strict=True)]
            for u, total in zip(later, totals, strict=True):
                self._single[u] = total
        return int(self._single[t])

    def _single_plan_tier(self, t: int) -> int:
        key = -1 - t
        if key not in self._single:
            codec = PlanCodec.build(self.prefs, [t], len(self._inst.configurations))
            if codec is None:
                self._single[key] = 0
            else:
                stages = self.stages()
                names = list(stages)
                total = 0
                for k, _ in joint_paths([self._initial[j] for j in names],
                                        [stages[j] for j in names], self._rides, codec):
                    total += codec.decode(k)[0] if k < INF else 0
                self._single[key] = total
        return int(self._single[key] or 0)


def initial_levels(inst: Instance, cfg: Configuration, side: str) -> dict[str, int] | None:
    """Configuration levels of the initial state in the first configuration, which every
    plan holds there (judged at time 0); a lock the loads rules do not require counts as Park
    (it may be held on). None if the initial state breaks a rule there."""
    joints = [sarj_of(side), *side_bgas(side)]
    targets = []
    for j in joints:
        s = inst.initial_state[j]
        m = MODE_CODE[s.mode]
        targets.append(Target(m, None if m == A else s.angle))
    levels = side_levels(inst, cfg, side, targets)
    if levels is None:
        return None
    sarj = targets[0]
    required = set()
    for i, (array, bga) in enumerate(zip(SIDES[side], targets[1:], strict=True)):
        if sarj.mode != A and bga.mode != A:
            assert sarj.angle is not None and bga.angle is not None  # fixed: an angle
            need_s, need_b = required_fixed_modes(inst.array_tables(cfg, array).L,
                                                  sarj.angle, bga.angle)
            if need_s == K:
                required.add(0)
            if need_b == K:
                required.add(1 + i)
    for i, t in enumerate(targets):
        if t.mode == K and i not in required:
            levels["mode"] -= 1
    return levels


@dataclass(frozen=True)
class SideBounds:
    """One side's part of the bounds (``side_bounds``): the two sides share nothing but the
    instance, so each can be computed where that side is planned (``solve.split``)."""

    side: str
    config_levels: dict[str, int]  # Σ over configurations of this side's optimum's levels
    plan_bound: list[int] | None  # Σ over its joints; None: a joint has no path (or no codec)
    complete: bool  # every joint has a path (False: ``guides`` stops before the first without)
    guides: dict[str, list[Target]]
    stages: dict[str, list[list[Target]]] | None  # None: not carried (``HorizonBounds.stages``)


@dataclass(frozen=True)
class PlanSetup:
    """What every side's plan-tier bound needs, computed once per instance (``plan_setup``;
    ``guides`` uses it too)."""

    initial: dict[str, Target]
    rides: list[bool]
    plan_tiers: list[int]
    codec: PlanCodec | None


def plan_setup(inst: Instance, prefs: Preferences) -> PlanSetup:
    """The initial states, rides, plan tiers and codec of ``inst``: shared by the sides' bounds
    and the guides (``guides``) so each computes them once."""
    configs = inst.configurations
    initial = {j: Target(MODE_CODE[s.mode], None if MODE_CODE[s.mode] == A else s.angle)
               for j, s in inst.initial_state.items()}
    rides = [ride_possible(inst, configs, i) for i in range(1, len(configs))]
    cfg_idx = [t for t, tier in enumerate(prefs.tiers) if any(n in CONFIG_LEVELS
                                                              for n, _ in tier)]
    plan_idx = [t for t, tier in enumerate(prefs.tiers) if any(n in PLAN_LEVELS
                                                               for n, _ in tier)]
    ordered = not cfg_idx or not plan_idx or max(cfg_idx) < min(plan_idx)
    plan_tiers = plan_idx if ordered else []
    codec = PlanCodec.build(prefs, plan_tiers, len(configs)) if plan_tiers else None
    return PlanSetup(initial, rides, plan_tiers, codec)


def side_stages(inst: Instance, optimum: OptimumFn, side: str
                ) -> tuple[dict[str, int], dict[str, list[list[Target]]]]:
    """The side's configuration levels (Σ of its optima; the initial state's in configuration
    0) and each of its joints' projections per configuration. Raises the optimizer's
    PlanningError where a configuration has no legal state on this side."""
    levels = dict.fromkeys(CONFIG_LEVELS, 0)
    joints = [sarj_of(side), *side_bgas(side)]
    stages: dict[str, list[list[Target]]] = {j: [] for j in joints}
    memo: dict[int, list[list[Target]]] = {}
    for ci, cfg in enumerate(inst.configurations):
        opt = optimum(cfg, side)
        if opt.infeasible is not None:
            raise PlanningError(opt.infeasible.message())
        first = initial_levels(inst, cfg, side) if ci == 0 else None
        for k, v in (first or opt.levels).items():
            levels[k] += v
        proj = memo.get(id(opt))
        if proj is None:
            proj = memo[id(opt)] = side_projections(opt)
        for j, states in zip(joints, proj, strict=True):
            stages[j].append(states)
    return levels, stages


def side_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn, side: str, *,
                keep_stages: bool = True, setup: PlanSetup | None = None) -> SideBounds:
    """One side's part of ``horizon_bounds``. ``keep_stages``: keep the projections (a
    megabyte for four weeks; a process that sends the part elsewhere leaves them out, and
    ``HorizonBounds.stages`` recomputes them should a bound need them). ``setup``: the
    instance's ``plan_setup``, when the caller has it."""
    setup = setup or plan_setup(inst, prefs)
    levels, stages = side_stages(inst, optimum, side)
    later = {j: s[1:] for j, s in stages.items()}  # configuration 0 holds the initial state
    guides: dict[str, list[Target]] = {}
    plan_bound = None
    complete = True
    codec = setup.codec
    if codec is not None:
        plan_bound = [0] * len(setup.plan_tiers)
        names = list(later)
        paths = joint_paths([setup.initial[j] for j in names], [later[j] for j in names],
                            setup.rides, codec)
        for j, (k, path_of) in zip(names, paths, strict=True):
            if k >= INF:
                plan_bound = None  # no sequence of optimal states at all: no plan meets the
                complete = False  # configuration bound, and its tiers are judged without it
                break
            guides[j] = [setup.initial[j], *path_of()]
            plan_bound = [a + b for a, b in zip(plan_bound, codec.decode(k), strict=True)]
    return SideBounds(side, levels, plan_bound, complete, guides,
                      later if keep_stages else None)


def combine_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn,
                   parts: list[SideBounds], setup: PlanSetup | None = None) -> HorizonBounds:
    """The bounds of ``inst`` from its sides' parts (in ``SIDES`` order). The guides stop at
    the first joint without a path, as one pass over every joint would."""
    setup = setup or plan_setup(inst, prefs)
    levels = dict.fromkeys(CONFIG_LEVELS, 0)
    guides: dict[str, list[Target]] = {}
    plan_bound: list[int] | None = [0] * len(setup.plan_tiers) if setup.codec else None
    complete = True
    stages: dict[str, list[list[Target]]] = {}
    lazy = []
    for part in parts:
        for k, v in part.config_levels.items():
            levels[k] += v
        if complete:
            guides.update(part.guides)
            complete = part.complete
        if plan_bound is not None:
            plan_bound = (None if part.plan_bound is None else
                          [a + b for a, b in zip(plan_bound, part.plan_bound, strict=True)])
        if part.stages is None:
            lazy.append(part.side)
        else:
            stages.update(part.stages)
    return HorizonBounds(prefs=prefs, config_levels=levels, plan_tiers=setup.plan_tiers,
                         plan_bound=plan_bound, guides=guides, _stages=stages,
                         _rides=setup.rides, _initial=setup.initial, _single={},
                         _optimum=optimum, _inst=inst, _lazy_sides=tuple(lazy))


def horizon_bounds(inst: Instance, prefs: Preferences, optimum: OptimumFn) -> HorizonBounds:
    """Bounds of ``inst`` under ``prefs``; ``optimum(cfg, side)`` gives each side's exact
    optimum (the candidate function's memoised one). Raises the optimizer's PlanningError
    where a configuration has no legal state (the first such, in configuration order)."""
    for cfg in inst.configurations:
        for side in SIDES:
            opt = optimum(cfg, side)
            if opt.infeasible is not None:
                raise PlanningError(opt.infeasible.message())
    setup = plan_setup(inst, prefs)
    return combine_bounds(inst, prefs, optimum,
                          [side_bounds(inst, prefs, optimum, side, setup=setup)
                           for side in SIDES], setup)


def bounds_text(bounds: list[TierBound]) -> list[str]:
    """The summary's lines: per tier value, bound, gap, and "optimal" where they meet."""
    lines = ["bounds     (lower bound per tier given the tiers above, docs/optimizer.md)",
             f"  {'tier':<40} {'value':>8} {'bound':>8} {'gap':>8}"]
    for b in bounds:
        bound = "-" if b.bound is None else str(b.bound)
        gap = "-" if b.gap is None else str(b.gap)
        lines.append(f"  {b.tier:<40} {b.value:>8} {bound:>8} {gap:>8}"
                     + ("  optimal" if b.optimal else ""))
    return lines
