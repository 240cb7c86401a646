"""The plan's preference levels (RULINGS §6, ``rules/preferences.py``), from the judged states.

- colour levels: per configuration and array, ``array_colour_levels`` of the colours read for
  the judged state;
- ``mode``: MODE_COST of each joint's judged mode, summed over joints and configurations —
  except that a joint locked/latched where the loads rules do not require it, while the same
  lock (one continuous locked state) also holds in the configuration before or after, counts
  as Park: Park–Lock–Park at one angle replaced by Lock throughout (pref. 5) must not cost
  more mode than the Park–Lock–Park it replaces; ``lock-cycles`` then prefers it;
- ``direction-changes``: per joint, turns whose direction differs from the joint's previous
  motion (a turn, or autotrack, which is positive motion);
- ``turn-distance``: degrees turned; ``lock-cycles``: lock + latch actions.
"""

from __future__ import annotations

from sacoplan.model.joints import JOINTS, MODE_NAME, TURN_POS, K, Mode, P
from sacoplan.rules.preferences import LEVELS, MODE_COST, PLAN_LEVELS, array_colour_levels
from sacoplan.rules.timing import distance
from sacoplan.validate.checks import Judged
from sacoplan.validate.report import JudgedConfiguration, JudgedJoint
from sacoplan.validate.segments import Placement
from sacoplan.validate.simulate import JointTimeline


def score_levels(placement: Placement, timelines: dict[str, JointTimeline], judged: Judged
                 ) -> tuple[dict[str, int], list[JudgedConfiguration]]:
    """The plan's preference levels and each configuration's judged joints: what the score and
    reports read."""
    levels = dict.fromkeys(LEVELS, 0)
    out: list[JudgedConfiguration] = []
    n = len(placement.configurations)
    for i, c in enumerate(placement.configurations):
        joints: dict[str, JudgedJoint] = {}
        for cols in judged.colours[i].values():
            for name, v in array_colour_levels(cols["P"], cols["L"], cols["S"],
                                               cols["E"]).items():
                levels[name] += v
        for j in JOINTS:
            r = judged.rests[i][j]
            mode = r.mode
            if mode == K and (i, j) not in judged.required_lock:
                same_before = i > 0 and judged.rests[i - 1][j] is r
                same_after = i + 1 < n and judged.rests[i + 1][j] is r
                if same_before or same_after:
                    mode = P
            cost = MODE_COST[mode]
            levels["mode"] += cost
            at = judged.instants[i][j]
            joints[j] = JudgedJoint(MODE_NAME[Mode(r.mode)], r.angle_at(at), at, cost)
        out.append(JudgedConfiguration(index=c.index, event=c.event.id, start_s=c.start_s,
                                       end_s=c.end_s, joints=joints, colours=judged.colours[i]))
    for tl in timelines.values():
        for name, value in joint_plan_levels(tl).items():
            levels[name] += value
    return levels, out


def joint_plan_levels(tl: JointTimeline) -> dict[str, int]:
    """One joint's share of the plan levels, so reports can say which joint costs what."""
    levels = dict.fromkeys(PLAN_LEVELS, 0)
    motions = sorted([(a.start, 1, a, f) for a, f in zip(tl.turns, tl.turn_from, strict=True)]
                     + [(a.start, 0, a, 0) for a in tl.autotracks],
                     key=lambda x: (x[0], x[2].line))
    prev_dir = 0
    for _, is_turn, a, frm in motions:
        if not is_turn:
            prev_dir = 1
            continue
        positive = a.name == TURN_POS
        deg = distance(frm, a.to_angle, positive)
        levels["turn-distance"] += deg
        if deg == 0:
            continue
        d = 1 if positive else -1
        if prev_dir and d != prev_dir:
            levels["direction-changes"] += 1
        prev_dir = d
    levels["lock-cycles"] = sum(1 for m in tl.moves if m.action.name in ("lock", "latch"))
    return levels
