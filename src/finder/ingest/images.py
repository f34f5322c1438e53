"""ROS image messages as arrays: ``sensor_msgs/Image`` (raw) and ``CompressedImage``.

Colour: raw ``rgb8``, ``bgr8``, ``rgba8``, ``bgra8``, ``mono8``; compressed JPEG or PNG, whose bytes
are kept as they are (written to the scene without decoding or re-encoding: lossless and fast).
Depth, returned as uint16 millimetres (the native scene's ``depth_scale`` 1000, 0 = no reading): raw
``16UC1``/``mono16`` (millimetres, as the ROS depth convention REP 118 says) and ``32FC1``
(metres; NaN, inf and values beyond 65.535 m become 0); compressed ``compressedDepth`` (16UC1 and
inverse-depth 32FC1, image_transport's layout: a 12-byte header, then a PNG) or a 16-bit PNG.
Instance ids (optional, synthetic or annotated recordings): ``16UC1``, ``mono16``, ``32SC1``, ``8UC1``,
``mono8``. Any other encoding is an error naming it and the ones supported.
"""

from __future__ import annotations

import io
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np
from PIL import Image

from finder.errors import SceneError

COLOR_ENCODINGS = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True), "mono8": (1, False)}
DEPTH_ENCODINGS = {"16uc1": np.uint16, "mono16": np.uint16, "32fc1": np.float32}
INSTANCE_ENCODINGS = {"16uc1": np.uint16, "mono16": np.uint16, "32sc1": np.int32, "8uc1": np.uint8, "mono8": np.uint8}
JPEG, PNG = b"\xff\xd8", b"\x89PNG"


@dataclass
class ColorImage:
    """A colour image: ``rgb`` (H, W, 3) uint8 for a raw message, or ``encoded`` bytes with their
    extension (``jpg``/``png``) for a compressed one (then ``rgb`` is None until decoded)."""

    width: int
    height: int
    rgb: np.ndarray | None = None
    encoded: bytes | None = None
    ext: str = "png"

    def pixels(self) -> np.ndarray:
        if self.rgb is None:
            assert self.encoded is not None
            self.rgb = np.asarray(Image.open(io.BytesIO(self.encoded)).convert("RGB"))
        return self.rgb


def _unsupported(topic: str, enc: str, what: str, known: list[str]) -> SceneError:
    return SceneError(
        f"{topic}: image encoding {enc!r} is not supported for {what}",
        f"record {what} as one of {', '.join(known)}, or convert the topic (e.g. with image_proc) before ingesting",
    )


def _pixels(msg: Any, topic: str, channels: int, dtype: Any) -> np.ndarray:
    """The (H, W, C) array of a raw Image, honouring ``step`` (row padding) and ``is_bigendian``."""
    h, w = int(msg.height), int(msg.width)
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    need = w * channels * dt.itemsize
    step = int(msg.step) or need
    data = np.asarray(msg.data, dtype=np.uint8)
    if h <= 0 or w <= 0 or step < need or data.size < step * (h - 1) + need:
        raise SceneError(
            f"{topic}: an image holds {data.size} bytes for {w}x{h} {msg.encoding} with step {msg.step}",
            "the message is cut short or its header is wrong; re-record the topic",
        )
    if data.size < step * h:  # the last row without its padding
        data = np.concatenate([data, np.zeros(step * h - data.size, np.uint8)])
    rows = data[: step * h].reshape(h, step)[:, :need]
    arr = np.ascontiguousarray(rows).view(dt).reshape(h, w, channels)
    return arr.astype(dt.newbyteorder("="), copy=False)


def _magic_ext(data: bytes) -> str | None:
    return "jpg" if data.startswith(JPEG) else "png" if data.startswith(PNG) else None


def decode_color(msg: Any, kind: str, topic: str) -> ColorImage:
    if kind == "CompressedImage":
        data = bytes(np.asarray(msg.data, dtype=np.uint8))
        ext = _magic_ext(data)
        if ext is None:
            raise _unsupported(topic, str(msg.format), "colour", ["jpeg", "png (CompressedImage)"])
        try:
            with Image.open(io.BytesIO(data)) as img:
                w, h = img.size
        except Exception as e:  # PIL's many kinds for a bad header
            raise SceneError(f"{topic}: a compressed image does not decode ({e})", "re-record the topic") from None
        return ColorImage(w, h, encoded=data, ext=ext)
    enc = str(msg.encoding).lower()
    if enc not in COLOR_ENCODINGS:
        raise _unsupported(topic, str(msg.encoding), "colour", list(COLOR_ENCODINGS))
    channels, bgr = COLOR_ENCODINGS[enc]
    px = _pixels(msg, topic, channels, np.uint8)
    rgb = np.repeat(px, 3, axis=2) if channels == 1 else px[:, :, 2::-1] if bgr else px[:, :, :3]
    return ColorImage(px.shape[1], px.shape[0], rgb=np.ascontiguousarray(rgb))


def _metres_to_mm(depth: np.ndarray) -> np.ndarray:
    mm = depth.astype(np.float64) * 1000.0
    bad = ~np.isfinite(mm) | (mm < 0) | (mm > 65535)
    mm[bad] = 0
    return np.rint(mm).astype(np.uint16)


def _compressed_depth(msg: Any, topic: str) -> np.ndarray:
    data = bytes(np.asarray(msg.data, dtype=np.uint8))
    fmt = str(msg.format).lower()
    header, png = (data[:12], data[12:]) if data[12:16] == PNG else (b"", data)
    if not png.startswith(PNG):
        raise _unsupported(topic, str(msg.format), "depth", ["compressedDepth png", "16-bit png (CompressedImage)"])
    try:
        raw = np.asarray(Image.open(io.BytesIO(png)))
    except Exception as e:
        raise SceneError(f"{topic}: a compressed depth image does not decode ({e})", "re-record the topic") from None
    if raw.dtype != np.uint16 or raw.ndim != 2:
        raise SceneError(
            f"{topic}: a compressed depth image is {raw.dtype} with shape {raw.shape}, not 16-bit single-channel",
            "record depth as 16UC1 (mm) or 32FC1 (m)",
        )
    if fmt.startswith("32fc1") and len(header) == 12:  # inverse depth: d = A / (v - B), v = 0 no reading
        _, qa, qb = struct.unpack("<iff", header)
        v = raw.astype(np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(raw > 0, qa / (v - qb), 0.0)
        return _metres_to_mm(d)
    return raw


def decode_depth(msg: Any, kind: str, topic: str) -> np.ndarray:
    """(H, W) uint16 millimetres, 0 = no reading."""
    if kind == "CompressedImage":
        return _compressed_depth(msg, topic)
    enc = str(msg.encoding).lower()
    if enc not in DEPTH_ENCODINGS:
        raise _unsupported(topic, str(msg.encoding), "depth", ["16UC1 (mm)", "mono16 (mm)", "32FC1 (m)"])
    px = _pixels(msg, topic, 1, DEPTH_ENCODINGS[enc])[:, :, 0]
    return px if px.dtype == np.uint16 else _metres_to_mm(px)


def decode_instance(msg: Any, kind: str, topic: str) -> np.ndarray:
    """(H, W) integer instance ids (0 = none)."""
    if kind == "CompressedImage":
        data = bytes(np.asarray(msg.data, dtype=np.uint8))
        if not data.startswith(PNG):
            raise _unsupported(topic, str(msg.format), "instance ids", ["png (CompressedImage)"])
        return np.asarray(Image.open(io.BytesIO(data)))
    enc = str(msg.encoding).lower()
    if enc not in INSTANCE_ENCODINGS:
        raise _unsupported(topic, str(msg.encoding), "instance ids", list(INSTANCE_ENCODINGS))
    return _pixels(msg, topic, 1, INSTANCE_ENCODINGS[enc])[:, :, 0]
