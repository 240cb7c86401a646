"""Whole-horizon optimisation of one side by dynamic programming over configurations.

Stages are configurations; the states of a stage are candidate planned states (the optimizer's
k best, plus the previous stage's states where they are still legal, so "stay put" through a
no-turn event is always on offer). An edge is feasible when ``plan_side`` can schedule the
transition in the time the timeline leaves; its cost adds the transition's direction changes,
turn distance and lock cycles to the target state's colour and mode levels. Scores are
preference vectors, which add up and compare lexicographically, so the DP's principle of
optimality holds per stage for the states it keeps (one best label per candidate).

``greedy=True`` is the baseline SACE-like strategy: each configuration takes its best state
independently (the first feasible one in score order), without looking ahead.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from itertools import compress

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.model.configurations import Configuration
from sacoplan.model.joints import BGA_RATE, A, K, P, Target, sarj_of, side_bgas
from sacoplan.model.vocabulary import ATTITUDE_HOLD, SIDES, TABLE_TYPES
from sacoplan.plan.actions import Action
from sacoplan.rules.colours import required_fixed_modes
from sacoplan.rules.preferences import LEVELS, MODE_COST, Preferences
from sacoplan.solve.evaluate import side_levels
from sacoplan.solve.restrict import stuck_on
from sacoplan.solve.stage import ScoreKey, StagePlans
from sacoplan.solve.transition import JointLabel, JointPlan, close_autotracks
from sacoplan.timefmt import format_seconds


@dataclass(frozen=True)
class Candidate:
    """A side's planned states in one configuration, offered to the search with their levels."""

    targets: tuple[Target, ...]  # SARJ first, then its four BGAs
    levels: tuple[tuple[str, int], ...]  # configuration-level preference levels


@dataclass(eq=False, slots=True)
class Node:
    """A search node: a candidate reached, the joints' labels there, the score so far (as its
    ``ScoreKey`` integer) and the edge that reached it. The levels and the actions of a path
    are put together for the returned plan only (at the end of ``solve_side``): most nodes are
    dropped a stage later."""

    cand: Candidate
    labels: list[JointLabel]
    key: int
    parent: Node | None
    plans: list[JointPlan] = field(default_factory=list)  # the edge's joint plans
    t: int = 0  # start of this node's configuration, as chosen (flexible events move)


CandidateFn = Callable[[Configuration, str, list[JointLabel] | None], list[Candidate]]


@dataclass
class SideSolution:
    """One side's best plan over the horizon."""

    side: str
    actions: list[Action]
    levels: dict[str, int]
    states: list[Candidate]  # planned state per configuration
    starts: list[int] = field(default_factory=list)  # chosen start of each configuration


def _add(a: dict[str, int], b: dict[str, int] | tuple[tuple[str, int], ...]) -> dict[str, int]:
    out = dict(a)
    for k, v in (b.items() if isinstance(b, dict) else b):
        out[k] = out.get(k, 0) + v
    return out


def no_turn_windows(configs: Sequence[Configuration]) -> list[tuple[int, int]]:
    """The spans of no-turn events, in plan seconds."""
    return [(c.start_s, c.end_s) for c in configs if c.event.no_turn]


def start_options(inst: Instance, configs: Sequence[Configuration]) -> list[list[int]]:
    """Start times the solver may choose for each configuration, nominal first.

    A flexible event may start anywhere in its window (RULINGS §1). The score does not depend
    on durations, so moving a boundary only matters for what transitions fit: the latest
    start gives the transition into the event the most time, an earlier one leaves more to
    the transition after it; the midpoint of the window is offered as that alternative.
    Boundaries next to a no-turn event stay nominal, so no-turn windows are fixed for the
    search (docs/decisions.md).
    """
    h0 = inst.horizon_start
    events = inst.timeline.events
    position = {e.number: i for i, e in enumerate(events)}  # a cut timeline starts past e01
    out = []
    for ci, cfg in enumerate(configs):
        opts = [cfg.start_s]
        first_of_event = ci == 0 or configs[ci - 1].event is not cfg.event
        i = position[cfg.event.number]
        if first_of_event and i > 0:
            lo, hi = inst.timeline.windows[i]
            if lo < hi and not cfg.event.no_turn and not events[i - 1].no_turn:
                mid = ((lo + hi) // 2 - h0) * 60
                if mid != cfg.start_s:
                    opts.append(mid)
        out.append(opts)
    return out


def solve_side(inst: Instance, side: str, configs: Sequence[Configuration], prefs: Preferences,
               candidate_fn: CandidateFn, *, greedy: bool = False,
               max_states: int = 10, starts: Sequence[list[int]] | None = None,
               keep_directions: bool | None = None,
               on_stage: Callable[[int, list[Node]], None] | None = None) -> SideSolution:
    """``starts``: allowed start times per configuration (``start_options``); default the
    configurations' own; read one configuration at a time, in order. ``on_stage(i,
    frontier)``: called with each configuration's frontier once it is built (``solve.split``
    learns from it which start times are settled). ``keep_directions``: keep apart nodes
    whose joints' last directions differ (exact where later direction changes depend on them,
    slower); default: when a joint starts the horizon without motion (parked or locked),
    where the first turns' ways decide every later count."""
    starts = starts or [[c.start_s] for c in configs]
    joints = [sarj_of(side), *side_bgas(side)]
    rates = [inst.timeline.sarj_rate] + [BGA_RATE] * 4
    windows = no_turn_windows(configs)
    end = configs[-1].end_s
    init = [inst.initial_state[j] for j in joints]
    from sacoplan.model.joints import MODE_CODE

    start_labels = [JointLabel(MODE_CODE[s.mode], s.angle, 0, 0,
                               +1 if MODE_CODE[s.mode] == A else 0) for s in init]
    if keep_directions is None:
        keep_directions = any(lab.last_dir == 0 for lab in start_labels)
    plan_w = [prefs.weights(n) for n in ("direction-changes", "turn-distance",
                                          "lock-cycles")]
    cand_scores: dict[tuple, tuple[int, ...]] = {}

    def cand_score(c: Candidate) -> tuple[int, ...]:
        hit = cand_scores.get(c.levels)
        if hit is None:
            hit = cand_scores[c.levels] = prefs.score(dict(c.levels))
        return hit

    rank = {name: t for t, tier in enumerate(prefs.tiers) for name, _ in tier}
    distance_first = rank.get("turn-distance", 99) < rank.get("direction-changes", 99)
    zero = dict.fromkeys(LEVELS, 0)
    score_key = ScoreKey(len(prefs.tiers))
    frontier: list[Node] = [Node(Candidate((), ()), start_labels,
                                 score_key.key(prefs.score(zero)), None)]
    prev_cands: list[Candidate] = []
    judged: dict = {}  # side_levels of carried states (_stage_candidates)
    plan_k = [score_key.key(w) for w in plan_w]  # a plan level's unit, as a score key
    lock_as_park = score_key.key(prefs.score({**zero, "mode": MODE_COST[K] - MODE_COST[P]}))
    # a margin no key reaches (every tier is below 2^BITS); an int, not inf: the margins are
    # compared with int keys in C (``below.__lt__``), and int-float comparisons are slower
    never = 1 << (ScoreKey.BITS * (len(prefs.tiers) + 1))
    for ci, cfg in enumerate(configs):
        cands = _stage_candidates(inst, cfg, side, frontier, prev_cands, candidate_fn,
                                  max_states, keep_directions, judged)
        # one best node per planned state, start time and the joints' last directions (a
        # later turn's direction change depends on them, so they are kept apart). Keyed by
        # the candidate's position (their states are distinct), start and directions as one
        # integer (``slot_of``: a tuple key was built and hashed per edge); valued [score
        # key, order, node], order = (candidate, start, node, first directions) of the edge
        # that reached the slot first: the search visits nodes outermost (each node's joint
        # plans are then looked up once for all candidates), the order keeps its result that
        # of visiting candidates outermost (ties go to the earliest edge, and to the earliest
        # slot)
        best: dict[int, list] = {}
        sources = [min(frontier, key=lambda n: n.key)] if greedy else frontier
        ride = ci > 0 and configs[ci - 1].event.name.kind == ATTITUDE_HOLD and not greedy
        stage = StagePlans(joints, rates, windows, ride, distance_first,
                           [(n.labels, n.t) for n in sources], [c.targets for c in cands],
                           plan_k)
        c_scores = [cand_score(c) for c in cands]
        c_keys = [score_key.key(sc) for sc in c_scores]
        # a lock the loads rules do not need here, held on from the previous
        # configuration, scores as Park (the validator's Park–Lock–Park rule): such a
        # candidate's key is taken at Park and the difference added back on every edge that
        # does not hold the lock (edges stay at least node + candidate, as the pruning needs)
        held_at = [_unrequired_locks(inst, cfg, side, c.targets) for c in cands]
        for c_i, locks in enumerate(held_at):
            c_keys[c_i] -= lock_as_park * len(locks)
        # edges that cannot be kept are not scheduled: an edge's key is at least its node's
        # plus its candidate's (plan levels are never negative), and the nodes come in score
        # order, so once a candidate and start hold a key that low, later nodes skip them.
        # The key an edge must beat there: the slot's own (a tie goes to the earlier edge);
        # with directions kept apart, the second best of the slots of that state and start
        # (the frontier keeps two per state and start, the earlier ones on ties), and an
        # edge must be strictly below it. ``margin[t][c_i]``: that key less the candidate's,
        # so that a node compares its own key
        variants: dict[int, dict] = {}
        margin = {t: [never] * len(cands) for t in starts[ci]}
        # a slot's key as one integer, (candidate, start, directions): ``slot_of[t_i][c_i]``
        # plus the edge's directions when they are kept apart (``dirs`` < ``n_dirs``)
        n_dirs = 3 ** len(joints) if keep_directions else 1
        n_starts = len(starts[ci])
        slot_of = [[(c_i * n_starts + t_i) * n_dirs for c_i in range(len(cands))]
                   for t_i in range(n_starts)]
        c_range = range(len(cands))
        for n_i, node in enumerate(sources):
            n_key = node.key
            moved = greedy or all(lab.last_dir for lab in node.labels)
            for t_i, t in enumerate(starts[ci]):
                if ci and t < node.t + 60:
                    continue
                below = n_key - keep_directions  # skip where margin <= n_key (<, kept apart)
                margin_t = margin[t]
                wanted = list(compress(c_range, map(below.__lt__, margin_t)))
                if moved:
                    edges = stage.edges_from(n_i, t, wanted)
                else:
                    edges = []
                    for c_i in wanted:
                        for f_i, first in enumerate(_first_directions(node.labels,
                                                                      cands[c_i].targets,
                                                                      greedy)):
                            e = stage.edge(n_i, c_i, t, first)
                            if e is not None:
                                edges.append((c_i, f_i, *e))
                slot_t = slot_of[t_i]
                labels = node.labels
                for c_i, f_i, cost, dirs, sarj, bgas in edges:
                    # scores are linear in the levels: add the parts' scores
                    k = n_key + c_keys[c_i] + cost
                    for j, a in held_at[c_i]:
                        if (labels[j].mode != K or labels[j].angle != a
                                or (bgas[j - 1] if j else sarj).steps):
                            k += lock_as_park  # not held on: it scores as a lock
                    slot = slot_t[c_i] + dirs if keep_directions else slot_t[c_i]
                    old = best.get(slot)
                    if old is None or k < old[0]:
                        if keep_directions:
                            group = variants.setdefault(slot_t[c_i], {})
                            group[dirs] = k
                            if len(group) >= 2:
                                margin_t[c_i] = sorted(group.values())[1] - c_keys[c_i]
                        else:
                            margin_t[c_i] = k - c_keys[c_i]
                        plans = [sarj, *bgas]
                        best[slot] = [k, (c_i, t_i, n_i, f_i) if old is None else old[1],
                                      Node(cands[c_i], [p.label for p in plans], k, node,
                                           plans, t)]
        if greedy and best:
            # the first feasible state in score order, as SACE does
            first_cand = min(order[0] for _, order, _ in best.values())
            best = {key: v for key, v in best.items() if v[1][0] == first_cand}
        if not best:
            raise PlanningError(
                f"no reachable legal state for the {side} side at {cfg.event.id} "
                f"({cfg.event.name}, {format_seconds(inst.horizon_start * 60 + cfg.start_s)}): "
                f"{len(cands)} candidate states, none can be reached in the time available")
        frontier = [n for _, _, n in sorted(best.values(), key=lambda v: (v[0], v[1]))]
        if keep_directions:
            # at most two direction variants of one state and start (the search stays the
            # size it has without them, give or take)
            count: dict[tuple, int] = {}
            kept = []
            for n in frontier:
                state_start = (n.cand.targets, n.t)
                count[state_start] = count.get(state_start, 0) + 1
                if count[state_start] <= 2:
                    kept.append(n)
            frontier = kept
        prev_cands = [n.cand for n in frontier]
        if on_stage is not None:
            on_stage(ci, frontier)
    finals = []
    for node in frontier:
        tail = close_autotracks(joints, node.labels, end, rates)
        if tail is not None:
            finals.append((node.key, node, tail))
    if not finals:
        raise PlanningError(f"{side} side: every plan ends with an autotrack shorter than "
                            "90 minutes")
    _, node, tail = min(finals, key=lambda f: f[0])
    path = []
    walk: Node | None = node
    while walk is not None and walk.parent is not None:
        path.append(walk)
        walk = walk.parent
    levels = zero
    for n in reversed(path):  # as the search added them, stage by stage
        dc, dist, lock_cycles = StagePlans.totals(n.plans)
        levels = _add(_add(levels, n.cand.levels), {"direction-changes": dc,
                                                     "turn-distance": dist,
                                                     "lock-cycles": lock_cycles})
    actions = list(tail)
    for n in path:
        actions.extend(StagePlans.side_plan(n.plans).actions)
    path.reverse()
    return SideSolution(side=side, actions=actions, levels=levels,
                        states=[n.cand for n in path], starts=[n.t for n in path])


def _unrequired_locks(inst: Instance, cfg: Configuration, side: str,
                      targets: tuple[Target, ...]) -> tuple[tuple[int, int], ...]:
    """(joint index, angle) of each joint ``targets`` lock (SARJ 0, BGAs 1–4) whose lock no
    loads rule needs here: a SARJ lock that no array with its BGA fixed asks for, a BGA
    latch that its array does not ask for (neither is asked for with the other joint
    autotracking)."""
    sarj = targets[0] if targets else None
    if sarj is None or not any(t.mode == K for t in targets):
        return ()
    need = set()
    if sarj.mode != A:
        for i, (array, bga) in enumerate(zip(SIDES[side], targets[1:], strict=True)):
            if bga.mode != A:
                assert sarj.angle is not None and bga.angle is not None  # fixed: an angle
                need_s, need_b = required_fixed_modes(inst.array_tables(cfg, array).L,
                                                      sarj.angle, bga.angle)
                need |= ({0} if need_s == K else set()) | ({1 + i} if need_b == K else set())
    unrequired = []
    for j, t in enumerate(targets):
        if t.mode == K and j not in need:
            assert t.angle is not None  # a locked joint has an angle
            unrequired.append((j, t.angle))
    return tuple(unrequired)


def _first_directions(labels: list[JointLabel], targets: tuple[Target, ...], greedy: bool
                      ) -> list[tuple[int, ...] | None]:
    """Which way the joints that have not moved yet make their first turn: either way costs
    no direction change, but it sets the direction later turns are counted against, so both
    are tried (the DP keeps the joints' last directions apart). Default: the shorter way."""
    if greedy or all(lab.last_dir for lab in labels):
        return [None]
    free = [i for i, (lab, tgt) in enumerate(zip(labels, targets, strict=True))
            if lab.mode != A and lab.last_dir == 0 and tgt.mode != A and tgt.angle is not None
            and tgt.angle != lab.angle]
    if greedy or not free:
        return [None]
    out: list[tuple[int, ...] | None] = []
    for dirs in itertools.product((1, -1), repeat=len(free)):
        first = [0] * len(labels)
        for i, d in zip(free, dirs, strict=True):
            first[i] = d
        out.append(tuple(first))
    return out


def _stage_candidates(inst: Instance, cfg: Configuration, side: str, frontier: list[Node],
                      prev: list[Candidate], candidate_fn: CandidateFn,
                      max_states: int, distinct: bool = False,
                      judged: dict | None = None) -> list[Candidate]:
    """Optimizer candidates (sorted by score) then carried-over states still legal here.
    ``judged``: a memo of ``side_levels`` kept by the caller for one side's search."""
    seen: set[tuple[Target, ...]] = set()
    out: list[Candidate] = []
    for c in candidate_fn(cfg, side, frontier[0].labels):
        if c.targets not in seen:
            seen.add(c.targets)
            out.append(c)
    # where the frontier holds a joint locked, candidates parking it at that angle are also
    # offered with it locked: the lock held on scores as the park (``_unrequired_locks``)
    # and saves a lock cycle
    locked = {(j, lab.angle) for n in frontier for j, lab in enumerate(n.labels)
              if lab.mode == K}
    for c in list(out) if locked else ():
        targets = tuple(Target(K, t.angle) if t.mode == P and (j, t.angle) in locked else t
                        for j, t in enumerate(c.targets))
        if targets != c.targets:
            if targets not in seen:
                seen.add(targets)
                levels = side_levels(inst, cfg, side, list(targets))
                if levels is not None:
                    out.append(Candidate(targets, tuple(levels.items())))
    if distinct:
        # nodes kept apart by their directions share a state: carry distinct states
        held: dict[tuple[Target, ...], Candidate] = {}
        for n in frontier[:2 * max_states]:
            t = tuple(Target(lab.mode, None if lab.mode == 0 else lab.angle)
                      for lab in n.labels)
            held.setdefault(t, Candidate(t, ()))
            if len(held) >= max_states:
                break
        carried = list(held.values())
        carried += [c for c in prev if c.targets not in held]
    else:
        carried = [Candidate(tuple(Target(lab.mode, None if lab.mode == 0 else lab.angle)
                                   for lab in n.labels), ()) for n in frontier[:max_states]]
        carried += prev
    context = None
    for c in carried[:2 * max_states]:
        if c.targets in seen:
            continue
        seen.add(c.targets)
        if judged is None:
            levels = side_levels(inst, cfg, side, list(c.targets))
        else:
            # a carried state is judged again in every configuration it is carried into:
            # configurations of one context and restriction judge it alike
            if context is None:
                context = (tuple(cfg.table(a, t).file for a in SIDES[side]
                                 for t in TABLE_TYPES),
                           cfg.context.contingency, stuck_on(inst, cfg, side))
            key = (*context, c.targets)
            if key not in judged:
                judged[key] = side_levels(inst, cfg, side, list(c.targets))
            levels = judged[key]
        if levels is not None:
            out.append(Candidate(c.targets, tuple(levels.items())))
    return out
