"""Palette PNGs read straight from their checked scanlines to colour classes, without libpng.

Every bundled table (and what ``tools/sacogen`` writes) is a 2-bit palette PNG. OpenCV can only
hand such an image back expanded to 8-bit BGR, three bytes a pixel, which alone costs about as
much as the serial ``cv2.imread`` loop the load is measured against (issue 11). But
``check_png`` has already inflated and checked the image data, undoing the PNG filters is a few
array passes over a stack of tables (the generator's rows are nine in ten "Up"), and the
classes then come from the palette — each entry classified by the same rule as a pixel —
through one lookup per packed byte.

The result is the same as decoding the pixels (the PNG standard fixes both the filters and the
palette lookup; ``tests/parse/test_png_palette.py`` compares them on every filter, depth and on
random data); ``decode_tables`` falls back to OpenCV for anything this module does not do
(interlaced images, an index outside the palette, a colour that is no class), so bad files get
exactly the old message, naming the first bad pixel.
"""

from __future__ import annotations

import cv2
import numpy as np

_NONE, _SUB, _UP, _AVG, _PAETH = range(5)
MAX_STACK_BYTES = 8_000_000  # image bytes per ``unfilter`` call: keeps its int32 sums exact


def unfilter(raws: list[bytes], height: int, stride: int) -> np.ndarray:
    """(len(raws), height, stride) uint8: the scanlines of same-sized images with the PNG
    filters undone (``distinct_rows``, expanded)."""
    rows, index = distinct_rows(raws, height, stride)
    return rows[index].reshape(len(raws), height, stride)


def distinct_rows(raws: list[bytes], height: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows, index): the scanlines of same-sized images with the PNG filters undone are
    ``rows[index]``, image after image, for images of at most one byte a pixel (the filters
    then look one byte to the left). At most ``MAX_STACK_BYTES`` of image a call.

    Each of ``raws`` is an image's checked, inflated data: ``height`` rows of a filter byte
    and ``stride`` bytes. An "Up" row of zeros repeats the row above (half the rows of the
    generator's tables), so it is not decoded: ``index`` points it at that row. The other rows
    are stacked into one tall image, and its None, Sub and Up rows done together, as running
    sums down the columns restarted at each None or Sub row (an image's first row always
    restarts: "Up" from nothing is "None"). Average and Paeth rows depend on the byte just
    decoded to their left: they restart the sums at zero, are decoded one by one afterwards,
    in order, and added to the rows below them up to the next restart. All arithmetic is
    modulo 256, as PNG's is.
    """
    n = len(raws)
    if n * height * stride > MAX_STACK_BYTES:
        raise ValueError("too many images for one call")
    every = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(n * height, stride + 1)
    filters = every[:, 0].copy()
    top = np.zeros(n * height, dtype=bool)
    top[::height] = True
    filters[top & (filters == _UP)] = _NONE
    kept = (filters != _UP) | every[:, 1:].any(axis=1)  # image tops are never Up now
    index = np.cumsum(kept) - 1
    rows = every[kept]
    x = rows[:, 1:]
    filters, top = filters[kept], top[kept]
    sub = filters == _SUB
    seq = filters >= _AVG
    z = x
    if sub.any() or seq.any():
        z = x.copy()
        z[sub] = np.cumsum(x[sub], axis=1, dtype=np.uint8)
        z[seq] = 0
    # running column sums: S[i, j+1] - S[i, j] is column j's sum over the rows before i
    s = cv2.integral(z)  # int32, exact below 2**31 = MAX_STACK_BYTES · 255 and more
    sums = cv2.subtract(s[:, 1:], s[:, :-1])  # (rows + 1, stride), row 0 zeros
    m = len(rows)
    restart = np.flatnonzero(filters != _UP)  # includes every image's first row
    starts = np.repeat(restart, np.diff(np.append(restart, m)))
    out = (sums[1:] - sums[starts]).astype(np.uint8)  # each row: the sum since its restart
    for i in np.flatnonzero(seq).tolist():
        prior = np.zeros(stride, dtype=np.uint8) if top[i] else out[i - 1]
        k = int(np.searchsorted(restart, i, side="right"))
        end = int(restart[k]) if k < len(restart) else m
        out[i:end] += _sequential_row(x[i], prior, int(filters[i]))
    return out, index


def _sequential_row(x: np.ndarray, prior: np.ndarray, kind: int) -> np.ndarray:
    """One Average or Paeth row (the left neighbour of the first byte is 0)."""
    if kind == _PAETH:
        return _paeth_row(x, prior)
    xs, bs = x.tolist(), prior.tolist()
    out = [0] * len(xs)
    a = 0
    for j, (xj, b) in enumerate(zip(xs, bs, strict=True)):
        a = out[j] = (xj + ((a + b) >> 1)) & 255
    return np.array(out, dtype=np.uint8)


def _paeth_row(x: np.ndarray, prior: np.ndarray) -> np.ndarray:
    """A Paeth row. Where the row above does not change (``b == c``) the predictor is the
    left byte (``pa = |b - c| = 0`` wins every comparison), so the row is a running sum
    there; only where it changes (a few places in a smooth table) does the choice depend on
    the left byte, and those are decided one at a time."""
    b = prior.astype(np.int16)
    c = np.concatenate(([0], b[:-1]))
    run = np.cumsum(x, dtype=np.uint8).astype(np.int16)  # x[0] + … + x[j], modulo 256
    decided = np.flatnonzero(b != c).tolist()
    if not decided:
        return run.astype(np.uint8)
    xs, bs, cs, rs = x.tolist(), b.tolist(), c.tolist(), run.tolist()
    anchor, base = -1, 0  # out[j] = base + run[j] - run[anchor] after the last decided byte
    values = []
    for j in decided:
        a = (base + rs[j - 1] - (rs[anchor] if anchor >= 0 else 0)) & 255 if j else 0
        bj, cj = bs[j], cs[j]
        pa, pb, pc = abs(bj - cj), abs(a - cj), abs(a + bj - 2 * cj)
        pred = a if pa <= pb and pa <= pc else bj if pb <= pc else cj
        base = (xs[j] + pred) & 255
        anchor = j
        values.append(base)
    at = np.full(len(xs), -1, dtype=np.int64)
    at[decided] = decided
    last = np.maximum.accumulate(at)
    value_at = np.zeros(len(xs), dtype=np.int16)
    value_at[decided] = values
    first = last < 0
    out = value_at[last] + run - run[last]
    out[first] = run[first]
    return (out & 255).astype(np.uint8)


def byte_lookup(entry_classes: np.ndarray, depth: int) -> np.ndarray:
    """(256,) of unsigned ints of 8/``depth`` bytes: for each packed byte, the classes of its
    pixels (most significant first) in memory order, so that one gather unpacks and
    classifies. ``entry_classes``: the class of each palette index (256 entries; any value
    for indices the palette lacks)."""
    per = 8 // depth
    shifts = np.arange(8 - depth, -1, -depth, dtype=np.uint8)
    indices = (np.arange(256, dtype=np.uint8)[:, None] >> shifts) & ((1 << depth) - 1)
    return np.ascontiguousarray(entry_classes[indices]).view(f"u{per}").reshape(256)


def classes(raws: list[bytes], width: int, height: int, depth: int, lookup: np.ndarray,
            out: np.ndarray | None = None) -> np.ndarray:
    """(len(raws), height, width) uint8 (``out`` if given): the class of each pixel of
    non-interlaced palette images of ``width`` × ``height`` pixels of ``depth`` bits (rows
    filling whole bytes); ``lookup`` from ``byte_lookup``."""
    stride = width * depth // 8
    per = max(1, MAX_STACK_BYTES // (height * stride))
    if out is None:
        out = np.empty((len(raws), height, width), dtype=np.uint8)
    for i in range(0, len(raws), per):
        rows, index = distinct_rows(raws[i:i + per], height, stride)
        cells = np.take(lookup, rows).view(np.uint8)  # (distinct rows, width)
        np.take(cells, index, axis=0, out=out[i:i + per].reshape(-1, width))
    return out
