"""LPG's copy of a horizon problem (``profiles.lpg.PadRepeatedDeletes`` on the UP timed
effects, then the model's writer): every timed delete LPG-td cannot count gets a timed add
before it, and nothing else changes but the end of ``current``.

LPG sizes its interval table as "each timed add, plus one per fact whose first timed literal is
a delete" and needs one entry per add and per delete that closes no open interval
(``make_timed_fct_vector``); the emulation below is that count, literal by literal in time
order, as LPG sorts them."""

from __future__ import annotations

import re
from fractions import Fraction

import pytest
from support import INSTANCES

from sacoplan.instance import load_instance
from sacoplan.planners.engines.factory import ENGINES
from sacoplan.planners.engines.lpg import lpg_problem_text
from sacoplan.planners.engines.profiles.lpg import CURRENT_LEAD, PAD, PadRepeatedDeletes
from sacoplan.rules.preferences import DEFAULT

LITERAL = re.compile(r"\(at ([0-9.]+) (\(not )?\(([^()]+)\)\)?\)")


def literals(text: str) -> list[tuple[Fraction, bool, str]]:
    return sorted(((Fraction(t), not neg, fact) for t, neg, fact in LITERAL.findall(text)),
                  key=lambda x: x[0])


def lpg_table(text: str) -> tuple[int, int]:
    """(entries LPG allocates, entries it fills)."""
    allocated, seen = 0, set()
    for _, add, fact in literals(text):
        if add:
            allocated += 1
            seen.add(fact)
        elif fact not in seen:
            allocated += 1
            seen.add(fact)
    # in time order an add never closes an interval (that needs a later delete seen first):
    # each add opens one; a delete closes the fact's open one or fills an entry of its own
    filled, open_add = 0, set()
    for _, add, fact in literals(text):
        if add:
            filled += 1
            open_add.add(fact)
        elif fact in open_add:
            open_add.discard(fact)
        else:
            filled += 1
    return allocated, filled


@pytest.fixture(scope="module")
def compiled():
    from sacoplan.pddl import build_model, compile_horizon, compile_windows

    inst = load_instance(INSTANCES / "easy-2")
    model = build_model(inst, DEFAULT, 1)
    return (compile_horizon(inst, DEFAULT, 1, model=model),
            compile_windows(inst, DEFAULT, 1, model=model)[0])


def lpg_text(problem) -> str:
    """The problem text LPG's adapter writes for ``problem``."""
    return lpg_problem_text(ENGINES["lpg"], problem)


def test_our_horizon_overflows_lpgs_table_and_its_copy_does_not(compiled):
    horizon_text = compiled[0].problem_text
    allocated, filled = lpg_table(horizon_text)
    assert filled > allocated  # what made LPG crash (malloc(): corrupted top size)
    allocated, filled = lpg_table(lpg_text(compiled[0]))
    assert filled <= allocated


def test_the_copy_only_adds_facts_back_just_before_they_are_deleted(compiled):
    before, after = literals(compiled[0].problem_text), literals(lpg_text(compiled[0]))
    added = sorted(set(after) - set(before))
    deleted_at = {(t, fact) for t, add, fact in before if not add}
    assert added
    moved_current = [x for x in added if x[2].startswith("current")]
    pads = [x for x in added if not x[2].startswith("current")]
    for t, add, fact in pads:
        assert add and (t + PAD, fact) in deleted_at
        assert fact.split()[0] in ("released", "may-turn")
    # the configuration ending there stops being current before the added stretch
    for t, add, fact in moved_current:
        assert not add and (t + PAD + CURRENT_LEAD, fact) in deleted_at
    assert set(before) - set(after) == {(t + PAD + CURRENT_LEAD, False, f)
                                         for t, _, f in moved_current}


def test_a_window_is_left_as_it_is(compiled):
    """LPG's windows are written as they are; and the transform, given a window (one
    configuration start: no delete repeats), finds nothing to pad there."""
    window = compiled[1]
    assert lpg_text(window) == window.problem_text
    pb = window.up_problem
    padded = PadRepeatedDeletes().compile(pb).problem
    assert literal_set(padded) == literal_set(pb)


def test_the_problem_given_is_left_as_it_is(compiled):
    pb = compiled[0].up_problem
    before = literal_set(pb)
    padded = PadRepeatedDeletes().compile(pb).problem
    assert literal_set(pb) == before and literal_set(padded) != before


def literal_set(pb) -> set[tuple[Fraction, str, str]]:
    return {(Fraction(t.delay), str(e.fluent), str(e.value))
            for t, es in pb.timed_effects.items() for e in es}
