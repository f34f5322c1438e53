"""Reading and writing the images of a scene, with errors that name the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from finder.errors import SceneError


def _require_file(path: Path, what: str) -> None:
    """SceneError unless ``path`` is a regular file: a FIFO or a device is never opened."""
    try:
        exists, regular = path.exists(), path.is_file()
    except OSError as e:  # a folder on the way without permission
        raise SceneError(
            f"cannot read {what} file {path}: {e.strerror or e}", "give the user running finder read permission"
        ) from None
    if not exists:
        raise SceneError(f"missing {what} file {path}", "check the scene folder is complete")
    if not regular:
        raise SceneError(f"{what} file {path} is not a regular file", "point the frame at an image file")


def _load_npy(path: Path, what: str) -> np.ndarray:
    """The one array of a ``.npy`` file. Memory-mapped first, so a header claiming more data than
    the file holds is refused (a ValueError) instead of allocating what it claims."""
    _require_file(path, what)
    try:
        arr = np.load(path, mmap_mode="r", allow_pickle=False)
        if not isinstance(arr, np.ndarray):  # an .npz archive under a .npy name
            arr.close()
            raise ValueError("it is an .npz archive, not one array")
        return np.array(arr)
    except (OSError, ValueError, EOFError) as e:
        raise SceneError(f"unreadable {what} file {path}: {e}", "re-export or remove this frame") from e


# dtype kinds: b bool, i signed, u unsigned, f float (c complex, U/S text, O objects, V records, M/m times)
_DEPTH_KINDS, _INSTANCE_KINDS = "iuf", "biu"


def _check_array(raw: np.ndarray, path: Path, what: str, kinds: str, want: str) -> None:
    """SceneError unless ``raw`` is one 2-D (height, width) image of a dtype kind in ``kinds``."""
    if raw.ndim != 2 or 0 in raw.shape:
        raise SceneError(
            f"{what} file {path} holds an array of shape {raw.shape}; expected one 2-D (height, width) image",
            f"save one {want} image of the frame's size per file",
        )
    if raw.dtype.kind not in kinds:
        raise SceneError(f"{what} file {path} holds {raw.dtype} values; expected {want}", f"save the image as {want}")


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
        mode = str(raw.dtype)
    else:
        img = _open(path)
        raw, mode = np.asarray(img), img.mode
    if raw.dtype.kind in "iu" and raw.dtype.itemsize == 1:  # 0-255 cannot hold indoor depth usefully
        raise SceneError(
            f"depth file {path} is 8-bit ({mode}); expected 16-bit or float depth",
            "export depth as 16-bit PNG (or a uint16 / float32 .npy)",
        )
    _check_array(raw, path, "depth", _DEPTH_KINDS, "16-bit integer or float depth")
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
    raw = _load_npy(path, "instance") if path.suffix == ".npy" else np.asarray(_open(path))
    _check_array(raw, path, "instance", _INSTANCE_KINDS, "integer instance ids")
    top = np.iinfo(np.int32).max
    if not np.can_cast(raw.dtype, np.int32) and (int(raw.max()) > top or int(raw.min()) < -top):
        raise SceneError(
            f"instance file {path} holds ids outside the 32-bit range", "number instances from 1 (0 = none)"
        )
    return raw.astype(np.int32)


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
