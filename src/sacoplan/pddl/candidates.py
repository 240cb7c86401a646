"""The planned states a compiled problem offers: ``PlanningModel``, shared by every problem.

What becomes a problem object is what the exact optimizer proposes: for each configuration and
side its k best states (plus the best state of each of its k best SARJ states), and the states
of the plans passed in (by default the built-in solver's), so the built-in plan is always a
plan of the compiled problem. Each candidate is judged by the rule book once, here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType

from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS, SIDE_JOINTS, A, K, Target, side_of
from sacoplan.model.vocabulary import SIDES
from sacoplan.pddl.plans import JointStart, histories, joint_starts_at, lock_runs
from sacoplan.plan.actions import Action
from sacoplan.rules import timing
from sacoplan.rules.colours import required_fixed_modes
from sacoplan.rules.preferences import DEFAULT, Preferences

__all__ = ["CandidateObject", "PlanningModel", "build_model", "plan_window_starts"]


@dataclass(frozen=True)
class CandidateObject:
    """A legal planned state of one side in one configuration, as a problem object."""

    name: str
    side: str
    configuration: int
    targets: tuple[Target, ...]  # SARJ first, then its four BGAs
    levels: MappingProxyType[str, int]  # configuration-level preference levels (colour, plain mode)
    required: MappingProxyType[str, bool]  # joint -> the loads rules require its lock/latch


def merge_spans(spans: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """Sorted, overlapping or touching spans joined: what the timed literals are written from."""
    out: list[tuple[int, int]] = []
    for lo, hi in sorted(spans):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


class PlanningModel:
    """One solver run's analysis of an instance: candidates per (side, configuration), the
    embedded plans' states and lock requirements. Built once (``build_model``), read by the
    horizon and every window compiled from it; never changed after construction."""

    def __init__(self, inst: Instance, prefs: Preferences, k: int,
                 plans: Sequence[list[Action]]) -> None:
        from sacoplan.solve.candidates import make_candidate_fn

        self.inst, self.prefs, self.k = inst, prefs, k
        self.cfgs = inst.configurations
        self.starts = [c.start_s for c in self.cfgs]
        self.end = (inst.horizon_end - inst.horizon_start) * 60
        self.sarj_rate = inst.timeline.sarj_rate
        self.no_turn = merge_spans([(c.start_s, c.end_s) for c in self.cfgs
                                    if c.event.no_turn])
        self.plans = [list(p) for p in plans]
        self.hist = [histories(p, inst.initial_state) for p in self.plans]
        cand_fn = make_candidate_fn(inst, prefs, k)
        self.cands: dict[tuple[str, int], list[CandidateObject]] = {}
        self.plan_states: list[list[dict[str, Target | None]]] = [
            [{j: h[j].state_at(t).target for j in JOINTS} for t in self.starts]
            for h in self.hist]
        for ci, cfg in enumerate(self.cfgs):
            for side in SIDES:
                joints = SIDE_JOINTS[side]
                seen: dict[tuple[Target, ...], CandidateObject] = {}
                proposals: list[tuple[Target, ...]] = []
                for st in self.plan_states:
                    tg = tuple(st[ci][j] for j in joints)
                    if all(t is not None for t in tg):
                        proposals.append(tg)  # type: ignore[arg-type]
                for c in cand_fn(cfg, side, None):
                    proposals.append(tuple(Target(t.mode, t.angle) for t in c.targets))
                for tg in proposals:
                    if tg in seen:
                        continue
                    cand = self._candidate(ci, side, tg, len(seen))
                    if cand is not None:
                        seen[tg] = cand
                self.cands[(side, ci)] = list(seen.values())
        self.plan_runs: list[list[dict[str, bool]]] = []
        for st in self.plan_states:
            req: list[dict[str, bool]] = []
            for ci in range(len(self.cfgs)):
                row: dict[str, bool] = {}
                for side in SIDES:
                    tg = tuple(st[ci][j] for j in SIDE_JOINTS[side])
                    match = self.find(side, ci, tg)  # type: ignore[arg-type]
                    if match is not None:
                        row.update(match.required)
                req.append(row)
            self.plan_runs.append(req)

    def _candidate(self, ci: int, side: str, tg: tuple[Target, ...], n: int
                   ) -> CandidateObject | None:
        from sacoplan.solve.evaluate import side_levels

        cfg = self.cfgs[ci]
        levels = side_levels(self.inst, cfg, side, [Target(m, a) for m, a in tg])
        if levels is None:
            return None
        joints = SIDE_JOINTS[side]
        required = dict.fromkeys(joints, False)
        sm, sa = tg[0]
        for array, bga, (bm, ba) in zip(SIDES[side], joints[1:], tg[1:], strict=True):
            if sm != A and bm != A:
                need_s, need_b = required_fixed_modes(self.inst.array_tables(cfg, array).L,
                                                      sa or 0, ba or 0)
                required[joints[0]] |= need_s == K
                required[bga] = need_b == K
        return CandidateObject(f"k{ci:03d}{side[0]}{n}", side, ci, tg,
                               MappingProxyType(dict(levels)), MappingProxyType(required))

    def find(self, side: str, ci: int, tg: tuple[Target, ...]) -> CandidateObject | None:
        """The candidate object of a side's states in configuration ``ci``, if the model offers
        it."""
        for c in self.cands.get((side, ci), []):
            if c.targets == tg:
                return c
        return None

    def rate(self, j: str) -> int:
        """Degrees per minute of joint ``j``."""
        return timing.rate(j, self.sarj_rate)

    def joint_targets(self, j: str, ci: int, top: int | None = None) -> tuple[Target, ...]:
        """Joint j's states in the candidates of configuration ci, each once in candidate
        order; with ``top``, only in the embedded plans' states and the ``top`` best optimizer
        candidates. A tuple, not a set: ``hash(None)`` changes from run to run, and the options
        (so the problem's object numbering) follow this order."""
        side = side_of(j)
        idx = SIDE_JOINTS[side].index(j)
        cands = self.cands[(side, ci)]
        if top is not None:
            cands = cands[:len(self.plans) + top]  # plan states come first
        return tuple(dict.fromkeys(c.targets[idx] for c in cands))

    def turn_ok(self, s: int, d: int) -> bool:
        """May a turn run from ``s`` for ``d`` seconds (it meets no no-turn event)?"""
        return all(not (s < w1 and s + d > w0) for w0, w1 in self.no_turn)


def _default_plans(inst: Instance, prefs: Preferences, plans: Sequence[list[Action]] | None
                   ) -> list[list[Action]]:
    if plans is not None:
        return list(plans)
    from sacoplan.solve.solver import solve

    return [solve(inst, prefs).actions]


def build_model(inst: Instance, prefs: Preferences = DEFAULT, k: int = 4,
                plans: Sequence[list[Action]] | None = None) -> PlanningModel:
    """The shared analysis; ``plans`` (default: the built-in solver's plan) are embedded."""
    return PlanningModel(inst, prefs, k, _default_plans(inst, prefs, plans))


def plan_window_starts(model: PlanningModel, plan_index: int = 0) -> list[dict[str, JointStart]]:
    """Each configuration's start state of every joint in one embedded plan, after the
    configuration's check (the lock run counts it)."""
    h = model.hist[plan_index]
    states = model.plan_states[plan_index]
    req = model.plan_runs[plan_index]
    runs = lock_runs(states, req, h, model.starts)
    return [joint_starts_at(h, runs, req, ci, t) for ci, t in enumerate(model.starts)]
