"""The table cache cannot lie (issue 12): entries poisoned in place (all red, all green,
truncated, random bytes) are discarded and the PNGs decoded again, so ``validate`` gives the
same verdict, violations and score as with a fresh cache, and the damage does not keep loading
as a hit on later runs.
"""

from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import numpy as np
import pytest
from support import INSTANCES

from sacoplan.cli import main
from sacoplan.reduce.cache import _ENTRY, _HEAD, _N, _PACK_MAGIC, TableCache

BASE = "medium-1"


def pack_entries(pack: Path) -> list[tuple[int, int]]:
    """(offset, length) of every entry of a pack, read from its index."""
    blob = pack.read_bytes()
    n = int(np.frombuffer(blob, dtype="<u4", count=1, offset=len(_PACK_MAGIC))[0])
    index = np.frombuffer(blob, dtype=_ENTRY, count=n, offset=len(_PACK_MAGIC) + 4)
    return [(int(o), int(n)) for o, n in zip(index["offset"], index["length"], strict=True)]


def poison(blob: bytearray, off: int, length: int, kind: str, rng: random.Random) -> None:
    """Damage one entry in place, its checksum left as it was (as a disk or a bug would)."""
    content = off + _HEAD + 4  # after magic, digests and the run count
    n = (length - (_HEAD + 4 + 2 * _N)) // 5
    if kind in ("all-red", "all-green"):
        colour = 2 if kind == "all-red" else 0
        blob[content:content + 2 * _N] = bytes([colour]) * (2 * _N)  # worst of rows, columns
        values = content + 2 * _N + 4 * n
        blob[values:values + n] = bytes([colour]) * n
    elif kind == "truncated":
        blob[off + length // 2:off + length] = bytes(length - length // 2)
    else:
        blob[off:off + length] = rng.randbytes(length)


def validate_json(inst: Path, plan: Path, capsys) -> dict:
    code = main(["validate", str(inst), str(plan), "--json"])
    out = json.loads(capsys.readouterr().out)
    out["exit"] = code
    return out


@pytest.fixture(scope="module")
def plans(tmp_path_factory) -> list[Path]:
    """The built-in plan (valid) and a damaged copy of it (violations), plus the empty plan."""
    d = tmp_path_factory.mktemp("plans")
    assert main(["solve", str(INSTANCES / BASE), "-o", str(d / "out"), "--quiet"]) == 0
    good = d / "out" / "plan.pddl"
    lines = good.read_text().splitlines()
    half = d / "half.pddl"
    half.write_text("\n".join(line for i, line in enumerate(lines) if i % 3) + "\n")
    empty = d / "empty.pddl"
    empty.write_text("")
    return [good, half, empty]


@pytest.mark.parametrize("kind", ["all-red", "all-green", "truncated", "random"])
def test_poisoned_entries_change_no_verdict(kind, plans, tmp_path, monkeypatch, capsys) -> None:
    inst = tmp_path / BASE
    shutil.copytree(INSTANCES / BASE, inst)
    monkeypatch.setenv("SACOPLAN_CACHE_DIR", str(tmp_path / "fresh"))
    fresh = [validate_json(inst, p, capsys) for p in plans]
    assert [f["exit"] for f in fresh] == [0, 1, 1]  # the cases differ: the test can fail

    cache_dir = tmp_path / "poisoned"
    monkeypatch.setenv("SACOPLAN_CACHE_DIR", str(cache_dir))
    validate_json(inst, plans[0], capsys)  # fills the cache
    (pack,) = cache_dir.glob("*.pack")
    blob = bytearray(pack.read_bytes())
    rng = random.Random(12)
    entries = pack_entries(pack)
    poisoned = []
    for off, length in rng.sample(entries, len(entries) // 2):
        before = bytes(blob[off:off + length])
        poison(blob, off, length, kind, rng)
        if blob[off:off + length] != before:  # an all-green table stays what it was
            poisoned.append(off)
    assert len(poisoned) > len(entries) // 4
    pack.write_bytes(bytes(blob))

    cache = TableCache(cache_dir)
    from sacoplan.instance import load_instance

    load_instance(inst, cache=cache)
    assert cache.discarded == len(poisoned) <= cache.misses  # files may share one entry
    again = TableCache(cache_dir)
    load_instance(inst, cache=again)  # the damage was dropped when the PNGs were re-decoded
    assert (again.discarded, again.misses) == (0, 0)

    pack_files = list(cache_dir.glob("*.pack"))
    for p in pack_files:  # poison again, then judge every plan on the damaged cache
        blob = bytearray(p.read_bytes())
        for off, length in rng.sample(pack_entries(p), len(entries) // 2):
            poison(blob, off, length, kind, rng)
        p.write_bytes(bytes(blob))
    judged = [validate_json(inst, p, capsys) for p in plans]
    assert judged == fresh


def test_damage_is_said_once_with_verbose(plans, tmp_path, monkeypatch, capsys) -> None:
    inst = INSTANCES / BASE
    cache_dir = tmp_path / "c"
    monkeypatch.setenv("SACOPLAN_CACHE_DIR", str(cache_dir))
    assert main(["validate", str(inst), str(plans[0])]) == 0
    (pack,) = cache_dir.glob("*.pack")
    blob = bytearray(pack.read_bytes())
    for off, length in pack_entries(pack)[:3]:
        poison(blob, off, length, "all-red", random.Random(1))
    pack.write_bytes(bytes(blob))
    capsys.readouterr()
    assert main(["--verbose", "validate", str(inst), str(plans[0])]) == 0
    notes = [line for line in capsys.readouterr().err.splitlines() if "cache" in line]
    assert len(notes) == 1 and "3 cache entries" in notes[0] and "discarded" in notes[0], notes
    assert main(["--verbose", "validate", str(inst), str(plans[0])]) == 0
    assert "cache entr" not in capsys.readouterr().err  # repaired: nothing to say
