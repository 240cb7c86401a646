"""Rule identifiers: every violation message and report names one of these."""

from __future__ import annotations

RULES: dict[str, str] = {
    # colours and lock/latch on a configuration (RULINGS §3-4)
    "COLOUR-POWER": "power must not be red (by mode: cell, worst row, worst column, worst table)",
    "COLOUR-LOADS": "loads must not be red",
    "COLOUR-SHADOW": "longeron shadowing must not be red",
    "AUTOTRACK-LOADS": "an autotracking joint sweeps only green loads (contingency: no red)",
    "AUTOTRACK-ENV": "an autotracking joint sweeps no red environment (except in contingency)",
    "LOADS-LOCK": "a fixed SARJ must be locked when the loads column it sweeps has red",
    "LOADS-LATCH": "a fixed BGA must be latched when the loads row it sweeps has red",
    "LOADS-LOCK-LATCH": "a yellow loads cell whose row has red needs both lock and latch",
    # time (RULINGS §5)
    "TURN-RATE": "a turn lasts at least its distance over the joint's rate",
    "LOCK-DURATION": "lock/latch and unlock/unlatch take 20 minutes",
    "AUTOTRACK-MIN": "autotrack lasts at least 90 minutes",
    "AUTOTRACK-ANGLE": "autotrack ends at its start angle advanced by rate × duration",
    "AUTOTRACK-START": "an autotrack starts when a configuration starts (or in an Attitude Hold):"
                       " no joint autotracks through a configuration that planned it fixed",
    "NO-TURN-DOCKING": "no joint turns during a docking",
    "NO-TURN-UNDOCKING": "no joint turns during an undocking",
    "NO-TURN-REBOOST": "no joint turns during a reboost",
    "NO-TURN-MANEUVER": "no joint turns during a maneuver",
    "SARJ-BEFORE-BGA": "on each side, SARJ turns of a transition complete before BGA turns start",
    "IN-POSITION": "each joint is at its planned angle and mode when a configuration starts",
    # a failed joint (sacoplan whatif --stuck, model/restrictions.py)
    "JOINT-STUCK": "a failed joint stays at its angle from the failure on: no turn or "
                   "autotrack on it then (lock/latch at that angle remain possible)",
    # plan well-formedness (RULINGS §8)
    "OVERLAP": "actions on one joint do not overlap",
    "FROM-ANGLE": "an action starts from the joint's current angle and mode",
    "SEGMENTS": "segments tile the horizon in order, keep fixed times and latest starts",
    "SYNTAX": "the plan file reads as RULINGS §8 actions",
}

NO_TURN_RULE = {"Docking": "NO-TURN-DOCKING", "Undocking": "NO-TURN-UNDOCKING",
                "Reboost": "NO-TURN-REBOOST", "Maneuver": "NO-TURN-MANEUVER"}
