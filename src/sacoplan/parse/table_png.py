"""Decode one 360 × 360 constraint table PNG into colour classes (green 0, yellow 1, red 2).

Each pixel is read as the nearest of pure red, yellow and green (RULINGS §2). For those three
the nearest-colour test reduces to two thresholds: red and yellow have R > 127.5, yellow and green
have G > 127.5 — so a pixel with both low is farther than 127 from all three and always bad.
The distance to the chosen colour must then be at most ``MAX_DISTANCE``. Greyscale PNGs are read
as the luminance (ITU-R 601) of the pure colours, what a greyscale export of a table gives.
"""

from __future__ import annotations

import cv2
import numpy as np

from sacoplan.errors import InputError
from sacoplan.model.vocabulary import GREEN, RED, YELLOW

SIZE = 360
MAX_DISTANCE = 120  # RGB Euclidean distance to the nearest pure colour
GREY_LEVELS = np.array([150, 226, 76])  # luminance of green, yellow, red
MAX_GREY_DISTANCE = 30

_PURE_BGR = np.array([[0, 255, 0], [0, 255, 255], [0, 0, 255]], dtype=np.int32)  # G, Y, R
# index (hi_r + 2*hi_g) -> class; 0 = both low = bad (255 marks it)
_CODE = np.array([255, RED, GREEN, YELLOW], dtype=np.uint8)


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
    buf = np.frombuffer(data, dtype=np.uint8)
    img = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED) if buf.size else None
    if img is None:
        raise InputError("unreadable image (not a PNG OpenCV can decode)", file=name)
    if img.shape[:2] != (SIZE, SIZE):
        raise InputError(f"table is {img.shape[1]} × {img.shape[0]} pixels (width × height), "
                         f"expected {SIZE} × {SIZE}", file=name)
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 2:  # grey + alpha
        img = img[:, :, 0]
    if img.ndim == 2 or img.shape[2] == 1:
        return _classify_grey(img.reshape(SIZE, SIZE), name)
    if img.shape[2] == 4:
        img = img[:, :, :3]
    if np.array_equal(img[:, :, 0], img[:, :, 1]) and np.array_equal(img[:, :, 1], img[:, :, 2]):
        # OpenCV expands grey(+alpha) PNGs to BGR(A); no table in colour has R = G = B
        return _classify_grey(img[:, :, 0], name)
    return _classify_bgr(img, name)


def _classify_bgr(img: np.ndarray, name: str) -> np.ndarray:
    b, g, r = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    code = (r >> 7) + ((g >> 7) << 1)
    classes = _CODE[code]
    bad = classes == 255
    if bad.any():
        row, col = _first_bad(bad)
        raise _bad_pixel(name, img, row, col, f"is more than {MAX_DISTANCE} from every colour")
    # fast path: pure colours (what the bundled palette tables hold)
    if not b.any() and np.all((r == 0) | (r == 255)) and np.all((g == 0) | (g == 255)):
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
