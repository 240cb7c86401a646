"""``StagePlans`` (the horizon search's edges, joint plans memoised per stage) against
``plan_side``, the transition scheduler it follows rule for rule, on random stages."""

from __future__ import annotations

import random

from sacoplan.model.joints import A, K, P, Target
from sacoplan.solve.stage import StagePlans
from sacoplan.solve.transition import JointLabel, plan_side

JOINTS = ["sarj-port", "bga-p1", "bga-p2", "bga-p3", "bga-p4"]
RATES = [9, 18, 18, 18, 18]
WEIGHTS = (1 << 40, 3, 1 << 20)  # distinct scales: each total shows in the cost


def _label(rng: random.Random, lo: int) -> JointLabel:
    mode = rng.choice([A, P, K])
    angle = rng.randrange(0, 360, 15)
    since = rng.randint(0, lo)
    free = rng.randint(since, lo + 400)  # now and then still busy at the node's start
    return JointLabel(mode, angle, since, free, +1 if mode == A else rng.choice([-1, 0, 1]))


def _target(rng: random.Random, label: JointLabel) -> Target:
    mode = rng.choice([A, P, K])
    if mode == A:
        return Target(A, None)
    if label.mode != A and rng.random() < 0.3:
        return Target(mode, label.angle)  # no turn: a mode change or nothing
    return Target(mode, rng.randrange(0, 360, 15))


def _windows(rng: random.Random, end: int) -> list[tuple[int, int]]:
    t, out = 0, []
    while True:
        t += rng.randint(600, 9000)
        w = rng.randint(60, 3000)
        if t + w > end:
            return out
        out.append((t, t + w))
        t += w


def _reference(sources, targets, t, first, ride, distance_first, windows, node, cand):
    labels, lo = sources[node]
    plan = plan_side(JOINTS, list(labels), list(targets[cand]), RATES, lo, t, windows,
                     mode_from=t, ride_from=lo + 1 if ride else None, first=first,
                     distance_first=distance_first)
    if plan is None:
        return None
    dirs = 0
    for lab in plan.labels:
        dirs = dirs * 3 + lab.last_dir + 1
    cost = (plan.direction_changes * WEIGHTS[0] + plan.distance * WEIGHTS[1]
            + plan.locks * WEIGHTS[2])
    return cost, dirs, plan.actions, plan.labels


def test_stage_edges_are_plan_sides():
    """Every edge ``edges_from`` and ``edge`` give (cost, directions, plans) is what
    ``plan_side`` schedules for that node, candidate and start, and only those: with
    candidates that share their BGA targets (they share the BGAs' part of an edge), nodes
    that share labels (all, or all but one: those that share their BGAs' share BGA parts
    too), several starts, skips, first directions, rides and both rankings."""
    rng = random.Random(11)
    checked = feasible = 0
    for _ in range(60):
        lo0 = rng.randint(0, 20000)
        nodes = []
        for _ in range(rng.randint(1, 4)):
            lo = lo0 + rng.choice([0, 0, rng.randint(1, 3000)])
            labels = ([_label(rng, lo) for _ in JOINTS] if not nodes or rng.random() < 0.5
                      else list(nodes[-1][0]))
            if nodes and rng.random() < 0.4:  # the same labels but one joint's
                labels = list(nodes[-1][0])
                labels[rng.randrange(len(JOINTS))] = _label(rng, lo)
            nodes.append((labels, lo))
        targets: list[tuple[Target, ...]] = []
        for _ in range(rng.randint(1, 8)):
            labels = rng.choice(nodes)[0]
            tg = tuple(_target(rng, lab) for lab in labels)
            if targets and rng.random() < 0.4:  # another SARJ target, the same BGA ones
                tg = (_target(rng, labels[0]), *targets[-1][1:])
            targets.append(tg)
        ride, distance_first = rng.random() < 0.5, rng.random() < 0.3
        windows = _windows(rng, lo0 + 80000)
        stage = StagePlans(JOINTS, RATES, windows, ride, distance_first, nodes, targets,
                           WEIGHTS)
        starts = sorted({lo0 + rng.randint(4000, 40000) for _ in range(2)})  # as a stage's
        for n in range(len(nodes)):
            for t in starts:
                skip = [rng.random() < 0.2 for _ in targets]
                wanted = [c for c in range(len(targets)) if not skip[c]]
                edges = stage.edges_from(n, t, wanted)
                assert [e[0] for e in edges] == sorted(e[0] for e in edges)
                got = {c: (cost, dirs, [sarj, *bgas]) for c, f, cost, dirs, sarj, bgas in edges}
                for c in range(len(targets)):
                    want = _reference(nodes, targets, t, None, ride, distance_first,
                                      windows, n, c)
                    checked += 1
                    if skip[c] or want is None:
                        assert c not in got
                        continue
                    feasible += 1
                    cost, dirs, plans = got[c]
                    side = StagePlans.side_plan(plans)
                    assert (cost, dirs, side.actions, side.labels) == want
                    first = tuple(rng.choice([-1, 0, 1]) for _ in JOINTS)
                    one = stage.edge(n, c, t, first)
                    want = _reference(nodes, targets, t, first, ride, distance_first,
                                      windows, n, c)
                    if want is None:
                        assert one is None
                    else:
                        cost, dirs, sarj, bgas = one
                        side = StagePlans.side_plan([sarj, *bgas])
                        assert (cost, dirs, side.actions, side.labels) == want
    assert feasible > 200 and checked - feasible > 100, (checked, feasible)
