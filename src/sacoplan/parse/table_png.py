"""Decode one 360 × 360 constraint table PNG into colour classes (green 0, yellow 1, red 2).

Each pixel is read as the nearest of pure red, yellow and green (RULINGS §2). For those three
the nearest-colour test reduces to two thresholds: red and yellow have R > 127.5, yellow and green
have G > 127.5 — so a pixel with both low is farther than 127 from all three and always bad.
The distance to the chosen colour must then be at most ``MAX_DISTANCE``. Greyscale PNGs are read
as the luminance (ITU-R 601) of the pure colours, what a greyscale export of a table gives
(greyscale: the PNG's colour type is grey or grey + alpha).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import cv2
import numpy as np

from sacoplan.errors import InputError, excerpt
from sacoplan.parse import png_palette
from sacoplan.parse.png_structure import PngImage, check_png

SIZE = 360
MAX_DISTANCE = 120  # RGB Euclidean distance to the nearest pure colour
GREY_LEVELS = np.array([150, 226, 76])  # luminance of green, yellow, red
MAX_GREY_DISTANCE = 30

_PURE_BGR = np.array([[0, 255, 0], [0, 255, 255], [0, 0, 255]], dtype=np.int32)  # G, Y, R


def _first_bad(mask: np.ndarray) -> tuple[int, int]:
    row, col = np.argwhere(mask)[0]
    return int(row), int(col)


def _bad_pixel(name: str, img: np.ndarray, row: int, col: int, why: str) -> InputError:
    px = img[row, col]
    shown = (f"RGB({int(px[2])},{int(px[1])},{int(px[0])})" if img.ndim == 3
             else f"grey {int(px)}")
    return InputError(
        f"pixel {shown} {why} (expected red, yellow or green)",
        file=name, where=f"pixel row {row} (SARJ {row}°), column {col} (BGA {col}°)")


def decode_table(data: bytes, name: str) -> np.ndarray:
    """PNG bytes -> (360, 360) uint8 classes. ``name`` is used in error messages only."""
    return decode_tables([(data, name)])[0]


def decode_tables(files: Sequence[tuple[bytes, str]]) -> np.ndarray:
    """(len(files), 360, 360) uint8 classes of (PNG bytes, name) pairs; the first bad file in
    order raises its ``InputError`` (``name`` is used in error messages only).

    Each structure is checked first (``png_structure``: size, bit depth, chunk lengths and
    CRCs, bounded inflation), so a decoder only sees a well-formed 360 × 360 PNG. Palette
    images (what the generator writes) are then read together from their checked scanlines
    (``png_palette``); any other, and a palette image with a pixel that is no class, through
    OpenCV (``_decode_opencv``), so a bad file gets the message it always had.
    """
    pngs: list[PngImage] = []
    broken: InputError | None = None  # the first file that is no valid PNG: nothing after it
    for data, name in files:          # can be the first error
        try:
            pngs.append(check_png(data, name, (SIZE, SIZE)))
        except InputError as exc:
            broken = exc
            break
    out = np.empty((len(pngs), SIZE, SIZE), dtype=np.uint8)
    groups: dict[tuple[bytes, int], list[int]] = {}
    for i, png in enumerate(pngs):
        if png.colour_type == 3 and not png.interlace and _few_sequential_rows(png):
            groups.setdefault((png.palette, png.bit_depth), []).append(i)
    direct = [False] * len(pngs)
    for (palette, depth), idx in groups.items():
        lookup = _byte_lookup(palette, depth)
        raws = [pngs[i].data for i in idx]
        if len(idx) == len(pngs):
            stack = png_palette.classes(raws, SIZE, SIZE, depth, lookup, out=out)
        else:
            stack = png_palette.classes(raws, SIZE, SIZE, depth, lookup)
            out[idx] = stack
        ok = stack.reshape(len(idx), -1).max(axis=1) <= 2  # else a pixel is no class
        for i, good in zip(idx, ok.tolist(), strict=True):
            direct[i] = good
    for i, ((_, name), png) in enumerate(zip(files, pngs, strict=False)):
        if not direct[i]:
            out[i] = _decode_opencv(png, name)
    if broken is not None:
        raise broken
    return out


MAX_SEQUENTIAL_BYTES = 8192  # Average/Paeth row bytes a table read byte by byte, at most


def _few_sequential_rows(png: PngImage) -> bool:
    """Are the table's Average and Paeth rows few enough for ``png_palette``, which reads them
    byte by byte in Python? (The generator's have 1.2 such rows a table, at most 48 of 90
    bytes; a noisy 8-bit image filtered Paeth throughout would take a second, OpenCV 1 ms.)"""
    stride = png.width * png.bit_depth // 8
    filters = png.data[::stride + 1]
    sequential = len(filters) - sum(filters.count(k) for k in (0, 1, 2))
    return sequential * stride <= MAX_SEQUENTIAL_BYTES


def _decode_opencv(png: PngImage, name: str) -> np.ndarray:
    """OpenCV's decoding of a checked PNG. The header's colour type says whether the table is
    greyscale; every other mode is read with ``IMREAD_COLOR`` (8-bit BGR: palette expanded,
    alpha dropped, 16-bit scaled), which is also OpenCV's fastest path."""
    grey = png.grey
    flag = cv2.IMREAD_GRAYSCALE if grey else cv2.IMREAD_COLOR
    try:
        img = cv2.imdecode(np.frombuffer(png.minimal, dtype=np.uint8), flag)
    except cv2.error as exc:
        raise InputError(f"unreadable image ({excerpt(str(exc).strip().splitlines()[-1])})",
                         file=name) from None
    if img is None:
        raise InputError("unreadable image (not a PNG OpenCV can decode)", file=name)
    if img.shape[:2] != (SIZE, SIZE):
        raise InputError(f"table is {img.shape[1]} × {img.shape[0]} pixels (width × height), "
                         f"expected {SIZE} × {SIZE}", file=name)
    if grey:
        return _classify_grey(img, name)
    b, g, r = cv2.split(img)
    return _classify_bgr(img, b, g, r, name)


@lru_cache(maxsize=64)
def _byte_lookup(palette: bytes, depth: int) -> np.ndarray:
    lookup = png_palette.byte_lookup(palette_classes(palette), depth)
    lookup.setflags(write=False)  # shared by every table with this palette
    return lookup


def palette_classes(palette: bytes) -> np.ndarray:
    """(256,) uint8: the class of each palette entry by the pixel rule of ``_classify_bgr``;
    255 for an entry that is no class and for indices past the palette."""
    rgb = np.frombuffer(palette, dtype=np.uint8).reshape(-1, 3).astype(np.int32)
    r_hi, g_hi = rgb[:, 0] > 127, rgb[:, 1] > 127
    cls = 2 * r_hi.astype(np.int32) - (r_hi & g_hi)
    diff = rgb[:, ::-1] - _PURE_BGR[cls]
    ok = (r_hi | g_hi) & ((diff * diff).sum(axis=1) <= MAX_DISTANCE * MAX_DISTANCE)
    out = np.full(256, 255, dtype=np.uint8)
    out[:len(rgb)] = np.where(ok, cls, 255)
    return out


def _classify_bgr(img: np.ndarray, b: np.ndarray, g: np.ndarray, r: np.ndarray,
                  name: str) -> np.ndarray:
    # OpenCV's thresholding and counting are vectorised over contiguous channels, far faster
    # than numpy on strided views. class = 2·[R high] − [R high and G high]: red 2, yellow 1,
    # green 0; a pixel with neither high is the "always too far" case.
    _, r_hi = cv2.threshold(r, 127, 1, cv2.THRESH_BINARY)
    _, g_hi = cv2.threshold(g, 127, 1, cv2.THRESH_BINARY)
    either = cv2.bitwise_or(r_hi, g_hi)
    if cv2.countNonZero(either) != either.size:
        row, col = _first_bad(either == 0)
        raise _bad_pixel(name, img, row, col, f"is more than {MAX_DISTANCE} from every colour")
    classes: np.ndarray = np.asarray(cv2.subtract(cv2.add(r_hi, r_hi),
                                                 cv2.bitwise_and(r_hi, g_hi)))
    # fast path: pure colours (what the bundled palette tables hold)
    if (cv2.countNonZero(b) == 0 and cv2.countNonZero(cv2.inRange(r, 1, 254)) == 0
            and cv2.countNonZero(cv2.inRange(g, 1, 254)) == 0):
        return classes
    diff = img.astype(np.int32) - _PURE_BGR[classes]
    dist2 = np.einsum("ijk,ijk->ij", diff, diff)
    far = dist2 > MAX_DISTANCE * MAX_DISTANCE
    if far.any():
        row, col = _first_bad(far)
        raise _bad_pixel(name, img, row, col, f"is more than {MAX_DISTANCE} from every colour")
    return classes


def _classify_grey(img: np.ndarray, name: str) -> np.ndarray:
    dist = np.abs(img.astype(np.int16)[:, :, None] - GREY_LEVELS[None, None, :])
    classes = dist.argmin(axis=2).astype(np.uint8)
    far = dist.min(axis=2) > MAX_GREY_DISTANCE
    if far.any():
        row, col = _first_bad(far)
        raise _bad_pixel(name, img, row, col,
                         f"is more than {MAX_GREY_DISTANCE} grey levels from the luminance of "
                         "every colour")
    return classes


def classes_to_text(classes: np.ndarray) -> str:
    """The spec §4 TXT form: 360 lines of 360 characters R/Y/G."""
    letters = np.array([ord("G"), ord("Y"), ord("R")], dtype=np.uint8)[classes]
    return "\n".join(row.tobytes().decode("ascii") for row in letters) + "\n"
