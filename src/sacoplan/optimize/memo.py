"""The memos of one ``SideOptimum``, in one object it owns (the optimum itself is a frozen
record; its memos are the one thing of it that changes)."""

from __future__ import annotations


class SideMemo:
    """What a side optimum remembers between calls, each bounded by its user.

    ``ties``: ``_tie_distances`` by (states, current angles) — the horizon solver asks the
    same optimum for its k best and its per-SARJ best from the same joints' angles, stage
    after stage (at most 64, oldest dropped). ``ranked``: ``k_best``'s ranked states by
    (k, current angles), and ``_within_kth``'s states under the bare k (at most 64 pairs,
    oldest dropped). ``choices``: ``_materialise``'s choices by (state, options) — the
    candidate lists ask both orders of one optimum from the same angles back to back, and
    many a choice again from the next stage's angles (cleared at 256)."""

    __slots__ = ("choices", "ranked", "ties")

    def __init__(self) -> None:
        self.ties: dict = {}
        self.ranked: dict = {}
        self.choices: dict = {}
