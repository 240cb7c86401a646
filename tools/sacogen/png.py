"""Palette-PNG writer for constraint tables (green 0, yellow 1, red 2).

Two-bit palette PNGs keep thousands of tables to a few KB each; the palette holds exactly the
three pure colours of docs/formats.md so every reader sees them unambiguously.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

#: Palette index -> RGB: 0 green #00FF00, 1 yellow #FFFF00, 2 red #FF0000.
PALETTE: tuple[tuple[int, int, int], ...] = ((0, 255, 0), (255, 255, 0), (255, 0, 0))


def write_table_png(path: str | Path, array_uint8: np.ndarray, *, bits: int = 2) -> None:
    """Write a table (values 0/1/2; any shape, so tests can write wrong sizes) as a palette PNG.

    ``bits`` is 2 (the bundled instances) or 8. The output is deterministic: no timestamps or
    text chunks, and the palette is never reordered.
    """
    arr = np.asarray(array_uint8)
    if arr.ndim != 2:
        raise ValueError(f"table must be 2-D, got shape {arr.shape}")
    if arr.size and (arr.min() < 0 or arr.max() > 2):
        raise ValueError("table values must be 0 (green), 1 (yellow) or 2 (red)")
    img = Image.fromarray(arr.astype(np.uint8), mode="P")
    flat = [c for rgb in PALETTE for c in rgb]
    if bits not in (2, 8):
        raise ValueError("bits must be 2 or 8")
    # pad the palette to the size of the bit depth (unused slots black): Pillow derives the
    # written bit depth from the palette length
    flat += [0, 0, 0] * ((4 if bits == 2 else 256) - len(PALETTE))
    img.putpalette(flat)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # optimize=False keeps the palette (Pillow's optimize may drop or reorder unused entries);
    # compress_level=9 gives the size.
    img.save(path, format="PNG", bits=bits, compress_level=9, optimize=False)
