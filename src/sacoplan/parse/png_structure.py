"""Check a PNG's structure before any decoder sees it, and hand on only what was checked.

A forged header or chunk length can make a decoder allocate gigabytes or print libpng warnings
on the terminal; so the chunks are walked here first (lengths inside the file, CRCs, IHDR's size
and bit depth, the palette), the image data is inflated with a bound on its size, and the
decoder gets a minimal PNG of the critical chunks only (ancillary ones such as a damaged iCCP
profile, or transparency, are dropped: colours are read as stored).
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from sacoplan.errors import InputError

SIGNATURE = b"\x89PNG\r\n\x1a\n"
# colour type -> (allowed bit depths, samples per pixel)
_COLOUR_TYPES = {0: ((1, 2, 4, 8, 16), 1), 2: ((8, 16), 3), 3: ((1, 2, 4, 8), 1),
                 4: ((8, 16), 2), 6: ((8, 16), 4)}
GREY_TYPES = (0, 4)
_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2),
          (0, 1, 1, 2))


@dataclass(frozen=True)
class PngImage:
    """What the PNG header says, and the chunks decoding needs: read before decoding, so a
    malformed file is named."""

    width: int
    height: int
    bit_depth: int
    colour_type: int
    interlace: int  # 0 none, 1 Adam7
    palette: bytes  # the PLTE chunk's RGB triples (palette images)
    data: bytes  # the image data inflated: filter byte and scanline, row after row
    kept: tuple[tuple[bytes, bytes], ...]  # (type, body) of the critical chunks, in order

    @cached_property
    def minimal(self) -> bytes:
        """Signature, IHDR, PLTE (palette images), the IDATs, IEND: what a decoder is given
        (built on demand: palette tables are read without one)."""
        return SIGNATURE + b"".join(_chunk(t, b) for t, b in self.kept)

    @property
    def grey(self) -> bool:
        """Is the image grey (with or without alpha)?"""
        return self.colour_type in GREY_TYPES


def check_png(data: bytes, name: str, size: tuple[int, int]) -> PngImage:
    """The checked image, or an ``InputError`` naming the file and the chunk at fault.

    ``size`` (width, height) is what the caller accepts: anything else is refused here, before
    a pixel buffer exists.
    """
    def fail(message: str) -> InputError:
        return InputError(f"unreadable image, not a valid PNG: {message}", file=name)

    if not data.startswith(SIGNATURE):
        raise fail("no PNG signature")
    chunks: list[tuple[bytes, bytes]] = []
    off = len(SIGNATURE)
    while True:
        if off + 12 > len(data):
            raise fail(f"truncated at byte {off} (no IEND chunk)")
        length, ctype = struct.unpack_from(">I4s", data, off)
        body = data[off + 8:off + 8 + length]
        if length > len(data) - off - 12:
            raise fail(f"chunk {_label(ctype)} at byte {off} claims {length} bytes, more than "
                       "the file holds")
        (crc,) = struct.unpack_from(">I", data, off + 8 + length)
        if zlib.crc32(ctype + body) != crc:
            raise fail(f"chunk {_label(ctype)} at byte {off} fails its CRC (damaged file)")
        chunks.append((ctype, body))
        off += 12 + length
        if ctype == b"IEND":
            break
    if chunks[0][0] != b"IHDR" or len(chunks[0][1]) != 13:
        raise fail("the first chunk is not a 13-byte IHDR")
    width, height, depth, colour, compression, filtering, interlace = struct.unpack(
        ">IIBBBBB", chunks[0][1])
    if colour not in _COLOUR_TYPES or depth not in _COLOUR_TYPES[colour][0]:
        raise fail(f"IHDR bit depth {depth} with colour type {colour} is not a PNG format")
    if compression or filtering or interlace > 1:
        raise fail("IHDR names an unknown compression, filter or interlace method")
    if (width, height) != size:
        raise InputError(f"table is {width} × {height} pixels (width × height), expected "
                         f"{size[0]} × {size[1]}", file=name)
    palette = [b for t, b in chunks if t == b"PLTE"]
    if colour == 3 and (len(palette) != 1 or not palette[0] or len(palette[0]) % 3
                        or len(palette[0]) > 768):
        raise fail("a palette image needs one PLTE chunk of 1-256 RGB entries")
    idat = b"".join(b for t, b in chunks if t == b"IDAT")
    if not idat:
        raise fail("no image data (IDAT)")
    bits = depth * _COLOUR_TYPES[colour][1]
    rows = _scanlines(width, height, bits, interlace)
    expected = sum(n * (1 + stride) for n, stride in rows)
    raw = _inflate(idat, expected, fail)
    _check_filters(raw, rows, fail)
    kept = [chunks[0]] + ([(b"PLTE", palette[0])] if colour == 3 else []) + [
        c for c in chunks if c[0] == b"IDAT"] + [(b"IEND", b"")]
    return PngImage(width, height, depth, colour, interlace,
                    palette[0] if colour == 3 else b"", raw, tuple(kept))


def _label(ctype: bytes) -> str:
    return repr(ctype.decode("latin-1"))


def _chunk(ctype: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + ctype + body + struct.pack(">I", zlib.crc32(ctype + body))


def _scanlines(width: int, height: int, bits: int, interlace: int) -> list[tuple[int, int]]:
    """(row count, bytes a row without its filter byte) of each pass."""
    passes = _ADAM7 if interlace else ((0, 0, 1, 1),)
    out = []
    for x0, y0, dx, dy in passes:
        w = (width - x0 + dx - 1) // dx if width > x0 else 0
        h = (height - y0 + dy - 1) // dy if height > y0 else 0
        if w and h:
            out.append((h, (w * bits + 7) // 8))
    return out


def _inflate(idat: bytes, expected: int, fail) -> bytes:
    """The image data, at most ``expected`` bytes: a zlib bomb stops at the bound."""
    d = zlib.decompressobj()
    try:
        raw = d.decompress(idat, expected + 1)
    except zlib.error as exc:
        raise fail(f"the image data does not inflate ({exc})") from None
    if len(raw) != expected or not d.eof or d.unused_data:
        raise fail(f"the image data holds {'more' if len(raw) > expected else 'less'} than "
                   f"the {expected} bytes the IHDR size implies")
    return raw


def _check_filters(raw: bytes, rows: list[tuple[int, int]], fail) -> None:
    buf = np.frombuffer(raw, dtype=np.uint8)
    off = 0
    for n, stride in rows:
        filters = buf[off:off + n * (1 + stride):1 + stride]
        if filters.size and int(filters.max()) > 4:
            raise fail(f"scanline filter type {int(filters.max())} (expected 0-4)")
        off += n * (1 + stride)
