"""Benchmark: the plan report's size and rendering time per bundled instance.

    python bench/report.py [INSTANCE ...]

For each instance: its built-in plan, then ``render_report`` timed (best of 2; the instance
load and the solve are not counted), the page's size and its parts: plotly.js, the tables
(packed cells), the two figures.
"""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path

from plotly.offline import get_plotlyjs

from sacoplan.instance import load_instance
from sacoplan.report import render_report
from sacoplan.report.page import DATA_ID
from sacoplan.rules.preferences import DEFAULT
from sacoplan.solve.solver import solve

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INSTANCES = ["easy-1", "medium-1", "medium-2", "hard-1"]


def main() -> int:
    names = sys.argv[1:] or DEFAULT_INSTANCES
    js = len(get_plotlyjs().encode())
    print(f"{'instance':<10} {'render s':>8} {'page MB':>8} {'plotly.js':>9} {'tables':>7} "
          f"{'figures':>7} {'tables n':>8}")
    for name in names:
        inst = load_instance(ROOT / "instances" / name)
        sol = solve(inst, DEFAULT)
        best, page = float("inf"), ""
        for _ in range(2):
            t0 = time.perf_counter()
            page = render_report(inst, sol.actions, sol.report)
            best = min(best, time.perf_counter() - t0)
        block = re.search(rf'id="{DATA_ID}">(.*?)</script>', page, re.S).group(1)
        data = json.loads(block)
        tables = len(json.dumps(data["tables"]))
        figures = len(json.dumps(data["figures"]))
        print(f"{name:<10} {best:>8.2f} {len(page.encode()) / 1e6:>8.2f} {js / 1e6:>9.2f} "
              f"{tables / 1e6:>7.2f} {figures / 1e6:>7.2f} {len(data['tables']['files']):>8}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
