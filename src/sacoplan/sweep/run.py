"""A sweep end to end: the variants not yet done run through ``sacoplan.execute``; each row is
appended to ``OUT/sweep.csv`` (flushed and synced) the moment it arrives, so an interrupted
sweep keeps what finished, and ``OUT/sweep.json`` is written from the rows at the end.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path

from sacoplan.atomic import RUN, holding, write_text
from sacoplan.execute import run_tasks
from sacoplan.sweep.rows import COLUMNS, VariantRow, read_rows, to_csv
from sacoplan.sweep.task import SweepContext, run_variant
from sacoplan.sweep.variants import Variant

CSV_FILE = "sweep.csv"
JSON_FILE = "sweep.json"
HTML_FILE = "sweep.html"


def _rewrite(path: Path, rows: Sequence[VariantRow]) -> None:
    """The CSV with just ``rows`` (a resumed sweep drops a line cut short by a crash)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(to_csv(r))
    write_text(path, buf.getvalue())


def run_sweep(ctx: SweepContext, variants: Sequence[Variant], out: Path, *,
              resume: bool = False, scheduler: str | None = None, workers: int | None = None,
              on_row: Callable[[VariantRow], None] | None = None,
              meta: dict | None = None) -> tuple[list[VariantRow], int]:
    """The rows of every variant in ``variants`` order, and how many were found in
    ``OUT/sweep.csv`` already (``resume``; without it the CSV starts afresh). OUT is held for
    the whole sweep: another sacoplan writing there meanwhile stops with ``OutputBusy``."""
    with holding(out, RUN):
        return _run_sweep(ctx, variants, out, resume=resume, scheduler=scheduler,
                          workers=workers, on_row=on_row, meta=meta)


def _run_sweep(ctx: SweepContext, variants: Sequence[Variant], out: Path, *, resume: bool,
               scheduler: str | None, workers: int | None,
               on_row: Callable[[VariantRow], None] | None,
               meta: dict | None) -> tuple[list[VariantRow], int]:
    out.mkdir(parents=True, exist_ok=True)
    path = out / CSV_FILE
    wanted = {v.id for v in variants}
    done: dict[str, VariantRow] = {}
    if resume and path.exists():
        for r in read_rows(path):
            if r.id in wanted:
                done.setdefault(r.id, r)
    _rewrite(path, list(done.values()))
    resumed = len(done)
    todo = [v for v in variants if v.id not in done]
    try:
        with open(path, "a", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, COLUMNS, lineterminator="\n")
            for _, row in run_tasks(run_variant, ctx, todo, scheduler=scheduler,
                                    workers=workers):
                if row.id in done:  # a task run twice: its row is written once
                    continue
                writer.writerow(to_csv(row))
                fh.flush()
                os.fsync(fh.fileno())
                done[row.id] = row
                if on_row:
                    on_row(row)
    finally:
        rows = [done[v.id] for v in variants if v.id in done]
        write_json(out / JSON_FILE, rows, complete=len(rows) == len(variants),
                   total=len(variants), meta=meta or {})
    return rows, resumed


def write_json(path: Path, rows: Sequence[VariantRow], *, complete: bool, total: int,
               meta: dict) -> None:
    """Write sweep.json atomically, so an interrupted sweep leaves a whole file that says how
    far it got."""
    doc = dict(meta, variants=total, finished=len(rows), complete=complete,
               rows=[r.as_dict() for r in rows])
    write_text(path, json.dumps(doc, indent=2) + "\n")
