"""``solve --exact``: widen the whole-horizon search until every tier meets its bound or the
time limit comes, keeping the best valid plan found so far (anytime).

Why widening and not a new search: the horizon DP is exact over the states it is given; what
it can miss are states outside its candidate lists (k per configuration and side) and labels
it merges (nodes whose joints' last directions differ). Each round doubles the lists and
keeps those labels apart, and every round's plan is validated like any other
(``solve``). It is not a complete search: a gap that remains at the limit is reported, not
proven irreducible (docs/optimizer.md, "--exact").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from sacoplan.errors import PlanningError
from sacoplan.instance import Instance
from sacoplan.rules.preferences import Preferences
from sacoplan.solve.solver import Solution, solve


@dataclass
class ExactRun:
    """An exact search's result and its rounds (k, states, time, score), for the summary."""

    solution: Solution
    rounds: list[tuple[int, int, float, tuple[int, ...]]] = field(default_factory=list)
    # (k, max_states, seconds, score) per round
    seconds: float = 0.0
    proven: bool = False  # every tier meets its bound

    def proven_tiers(self) -> list[str]:
        """The tiers proved optimal."""
        return [b.tier for b in self.solution.bounds if b.optimal]


def solve_exact(inst: Instance, prefs: Preferences, *, time_limit: float = 60.0, k: int = 6,
                max_rounds: int = 6) -> ExactRun:
    """Rounds of ``solve`` with k, max_states = (k, 10), (2k, 20), (4k, 40), ..., from the
    second round on keeping nodes apart by the joints' last directions; a round is started
    only if, at the pace of the last one (times three: each round is wider), it
    should end within ``time_limit`` seconds of the start."""
    t0 = time.perf_counter()
    best: Solution | None = None
    run = ExactRun(solution=None)  # type: ignore[arg-type]
    width, states, last = k, 10, 0.0
    for _ in range(max_rounds):
        elapsed = time.perf_counter() - t0
        if best is not None and elapsed + 3 * last > time_limit:
            break
        t1 = time.perf_counter()
        try:
            sol = solve(inst, prefs, k=width, max_states=states,
                        keep_directions=True if run.rounds else None)
        except PlanningError:
            if best is None:
                raise
            break
        last = time.perf_counter() - t1
        run.rounds.append((width, states, last, sol.score))
        if best is None or sol.score < best.score:
            best = sol
        if all(b.optimal for b in best.bounds):
            run.proven = True
            break
        width, states = 2 * width, 2 * states
    assert best is not None
    best.seconds = time.perf_counter() - t0
    run.solution = best
    run.seconds = best.seconds
    return run
