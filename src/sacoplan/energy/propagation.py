"""Energy propagation over a fully instantiated plan: forward Φ (§3.1) and the two backward
computations of Ψ (§3.2) — the zero search of eq. 3 and the recursion of eq. 4.

All three work on the constant-rate pieces of ``model.timeline``; production and consumption do
not depend on the energy level, only the saturation at Emax does.
"""

from __future__ import annotations

from dataclasses import dataclass

from sacoplan.energy.model import Piece

INFEASIBLE = float("inf")


@dataclass(frozen=True)
class Profile:
    """Φ_{π,E0}: the energy at every piece boundary, its minimum and its final value."""

    times: tuple[int, ...]
    levels: tuple[float, ...]

    @property
    def minimum(self) -> float:
        """The lowest energy the profile reaches: what thresholds guard."""
        return min(self.levels)

    @property
    def final(self) -> float:
        """The energy at the end of the profile."""
        return self.levels[-1]

    def at(self, t: int) -> float:
        """Energy at time ``t`` (linear inside a piece)."""
        for i in range(1, len(self.times)):
            if t <= self.times[i]:
                t0, t1 = self.times[i - 1], self.times[i]
                e0, e1 = self.levels[i - 1], self.levels[i]
                if t1 == t0:
                    return e1
                # saturation makes the piece concave; the linear reading is a lower bound
                return e0 + (e1 - e0) * (t - t0) / (t1 - t0)
        return self.levels[-1]


def forward(pieces: list[Piece], e0: float, emax: float, start: int | None = None) -> Profile:
    """Φ: propagate ``e0`` through ``pieces`` with saturation at ``emax``.

    The level may go below Emin: callers decide what that means (eq. 1 rejects it).
    """
    t = pieces[0].t0 if pieces else (start or 0)
    times, levels = [t], [e0]
    e = e0
    for p in pieces:
        e = min(emax, e + p.net * (p.t1 - p.t0))
        times.append(p.t1)
        levels.append(e)
    return Profile(tuple(times), tuple(levels))


def consistent(pieces: list[Piece], e0: float, emin: float, emax: float, e_end: float,
               tol: float = 0.0) -> bool:
    """e0 ∈ Θ_{π,E} (eq. 1): never below Emin, at least ``e_end`` at the end.

    Exact by default: the ground decides on the safe side, and only the state model allows
    for floating-point error (``model.ENERGY_TOLERANCE``); tests pass their own ``tol``."""
    prof = forward(pieces, e0, emax)
    return prof.minimum >= emin - tol and prof.final >= e_end - tol


def psi_recursion(pieces: list[Piece], e_end: float, emin: float, emax: float) -> float:
    """Ψ_{π,E} by the backward recursion of eq. 4: β_k = max(Emin, β_{k+1} − μ_k (t_{k+1} − t_k)).

    Returns ``INFEASIBLE`` when Θ is empty (some β exceeds Emax: not even a full battery makes
    it). With saturation, a piece of positive net power cannot carry more than Emax into its
    end, hence the check on β_{k+1} before stepping back over a charging piece.
    """
    beta = max(e_end, emin)
    if beta > emax:
        return INFEASIBLE
    for p in reversed(pieces):
        beta = max(emin, beta - p.net * (p.t1 - p.t0))
        if beta > emax:
            return INFEASIBLE
    return beta


def f_margin(pieces: list[Piece], e: float, e_end: float, emin: float, emax: float) -> float:
    """f(e) of eq. 3: the worst of the final margin and the margin over Emin."""
    prof = forward(pieces, e, emax)
    return min(prof.final - e_end, prof.minimum - emin)


def psi_bisection(pieces: list[Piece], e_end: float, emin: float, emax: float,
                  tol: float = 1e-9) -> float:
    """Ψ_{π,E} as the smallest zero of f (eq. 3), by dichotomy between Emin and Emax.

    f is non-decreasing in e (more energy at the start never hurts), so dichotomy converges to
    min Θ; ``INFEASIBLE`` when f(Emax) < 0.
    """
    if f_margin(pieces, emax, e_end, emin, emax) < -tol:
        return INFEASIBLE
    if f_margin(pieces, emin, e_end, emin, emax) >= 0:
        return emin
    lo, hi = emin, emax
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if f_margin(pieces, mid, e_end, emin, emax) >= 0:
            hi = mid
        else:
            lo = mid
    return hi


def restrict(pieces: list[Piece], t0: int, t1: int) -> list[Piece]:
    """The pieces over ``[t0, t1]``, cut at both ends."""
    out = []
    for p in pieces:
        a, b = max(p.t0, t0), min(p.t1, t1)
        if a < b:
            out.append(Piece(a, b, p.production, p.consumption))
    return out
