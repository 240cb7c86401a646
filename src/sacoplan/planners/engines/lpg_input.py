"""The problem text LPG gets: our problem with the timed literals LPG-td 1.4 cannot count.

LPG builds one interval per stretch of time a timed fact holds (``make_timed_fct_vector``). It
sizes that table as "every timed add, plus one for each fact whose first timed literal is a
delete", but makes one interval per delete that follows no timed add. A fact that the timed
literals delete at every configuration start and only actions add back (``released``, the
BGAs' ``may-turn``) overflows the table: on the easy-1 horizon, ``malloc(): corrupted top
size`` and exit -6 (easy-2 and medium-1: -6, -11). A window has one configuration start, so
each fact is deleted once there and LPG runs.

So LPG's copy adds such a fact back ``PAD`` before each repeated delete. That adds nothing a
valid plan can use: the delete comes ``PAD`` later, and the configuration ending there stops
being ``current`` before the added stretch begins (its delete is moved ``PAD + CURRENT_LEAD``
earlier), so the check of that configuration, which needs ``(released j)`` given back by the
check itself, cannot follow anything done in the stretch. A joint that was not checked in time
stays unchecked: the goal ``(held j c)`` is still out of reach, as in our problem.
"""

from __future__ import annotations

import re
from collections import defaultdict
from fractions import Fraction

PAD = Fraction(1, 20)
CURRENT_LEAD = Fraction(1, 100)
# the facts that may be added back: nothing needs them at the start alone but moves that must
# last past the delete (turns, over all), or checks (which need the configuration current)
PADDABLE = ("released", "may-turn")
CURRENT = "current"

_LITERAL = re.compile(r"^(\s*)\(at ([0-9.]+) (\(not )?\(([^()]+)\)\)?\)\s*$")


def _repeated_deletes(lines: list[str]) -> dict[str, list[Fraction]]:
    """Per fact, the times of the timed deletes that follow another timed delete of it with
    no timed add between (the ones LPG does not count)."""
    events: dict[str, list[tuple[Fraction, bool]]] = defaultdict(list)
    for line in lines:
        m = _LITERAL.match(line)
        if m:
            events[m.group(4).strip()].append((Fraction(m.group(2)), m.group(3) is None))
    repeated: dict[str, list[Fraction]] = {}
    for fact, seq in events.items():
        seq.sort(key=lambda e: e[0])
        times = [t for i, (t, add) in enumerate(seq)
                 if not add and i > 0 and not seq[i - 1][1]]
        if times:
            repeated[fact] = times
    return repeated


def _text(t: Fraction) -> str:
    return f"{float(t):.6f}".rstrip("0").rstrip(".")


def lpg_problem_text(problem_text: str) -> str:
    """``problem_text`` with each repeated timed delete of a ``PADDABLE`` fact preceded by a
    timed add ``PAD`` earlier, and the ``current`` deletes at those instants moved before it.
    Facts of other predicates are left as they are (none in our model)."""
    lines = problem_text.splitlines()
    repeated = {f: ts for f, ts in _repeated_deletes(lines).items()
                if f.split()[0] in PADDABLE}
    if not repeated:
        return problem_text
    padded_at = {t for ts in repeated.values() for t in ts}
    out: list[str] = []
    for line in lines:
        m = _LITERAL.match(line)
        if m is None:
            out.append(line)
            continue
        indent, t, neg, fact = m.group(1), Fraction(m.group(2)), m.group(3), m.group(4).strip()
        if neg and fact.split()[0] == CURRENT and t in padded_at:
            out.append(f"{indent}(at {_text(t - PAD - CURRENT_LEAD)} (not ({fact})))")
            continue
        if neg and t in repeated.get(fact, ()):
            out.append(f"{indent}(at {_text(t - PAD)} ({fact}))")
        out.append(line)
    return "\n".join(out) + "\n"
