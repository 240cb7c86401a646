"""PNG tables: every PNG mode loads, anti-aliasing reads, foreign colours and sizes are errors."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from PIL import Image

from sacoplan.errors import InputError
from sacoplan.parse.table_png import classes_to_text, decode_table
from sacoplan.reduce.cache import TableCache, decode, encode
from sacoplan.reduce.loader import load_one

RGB = np.array([[0, 255, 0], [255, 255, 0], [255, 0, 0]], dtype=np.uint8)  # G, Y, R


def random_classes(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    # banded, like real tables, with some noise so every class occurs
    cols = (np.arange(360)[None, :] // rng.integers(20, 60)) % 3
    rows = (np.arange(360)[:, None] // rng.integers(30, 90)) % 2
    c = ((cols + rows) % 3).astype(np.uint8)
    c[rng.integers(0, 360, 50), rng.integers(0, 360, 50)] = rng.integers(0, 3, 50)
    return c


def png_bytes(img: Image.Image) -> bytes:
    import io

    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


@pytest.mark.parametrize("mode", ["P", "RGB", "RGBA", "L", "LA"])
def test_every_png_mode_loads(mode: str) -> None:
    classes = random_classes(1)
    rgb = Image.fromarray(RGB[classes])
    img = rgb.convert(mode) if mode != "P" else rgb.quantize(colors=3)
    got = decode_table(png_bytes(img), "t.png")
    assert np.array_equal(got, classes)


def test_anti_aliased_and_jpeg_like_pixels_read_to_nearest() -> None:
    classes = random_classes(2)
    rgb = RGB[classes].astype(np.int16)
    rng = np.random.default_rng(3)
    noisy = np.clip(rgb + rng.integers(-40, 41, rgb.shape), 0, 255).astype(np.uint8)
    got = decode_table(png_bytes(Image.fromarray(noisy)), "noisy.png")
    assert np.array_equal(got, classes)


@pytest.mark.parametrize("colour,name", [((255, 255, 255), "white"), ((0, 0, 0), "black"),
                                          ((128, 128, 128), "grey"), ((0, 0, 255), "blue")])
def test_foreign_colour_names_file_and_first_bad_pixel(colour, name) -> None:
    img = RGB[random_classes(4)].copy()
    img[17, 42] = colour
    img[200, 3] = colour
    with pytest.raises(InputError) as exc:
        decode_table(png_bytes(Image.fromarray(img)), "bad.png")
    msg = str(exc.value)
    assert msg.startswith("bad.png")
    assert "row 17" in msg and "column 42" in msg, msg


def test_wrong_size_is_an_error() -> None:
    img = Image.fromarray(RGB[np.zeros((100, 360), dtype=np.uint8)])
    with pytest.raises(InputError, match="360 × 100 pixels"):
        decode_table(png_bytes(img), "small.png")


def test_unreadable_bytes_are_an_error() -> None:
    with pytest.raises(InputError, match="unreadable image"):
        decode_table(b"not a png at all", "junk.png")


def test_rgb_channel_order_is_not_swapped() -> None:
    # a pure red table must read red (2), not blue-ish: OpenCV gives BGR
    img = Image.fromarray(RGB[np.full((360, 360), 2, dtype=np.uint8)])
    assert set(np.unique(decode_table(png_bytes(img), "r.png"))) == {2}


def test_png2txt_text_form() -> None:
    classes = random_classes(5)
    text = classes_to_text(classes)
    lines = text.splitlines()
    assert len(lines) == 360 and all(len(line) == 360 for line in lines)
    assert lines[10][20] == "GYR"[classes[10, 20]]


def test_cache_blob_round_trip() -> None:
    from sacoplan.reduce.tables import ReducedTable

    c = random_classes(6)
    back = decode(encode(ReducedTable.from_cells(c)))
    assert np.array_equal(back.row_worst, c.max(axis=1))
    assert np.array_equal(back.col_worst, c.max(axis=0))
    assert back.worst == c.max()
    assert np.array_equal(back.cells, c)
    assert decode(b"garbage") is None


def test_cache_hits_and_changed_file_is_reread(tmp_path) -> None:
    path = tmp_path / "t.png"
    a, b = random_classes(7), random_classes(8)
    cv2.imwrite(str(path), cv2.cvtColor(RGB[a], cv2.COLOR_RGB2BGR))
    cache = TableCache(tmp_path / "cache")
    first = load_one(path, cache, "test")
    again = load_one(path, cache, "test")
    assert (cache.misses, cache.hits) == (1, 1)
    assert np.array_equal(first.cells, again.cells)
    cv2.imwrite(str(path), cv2.cvtColor(RGB[b], cv2.COLOR_RGB2BGR))
    changed = load_one(path, cache, "test")
    assert cache.misses == 2
    assert np.array_equal(changed.cells, b)


def test_missing_file_names_who_named_it(tmp_path) -> None:
    with pytest.raises(InputError, match="named by headers.xlsx row 9"):
        load_one(tmp_path / "nope.png", TableCache(enabled=False), "headers.xlsx row 9")


def test_reductions_are_worst_of_rows_columns_table() -> None:
    from sacoplan.reduce.tables import ReducedTable

    c = random_classes(9)
    r = ReducedTable.from_cells(c)
    for i in (0, 17, 359):
        assert r.row_worst[i] == max(c[i, :])
        assert r.col_worst[i] == max(c[:, i])
    assert r.worst == c.max()


def test_cache_packs_merge_and_a_corrupt_pack_only_costs_a_decode(tmp_path) -> None:
    from sacoplan.reduce.cache import MAX_PACKS
    from sacoplan.reduce.loader import load_tables

    cache_dir = tmp_path / "cache"
    paths = []
    for i in range(MAX_PACKS + 3):  # one run per table: one pack each, until they merge
        p = tmp_path / f"t{i}.png"
        cv2.imwrite(str(p), cv2.cvtColor(RGB[random_classes(100 + i)], cv2.COLOR_RGB2BGR))
        paths.append(p)
        load_tables([(p.name, p, "test")], TableCache(cache_dir))
    assert len(list(cache_dir.glob("*.pack"))) <= MAX_PACKS
    warm = TableCache(cache_dir)
    tables = load_tables([(p.name, p, "test") for p in paths], warm)
    assert (warm.hits, warm.misses) == (len(paths), 0)
    for i, p in enumerate(paths):
        assert np.array_equal(tables[p.name].cells, random_classes(100 + i))
    for pack in cache_dir.glob("*.pack"):
        pack.write_bytes(b"SCPPACK1 truncated")
    again = TableCache(cache_dir)
    tables = load_tables([(p.name, p, "test") for p in paths], again)
    assert again.misses == len(paths)
    assert np.array_equal(tables[paths[0].name].cells, random_classes(100))


def test_stack_reductions_and_cache_entries_equal_the_per_table_ones() -> None:
    import pickle

    from sacoplan.reduce.tables import ReducedTable

    # banded, uniform (one run, across the table boundary too) and noisy tables
    stack = np.stack([random_classes(20), np.zeros((360, 360), np.uint8),
                      np.zeros((360, 360), np.uint8), np.full((360, 360), 2, np.uint8),
                      random_classes(21)])
    tables = ReducedTable.from_stack(stack)
    for i, (cells, table) in enumerate(zip(stack.copy(), tables, strict=True)):
        one = ReducedTable.from_cells(cells)
        digest = bytes([i]) * 16
        assert np.array_equal(table.row_worst, one.row_worst)
        assert np.array_equal(table.col_worst, one.col_worst)
        assert table.worst == one.worst
        assert encode(table, digest) == encode(one, digest)  # from the runs, from the cells
        assert np.array_equal(decode(encode(table, digest), digest).cells, cells)
        assert np.array_equal(pickle.loads(pickle.dumps(table)).cells, cells)
        assert np.array_equal(table.cells, cells)


def test_a_cell_read_off_the_runs_is_the_expanded_cell_and_expands_nothing() -> None:
    from sacoplan.reduce.tables import ReducedTable

    rng = np.random.default_rng(7)
    stack = np.stack([random_classes(30), np.full((360, 360), 1, np.uint8),
                      random_classes(31)])
    tables = ReducedTable.from_stack(stack)
    # the corners, run ends and random cells
    cells = [(0, 0), (0, 359), (359, 0), (359, 359)]
    cells += [tuple(int(v) for v in rng.integers(0, 360, 2)) for _ in range(300)]
    for cells_i, table in zip(stack, tables, strict=True):
        for alpha, beta in cells:
            assert table.cell(alpha, beta) == cells_i[alpha, beta]
        assert table._cells is None  # read off the runs: never expanded
        assert np.array_equal(table.cells, cells_i)
        assert all(table.cell(a, b) == cells_i[a, b] for a, b in cells)  # expanded now
    with pytest.raises(IndexError):
        tables[0].runs().at(360, 0)
