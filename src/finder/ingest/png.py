"""A fast PNG encoder for the images an ingest writes (16-bit grey depth and ids, 8-bit RGB colour).

Standard PNG (any reader, Pillow included, reads it back exactly): the rows get PNG's "Up" filter
(each byte minus the byte above, mod 256: smooth depth turns into small numbers), computed with
numpy, and one ``zlib.compress`` at level 1. ``zlib`` releases the GIL while it compresses, so the
ingest's encoding threads run in parallel, which Pillow's PNG encoder did not do here; at level 1 a
640x480 depth image encodes in a few milliseconds.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
COLOR_TYPE = {1: 0, 3: 2, 4: 6}  # channels -> PNG colour type: grey, RGB, RGBA
UP = 2  # PNG filter type


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png_bytes(img: np.ndarray, level: int = 1) -> bytes:
    """PNG of a (H, W) or (H, W, C) uint8 or uint16 array (C = 1, 3 or 4)."""
    a = np.asarray(img)
    if a.dtype not in (np.uint8, np.uint16) or a.ndim not in (2, 3) or 0 in a.shape:
        raise ValueError(f"png_bytes takes a uint8 or uint16 image, not {a.dtype} of shape {a.shape}")
    h, w = a.shape[:2]
    channels = 1 if a.ndim == 2 else a.shape[2]
    if channels not in COLOR_TYPE:
        raise ValueError(f"png_bytes takes 1, 3 or 4 channels, not {channels}")
    rows = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder(">")).view(np.uint8).reshape(h, -1)
    out = np.empty((h, rows.shape[1] + 1), np.uint8)
    out[:, 0] = UP
    out[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=out[1:, 1:])  # uint8 arithmetic wraps mod 256, as PNG wants
    header = struct.pack(">IIBBBBB", w, h, 8 * a.dtype.itemsize, COLOR_TYPE[channels], 0, 0, 0)
    return b"".join(
        (SIGNATURE, _chunk(b"IHDR", header), _chunk(b"IDAT", zlib.compress(out.data, level)), _chunk(b"IEND", b""))
    )
