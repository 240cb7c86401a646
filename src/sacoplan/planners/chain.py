"""Window chaining: each window is compiled from the state the engine's own plan of the
previous windows leaves, not from the built-in plan's.

Why: an engine may choose another candidate than the built-in solver (LPG parks a SARJ where
the built-in plan autotracks); a window compiled from the built-in plan's state would then
start from a state the stitched plan never reaches, and the stitched plan is invalid.

The state at a configuration start is read the way the compiler reads its embedded plans
(``sacoplan.pddl.plans``: ``histories``, ``lock_runs``; the
same reading as ``compile.plan_window_starts``), so a chained window is compiled exactly as
``compile_windows`` would compile it for a plan that is the engine's. An autotrack the engine
starts in a window and that runs on past it (``sc-track``) has no end yet: it is an *open
track* ``joint -> (start, FROM)``, carried into the next window (whose ``sc-untrack`` ends it),
and closed at the horizon end after the last window.
"""

from __future__ import annotations

from sacoplan.instance import Instance
from sacoplan.model.joints import JOINTS, SIDE_JOINTS
from sacoplan.pddl.plans import histories, joint_starts_at, lock_runs
from sacoplan.plan.actions import Action, angle_name
from sacoplan.rules import timing
from sacoplan.rules.timing import autotrack_end_angle

OpenTracks = dict[str, tuple[int, int]]  # joint -> (absolute start s, FROM angle)


def horizon_seconds(inst: Instance) -> int:
    """The horizon's length in plan seconds."""
    return (inst.horizon_end - inst.horizon_start) * 60


def with_open_tracks(inst: Instance, actions: list[Action], open_tracks: OpenTracks
                     ) -> list[Action]:
    """``actions`` plus, for each open track, an autotrack running to the horizon end: that is
    what the joint does until a later window stops it, and it makes the plan readers see the
    joint autotracking from its start."""
    end = horizon_seconds(inst)
    extra = [Action(t0, "autotrack", (j, angle_name(frm), angle_name(frm)), max(1, end - t0))
             for j, (t0, frm) in open_tracks.items()]
    return list(actions) + extra


def close_open_tracks(inst: Instance, open_tracks: OpenTracks) -> list[Action]:
    """The autotracks still running after the last window, as plan actions: they track to the
    horizon end (the built-in plan does the same after its last configuration start), their TO
    angle is where the sun has taken them."""
    end = horizon_seconds(inst)
    out = []
    for j, (t0, frm) in sorted(open_tracks.items()):
        d = end - t0
        rate = timing.rate(j, inst.timeline.sarj_rate)
        out.append(Action(t0, "autotrack", (j, angle_name(frm),
                                            angle_name(autotrack_end_angle(frm, d, rate))), d))
    return out


def chained_start(inst: Instance, model: object, actions: list[Action],
                  open_tracks: OpenTracks, ci: int) -> dict:
    """Every joint's ``JointStart`` at configuration ``ci``'s start under the plan ``actions``
    (+ ``open_tracks``): the start state of window ``ci + 1``. Mirrors
    ``compile.plan_window_starts`` for a plan that is not embedded in the model; the lock-run
    state needs the configurations' required locks, which ``model.find`` knows for states that
    are candidates (others require none)."""
    acts = [a for a in with_open_tracks(inst, actions, open_tracks) if a.name != "segment"]
    hist = histories(acts, inst.initial_state)
    starts = [c.start_s for c in inst.configurations][:ci + 1]
    states = [{j: hist[j].state_at(t).target for j in JOINTS} for t in starts]
    find = getattr(model, "find", None)
    req: list[dict[str, bool]] = []
    for c, st in enumerate(states):
        row: dict[str, bool] = {}
        for side, joints in SIDE_JOINTS.items():  # SARJ first, then its BGAs
            tg = tuple(st[j] for j in joints)
            cand = find(side, c, tg) if find is not None else None
            if cand is not None:
                row.update(cand.required)
        req.append(row)
    runs = lock_runs(states, req, hist, starts)
    return joint_starts_at(hist, runs, req, ci, starts[ci])
