"""Reading and writing the images of a scene, with errors that name the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from finder.errors import SceneError


def _require_file(path: Path, what: str) -> None:
    """SceneError unless ``path`` is a regular file: a FIFO or a device is never opened."""
    if not path.exists():
        raise SceneError(f"missing {what} file {path}", "check the scene folder is complete")
    if not path.is_file():
        raise SceneError(f"{what} file {path} is not a regular file", "point the frame at an image file")


def _load_npy(path: Path, what: str) -> np.ndarray:
    _require_file(path, what)
    try:
        return np.load(path)
    except (OSError, ValueError, EOFError) as e:
        raise SceneError(f"unreadable {what} file {path}: {e}", "re-export or remove this frame") from e


def _open(path: Path) -> Image.Image:
    _require_file(path, "image")
    try:
        img = Image.open(path)
        img.load()
        return img
    except Exception as e:  # PIL raises many kinds
        raise SceneError(f"unreadable image file {path}: {e}", "re-export or remove this frame") from e


def read_color(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB."""
    return np.asarray(_open(Path(path)).convert("RGB"))


def read_depth(path: Path, depth_scale: float) -> np.ndarray:
    """(H, W) float32 metres from a 16-bit PNG, a float TIFF or a .npy; 0 = invalid."""
    path = Path(path)
    if path.suffix == ".npy":
        raw = _load_npy(path, "depth")
    else:
        img = _open(path)
        raw = np.asarray(img)
        if raw.dtype == np.uint8 and img.mode not in ("I", "I;16", "F"):
            raise SceneError(
                f"depth file {path} is 8-bit ({img.mode}); expected 16-bit or float depth", "export depth as 16-bit PNG"
            )
    scale = np.float32(depth_scale)
    depth = raw.astype(np.float32)
    depth /= scale  # in place: one pass less over a frame the loop reads per detection
    # unsigned integers (16-bit PNG) over a positive finite scale are never negative, nan or inf
    if raw.dtype.kind != "u" or not 0 < scale < np.inf:
        depth[~np.isfinite(depth)] = 0.0
        depth[depth < 0] = 0.0
    return depth


def read_instance(path: Path) -> np.ndarray:
    """(H, W) int32 instance ids from a 16-bit PNG or a .npy."""
    path = Path(path)
    if path.suffix == ".npy":
        return _load_npy(path, "instance").astype(np.int32)
    return np.asarray(_open(path)).astype(np.int32)


def write_color(path: Path, rgb: np.ndarray, quality: int = 90) -> None:
    img = Image.fromarray(np.asarray(rgb, dtype=np.uint8))
    if Path(path).suffix.lower() in (".jpg", ".jpeg"):
        img.save(path, quality=quality)
    else:
        img.save(path, optimize=False)


def write_depth(path: Path, depth_m: np.ndarray, depth_scale: float) -> None:
    """Write metres as a 16-bit PNG at ``depth_scale`` units per metre (0 = invalid)."""
    d = np.nan_to_num(np.asarray(depth_m, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    raw = np.clip(np.round(d * depth_scale), 0, 65535).astype(np.uint16)
    Image.fromarray(raw).save(path)


def write_instance(path: Path, ids: np.ndarray) -> None:
    ids = np.asarray(ids)
    if ids.max(initial=0) > 65535 or ids.min(initial=0) < 0:
        raise ValueError("instance ids must be in [0, 65535] for a 16-bit PNG")
    Image.fromarray(ids.astype(np.uint16)).save(path)
