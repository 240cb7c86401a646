"""Write an instance's ``initial-state.toml``: the state the previous plan left the joints in.

A real horizon starts where the last plan ended, so the joints are in a state that is legal for
the first configuration. When the default (every joint autotracking at 0) is not legal there —
e.g. hard-1 opens at solar beta −60 in XVV, where autotracking sweeps red power — this writes
the optimizer's best state for the first configuration instead (autotracking joints at 0).

    python tools/initial_state.py INSTANCE [--force]

Uses the installed sacoplan package (the parsers and optimizer), so run it from the venv.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.instance import INITIAL_STATE_FILE, load_instance
from sacoplan.model.joints import A, K, bga_of, lock_word, sarj_of
from sacoplan.model.vocabulary import SIDES
from sacoplan.optimize.configuration import optimize_configuration
from sacoplan.rules.colours import judge


def default_is_legal(inst) -> bool:
    cfg = inst.configurations[0]
    return all(not judge(inst.array_tables(cfg, a), cfg.context.contingency, A, 0, A, 0)[0]
               for arrays in SIDES.values() for a in arrays)


def initial_state_toml(inst) -> str:
    opt = optimize_configuration(inst, inst.configurations[0])
    choice = opt.choose()
    lines = ["# The state the previous plan left the joints in at the horizon start",
             "# (written by tools/initial_state.py: the best legal state of the first",
             "# configuration, since autotracking everywhere is not legal there).", ""]
    for side, arrays in SIDES.items():
        sc = choice[side]
        joints = [(sarj_of(side), sc.sarj)] + [(bga_of(a), b) for a, b in zip(arrays, sc.bgas,
                                                                              strict=True)]
        for joint, (mode, angle) in joints:
            name = "autotrack" if mode == A else (lock_word(joint) if mode == K else "park")
            lines += [f"[joints.{joint}]", f'mode = "{name}"', f"angle = {angle or 0}", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instance", type=Path)
    ap.add_argument("--force", action="store_true", help="write even if the default is legal")
    args = ap.parse_args(argv)
    path = args.instance / INITIAL_STATE_FILE
    path.unlink(missing_ok=True)
    inst = load_instance(args.instance)
    if default_is_legal(inst) and not args.force:
        print(f"{args.instance}: the default initial state is legal; none written")
        return 0
    path.write_text(initial_state_toml(inst), encoding="utf-8")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
