"""The constraint tables of every configuration, packed small enough for hard-1's 2,000+.

Each applicable table is stored once: its cells (0 green, 1 yellow, 2 red) four to a byte,
deflated, base64. The page inflates a configuration's tables when it is chosen
(``DecompressionStream``, report.js) and draws them as heatmaps, so a four-week instance costs
a few megabytes and opens at once. Row = SARJ angle, column = BGA angle (docs/formats.md).
"""

from __future__ import annotations

import base64
import zlib

import numpy as np

from sacoplan.instance import Instance
from sacoplan.model.joints import bga_of, sarj_of
from sacoplan.model.vocabulary import ARRAYS, COLOUR_NAMES, SIDES, TABLE_TYPES
from sacoplan.report.axis import mission_time
from sacoplan.report.planview import PlanView
from sacoplan.validate.report import ValidationReport

SIDE_OF_ARRAY = {a: side for side, arrays in SIDES.items() for a in arrays}


def encode_cells(cells: np.ndarray) -> str:
    """(n, n) colours -> base64 of the deflated 2-bit cells, row-major, rows padded to 4."""
    n_rows, n_cols = cells.shape
    width = -(-n_cols // 4) * 4
    padded = np.zeros((n_rows, width), dtype=np.uint8)
    padded[:, :n_cols] = cells
    packed = (padded[:, 0::4] | (padded[:, 1::4] << 2) | (padded[:, 2::4] << 4)
              | (padded[:, 3::4] << 6))
    return base64.b64encode(zlib.compress(packed.tobytes(), 6)).decode("ascii")


def decode_cells(text: str, n_rows: int, n_cols: int) -> np.ndarray:
    """Inverse of ``encode_cells`` (what report.js does in the browser)."""
    packed = np.frombuffer(zlib.decompress(base64.b64decode(text)), dtype=np.uint8)
    packed = packed.reshape(n_rows, -1)
    out = np.stack([(packed >> s) & 3 for s in (0, 2, 4, 6)], axis=-1).reshape(n_rows, -1)
    return out[:, :n_cols]


def tables_payload(inst: Instance, view: PlanView, report: ValidationReport) -> dict:
    """Per configuration the label, and per array its four tables, judged colours and the
    planned SARJ and BGA states; plus every table used, packed once."""
    files: dict[str, dict] = {}
    configs = []
    judged = {c.index: c for c in report.configurations}
    for cfg in view.placement.configurations:
        jc = judged.get(cfg.index)
        arrays = {}
        for array in ARRAYS:
            if any((array, t) not in cfg.tables for t in TABLE_TYPES):
                continue
            names = {t: cfg.table(array, t).file for t in TABLE_TYPES}
            for name in names.values():
                if name not in files:
                    cells = inst.tables[name].cells
                    files[name] = {"rows": int(cells.shape[0]), "cols": int(cells.shape[1]),
                                   "cells": encode_cells(cells)}
            entry: dict = {"tables": names, "side": SIDE_OF_ARRAY[array]}
            if jc is not None:
                entry["colours"] = {t: COLOUR_NAMES[c]
                                    for t, c in jc.colours.get(array, {}).items()}
                for key, joint in (("sarj", sarj_of(SIDE_OF_ARRAY[array])),
                                   ("bga", bga_of(array))):
                    s = jc.joints.get(joint)
                    if s is not None:
                        entry[key] = {"joint": joint, "mode": s.mode, "angle": s.angle}
            arrays[array] = entry
        e = cfg.event
        configs.append({
            "index": cfg.index, "event": e.id, "name": str(e.name),
            "start": mission_time(view.h0, cfg.start_s), "end": mission_time(view.h0, cfg.end_s),
            "contingency": cfg.context.contingency,
            "thrusters": "/".join(cfg.thrusters), "attitude": f"{e.attitude}/{e.frame}",
            "beta": e.solar_beta, "arrays": arrays,
            "findings": [f"#{k} {v.rule} {v.joint or '-'}"
                         for k, v in enumerate(report.violations, start=1)
                         if cfg.start_s <= v.time_s < cfg.end_s]})
    return {"files": files, "configurations": configs}
