"""Summarise a finished ``mutmut run`` (``make mutation``): counts per file and every survivor
as the one line it changes, so the survivors can be read without ``mutmut show`` one by one.

Reads ``mutants/**/*.py.meta`` (results) and finds each mutant's function in the mutated copy
with ``ast``. Usage: ``python tools/mutation_report.py [MUTANTS_DIR] [--all]``.
"""

from __future__ import annotations

import ast
import difflib
import json
import sys
from collections import Counter
from pathlib import Path

STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests", 34: "skipped",
          None: "not checked", 36: "timeout", 24: "timeout", -24: "timeout", 152: "timeout",
          255: "timeout", 37: "type check", -9: "segfault", -11: "segfault"}


def functions(text: str) -> dict[str, list[str]]:
    """Every function of the mutated copy by name (mutmut names them ``x_f__mutmut_N``)."""
    lines = text.splitlines()
    return {n.name: lines[n.lineno - 1:n.end_lineno] for n in ast.walk(ast.parse(text))
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and "__mutmut_" in n.name}


def changed_lines(funcs: dict[str, list[str]], key: str) -> str:
    """What the mutant changes, as ``- old`` / ``+ new`` source lines."""
    local = key.rsplit(".", 1)[-1]
    orig = local.split("__mutmut_")[0] + "__mutmut_orig"
    if local not in funcs or orig not in funcs:
        return "    (source not found)"
    a, b = funcs[orig][1:], funcs[local][1:]  # the def lines differ by name only
    out = [x for x in difflib.unified_diff(a, b, lineterm="", n=0)
           if x[:1] in "-+" and not x.startswith(("---", "+++"))]
    return "\n".join(f"    {x[0]} {x[1:].strip()}" for x in out) or "    (no textual change)"


def main(argv: list[str]) -> int:
    root = Path(argv[0]) if argv and not argv[0].startswith("-") else Path("mutants")
    show_all = "--all" in argv
    total: Counter[str] = Counter()
    rows = []
    for meta in sorted(root.rglob("*.py.meta")):
        data = json.loads(meta.read_text(encoding="utf-8"))
        codes = data.get("exit_code_by_key", {})
        if not codes:
            continue
        src = meta.with_suffix("")  # x.py.meta -> x.py
        funcs = functions(src.read_text(encoding="utf-8"))
        per = Counter(STATUS.get(c, f"exit {c}") for c in codes.values())
        total.update(per)
        name = src.relative_to(root).as_posix()
        rows.append((name, per))
        for key, code in codes.items():
            status = STATUS.get(code, f"exit {code}")
            if status != "killed" and (show_all or status in ("survived", "timeout")):
                print(f"{status}: {key}")
                print(changed_lines(funcs, key))
    print()
    print(f"{'file':<40} {'mutants':>7} {'killed':>7} {'survived':>8} {'timeout':>7} "
          f"{'no tests':>8}")
    for name, per in rows + [("total", total)]:
        n = sum(per.values())
        print(f"{name:<40} {n:>7} {per['killed']:>7} {per['survived']:>8} {per['timeout']:>7} "
              f"{per['no tests']:>8}")
    n = sum(total.values())
    if n:
        print(f"kill rate {total['killed'] / n:.1%} ({total['killed']} of {n}; timeouts and "
              "untested mutants count as not killed)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
