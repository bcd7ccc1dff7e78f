"""PNG files from rendered pixels, written without row filters: the fast way to save a figure.

matplotlib saves PNGs through Pillow, which chooses each row's PNG filter by trying
all five on it.  For a bench figure (1210 x 715 pixels) that search is most of the
~35 ms the save takes; unfiltered, the same pixels (mostly flat white, grid lines
and traces) compress to about the same size (153 KB against 165 KB) in ~8 ms, and a
reproduce writes about fifty figures.  The format is the PNG specification's
(ISO/IEC 15948): the chunks IHDR, pHYs (the resolution), IDAT and IEND; 8-bit RGB
(colour type 2) when every pixel is opaque, else RGBA (type 6); filter type 0 (none)
on every row.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: zlib level of the image data: 1 is ~3x faster than 6 for ~10 % more bytes
ZLIB_LEVEL = 1
_METRES_PER_INCH = 0.0254


def _chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data, CRC-32 of type and data."""
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(pixels: np.ndarray, dpi: float | None = None) -> bytes:
    """The PNG file of an image.

    Parameters
    ----------
    pixels : (height, width, 3 or 4) uint8 array, RGB or RGBA, top row first
    dpi : resolution recorded in the file (pixels per inch), or None for none

    Raises
    ------
    ValueError
        For an array that is not (h, w, 3|4) uint8 with h, w >= 1.
    """
    px = np.asarray(pixels)
    if px.dtype != np.uint8 or px.ndim != 3 or px.shape[2] not in (3, 4) or 0 in px.shape[:2]:
        raise ValueError(f"expected an (h, w, 3|4) uint8 image, got {px.dtype} {px.shape}")
    height, width, channels = px.shape
    if channels == 4 and px[..., 3].min() == 255:
        channels = 3                                      # opaque: the alpha channel says nothing
    rows = np.empty((height, 1 + width * channels), dtype=np.uint8)
    rows[:, 0] = 0                                        # filter type 0 (none) on every row
    image = rows[:, 1:].reshape(height, width, channels)  # a view: each row's pixels are contiguous
    for c in range(channels):      # channel by channel: ~4x faster than one copy of (h, w, 3) from RGBA
        image[..., c] = px[..., c]
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if channels == 3 else 6, 0, 0, 0)
    parts = [PNG_SIGNATURE, _chunk(b"IHDR", header)]
    if dpi is not None:
        per_metre = int(round(dpi / _METRES_PER_INCH))
        parts.append(_chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)))
    parts += [_chunk(b"IDAT", zlib.compress(rows, ZLIB_LEVEL)), _chunk(b"IEND", b"")]
    return b"".join(parts)
