"""Hand-worked transition schedules: late placement, riding an autotrack, no-turn windows,
SARJ before BGA, lock after turn."""

from __future__ import annotations

from sacoplan.model.joints import A, K, P, Target
from sacoplan.solve.transition import JointLabel, plan_joint, plan_side


def test_autotracking_joint_rides_to_its_target_angle() -> None:
    # SARJ at 9 deg/min from a000 at t=0 passes a090 at 600 s, then every 2400 s
    lab = JointLabel(A, 0, 0, 0)
    plan = plan_joint("sarj-port", lab, Target(P, 90), 9, 0, 9000, 0, [])
    assert plan is not None and plan.turn is None and plan.distance == 0
    (track,) = plan.actions
    assert (track.name, track.start, track.duration, track.args[2]) == ("autotrack", 0, 7800,
                                                                        "a090")


def test_autotrack_too_short_to_stop_is_refused() -> None:
    lab = JointLabel(A, 0, 0, 0)
    assert plan_joint("sarj-port", lab, Target(P, 90), 9, 0, 5000, 0, []) is None


def test_parked_turn_is_placed_last_and_pushed_before_a_no_turn_window() -> None:
    lab = JointLabel(P, 0, 0, 0)
    # 90 deg at 18 deg/min = 300 s, deadline 10000: placed 9700-10000
    late = plan_joint("bga-p1", lab, Target(P, 90), 18, 0, 10000, 0, [])
    assert late.turn == (9700, 10000)
    pushed = plan_joint("bga-p1", lab, Target(P, 90), 18, 0, 10000, 0, [(9000, 9900)])
    assert pushed.turn == (8700, 9000)


def test_lock_follows_the_turn_and_unlock_precedes_it() -> None:
    lab = JointLabel(K, 10, 0, 0)
    plan = plan_joint("sarj-port", lab, Target(K, 100), 9, 0, 20000, 0, [])
    names = [a.name for a in plan.actions]
    assert names == ["unlock", "turn-pos", "lock"]
    unlock, turn, lock = plan.actions
    assert unlock.end == turn.start and turn.end == lock.start and lock.end == 20000
    assert turn.duration == 600 and plan.locks == 1


def test_sarj_turns_end_before_bga_turns_start() -> None:
    parked = JointLabel(P, 0, 0, 0)
    joints = ["sarj-port", "bga-p1", "bga-p2", "bga-p3", "bga-p4"]
    targets = [Target(P, 180), Target(P, 90), Target(P, 0), Target(P, 0), Target(P, 270)]
    plan = plan_side(joints, [parked] * 5, targets, [9, 18, 18, 18, 18], 0, 10000, [])
    turns = {a.args[0]: a for a in plan.actions if a.name.startswith("turn")}
    assert set(turns) == {"sarj-port", "bga-p1", "bga-p4"}
    assert turns["sarj-port"].end <= min(turns["bga-p1"].start, turns["bga-p4"].start)
    assert turns["bga-p4"].name == "turn-neg"  # 90 deg the short way
    assert plan.distance == 180 + 90 + 90


def test_overlap_lookup_is_the_first_window_a_scan_finds():
    """``_overlaps`` bisects the no-turn windows: on random disjoint, time-ordered windows
    (touching ones too) it returns what a plain scan returns, for turns of every position."""
    import random

    from sacoplan.solve.transition import _overlaps

    def scan(a, b, windows):
        return next(((w0, w1) for w0, w1 in windows if a < w1 and b > w0), None)

    rng = random.Random(7)
    for _ in range(300):
        t, windows = 0, []
        for _ in range(rng.randint(0, 8)):
            t += rng.choice([0, rng.randint(1, 50)])  # 0: touches the previous window
            w = rng.randint(1, 40)
            windows.append((t, t + w))
            t += w
        for _ in range(20):
            a = rng.randint(-10, t + 10)
            b = a + rng.randint(0, 60)
            assert _overlaps(a, b, windows) == scan(a, b, windows), (a, b, windows)


def test_ways_round_are_ordered_as_sorting_by_the_rule_key():
    """``_ways`` compares the two ways round instead of sorting them: the same order as the
    stable sort by (direction change, distance), or (distance, direction change) when
    distance ranks first, for every angle pair and last direction."""
    from sacoplan.rules.timing import distance
    from sacoplan.solve.transition import _ways

    def sort(a, b, last, distance_first):
        options = [(distance(a, b, True), True), (distance(a, b, False), False)]

        def change(o):
            return last != 0 and (1 if o[1] else -1) != last

        options.sort(key=(lambda o: (o[0], change(o))) if distance_first
                     else (lambda o: (change(o), o[0])))
        return options

    for a in range(0, 360, 5):
        for b in (0, 1, 90, 179, 180, 181, 270, 359):
            for last in (-1, 0, 1):
                for distance_first in (False, True):
                    assert (_ways(a, b, last, distance_first)
                            == sort(a, b, last, distance_first)), (a, b, last)


def test_joint_plan_actions_are_made_when_asked():
    """A plan keeps its actions as steps; ``actions`` makes the records, the same each time,
    lock changes named for the joint (lock/unlock on a SARJ, latch/unlatch on a BGA)."""
    bga = plan_joint("bga-p1", JointLabel(K, 10, 0, 0), Target(K, 100), 18, 0, 20000, 0, [])
    assert [a.name for a in bga.actions] == ["unlatch", "turn-pos", "latch"]
    assert bga.actions == bga.actions
    assert [a.args for a in bga.actions] == [("bga-p1", "a010"), ("bga-p1", "a010", "a100"),
                                             ("bga-p1", "a100")]


def test_joint_labels_compare_and_hash_as_their_fields():
    """Labels are tuples (cheap to make and hash in the search's memo keys): equal and
    hashed as the tuple of their fields, as the frozen dataclass they replace was."""
    lab = JointLabel(K, 10, 5, 7, -1)
    assert lab == JointLabel(K, 10, 5, 7, -1) and lab != JointLabel(K, 10, 5, 7, +1)
    assert hash(lab) == hash((K, 10, 5, 7, -1))
    assert JointLabel(P, 0, 0, 0).last_dir == 0
    assert {(lab, 3): 1}[(JointLabel(K, 10, 5, 7, -1), 3)] == 1
