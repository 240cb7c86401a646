"""An external plan's score against the built-in plan's: which tier first differs, and by
how much (the CLI's "equal to / better than / worse than" line, the benchmark's ratio)."""

from __future__ import annotations


def score_ratio(score: tuple[int, ...], reference: tuple[int, ...],
                tiers: list[str]) -> tuple[str, float | None] | None:
    """Where ``score`` is worse than ``reference`` (lexicographic, lower is better): the first
    tier where they differ and the ratio of the two values there (None when the reference is
    0). None when ``score`` is not worse."""
    if tuple(score) <= tuple(reference):
        return None
    for name, a, b in zip(tiers, score, reference, strict=True):
        if a != b:
            return name, (a / b if b else None)
    return None


def compare_text(score: tuple[int, ...], reference: tuple[int, ...], tiers: list[str]) -> str:
    """'equal to', 'better than' or 'worse than (tier a/b = r)' the built-in plan."""
    if tuple(score) == tuple(reference):
        return "equal to the built-in plan's score"
    if tuple(score) < tuple(reference):
        for name, a, b in zip(tiers, score, reference, strict=True):
            if a != b:
                return f"better than the built-in plan ({name} {a} vs {b})"
    worse = score_ratio(score, reference, tiers)
    assert worse is not None
    name, ratio = worse
    i = tiers.index(name)
    r = f" = {ratio:.2f}x" if ratio is not None else ""
    return f"worse than the built-in plan ({name} {score[i]} vs {reference[i]}{r})"
