"""The one PDDL 2.1 domain of the ISS solar-array problem (docs/pddl.md).

Both compile modes (whole horizon, one window per transition) share it, and
``domains/iss-solar-arrays/domain.pddl`` is this text, byte for byte. The eight actions of
RULINGS §8 carry the plan vocabulary's names and parameters, so a planner's plan, once the
``sc-`` bookkeeping actions are dropped, is a plan file the validator reads. Everything that
varies per instance (durations, costs, options) is a problem-file fact or function, so the
domain never changes with the instance or the preferences.
"""

from __future__ import annotations

JOINT_CONSTANTS = {
    "sarj": ("sarj-port", "sarj-stbd"),
    "bga": ("bga-p1", "bga-p2", "bga-p3", "bga-p4", "bga-s1", "bga-s2", "bga-s3", "bga-s4"),
}
SIDE_JOINTS = {
    "port": ("sarj-port", "bga-p1", "bga-p2", "bga-p3", "bga-p4"),
    "stbd": ("sarj-stbd", "bga-s1", "bga-s2", "bga-s3", "bga-s4"),
}
BOOKKEEPING_PREFIX = "sc-"


def _turn(name: str, sign: str) -> str:
    return f"""
  ;; RULINGS §8 ({name} J FROM TO) [d]: a parked joint turns the {sign} way round; d is the
  ;; angular distance over the joint's rate, rounded up (a problem function).
  (:durative-action {name}
    :parameters (?j - joint ?from - angle ?to - angle)
    :duration (= ?duration ({name}-seconds ?j ?from ?to))
    :condition (and (at start (can-{name} ?j ?from ?to))
                    (at start (idle-turn ?j))
                    (over all (parked ?j ?from))
                    (over all (idle-track ?j))
                    (over all (idle-lock ?j))
                    (over all (turn-allowed))
                    (at end (turn-allowed))
                    (over all (may-turn ?j))
                    (at end (dir-{sign[:3]} ?j)))
    :effect (and (at start (not (idle-turn ?j)))
                 (at start (increase (total-cost) ({name}-cost ?j ?from ?to)))
                 (at end (not (parked ?j ?from)))
                 (at end (parked ?j ?to))
                 (at end (idle-turn ?j))))
"""


def _lock(name: str, kind: str) -> str:
    return f"""
  ;; ({name} J A) [1200]: parked -> locked (SARJ) / latched (BGA). (in-window) is false from
  ;; a window problem's end on: Aries once started a lock in a window's last second.
  (:durative-action {name}
    :parameters (?j - joint ?a - angle)
    :duration (= ?duration 1200)
    :condition (and (at start (is-{kind} ?j))
                    (at start (can-lock ?j ?a))
                    (at start (idle-lock ?j))
                    (over all (parked ?j ?a))
                    (over all (idle-turn ?j))
                    (over all (idle-track ?j))
                    (at end (in-window)))
    :effect (and (at start (not (idle-lock ?j)))
                 (at start (increase (total-cost) (lock-cycle-cost)))
                 (at end (not (parked ?j ?a)))
                 (at end (locked ?j ?a))
                 (at end (idle-lock ?j))
                 (at end (lk-new ?j))
                 (at end (not (lk-old ?j)))))
"""


def _unlock(name: str, kind: str) -> str:
    return f"""
  ;; ({name} J A) [1200]: back to parked. A lock judged in one configuration only, where the
  ;; loads rules did not need it, must first pay its full mode cost (sc-lone-lock).
  (:durative-action {name}
    :parameters (?j - joint ?a - angle)
    :duration (= ?duration 1200)
    :condition (and (at start (is-{kind} ?j))
                    (at start (can-lock ?j ?a))
                    (at start (idle-lock ?j))
                    (at start (lk-unowed ?j))
                    (over all (locked ?j ?a))
                    (at end (in-window)))
    :effect (and (at start (not (idle-lock ?j)))
                 (at end (not (locked ?j ?a)))
                 (at end (parked ?j ?a))
                 (at end (idle-lock ?j))))
"""


def _choose_action(name: str, side: str, static: str, effects: str) -> str:
    return f"""  (:durative-action {name}
    :parameters (?c - config ?k - cand)
    :duration (= ?duration 1)
    :condition (and (at start (cfg-open ?c))
                    (at start ({static} ?c))
                    (at start (cand-{side} ?k ?c))
                    (at start (unchosen-{side} ?c)))
    :effect (and (at start (not (unchosen-{side} ?c)))
                 (at start (chosen ?k))
                 (at start (increase (total-cost) (cand-cost ?k))){effects}))
"""


def _choose(side: str) -> str:
    sarj, *bgas = SIDE_JOINTS[side]
    bga_off = "".join(f"\n                 (at start (not (may-turn {b})))" for b in bgas)
    bga_on = "\n".join(f"                 (at start (may-turn {b}))" for b in bgas)
    opens = f"\n                 (at start (may-turn {sarj})){bga_off}"
    return f"""
  ;; Bookkeeping: the {side} side picks its planned state (a candidate) for configuration ?c,
  ;; at the configuration's start; pays the candidate's colour cost; a new transition begins
  ;; (SARJ turns first).
{_choose_action(f"sc-choose-{side}", side, "cfg-next", opens)}
  ;; Bookkeeping: the same for the configuration that ends a window problem; no transition
  ;; follows in the problem. (With sc-choose-{side} there, LPG, which does not keep the
  ;; deadline of a timed literal, let the BGA turns follow the choose and overrun the window.)
{_choose_action(f"sc-choose-last-{side}", side, "cfg-last", "")}
  ;; Bookkeeping: on the {side} side the SARJ turns of this transition are over; BGAs may turn.
  (:durative-action sc-bga-turns-{side}
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (may-turn {sarj}))
    :effect (and (at start (not (may-turn {sarj})))
{bga_on}))
"""


def _hold(name: str, state: str, params: str, static: str, extra_cond: str, effects: str,
          cost: str, comment: str) -> str:
    cost_line = f"\n                 (at start (increase (total-cost) ({cost})))" if cost else ""
    return f"""
  ;; {comment}
  (:durative-action {name}
    :parameters (?j - joint ?c - config ?k - cand{params})
    :duration (= ?duration 1)
    :condition (and (at start (cfg-open ?c))
                    (at start (cand-in ?k ?c))
                    (at start ({static}))
                    (at end (chosen ?k))
                    (at end ({state})){extra_cond})
    :effect (and (at start (held ?j ?c)){cost_line}{effects}))
"""


def _holds() -> str:
    idle = ("\n                    (at end (idle-turn ?j))"
            "\n                    (at end (idle-track ?j))"
            "\n                    (at end (idle-lock ?j))")
    out = [_hold("sc-hold-park", "parked ?j ?a", " ?a - angle", "cand-park ?k ?j ?a", idle, "",
                 "park-cost", "Bookkeeping: ?j is parked at ?a when configuration ?c starts, "
                 "as candidate ?k plans (IN-POSITION)."),
           _hold("sc-hold-track", "tracking ?j", "", "cand-track ?k ?j", "", "", "",
                 "Bookkeeping: ?j is autotracking when configuration ?c starts.")]
    # lock runs (preference 5, Park-Lock-Park): lk-new (no configuration judged yet),
    # lk-lone (judged once, not required: owes one mode unit), lk-old (judged, settled)
    for req, static, cost in (("", "cand-lock-free ?k ?j ?a", "lock-plp-cost"),
                              ("-req", "cand-lock-req ?k ?j ?a", "lock-cost")):
        for run, effects in (
                ("new", ["(not (lk-new ?j))",
                         "(lk-lone ?j)" if not req else "(lk-old ?j)",
                         "(not (lk-unowed ?j))" if not req else None]),
                ("lone", ["(not (lk-lone ?j))", "(lk-old ?j)", "(lk-unowed ?j)"]),
                ("old", [])):
            effs = "".join(f"\n                 (at end {e})" for e in effects if e)
            what = "required by the loads rules" if req else "not required"
            out.append(_hold(f"sc-hold-lock{req}-{run}", "locked ?j ?a", " ?a - angle", static,
                             f"\n                    (at end (lk-{run} ?j))"
                             "\n                    (at end (idle-lock ?j))", effs, cost,
                             f"Bookkeeping: ?j locked/latched at ?a ({what}) when ?c starts; "
                             f"its lock run was {run}."))
    return "".join(out)


def _direction() -> str:
    out = []
    for sign, other in (("pos", "neg"), ("neg", "pos")):
        out.append(f"""
  ;; Bookkeeping: the first motion of a joint that starts parked is free of direction cost.
  ;; (turns ?j): the problem offers ?j a turn (no direction bookkeeping for the others).
  (:durative-action sc-first-{sign}
    :parameters (?j - joint)
    :duration (= ?duration 1)
    :condition (and (at start (turns ?j)) (at start (dir-free ?j)))
    :effect (and (at start (not (dir-free ?j))) (at start (dir-{sign} ?j))))

  ;; Bookkeeping: a change of turning direction (preference 3).
  (:durative-action sc-reverse-{sign}
    :parameters (?j - joint)
    :duration (= ?duration 1)
    :condition (and (at start (turns ?j)) (at start (dir-{other} ?j)))
    :effect (and (at start (not (dir-{other} ?j))) (at start (dir-{sign} ?j))
                 (at start (increase (total-cost) (reverse-cost)))))
""")
    return "".join(out)


def _build() -> str:
    # every joint is a plain `joint` (no sarj/bga subtypes): pytamer rejects a subtype
    # constant as the argument of a fluent declared over the supertype; is-sarj/is-bga
    # (static, written in every problem) tell locks from latches
    consts = "\n".join(f"    {' '.join(names)} - joint" for names in
                       JOINT_CONSTANTS.values())
    head = f""";; sacoplan: ISS solar arrays (ICKEPS 2012), PDDL 2.1 temporal domain.
;; Generated by `sacoplan compile` (src/sacoplan/pddl/domain.py); docs/pddl.md explains it.
;; Actions without the sc- prefix are the plan vocabulary of RULINGS §8; sc- actions are
;; bookkeeping and are dropped from plans. Times and durations are integer seconds.
;; Action starts never write a joint's rest facts (parked/locked): those change at action
;; ends and are required "over all", so one action may start the instant another ends on
;; the same joint without two happenings writing one fact (idle-* flags keep a joint's
;; actions from overlapping).
(define (domain iss-solar-arrays)
  (:requirements :strips :typing :durative-actions :timed-initial-literals :numeric-fluents)
  (:types joint angle event config cand span - object)
  (:constants
{consts})
  (:predicates
    (is-sarj ?j - joint) (is-bga ?j - joint)
    (parked ?j - joint ?a - angle)
    (locked ?j - joint ?a - angle)
    (tracking ?j - joint)
    (idle-turn ?j - joint) (idle-track ?j - joint) (idle-lock ?j - joint)
    (turn-allowed) (track-allowed) (in-window)
    (may-turn ?j - joint)
    (dir-free ?j - joint) (dir-pos ?j - joint) (dir-neg ?j - joint)
    (turns ?j - joint)
    (lk-new ?j - joint) (lk-lone ?j - joint) (lk-old ?j - joint) (lk-unowed ?j - joint)
    (can-turn-pos ?j - joint ?from - angle ?to - angle)
    (can-turn-neg ?j - joint ?from - angle ?to - angle)
    (can-autotrack ?j - joint ?from - angle ?to - angle)
    (span-of ?o - span ?j - joint ?from - angle ?to - angle)
    (can-lock ?j - joint ?a - angle)
    (can-track ?j - joint ?from - angle)
    (can-untrack ?j - joint ?to - angle)
    (carry ?j - joint)
    (seg-open ?e - event) (unsegmented ?e - event) (segmented ?e - event)
    (cfg-open ?c - config) (cfg-next ?c - config) (cfg-last ?c - config)
    (cand-port ?k - cand ?c - config) (cand-stbd ?k - cand ?c - config)
    (cand-in ?k - cand ?c - config)
    (unchosen-port ?c - config) (unchosen-stbd ?c - config)
    (chosen ?k - cand)
    (cand-park ?k - cand ?j - joint ?a - angle)
    (cand-lock-free ?k - cand ?j - joint ?a - angle)
    (cand-lock-req ?k - cand ?j - joint ?a - angle)
    (cand-track ?k - cand ?j - joint)
    (held ?j - joint ?c - config))
  (:functions
    (total-cost) - number
    (turn-pos-seconds ?j - joint ?from - angle ?to - angle) - number
    (turn-neg-seconds ?j - joint ?from - angle ?to - angle) - number
    (turn-pos-cost ?j - joint ?from - angle ?to - angle) - number
    (turn-neg-cost ?j - joint ?from - angle ?to - angle) - number
    (autotrack-seconds ?j - joint ?from - angle ?to - angle) - number
    (span-seconds ?o - span) - number
    (untrack-seconds ?j - joint ?to - angle) - number
    (segment-seconds ?e - event) - number
    (cand-cost ?k - cand) - number
    (park-cost) - number
    (lock-cost) - number
    (lock-plp-cost) - number
    (reverse-cost) - number
    (lock-cycle-cost) - number)
"""
    body = [_turn("turn-pos", "positive"), _turn("turn-neg", "negative")]
    body.append("""
  ;; (autotrack J FROM TO) [d]: track the sun for d seconds; TO is FROM advanced by rate x d.
  ;; One grounding per (J, FROM, TO) option; d is the fluent (autotrack-seconds J FROM TO),
  ;; read when the action starts. Durations that differ by whole revolutions share a
  ;; grounding: sc-autotrack-span switches the fluent between them. It starts only while
  ;; (track-allowed) holds: at a configuration start, or in an Attitude Hold (AUTOTRACK-START).
  (:durative-action autotrack
    :parameters (?j - joint ?from - angle ?to - angle)
    :duration (= ?duration (autotrack-seconds ?j ?from ?to))
    :condition (and (at start (can-autotrack ?j ?from ?to))
                    (at start (track-allowed))
                    (at start (idle-track ?j))
                    (over all (parked ?j ?from))
                    (over all (idle-turn ?j))
                    (over all (idle-lock ?j)))
    :effect (and (at start (not (idle-track ?j)))
                 (at start (tracking ?j))
                 (at start (dir-pos ?j))
                 (at start (not (dir-neg ?j)))
                 (at start (not (dir-free ?j)))
                 (at end (not (tracking ?j)))
                 (at end (idle-track ?j))
                 (at end (not (parked ?j ?from)))
                 (at end (parked ?j ?to))))
""")
    body += [_lock("lock", "sarj"), _lock("latch", "bga"), _unlock("unlock", "sarj"),
             _unlock("unlatch", "bga")]
    body.append("""
  ;; (segment E) [d]: event E runs from the action's start for d seconds.
  (:durative-action segment
    :parameters (?e - event)
    :duration (= ?duration (segment-seconds ?e))
    :condition (and (at start (seg-open ?e))
                    (at start (unsegmented ?e)))
    :effect (and (at start (not (unsegmented ?e)))
                 (at end (segmented ?e))))
""")
    body += [_choose("port"), _choose("stbd"), _holds()]
    body.append("""
  ;; Bookkeeping: a lock judged in one configuration only, not required: full mode cost.
  (:durative-action sc-lone-lock
    :parameters (?j - joint)
    :duration (= ?duration 1)
    :condition (at start (lk-lone ?j))
    :effect (and (at start (not (lk-lone ?j))) (at start (lk-old ?j))
                 (at start (lk-unowed ?j))
                 (at start (increase (total-cost) (park-cost)))))
""")
    body.append(_direction())
    body.append("""
  ;; Bookkeeping: the next (autotrack ?j ?from ?to) lasts (span-seconds ?o), one of the
  ;; durations with the same end angle (they differ by whole revolutions).
  (:durative-action sc-autotrack-span
    :parameters (?o - span ?j - joint ?from - angle ?to - angle)
    :duration (= ?duration 1)
    :condition (at start (span-of ?o ?j ?from ?to))
    :effect (and (at start (assign (autotrack-seconds ?j ?from ?to) (span-seconds ?o)))))

  ;; Window problems only: a parked joint starts an autotrack that outlasts the window.
  (:durative-action sc-track
    :parameters (?j - joint ?from - angle)
    :duration (= ?duration 1)
    :condition (and (at start (can-track ?j ?from))
                    (at start (track-allowed))
                    (at start (idle-track ?j))
                    (over all (parked ?j ?from))
                    (over all (idle-turn ?j))
                    (over all (idle-lock ?j)))
    :effect (and (at start (not (idle-track ?j)))
                 (at end (not (parked ?j ?from)))
                 (at start (tracking ?j))
                 (at start (dir-pos ?j))
                 (at start (not (dir-neg ?j)))
                 (at start (not (dir-free ?j)))))

  ;; Window problems only: the autotrack running at the window start stops at ?to; it is
  ;; the end of one (autotrack J FROM TO) of the plan, started in an earlier window.
  (:durative-action sc-untrack
    :parameters (?j - joint ?to - angle)
    :duration (= ?duration (untrack-seconds ?j ?to))
    :condition (and (at start (carry ?j))
                    (at start (can-untrack ?j ?to))
                    (at start (tracking ?j)))
    :effect (and (at start (not (carry ?j)))
                 (at end (not (tracking ?j)))
                 (at end (idle-track ?j))
                 (at end (parked ?j ?to))))
)
""")
    return head + "".join(body)


DOMAIN = _build()


def domain_text() -> str:
    """The domain file's text (identical for every instance and preference order)."""
    return DOMAIN
