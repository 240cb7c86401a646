"""Synthesis of realistic 360x360 keep-out maps (0 green, 1 yellow, 2 red).

Row = SARJ angle, column = BGA angle, both periodic: every shape is drawn with its eight
360-degree translates so blobs and bands wrap around the edges seamlessly. Shapes are smooth
(bands whose edges follow a few Fourier terms of the SARJ angle, OpenCV ellipses, plume sectors)
so that the tables look like flight-rule keep-out maps rather than noise, and so that
"worst of a row / column" (Autotrack, RULINGS §3) is meaningful: bands leave whole columns green.

Each function takes a ``numpy.random.Generator`` seeded from the table's header key, so a table
depends only on what it is for, never on generation order.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import cv2
import numpy as np

N = 360
GREEN, YELLOW, RED = 0, 1, 2
_ALPHA = np.arange(N, dtype=np.float64)
_COLS = np.arange(N, dtype=np.float64)

#: Mounting offset of each array's BGA zero relative to its side's sun-facing angle (degrees):
#: inboard/outboard arrays see the sun through slightly different structure.
ARRAY_OFFSET: dict[str, float] = {
    "P1": 3.0, "P2": -2.0, "P3": 5.0, "P4": -4.0,
    "S1": -3.0, "S2": 2.0, "S3": -5.0, "S4": 4.0,
}
ATTITUDE_OFFSET: dict[str, float] = {"XVV": 0.0, "XPH": 40.0, "YVV": 90.0}
FRAME_OFFSET: dict[str, float] = {"LVLH": 0.0, "XPOP": 25.0}


def side_sign(array: str) -> int:
    """Port and starboard BGAs rotate with opposite sign conventions."""
    return -1 if array.startswith("P") else 1


def seed_for(*parts: object) -> int:
    """A stable 64-bit seed from any printable parts (hash(), unlike this, is salted per run)."""
    digest = hashlib.sha256("|".join(repr(p) for p in parts).encode()).digest()
    return int.from_bytes(digest[:8], "little")


def rng_for(*parts: object) -> np.random.Generator:
    return np.random.default_rng(seed_for(*parts))


def smooth_periodic(rng: np.random.Generator, amp: float, terms: int = 3) -> np.ndarray:
    """A smooth 360-periodic function of the SARJ angle with max |f| <= amp."""
    f = np.zeros(N)
    for k in range(1, terms + 1):
        f += rng.normal() / k * np.sin(2 * np.pi * k * _ALPHA / N + rng.uniform(0, 2 * np.pi))
    peak = float(np.abs(f).max()) or 1.0
    return f * (amp / peak)


def circ_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance between angles on the circle (degrees)."""
    return np.abs((a - b + 180.0) % 360.0 - 180.0)


def _ellipse(tab: np.ndarray, col: float, row: float, ax_c: float, ax_r: float, angle: float,
             value: int, a0: float = 0.0, a1: float = 360.0) -> None:
    """Fill an ellipse (or a pie sector a0..a1) with ``value``, wrapped, keeping the worst."""
    layer = np.zeros((N, N), np.uint8)
    c, r = int(round(col)) % N, int(round(row)) % N
    axes = (max(1, int(round(ax_c))), max(1, int(round(ax_r))))
    for dy in (-N, 0, N):
        for dx in (-N, 0, N):
            cv2.ellipse(layer, (c + dx, r + dy), axes, float(angle), float(a0), float(a1),
                        int(value), -1, cv2.LINE_8)
    np.maximum(tab, layer, out=tab)


def sun_center(beta: int, attitude: str, frame: str, array: str, yaw_dev: float = 0.0) -> float:
    """BGA angle facing the sun: beta tilts port and starboard BGAs opposite ways."""
    return (180.0 + side_sign(array) * beta + ATTITUDE_OFFSET[attitude] + FRAME_OFFSET[frame]
            + ARRAY_OFFSET[array] + 0.5 * yaw_dev) % 360.0


def green_halfwidth(beta: int) -> float:
    """Half-width of the power sweet spot; it narrows as |beta| grows."""
    return 36.0 - 0.22 * abs(beta)


# --------------------------------------------------------------------------- power
def power_table(rng: np.random.Generator, *, beta: int, attitude: str, frame: str, array: str,
                yaw_dev: float = 0.0, red: bool = True, green_only: bool = False) -> np.ndarray:
    """Green band of sun-facing BGA angles, yellow flanks, red (or yellow) beyond.

    The band edges breathe gently with the SARJ angle, and the truss shades a band edge over a
    SARJ range (yellow ellipses). The core of the band stays green in every row, so SARJ
    Autotrack with the BGA parked in the band reads green.
    """
    tab = np.zeros((N, N), np.uint8)
    if green_only:
        return tab
    c0 = sun_center(beta, attitude, frame, array, yaw_dev)
    hw0 = green_halfwidth(beta)
    c = c0 + smooth_periodic(rng, 3.0)
    hw_g = hw0 + smooth_periodic(rng, 4.0)
    hw_y = hw_g + 26.0 + 0.3 * abs(beta) + np.abs(smooth_periodic(rng, 8.0))
    d = circ_dist(_COLS[None, :], c[:, None])
    tab[d > hw_g[:, None]] = YELLOW
    if red:
        tab[d > hw_y[:, None]] = RED
    for _ in range(int(rng.integers(1, 3))):
        s = 1 if rng.random() < 0.5 else -1
        _ellipse(tab, c0 + s * (hw0 - 2.0), rng.uniform(0, N), rng.uniform(6, 9),
                 rng.uniform(18, 40), rng.uniform(-10, 10), YELLOW)
    if red and abs(beta) >= 35:
        # at high beta the opposite face sees the truss shadow: a red blob in the yellow flank
        s = 1 if rng.random() < 0.5 else -1
        _ellipse(tab, c0 + s * (hw0 + 20.0 + 0.2 * abs(beta)), rng.uniform(0, N),
                 rng.uniform(6, 10), rng.uniform(20, 45), rng.uniform(-20, 20), RED)
    return tab


# --------------------------------------------------------------------------- shadowing
def shadow_table(rng: np.random.Generator, *, beta: int, attitude: str, frame: str, array: str,
                 red: bool = True, green_only: bool = False) -> np.ndarray:
    """Longeron shadowing: yellow BGA bands (columns) near the edges of the power band.

    Their width grows with |beta|; at |beta| >= 15 (when ``red``) they get red cores. The band
    centre wanders a little with the SARJ angle, and at high beta the mast adds a yellow blob.
    """
    tab = np.zeros((N, N), np.uint8)
    if green_only:
        return tab
    babs = abs(beta)
    c0 = sun_center(beta, attitude, frame, array)
    hw0 = green_halfwidth(beta)
    sides = (-1, 1) if babs >= 8 else ((-1,) if rng.random() < 0.5 else (1,))
    d_cols = _COLS[None, :]
    for s in sides:
        centre = c0 + s * (hw0 + rng.uniform(-6.0, 8.0)) + smooth_periodic(rng, 5.0)
        half_y = 2.0 + 0.1 * babs + np.abs(smooth_periodic(rng, 1.5))
        d = circ_dist(d_cols, centre[:, None])
        band = np.where(d <= half_y[:, None], YELLOW, GREEN).astype(np.uint8)
        if red and babs >= 15:
            half_r = 0.5 + 0.04 * babs + np.abs(smooth_periodic(rng, 1.0))
            band[d <= half_r[:, None]] = RED
        np.maximum(tab, band, out=tab)
    if babs >= 40:
        _ellipse(tab, c0 + rng.uniform(60, 120) * (1 if rng.random() < 0.5 else -1),
                 rng.uniform(0, N), rng.uniform(10, 20), rng.uniform(25, 50), rng.uniform(0, 180),
                 YELLOW)
    return tab


# --------------------------------------------------------------------------- blobs
@dataclass(frozen=True)
class Blob:
    """An irregular blob: a main ellipse plus satellites; yellow rim, optional red core."""

    col: float
    row: float
    ax_c: float
    ax_r: float
    angle: float
    red: bool
    rim: float = 0.45  # fraction of the blob that is yellow rim


def draw_blob(tab: np.ndarray, rng: np.random.Generator, b: Blob) -> None:
    parts = [(b.col, b.row, b.ax_c, b.ax_r, b.angle)]
    for _ in range(int(rng.integers(1, 3))):
        parts.append((b.col + rng.uniform(-0.6, 0.6) * b.ax_c,
                      b.row + rng.uniform(-0.6, 0.6) * b.ax_r,
                      b.ax_c * rng.uniform(0.45, 0.8), b.ax_r * rng.uniform(0.45, 0.8),
                      b.angle + rng.uniform(-40, 40)))
    for col, row, axc, axr, ang in parts:
        _ellipse(tab, col, row, axc, axr, ang, YELLOW)
    if b.red:
        col, row, axc, axr, ang = parts[0]
        k = 1.0 - b.rim
        _ellipse(tab, col, row, axc * k, axr * k, ang, RED)


def plume(tab: np.ndarray, rng: np.random.Generator, *, col: float, row: float, length: float,
          direction: float, spread: float, red: bool) -> None:
    """A thruster or vent plume: a widening cone of discs from its source (smooth, rounded),
    yellow, with a shorter, narrower red cone inside.
    """
    th = np.deg2rad(direction)
    ux, uy = np.cos(th), np.sin(th)
    bend = rng.uniform(-0.25, 0.25)  # plumes curl a little in (SARJ, BGA) space
    for part, value, ln, sp in ((0, YELLOW, length, spread), (1, RED, length * 0.55, spread * 0.5)):
        if part == 1 and not red:
            break
        steps = 24
        for k in range(steps + 1):
            f = k / steps
            x = col + ux * ln * f - uy * bend * ln * f * f
            y = row + uy * ln * f + ux * bend * ln * f * f
            rad = 3.0 + ln * f * np.tan(np.deg2rad(sp)) * (1.0 - 0.35 * f * f)
            _ellipse(tab, x, y, rad, rad * 0.85, direction, value)


def source_geometry(source: str, array: str) -> tuple[float, float, float]:
    """Where a plume/load source sits in (BGA col, SARJ row) for an array, and its direction.

    Seeded by the source name and the side only, so one source projects consistently onto the
    four arrays of a side (nudged per array), and the two sides see it mirrored.
    """
    side = "port" if array.startswith("P") else "stbd"
    g = rng_for("geometry", source, side)
    col, row, direction = g.uniform(0, N), g.uniform(0, N), g.uniform(0, 360)
    a = rng_for("geometry", source, array)
    return ((col + a.uniform(-12, 12)) % N, (row + a.uniform(-12, 12)) % N,
            direction + a.uniform(-15, 15))


def loads_table(rng: np.random.Generator, *, event_base: str, event: str,
                thrusters: tuple[str, str, str] | None, array: str, red: bool,
                contingency: bool = False) -> np.ndarray:
    """Structural loads of a thruster-firing event: blobs placed by the firing jets.

    Each distinct jet set (a docked vehicle's or the SM's) loads the structure at its own SARJ /
    BGA geometry; docked vehicles sit on a longer lever arm (bigger blobs); a reboost loads the
    arrays that face the thrust axis (blobs stretched along the BGA axis, in opposite SARJ pairs);
    alternate jet selects in a contingency shift the blobs.
    """
    tab = np.zeros((N, N), np.uint8)
    jets = sorted(set(thrusters or ("ISS-SM",)) - {"ISS-CMG"}) or ["ISS-CMG"]
    size = {"Reboost": 1.0, "Docking": 0.8, "Undocking": 0.6, "Maneuver": 0.9}.get(event_base, 0.7)
    if event.startswith("Undocking (Orbiter)"):
        size = 1.0
    if event.startswith("Maneuver (attitude)"):
        size = 0.6
    for jet in jets:
        col, row, _ = source_geometry(jet, array)
        scale = size * (1.25 if jet.startswith("Docked") else 1.0) * (0.5 if jet == "ISS-CMG"
                                                                      else 1.0)
        if contingency:
            col += rng.uniform(15, 30)
            row += rng.uniform(-25, 25)
            scale *= 1.15
        if event_base == "Reboost":
            # the thrust bends the masts at the SARJ angles where the arrays face the thrust
            # axis (two opposite ranges), nearly whatever the BGA angle: red across the table
            for k in (0, 1):
                centre = row + 180 * k + rng.uniform(-10, 10) + smooth_periodic(rng, 8.0)
                half_r = scale * (9.0 + np.abs(smooth_periodic(rng, 6.0)))
                half_y = half_r + scale * (10.0 + np.abs(smooth_periodic(rng, 5.0)))
                d = circ_dist(_ALPHA[:, None], centre[None, :])  # rows x columns
                band = np.where(d <= half_y[None, :], YELLOW, GREEN).astype(np.uint8)
                if red:
                    band[d <= half_r[None, :]] = RED
                np.maximum(tab, band, out=tab)
            draw_blob(tab, rng, Blob(col, row + 90, scale * rng.uniform(20, 35),
                                     scale * rng.uniform(15, 25), rng.uniform(0, 180), False))
        else:
            for _ in range(int(rng.integers(1, 3))):
                jump = rng.uniform(0, 360) if rng.random() < 0.3 else 0.0  # a far load path
                _b = Blob(col + rng.uniform(-30, 30) + jump, row + rng.uniform(-30, 30),
                          scale * rng.uniform(16, 36), scale * rng.uniform(14, 32),
                          rng.uniform(0, 180), red and jet != "ISS-CMG")
                draw_blob(tab, rng, _b)
    return tab


def env_table(rng: np.random.Generator, *, event_base: str, event: str,
              thrusters: tuple[str, str, str] | None, array: str, red: bool,
              contingency: bool = False) -> np.ndarray:
    """Contamination: plumes of purges, dumps, approaching vehicles and docked/SM jets."""
    tab = np.zeros((N, N), np.uint8)
    sources: list[tuple[str, float, float, bool]] = []  # name, length, spread, red
    params = event[len(event_base):].strip(" ()")
    if event_base == "Prop Purge":
        sources.append((f"purge {params}", 110.0, 24.0, red))
    elif event_base == "Water Dump":
        sources.append((f"dump {params}", 80.0, 30.0, red))
    elif event_base == "Approach":
        sources.append((f"approach {params}", 90.0, 18.0, red and params == "Orbiter"))
    firing = event_base in ("Docking", "Undocking", "Reboost", "Maneuver")
    for jet in sorted(set(thrusters or ())):
        if jet.startswith("Docked"):
            sources.append((f"jets {jet}", 95.0 if firing else 60.0, 20.0, red and firing))
        elif jet == "ISS-SM" and firing:
            sources.append(("jets ISS-SM", 85.0, 18.0, red))
    for name, length, spread, is_red in sources:
        col, row, direction = source_geometry(name, array)
        if contingency:
            direction += rng.uniform(20, 50)
            length *= 1.1
        length *= rng.uniform(0.85, 1.15)
        plume(tab, rng, col=col, row=row, length=length, direction=direction, spread=spread,
              red=is_red)
        if name.startswith("dump"):
            draw_blob(tab, rng, Blob(col + rng.uniform(-40, 40), row + rng.uniform(-40, 40),
                                     rng.uniform(12, 25), rng.uniform(12, 25),
                                     rng.uniform(0, 180), False))
    return tab
