"""Branch and bound over one side's whole horizon, within a declared search space.

Why: the horizon DP (``solve.horizon``) keeps one label per (state, start, directions) and
caps what it carries, so it is exact over less than its candidate lists span. This search is
exact over the space it is given: depth first over configurations, every listed state of
every configuration (plus "stay where you are"), every first-turn direction, each transition
scheduled by ``plan_side`` at the fixed configuration starts; a node is cut when its score so
far plus the sum of the remaining configurations' exact optima is no better than the best
plan found (admissible: every later configuration scores at least its optimum, plan tiers at
least 0), or when a node with the same configuration and the same joint labels (which decide
everything after) was reached with no worse score. Anytime: the best plan so far is kept.

What "complete" means here (docs/optimizer.md, "--exact"): every plan whose planned states are
in the lists, at these configuration starts, with transitions as ``plan_side`` places them, has
been covered. It is *not* a proof over every legal plan: other event times, other placements
of a turn, states outside the lists are not in the space. Proofs over every legal plan come
from the bounds (``solve.bounds``, ``solve.tighten``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import BGA_RATE, MODE_CODE, A, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import ATTITUDE_HOLD
from sacoplan.plan.actions import Action
from sacoplan.rules.preferences import LEVELS, Preferences
from sacoplan.solve.evaluate import side_levels
from sacoplan.solve.horizon import Candidate, SideSolution, _first_directions, no_turn_windows
from sacoplan.solve.transition import JointLabel, close_autotracks, plan_side


@dataclass
class SearchResult:
    """One side's search: its best plan (if better than the incumbent) and whether the
    space was covered, which is what the output may claim."""

    side: str
    solution: SideSolution | None  # best plan of the side found (None: none found)
    score: tuple[int, ...] | None  # its score as the search counts it
    complete: bool  # the whole space was covered (not stopped by a limit)
    nodes: int  # transitions scheduled


def _add(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(x + y for x, y in zip(a, b, strict=True))


def _norm(labels: list[JointLabel], t: int) -> tuple:
    """What of the labels decides the future from configuration start t: a joint free before
    t is as good as free at t; a fixed joint's ``since`` is never read again."""
    return tuple((lab.mode, lab.angle, lab.since if lab.mode == A else 0,
                  max(lab.free_at, t), lab.last_dir) for lab in labels)


def search_side(inst: Instance, side: str, configs: Sequence[Configuration], prefs: Preferences,
                lists: list[list[Candidate]], starts: list[int], optima: list[tuple[int, ...]],
                incumbent: tuple[int, ...] | None = None, *, node_limit: int | None = None,
                stop: Callable[[], bool] | None = None) -> SearchResult:
    """``lists[i]``: the states of configuration i in the space (levels computed);
    ``starts[i]``: its start; ``optima[i]``: its exact optimum's score (a lower bound on any
    state's there); ``incumbent``: a score to beat (None: any); ``stop()``: true when time is
    up. Returns the best plan strictly better than ``incumbent``, if one is found."""
    joints = [sarj_of(side), *side_bgas(side)]
    rates = [inst.timeline.sarj_rate] + [BGA_RATE] * 4
    windows = no_turn_windows(configs)
    end = configs[-1].end_s
    init = [inst.initial_state[j] for j in joints]
    labels0 = [JointLabel(MODE_CODE[s.mode], s.angle, 0, 0, +1 if MODE_CODE[s.mode] == A else 0)
               for s in init]
    plan_w = [prefs.weights(n) for n in ("direction-changes", "turn-distance", "lock-cycles")]
    rank = {name: t for t, tier in enumerate(prefs.tiers) for name, _ in tier}
    distance_first = rank.get("turn-distance", 99) < rank.get("direction-changes", 99)
    m = len(configs)
    zero = prefs.score(dict.fromkeys(LEVELS, 0))
    suffix = [zero] * (m + 1)  # Σ of the optima of configurations i..m-1
    for i in range(m - 1, -1, -1):
        suffix[i] = _add(suffix[i + 1], optima[i])
    scores = [[prefs.score(dict(c.levels)) for c in lst] for lst in lists]
    held: dict[tuple[int, tuple[Target, ...]], Candidate | None] = {}
    seen: dict[tuple, tuple[int, ...]] = {}
    cache: dict = {}
    best: list = [incumbent, None]  # score, (path of (cand, t, actions), tail)
    count = [0]
    stopped = [False]
    done = [False]  # a plan at the side's bound was found

    def hold(ci: int, labels: list[JointLabel]) -> Candidate | None:
        targets = tuple(Target(lab.mode, None if lab.mode == A else lab.angle)
                        for lab in labels)
        key = (ci, targets)
        if key not in held:
            lv = side_levels(inst, configs[ci], side, list(targets))
            held[key] = None if lv is None else Candidate(targets, tuple(lv.items()))
        return held[key]

    def children(ci: int, labels: list[JointLabel], t_prev: int):
        t = starts[ci]
        if ci and t < t_prev + 60:
            return []
        ride = ci > 0 and configs[ci - 1].event.name.kind == ATTITUDE_HOLD
        options = list(zip(lists[ci], scores[ci], strict=True))
        h = hold(ci, labels)
        if h is not None and all(c.targets != h.targets for c, _ in options):
            options.append((h, prefs.score(dict(h.levels))))
        out = []
        for cand, cs in options:
            for first in _first_directions(labels, cand.targets, False):
                count[0] += 1
                plan = plan_side(joints, labels, list(cand.targets), rates, t_prev, t, windows,
                                 t, t_prev + 1 if ride else None, first, cache,
                                 distance_first)
                if plan is None:
                    continue
                step = tuple(c + plan.direction_changes * wd + plan.distance * wt
                             + plan.locks * wl
                             for c, wd, wt, wl in zip(cs, *plan_w, strict=True))
                out.append((step, cand, plan))
        out.sort(key=lambda o: o[0])
        return out

    def dive(ci: int, labels: list[JointLabel], t_prev: int, acc: tuple[int, ...], path: list
             ) -> None:
        if stopped[0] or done[0]:
            return
        if ci == m:
            tail = close_autotracks(joints, labels, end, rates)
            if tail is not None and (best[0] is None or acc < best[0]):
                best[0], best[1] = acc, (list(path), tail)
                if acc == suffix[0]:
                    done[0] = True  # at the side's own bound: nothing can be better
            return
        if (node_limit is not None and count[0] >= node_limit) or (stop and stop()):
            stopped[0] = True
            return
        for step, cand, plan in children(ci, labels, t_prev):
            total = _add(acc, step)
            if best[0] is not None and _add(total, suffix[ci + 1]) >= best[0]:
                break  # children are sorted: no later one can do better
            key = (ci, _norm(plan.labels, starts[ci]))
            old = seen.get(key)
            if old is not None and old <= total:
                continue
            seen[key] = total
            path.append((cand, starts[ci], plan.actions))
            dive(ci + 1, plan.labels, starts[ci], total, path)
            path.pop()
            if stopped[0] or done[0]:
                return

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 4 * m + 200))  # one frame per stage
    dive(0, labels0, 0, zero, [])
    sol = None
    if best[1] is not None:
        path, tail = best[1]
        actions: list[Action] = list(tail)
        for _, _, acts in path:
            actions.extend(acts)
        levels: dict[str, int] = {}  # the validator scores the combined plan; not needed here
        sol = SideSolution(side=side, actions=actions, levels=levels,
                           states=[c for c, _, _ in path], starts=[t for _, t, _ in path])
    return SearchResult(side=side, solution=sol, score=best[0] if sol else None,
                        complete=not stopped[0], nodes=count[0])
