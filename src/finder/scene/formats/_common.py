"""Helpers shared by the external-format loaders: pose parsing, image headers, up-axis guess.

Nothing here decodes an image: ``image_size`` reads only a header, so a loader
can learn a stream's resolution while building its index.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from itertools import islice
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from finder.errors import SceneError
from finder.scene.model import Intrinsics, Scene


def check_frame_count(n: int, source: str) -> None:
    """Refuse a scene of more than ``finder.limits.MAX_FRAMES`` frames, before its frames are read."""
    from finder import limits

    if n > limits.MAX_FRAMES:
        raise SceneError(
            f"{source} lists {n:,} frames; the limit is {limits.MAX_FRAMES:,} frames a scene (finder.limits.MAX_FRAMES)",
            f"split the recording into scenes of at most {limits.MAX_FRAMES:,} frames, or keep every k-th frame",
        )


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) from quaternions (..., 4) in ``qx qy qz qw`` order (TUM's).

    The quaternion is normalised first; a zero quaternion gives NaN (flagged later as a bad pose).
    """
    q = np.asarray(q, dtype=np.float64)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.where(n > 1e-12, q / n, np.nan)
    x, y, z, w = np.moveaxis(q, -1, 0)
    R = np.stack(
        [
            1 - 2 * (y * y + z * z),
            2 * (x * y - z * w),
            2 * (x * z + y * w),
            2 * (x * y + z * w),
            1 - 2 * (x * x + z * z),
            2 * (y * z - x * w),
            2 * (x * z - y * w),
            2 * (y * z + x * w),
            1 - 2 * (x * x + y * y),
        ],
        axis=-1,
    )
    return R.reshape(q.shape[:-1] + (3, 3))


def pose_from_values(values: Iterable[float], source: str) -> np.ndarray:
    """A 4x4 camera-to-world matrix from the numbers of one pose record.

    Accepts 16 values (row-major 4x4), 12 (row-major 3x4, bottom row implied),
    7 (``tx ty tz qx qy qz qw``, TUM order) or 8 (a TUM line with its timestamp first),
    because 7-value poses are often fed where a 4x4 matrix is expected.
    """
    v = np.asarray(list(values), dtype=np.float64)
    if v.size == 8:
        v = v[1:]
    if v.size == 16:
        return v.reshape(4, 4)
    if v.size == 12:
        return np.vstack([v.reshape(3, 4), [0.0, 0.0, 0.0, 1.0]])
    if v.size == 7:
        T = np.eye(4)
        T[:3, :3] = quat_to_matrix(v[3:])
        T[:3, 3] = v[:3]
        return T
    raise SceneError(
        f"{source}: pose has {v.size} numbers",
        "expected a 4x4 matrix (16 numbers), 3x4 (12) or 'tx ty tz qx qy qz qw' (7)",
    )


def read_pose_file(path: Path) -> np.ndarray:
    """Pose from a small text file (4 rows of 4 numbers, or any form ``pose_from_values`` takes).

    ``inf``/``nan`` tokens parse (ScanNet writes ``-inf`` for lost tracking); validation flags them.
    """
    if Path(path).exists() and not Path(path).is_file():  # a FIFO would block the read
        raise SceneError(f"pose file {path} is not a regular file", "point the frame at a text file")
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(
            f"cannot read pose file {path}: {getattr(e, 'strerror', None) or e}", "check the scene folder is complete"
        ) from e
    try:
        values = [float(t) for t in text.replace(",", " ").split()]
    except ValueError as e:
        raise SceneError(f"pose file {path} holds a non-number ({e})", "each pose file needs 16 numbers") from e
    return pose_from_values(values, str(path))


def read_matrix_file(path: Path, what: str) -> np.ndarray:
    """A 3x3 or 4x4 intrinsics matrix from a text file, as 3x3."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"missing {what} file {path}", "export the scene's intrinsics too")
    try:
        text = path.read_text()
    except UnicodeDecodeError as e:
        raise SceneError(f"{what} file {path} is not UTF-8 text: {e}", "write the matrix as 9 or 16 numbers") from e
    try:
        v = np.asarray([float(t) for t in text.split()], dtype=np.float64)
    except ValueError as e:
        raise SceneError(f"{what} file {path} holds a non-number ({e})", "write the matrix as 9 or 16 numbers") from e
    if v.size == 16:
        return v.reshape(4, 4)[:3, :3]
    if v.size == 9:
        return v.reshape(3, 3)
    raise SceneError(f"{what} file {path} has {v.size} numbers", "expected a 3x3 or 4x4 matrix")


def image_size(path: Path, what: str) -> tuple[int, int]:
    """(width, height) of an image from its header only (PIL decodes lazily)."""
    path = Path(path)
    if path.exists() and not path.is_file():  # a FIFO would block the read
        raise SceneError(f"{what} image {path} is not a regular file", "point the frame at an image file")
    try:
        with Image.open(path) as img:
            return int(img.size[0]), int(img.size[1])
    except FileNotFoundError:
        raise SceneError(f"missing {what} image {path}", "check the scene folder is complete") from None
    except Exception as e:  # PIL raises many kinds for a bad header
        raise SceneError(
            f"cannot read the header of {what} image {path}: {e}", "re-export this image or remove the frame"
        ) from e


def make_intrinsics(K: np.ndarray, width: int, height: int, source: str) -> Intrinsics:
    """``Intrinsics`` from a 3x3 matrix, with a SceneError naming ``source`` when values are invalid."""
    K = np.asarray(K, dtype=np.float64)
    return Intrinsics.checked(
        source, fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2], width=int(width), height=int(height)
    )


def principal_point_warning(k: Intrinsics, source: str) -> str | None:
    """Warn when the principal point lies far from the image centre: the intrinsics likely belong
    to another resolution than the images (e.g. colour intrinsics used for resized frames)."""
    if not (0.3 * k.width < k.cx < 0.7 * k.width and 0.3 * k.height < k.cy < 0.7 * k.height):
        return (
            f"{source}: principal point ({k.cx:.1f}, {k.cy:.1f}) is far from the centre of the "
            f"{k.width}x{k.height} images; the intrinsics may belong to another resolution"
        )
    return None


def numbered_files(folder: Path, pattern: str) -> list[tuple[int, str]]:
    """(number, file name) for names matching ``pattern`` (one group = the number), sorted by number.

    One directory listing, no per-file stat, so thousands of frames list in milliseconds.
    """
    rx = re.compile(pattern)
    out = []
    try:
        with os.scandir(folder) as it:
            for entry in it:
                m = rx.fullmatch(entry.name)
                if m:
                    out.append((int(m.group(1)), entry.name))
    except FileNotFoundError:
        raise SceneError(f"missing folder {folder}", "check the scene folder is complete") from None
    except PermissionError:
        raise SceneError(
            f"no permission to list folder {folder}", f"let the user running finder read it: chmod a+rX {folder}"
        ) from None
    except OSError as e:  # e.g. a file where the folder should be
        raise SceneError(f"cannot list folder {folder}: {e.strerror or e}", "check the scene folder's layout") from None
    out.sort()
    return out


def has_numbered_file(folder: Path, pattern: str) -> bool:
    """Whether ``folder`` holds at least one name matching ``pattern`` (stops at the first)."""
    rx = re.compile(pattern)
    try:
        with os.scandir(folder) as it:
            return any(rx.fullmatch(e.name) for e in it)
    except OSError:
        return False


def guess_up_axis(scene: Scene) -> None:
    """Record in ``scene.up_axis`` which world axis points up, without rotating anything.

    OpenCV cameras have y pointing down, so the mean of the poses' y columns is the world's
    down direction for a camera held roughly upright (as in hand-held and robot captures).
    Sets ``scene.up_vector`` (unit, 3 floats) and ``up_axis`` (e.g. ``"+z"``, or ``"unknown"`` when the
    cameras' down vectors disagree too much to say).
    """
    all_poses = scene.table.poses
    finite = np.isfinite(all_poses).all(axis=(1, 2))
    poses = all_poses if finite.all() else all_poses[finite]
    if not len(poses):
        scene.up_axis = "unknown"
        return
    down = np.mean(poses[:, :3, 1], axis=0)
    norm = float(np.linalg.norm(down))
    if norm < 0.5:  # cameras rolled or pitched all over: no reliable guess
        scene.up_axis = "unknown"
        return
    up = -down / norm
    scene.up_vector = [round(float(x), 4) for x in up]
    i = int(np.argmax(np.abs(up)))
    scene.up_axis = ("+" if up[i] > 0 else "-") + "xyz"[i] if abs(up[i]) > 0.8 else "oblique"
    if scene.up_axis != "+z":
        scene.warnings.append(
            f"world up looks like {scene.up_axis} (vector {scene.up_vector}), "
            "not +z as Finder assumes; the data is kept in the dataset's own world frame"
        )


HEADER_TRIES = 5  # images whose header a loader tries before assuming a default size


def header_size_or_default(
    paths: Iterable[Path], what: str, default: tuple[int, int], warnings: list[str]
) -> tuple[int, int]:
    """Image size from the first readable header among the first ``HEADER_TRIES`` of ``paths``, or
    ``default`` (with a warning) when none reads, so one corrupt first image does not make a whole
    scene unloadable (the deep check flags that frame)."""
    problems = []
    for path in islice(paths, HEADER_TRIES):
        try:
            return image_size(path, what)
        except SceneError as e:
            problems.append(e.message)
    why = problems[0] if problems else f"no {what} image found"
    warnings.append(f"{why}; assuming {default[0]}x{default[1]}")
    return default


def load_poses(paths: list[tuple[int, Path]]) -> tuple[dict[int, np.ndarray], list[tuple[int, str, str]]]:
    """Read per-frame pose files; returns poses by frame number and (number, reason, detail) problems."""
    poses: dict[int, np.ndarray] = {}
    problems: list[tuple[int, str, str]] = []
    for num, p in paths:
        try:
            poses[num] = read_pose_file(p)
        except SceneError as e:
            reason = "missing pose file" if not p.exists() else "bad pose file"
            problems.append((num, reason, e.message))
    return poses, problems


def loads_scene_json(text: str, what: str, fix: str) -> Any:
    """``finder.limits.loads_json`` for a scene's files: the same nesting limit and the same
    messages, raised as a SceneError (the scene is wrong, not the configuration)."""
    from finder.errors import ConfigError
    from finder.limits import loads_json

    try:
        return loads_json(text, what, fix)
    except ConfigError as e:
        raise SceneError(e.message, e.fix) from None


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON object from ``path``, with a SceneError naming the file otherwise (unreadable, not
    UTF-8, not valid JSON, nested deeper than ``finder.limits.MAX_JSON_DEPTH``, not an object)."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as e:
        why = getattr(e, "strerror", None) or e
        raise SceneError(f"cannot read {path}: {why}", "fix or remove the file") from e
    data = loads_scene_json(text, str(path), "fix or remove the file")
    if not isinstance(data, dict):
        raise SceneError(
            f"{path} must hold a JSON object, not a JSON {type(data).__name__}",
            "write the file as one JSON object {...}",
        )
    return data


def finder_intrinsics_override(
    root: Path, default_cam: dict[str, float], default_scale: float
) -> tuple[dict[str, float], float, str] | None:
    """``finder_intrinsics.json`` in ``root``: keys ``fx fy cx cy width height`` (any subset, the rest
    from ``default_cam``) and optional ``depth_scale``; returns (camera, depth scale, source) or None."""
    own = Path(root) / "finder_intrinsics.json"
    if not own.is_file():
        return None
    data = read_json_object(own)
    unknown = sorted(set(data) - set(default_cam) - {"depth_scale"})
    if unknown:
        raise SceneError(f"{own}: unknown keys {unknown}", "allowed keys: fx, fy, cx, cy, width, height, depth_scale")
    cam = {**default_cam, **{k: data[k] for k in default_cam if k in data}}
    try:
        scale = float(data.get("depth_scale", default_scale))
    except (TypeError, ValueError) as e:
        raise SceneError(f"{own}: depth_scale must be a number", "give the raw depth units per metre, e.g. 1000") from e
    return cam, scale, str(own)
