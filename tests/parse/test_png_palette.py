"""Palette tables read from their scanlines give exactly what OpenCV's decoding gives: on every
PNG filter, bit depth and palette, alone and stacked; bad pixels keep OpenCV's message."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from sacoplan.errors import InputError
from sacoplan.parse import png_palette
from sacoplan.parse.png_structure import SIGNATURE, check_png
from sacoplan.parse.table_png import _decode_opencv, decode_table, decode_tables

INSTANCES = Path(__file__).resolve().parents[2] / "instances"
PURE = [(0, 255, 0), (255, 255, 0), (255, 0, 0)]  # G, Y, R


def filtered(packed: np.ndarray, kinds: list[int]) -> bytes:
    """The PNG filtering of ``packed`` (rows of bytes, one byte a pixel or less), row ``i``
    with filter ``kinds[i]``. Filtering only looks at the unfiltered bytes, so unlike the
    decoding it is a plain formula per byte (PNG spec, section 9)."""
    x = packed.astype(np.int32)
    a = np.pad(x, ((0, 0), (1, 0)))[:, :-1]  # left
    b = np.pad(x, ((1, 0), (0, 0)))[:-1]  # above
    c = np.pad(x, ((1, 0), (1, 0)))[:-1, :-1]  # above left
    pa, pb, pc = np.abs(b - c), np.abs(a - c), np.abs(a + b - 2 * c)
    paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
    preds = np.stack([np.zeros_like(x), a, b, (a + b) >> 1, paeth])
    k = np.asarray(kinds)
    pred = preds[k, np.arange(len(k))]
    body = ((x - pred) & 255).astype(np.uint8)
    return np.hstack([k.astype(np.uint8)[:, None], body]).tobytes()


def _chunk(ctype: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + ctype + body + struct.pack(">I",
                                                                  zlib.crc32(ctype + body))


def palette_png(indices: np.ndarray, depth: int, palette: list[tuple[int, int, int]],
                kinds: list[int]) -> bytes:
    """A non-interlaced palette PNG of ``indices`` at ``depth`` bits, rows filtered by
    ``kinds``."""
    h, w = indices.shape
    per = 8 // depth
    shifts = np.arange(8 - depth, -1, -depth)
    packed = (indices.reshape(h, w // per, per).astype(np.uint16) << shifts).sum(axis=2)
    raw = filtered(packed.astype(np.uint8), kinds)
    ihdr = struct.pack(">IIBBBBB", w, h, depth, 3, 0, 0, 0)
    plte = bytes(v for rgb in palette for v in rgb)
    return (SIGNATURE + _chunk(b"IHDR", ihdr) + _chunk(b"PLTE", plte)
            + _chunk(b"IDAT", zlib.compress(raw, 6)) + _chunk(b"IEND", b""))


def banded(rng: np.random.Generator, colours: int) -> np.ndarray:
    """Bands and blobs like real tables, with noise: long Paeth and Up chains and short ones."""
    cols = (np.arange(360)[None, :] // int(rng.integers(5, 60))) % colours
    rows = (np.arange(360)[:, None] // int(rng.integers(3, 90))) % colours
    c = ((cols + rows) % colours).astype(np.uint8)
    n = int(rng.integers(0, 400))
    c[rng.integers(0, 360, n), rng.integers(0, 360, n)] = rng.integers(0, colours, n)
    return c


def opencv(data: bytes) -> np.ndarray:
    return _decode_opencv(check_png(data, "t.png", (360, 360)), "t.png")


@pytest.mark.parametrize("depth", [1, 2, 4, 8])
@pytest.mark.parametrize("kind", ["none", "sub", "up", "avg", "paeth", "mixed"])
def test_each_filter_and_depth_reads_as_opencv_does(depth: int, kind: str) -> None:
    rng = np.random.default_rng(depth * 10 + len(kind))
    colours = min(3, 1 << depth)
    palette = (PURE + [(0, 0, 0)] * 256)[:1 << depth]
    pngs, want = [], []
    for _ in range(3):
        c = banded(rng, colours)
        kinds = (list(rng.integers(0, 5, 360)) if kind == "mixed"
                 else [["none", "sub", "up", "avg", "paeth"].index(kind)] * 360)
        data = palette_png(c, depth, palette, [int(k) for k in kinds])
        pngs.append(data)
        want.append(opencv(data))
        assert np.array_equal(want[-1], c)  # the writer is right, as OpenCV reads it
    got = decode_tables([(d, f"t{i}.png") for i, d in enumerate(pngs)])
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g, w)


def test_random_bytes_every_filter_random_palette_match_opencv() -> None:
    # not smooth at all: every byte value, every filter per row, anti-aliased palette colours
    rng = np.random.default_rng(7)
    for trial in range(4):
        palette = [tuple(int(v) for v in np.clip(np.array(PURE[int(rng.integers(0, 3))])
                                                  + rng.integers(-60, 61, 3), 0, 255))
                   for _ in range(256)]
        palette = [p if (p[0] > 127 or p[1] > 127) else (0, 255, 0) for p in palette]
        c = rng.integers(0, 256, (360, 360)).astype(np.uint8)
        kinds = [int(k) for k in rng.integers(0, 5, 360)]
        data = palette_png(c, 8, palette, kinds)
        try:
            want = opencv(data)
        except InputError as exc:  # a colour farther than 120: both must say the same
            with pytest.raises(InputError) as got:
                decode_table(data, "t.png")
            assert str(got.value) == str(exc)
            continue
        assert np.array_equal(decode_table(data, "t.png"), want), trial


def test_every_bundled_table_reads_as_opencv_does_alone_and_stacked() -> None:
    datas = [p.read_bytes() for p in sorted(INSTANCES.glob("*/tables/*.png"))]
    assert len(datas) > 3000
    want = np.stack([opencv(d) for d in datas])
    got = np.concatenate([decode_tables([(d, "t.png") for d in datas[i:i + 64]])
                          for i in range(0, len(datas), 64)])
    assert np.array_equal(got, want)
    for i in range(0, len(datas), 97):  # one at a time, and in odd-sized stacks
        assert np.array_equal(decode_table(datas[i], "t.png"), want[i])
        assert np.array_equal(decode_tables([(d, "t") for d in datas[i:i + 7]]),
                              want[i:i + 7])


def test_a_stack_past_the_int32_bound_is_split_and_exact() -> None:
    rng = np.random.default_rng(3)
    c = banded(rng, 3)
    data = palette_png(c, 8, PURE, [2] * 360)  # all Up: the largest running sums
    n = png_palette.MAX_STACK_BYTES // (360 * 360) + 3
    got = decode_tables([(data, "t.png")] * n)
    assert got.shape == (n, 360, 360) and all(np.array_equal(g, c) for g in got)
    with pytest.raises(ValueError):
        png_palette.unfilter([check_png(data, "t", (360, 360)).data] * n, 360, 360)


@pytest.mark.parametrize("bad", ["past the palette", "foreign colour", "black"])
def test_a_bad_pixel_gets_opencvs_message(bad: str) -> None:
    rng = np.random.default_rng(11)
    c = banded(rng, 3)
    palette = list(PURE)
    if bad == "foreign colour":
        palette.append((0, 0, 255))  # blue
    elif bad == "black":
        palette.append((0, 0, 0))
    c[17, 42] = c[200, 3] = 3  # index 3: past a 3-entry palette, or the bad 4th colour
    data = palette_png(c, 2, palette, [4] * 360)
    with pytest.raises(InputError) as want:
        opencv(data)
    with pytest.raises(InputError) as got:
        decode_table(data, "t.png")
    assert str(got.value) == str(want.value)
    assert "row 17" in str(got.value) and "column 42" in str(got.value)


def test_an_unused_bad_palette_entry_is_no_error() -> None:
    c = banded(np.random.default_rng(12), 3)
    data = palette_png(c, 2, PURE + [(0, 0, 255)], [2] * 360)
    assert np.array_equal(decode_table(data, "t.png"), c)


def test_the_first_bad_file_in_order_is_the_one_reported() -> None:
    rng = np.random.default_rng(13)
    good = palette_png(banded(rng, 3), 2, PURE, [2] * 360)
    c = banded(rng, 3)
    c[5, 6] = 3
    bad_pixel = palette_png(c, 2, PURE, [2] * 360)
    broken = good[:60] + b"\x00" + good[61:]  # a damaged chunk: fails its CRC
    with pytest.raises(InputError, match="^b.png") as exc:
        decode_tables([(good, "a.png"), (bad_pixel, "b.png"), (good, "c.png"),
                       (broken, "d.png")])
    assert "row 5" in str(exc.value)
    with pytest.raises(InputError, match="^b.png.*CRC"):
        decode_tables([(good, "a.png"), (broken, "b.png"), (bad_pixel, "c.png")])


def test_other_modes_in_a_stack_keep_their_place() -> None:
    import cv2

    rng = np.random.default_rng(14)
    cs = [banded(rng, 3) for _ in range(3)]
    rgb = np.array([[0, 255, 0], [0, 255, 255], [0, 0, 255]], dtype=np.uint8)  # BGR
    ok, encoded = cv2.imencode(".png", rgb[cs[1]])
    assert ok
    files = [(palette_png(cs[0], 2, PURE, [4] * 360), "a.png"), (encoded.tobytes(), "b.png"),
             (palette_png(cs[2], 8, PURE, [1] * 360), "c.png")]
    got = decode_tables(files)
    assert all(np.array_equal(g, c) for g, c in zip(got, cs, strict=True))


def test_palette_entries_are_classified_as_the_nearest_pure_colour() -> None:
    # RULINGS §2 written out: the nearest of green, yellow, red; no class beyond 120
    from sacoplan.parse.table_png import MAX_DISTANCE, palette_classes

    grid = np.arange(0, 256, 3)
    rgb = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    d2 = ((rgb[:, None, :].astype(np.int64) - np.array(PURE)[None]) ** 2).sum(axis=2)
    want = np.where(d2.min(axis=1) <= MAX_DISTANCE ** 2, d2.argmin(axis=1), 255)
    for i in range(0, len(rgb), 256):
        part = rgb[i:i + 256]
        got = palette_classes(part.astype(np.uint8).tobytes())
        assert np.array_equal(got[:len(part)], want[i:i + 256])
        assert (got[len(part):] == 255).all()


def test_repeated_rows_then_paeth_and_average_rows_read_as_opencv_does() -> None:
    # blocks of equal rows filtered "Up" are all zeros (not decoded, pointed at the row
    # above); Paeth and Average rows right after them must see that row as their prior
    rng = np.random.default_rng(15)
    c = np.repeat(banded(rng, 3)[::9], 9, axis=0)[:360]
    kinds = [int(k) for k in rng.choice([2, 2, 2, 3, 4, 0, 1], 360)]
    for depth in (2, 8):
        data = palette_png(c, depth, PURE + [(0, 0, 0)] * 253, kinds)
        raw = np.frombuffer(check_png(data, "t", (360, 360)).data, dtype=np.uint8)
        rows = raw.reshape(360, -1)
        assert ((rows[:, 0] == 2) & ~rows[:, 1:].any(axis=1)).sum() > 100  # zero Up rows
        assert np.array_equal(decode_tables([(data, "a"), (data, "b")]),
                              np.stack([opencv(data)] * 2))


def test_tables_with_many_byte_by_byte_rows_go_to_opencv() -> None:
    from sacoplan.parse import table_png

    rng = np.random.default_rng(16)
    c = rng.integers(0, 3, (360, 360)).astype(np.uint8)  # noise: Paeth decides every byte
    data = palette_png(c, 8, PURE, [4] * 360)
    png = check_png(data, "t", (360, 360))
    assert not table_png._few_sequential_rows(png)  # 360 × 360 bytes one by one: OpenCV's
    got = decode_tables([(data, "t.png")] * 4)
    assert all(np.array_equal(g, c) for g in got)
    few = palette_png(c, 2, PURE, [4] * 30 + [2] * 330)  # 30 Paeth rows of 90 bytes
    assert table_png._few_sequential_rows(check_png(few, "t", (360, 360)))
    assert np.array_equal(decode_table(few, "t.png"), c)
