"""The bundled instances: one scripted ops scenario each, with its seed and severity profile.

Scripts use the nominal schedule of ``ScenarioBuilder`` (durations in minutes). Every
no-turn event (Docking, Undocking, Reboost, Maneuver) is preceded by a turnable event of at
least 90 minutes, enough for a 180-degree SARJ turn at 9 deg/min, a BGA turn and a lock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .build import Profile
from .model import Event, ThrusterRow, at
from .pdf import TimelineStyle
from .timeline import ScenarioBuilder


@dataclass
class Scenario:
    name: str
    seed: int
    summary: str
    exercises: list[str]
    profile: Profile
    events: list[Event]
    thrusters: list[ThrusterRow]
    style: TimelineStyle = field(default_factory=TimelineStyle)
    wildcard: str = ""


def _drift(t0: int, beta0: float, per_day: float) -> Callable[[int], int]:
    return lambda t: int(round(beta0 + per_day * (t - t0) / 1440.0))


def easy_1() -> Scenario:
    seed = 1001
    t0 = at(170, 6)
    b = ScenarioBuilder(start=t0, beta_of=lambda t: -27, rng=np.random.default_rng(seed),
                        docked={"DC1": "Progress", "FGB": "Soyuz"})
    b.hold(150)
    b.seg("Prop Purge", 300, ("DC1",))
    b.reboost(60)
    b.hold(630, flexible=True)
    b.seg("Water Dump", 120, ("Lab",), flexible=True)
    b.hold(180)
    ev, th = b.finish()
    return Scenario(
        "easy-1", seed, "One day in XVV/LVLH at beta -27 (the spec's Figure 2 day), every "
        "table green (spec §3.1).",
        ["parsing of all three file kinds", "flexible events (latest starts)",
         "wildcard header fields (S/L/E tables apply to every configuration)",
         "thruster changes around a reboost", "all-Autotrack plans"],
        Profile(all_green=True), ev, th)


def easy_2() -> Scenario:
    seed = 1002
    t0 = at(120, 0)
    b = ScenarioBuilder(start=t0, beta_of=_drift(t0, -18.4, 2.0), rng=np.random.default_rng(seed),
                        docked={"DC1": "Progress", "FGB": "Soyuz"}, cmg_quiet=True)
    b.hold(180)
    b.seg("Water Dump", 120, ("Lab",), flexible=True)
    b.hold(360, flexible=True)
    b.seg("Prop Purge", 150, ("SM",))
    b.hold(300)
    b.reboost(45)
    b.hold(240, flexible=True)
    b.seg("Water Dump", 120, ("Lab",))
    b.hold(300)
    ev, th = b.finish()
    return Scenario(
        "easy-2", seed, "A day and a half in XVV/LVLH, beta drifting from -18 to -15; power and "
        "shadowing tables have yellow, nothing is red, loads and environment are green.",
        ["colour preferences (yellow power/shadow, spec §3.1)", "sweet spots where P and S "
         "are both green", "'*' wildcards in headers.xlsx",
         "most-specific match: generic (attitude, frame) shadow tables vs beta-specific ones",
         "ISS-CMG attitude control with jets only during firing events"],
        Profile(shadow_generic_below=17), ev, th, wildcard="*")


def medium_1() -> Scenario:
    seed = 2001
    t0 = at(200, 0)
    b = ScenarioBuilder(start=t0, beta_of=_drift(t0, 21.6, 2.2), rng=np.random.default_rng(seed),
                        docked={"DC1": "Progress", "SM": "ATV", "FGB": "Soyuz"})
    b.hold(180)
    b.seg("Water Dump", 120, ("Lab",), flexible=True)
    b.hold(240, flexible=True)
    b.undock("Progress", port="DC1")
    b.hold(300)
    b.seg("Prop Purge", 180, ("DC1",))
    b.hold(420, flexible=True)
    b.dock("Progress", "DC1", approach=120)
    b.hold(300)
    b.reboost(60)
    b.hold(240, flexible=True)
    b.maneuver("debris-avoidance", dur=30)
    b.hold(300)
    b.seg("Water Dump", 120, ("Lab",), flexible=True)
    b.hold(240)
    b.seg("Prop Purge", 150, ("SM",))
    b.hold(240)
    ev, th = b.finish()
    return Scenario(
        "medium-1", seed, "Two and a half days in XVV/LVLH, beta 22 -> 27: a Progress swap at "
        "DC1, an ATV reboost, a debris-avoidance maneuver, water dumps and prop purges.",
        ["lock/latch rules (loads red in thruster-firing events, yellow cells in red rows)",
         "environment red (permitted) and Autotrack bans through red", "power red from "
         "beta 24, shadowing red cores from beta 25 (early configurations allow full Autotrack)",
         "no turns during Docking/Undocking/Reboost/Maneuver", "docked-vehicle thrusters"],
        Profile(power_red_beta=24, shadow_red_beta=25, shadow_generic_below=0, loads=True,
                loads_red=True, env=True, env_red=True), ev, th)


def medium_2() -> Scenario:
    seed = 2002
    t0 = at(230, 0)
    b = ScenarioBuilder(start=t0, beta_of=_drift(t0, -30.3, -1.5), rng=np.random.default_rng(seed),
                        sarj_rate=12, docked={"DC1": "Progress", "SM": "Soyuz"})
    b.hold(240)
    b.seg("Prop Purge", 150, ("SM",), flexible=True)
    b.hold(300, flexible=True)
    b.dock("Orbiter", "FGB", approach=150)
    b.hold(300)
    b.maneuver("attitude", attitude=("YVV", "LVLH"))
    b.hold(360, flexible=True)
    b.seg("Water Dump", 120, ("Orbiter",), flexible=True)
    b.contingency = True
    b.hold(240)
    b.reboost(50)
    b.hold(300)
    b.maneuver("attitude", attitude=("XVV", "LVLH"))
    b.contingency = False
    b.hold(240)
    b.undock("Orbiter")
    b.hold(300, flexible=True)
    b.undock("Soyuz")
    b.hold(240)
    b.seg("Water Dump", 120, ("Lab",), flexible=True)
    b.hold(90)
    ev, th = b.finish(last_flexible=True)
    return Scenario(
        "medium-2", seed, "Two and a half days, beta -30 -> -34, SARJ rate 12: an Orbiter visit "
        "flown in YVV/LVLH, a reboost and an attitude maneuver during a contingency period, a "
        "Soyuz undocking; the last event is flexible.",
        ["contingency relaxations (L/E tables keyed Contingency=Y)", "a second attitude",
         "Event with parameters beats the bare name: 'Undocking (Orbiter)' vs 'Undocking'",
         "YPR-specific power tables (reboost attitude)", "'*' wildcards, 'Prog', one-digit "
         "hours and 'XVV /LVLH' spellings", "horizon end = last latest start + 90 min"],
        Profile(power_red_beta=32, power_red_attitudes=frozenset({"YVV"}), shadow_red_beta=32,
                loads=True, loads_red=True, env=True, env_red=True, ypr_specific=True,
                contingency_tables=True), ev, th,
        style=TimelineStyle(short_hour=True, attitude_sep=" /",
                            spacecraft_alias={"Progress": "Prog"}),
        wildcard="*")


def _quiet_fill(b: ScenarioBuilder, rng: np.random.Generator, until: int) -> None:
    """Quiet-time activities up to ``until``; the last one is fixed so the next starts on
    time, and it is at least 120 minutes (room for turns and a lock before no-turn events).
    """
    while until - b.t > 0:
        left = until - b.t
        if left <= 480:
            b.hold(left)
            return
        r = rng.random()
        if r < 0.16 and left >= 90 + 240:
            loc = "Orbiter" if ("Orbiter" in b.docked.values() and rng.random() < 0.5) \
                else "Lab"
            b.seg("Water Dump", int(rng.integers(9, 16)) * 10, (loc,),
                  flexible=rng.random() < 0.45)
        elif r < 0.25 and left >= 240 + 240:
            b.seg("Prop Purge", int(rng.integers(12, 25)) * 10,
                  ("SM" if rng.random() < 0.5 else "DC1",), flexible=rng.random() < 0.3)
        else:
            dur = int(rng.integers(12, 37)) * 10
            b.hold(min(dur, left - 240), flexible=rng.random() < 0.35)


# the severity of hard-1, shared by the long-horizon instances (issue "Scale")
HARD_PROFILE = Profile(power_red_beta=20, power_red_attitudes=frozenset({"XPH", "YVV"}),
                       shadow_red_beta=15, shadow_generic_below=6, loads=True, loads_red=True,
                       env=True, env_red=True, ypr_specific=True, contingency_tables=True,
                       library_margin=2)


def hard_1() -> Scenario:
    """Four weeks, day 170 to day 198, procedurally filled around scripted milestones."""
    seed = 3001
    rng = np.random.default_rng(seed)
    t0 = at(170, 0)

    def beta_of(t: int) -> int:
        d = t / 1440.0
        return int(round(60.0 * math.sin(2 * math.pi * (d - 184.0) / 56.0)))

    b = ScenarioBuilder(start=t0, beta_of=beta_of, rng=rng, sarj_rate=9,
                        docked={"DC1": "Progress", "SM": "Progress"})
    # (day, hour, action); actions run at (or just after) that time
    milestones: list[tuple[int, int, Callable[[], None]]] = [
        (172, 10, lambda: b.undock("Progress", port="DC1")),
        (174, 8, lambda: b.dock("Progress", "DC1", approach=150)),
        (176, 14, lambda: b.reboost(70)),
        (178, 6, lambda: b.dock("Orbiter", "FGB", approach=180)),
        (178, 12, lambda: b.maneuver("attitude", attitude=("YVV", "LVLH"))),
        (180, 9, lambda: b.maneuver("debris-avoidance", dur=30)),
        (183, 2, lambda: setattr(b, "contingency", True)),
        (183, 14, lambda: setattr(b, "contingency", False)),
        (184, 16, lambda: b.maneuver("attitude", attitude=("XVV", "LVLH"))),
        (185, 6, lambda: b.undock("Orbiter")),
        (186, 10, lambda: b.undock("Progress", port="SM")),
        (187, 20, lambda: b.maneuver("debris-avoidance", dur=25)),
        (188, 12, lambda: b.maneuver("attitude", attitude=("XPH", "XPOP"))),
        (190, 4, lambda: b.dock("ATV", "SM", approach=240)),
        (191, 8, lambda: setattr(b, "contingency", True)),
        (191, 16, lambda: b.reboost(60)),
        (191, 20, lambda: setattr(b, "contingency", False)),
        (193, 10, lambda: b.reboost(80)),
        (194, 6, lambda: b.maneuver("attitude", attitude=("XVV", "XPOP"))),
        (195, 12, lambda: b.dock("Soyuz", "FGB", approach=150)),
        (196, 22, lambda: b.maneuver("attitude", attitude=("XVV", "LVLH"))),
        (197, 12, lambda: b.reboost(60)),
    ]
    end = at(198, 0)

    def fill(until: int) -> None:
        _quiet_fill(b, rng, until)

    for day, hour, action in milestones:
        fill(at(day, hour))
        action()
    fill(end)
    ev, th = b.finish()
    return Scenario(
        "hard-1", seed, "Four weeks (day 170 to 198): beta sweeping from -60 through 0 (day "
        "184) to 60, XVV/LVLH, YVV/LVLH (Orbiter docked), XPH/XPOP and XVV/XPOP, Progress, "
        "Orbiter, ATV and Soyuz traffic, four reboosts, two contingency periods.",
        ["scale: thousands of distinct tables, some never applicable (library tables for "
         "betas just outside each attitude's range)", "beta drifting over weeks (one power and one "
         "shadow context per beta and attitude)", "every rule of medium-1/medium-2",
         "YPR-specific power tables", "many flexible events"],
        HARD_PROFILE, ev, th)


def _week(b: ScenarioBuilder, w: int, day0: int) -> list[tuple[int, int, Callable[[], None]]]:
    """Week ``w``'s milestones, starting on day ``day0``: hard-1's kinds of operations on a
    rota — a Progress swap and a reboost every week, an Orbiter visit in YVV/LVLH every fourth
    week, XPH/XPOP or XVV/XPOP spells, debris avoidance, a contingency period every fifth."""
    ms: list[tuple[int, int, Callable[[], None]]] = [
        (day0 + 1, 10, lambda: b.undock("Progress", port="DC1")),
        (day0 + 2, 14, lambda: b.reboost(60 + 10 * (w % 3))),
        (day0 + 3, 8, lambda: b.dock("Progress", "DC1", approach=150)),
    ]
    if w % 5 == 3:
        ms += [(day0 + 2, 2, lambda: setattr(b, "contingency", True)),
               (day0 + 2, 12, lambda: setattr(b, "contingency", False))]
    if w % 4 == 1:
        ms += [(day0 + 4, 6, lambda: b.dock("Orbiter", "FGB", approach=180)),
               (day0 + 4, 12, lambda: b.maneuver("attitude", attitude=("YVV", "LVLH"))),
               (day0 + 5, 16, lambda: b.maneuver("attitude", attitude=("XVV", "LVLH"))),
               (day0 + 6, 6, lambda: b.undock("Orbiter"))]
    elif w % 6 == 4:
        attitude = ("XPH", "XPOP") if w % 12 == 4 else ("XVV", "XPOP")
        ms += [(day0 + 4, 12, lambda: b.maneuver("attitude", attitude=attitude)),
               (day0 + 5, 20, lambda: b.maneuver("attitude", attitude=("XVV", "LVLH")))]
    if w % 3 == 2:
        ms.append((day0 + 6, 18, lambda: b.maneuver("debris-avoidance", dur=25)))
    return sorted(ms, key=lambda m: (m[0], m[1]))


def scale_weeks(weeks: int) -> Scenario:
    """``weeks`` weeks from day 1 (at most 52: day-of-year times within one year), with
    hard-1's kinds of events, attitudes, beta drift and table density, for the scale benchmark
    (``--weeks N``: not bundled, generated on demand)."""
    if not 1 <= weeks <= 52:
        raise ValueError(f"--weeks must be 1 to 52 (times are days of one year), not {weeks}")
    seed = 5200 + weeks
    rng = np.random.default_rng(seed)
    t0 = at(1, 0)

    def beta_of(t: int) -> int:
        d = t / 1440.0
        return int(round(60.0 * math.sin(2 * math.pi * (d - 15.0) / 56.0)))

    b = ScenarioBuilder(start=t0, beta_of=beta_of, rng=rng, sarj_rate=9,
                        docked={"DC1": "Progress", "SM": "Progress"})
    for w in range(weeks):
        for day, hour, action in _week(b, w, 1 + 7 * w):
            _quiet_fill(b, rng, at(day, hour))
            before = b.t
            action()
            if b.t > before:  # an event, not a flag: a turnable hold after it, as before it
                b.hold(150)
    _quiet_fill(b, rng, at(1 + 7 * weeks, 0))
    ev, th = b.finish()
    return Scenario(
        f"scale-{weeks}w", seed, f"{weeks} week(s) from day 1: hard-1's kinds of events on a "
        "weekly rota (Progress swap and reboost weekly, an Orbiter visit in YVV/LVLH every "
        "fourth week, XPOP spells, debris avoidance, contingency periods), beta sweeping "
        "between -60 and 60 every 56 days.",
        ["scale: cost per configuration over long horizons"], HARD_PROFILE, ev, th)


SCENARIOS: dict[str, Callable[[], Scenario]] = {
    "easy-1": easy_1, "easy-2": easy_2, "medium-1": medium_1, "medium-2": medium_2,
    "hard-1": hard_1,
}
