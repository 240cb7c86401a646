"""One variant's result as a row of ``sweep.csv`` and ``sweep.json``, and back.

The CSV is the sweep's log: rows are appended as variants finish and read back by
``--resume``, so a row must come back from its CSV form unchanged (vectors are written as
space-separated integers, tiers separated by ``|``).
"""

from __future__ import annotations

import csv
import re
from dataclasses import asdict, dataclass, fields

FEASIBLE, INFEASIBLE, REJECTED = "feasible", "infeasible", "rejected"


@dataclass(frozen=True)
class VariantRow:
    """One variant's outcome: a row of sweep.csv and an entry of sweep.json."""

    id: str
    name: str
    changes: str  # as sacoplan whatif arguments
    status: str  # feasible | infeasible (no valid plan) | rejected (the change does not apply)
    plan_valid: bool | None  # is the baseline plan still valid under the change
    plan_violations: int | None
    failure: str  # why infeasible or rejected, as whatif says it
    fail_configuration: int | None
    fail_side: str
    fail_arrays: str  # "P2 P4"
    tiers: tuple[str, ...]
    baseline: tuple[int, ...]  # the baseline plan's score (with the variant's preferences)
    score: tuple[int, ...]  # the re-plan's score; () when infeasible
    delta: tuple[int, ...]
    verdict: str  # better | equal | worse | ""
    seconds: float

    def as_dict(self) -> dict:
        """The JSON form, score vectors as lists."""
        d = asdict(self)
        for k in ("tiers", "baseline", "score", "delta"):
            d[k] = list(d[k])
        return d


COLUMNS = [f.name for f in fields(VariantRow)]
_VECTORS = ("baseline", "score", "delta")


def to_csv(row: VariantRow) -> dict[str, str]:
    """The CSV form: score vectors joined, blanks for None, so the file reads in a spreadsheet."""
    out = {}
    for k, v in asdict(row).items():
        if k in _VECTORS:
            out[k] = " ".join(str(x) for x in v)
        elif k == "tiers":
            out[k] = "|".join(v)
        elif v is None:
            out[k] = ""
        elif k == "seconds":
            out[k] = f"{v:.3f}"
        else:
            out[k] = str(v)
    return out


def from_csv(rec: dict[str, str]) -> VariantRow:
    """The row as ``to_csv`` wrote it; ValueError if it is not one."""
    if set(rec) != set(COLUMNS) or any(v is None for v in rec.values()):
        raise ValueError("not a sweep row")

    def opt_int(s: str) -> int | None:
        return int(s) if s else None

    valid = {"True": True, "False": False, "": None}[rec["plan_valid"]]
    return VariantRow(
        id=rec["id"], name=rec["name"], changes=rec["changes"], status=rec["status"],
        plan_valid=valid, plan_violations=opt_int(rec["plan_violations"]),
        failure=rec["failure"], fail_configuration=opt_int(rec["fail_configuration"]),
        fail_side=rec["fail_side"], fail_arrays=rec["fail_arrays"],
        tiers=tuple(rec["tiers"].split("|")) if rec["tiers"] else (),
        **{k: tuple(int(x) for x in rec[k].split()) for k in _VECTORS},
        verdict=rec["verdict"], seconds=float(rec["seconds"]))


def read_rows(path) -> list[VariantRow]:
    """The complete rows of a sweep CSV (a line cut short by a crash is dropped)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as fh:
        for rec in csv.DictReader(fh):
            try:
                rows.append(from_csv(rec))
            except (ValueError, KeyError):
                continue
    return rows


_CONFIGURATION = re.compile(r"configuration (\d+)")
_SIDE = re.compile(r"\bside (port|stbd)\b|\b(port|stbd) side\b")
_ARRAY = re.compile(r"\b([PS][1-4])\b")


def failure_place(message: str) -> tuple[int | None, str, str]:
    """(configuration, side, arrays) named in the solver's message (docs/whatif.md: it says
    where a plan fails); what it does not name is left empty."""
    c = _CONFIGURATION.search(message)
    s = _SIDE.search(message)
    arrays = sorted(set(_ARRAY.findall(message)))
    return (int(c.group(1)) if c else None, (s.group(1) or s.group(2)) if s else "",
            " ".join(arrays))


def severity(row: VariantRow) -> tuple:
    """Sort key of the summary: infeasible first, then the largest score delta (compared
    tier by tier, the most important first), rejected changes last."""
    rank = {INFEASIBLE: 0, FEASIBLE: 1, REJECTED: 2}[row.status]
    return (rank, tuple(-d for d in row.delta), row.name)
