"""TUM RGB-D benchmark sequences (``rgbd_dataset_freiburg1_xyz`` and friends).

Layout::

    rgb.txt           "timestamp rgb/<timestamp>.png" per line, '#' comments
    depth.txt         "timestamp depth/<timestamp>.png"; uint16, depth_scale 5000
    groundtruth.txt   "timestamp tx ty tz qx qy qz qw": camera-to-world of the colour optical frame

How frames are built (documented choices):

- rgb <-> depth: greedy nearest-timestamp matching within 0.02 s, each image used at most once,
  as TUM's ``associate.py`` does. An rgb image with no depth partner is skipped ("no depth partner").
- pose: groundtruth interpolated at the rgb timestamp, linearly for translation and by slerp for
  rotation, between the two groundtruth samples that bracket it. A frame before the first or after
  the last sample is skipped ("outside groundtruth span"); one whose bracketing samples are more than
  0.05 s apart (a motion-capture dropout) is skipped ("groundtruth gap").
- ``Frame.index`` is the rgb image's position in ``rgb.txt`` (0-based); ``Frame.timestamp`` its time.

Intrinsics: TUM's calibrated Freiburg cameras by folder name (``freiburg1``/``freiburg2``/``freiburg3``,
or ``fr1``...), fr1 when the name says nothing; ``finder_intrinsics.json`` in the folder overrides
(keys ``fx fy cx cy width height depth_scale``). Depth is pre-registered to colour, so both share
them; lens distortion (fr1, fr2) is ignored. The world is the motion-capture frame, not necessarily
z-up; ``scene.up_axis`` records a guess.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from finder.errors import SceneError
from finder.scene.formats._common import (
    check_frame_count,
    finder_intrinsics_override,
    guess_up_axis,
    header_size_or_default,
    quat_to_matrix,
)
from finder.scene.model import Frame, Intrinsics, Scene, SkippedFrame
from finder.scene.scene_format import SceneFormat, register_format

DEPTH_SCALE = 5000.0
MAX_ASSOC_DIFF = 0.02  # s, associate.py's default
MAX_GT_GAP = 0.05  # s, between the groundtruth samples a pose is interpolated from
CAMERAS = {
    "freiburg1": {"fx": 517.3, "fy": 516.5, "cx": 318.6, "cy": 255.3, "width": 640, "height": 480},
    "freiburg2": {"fx": 520.9, "fy": 521.0, "cx": 325.1, "cy": 249.7, "width": 640, "height": 480},
    "freiburg3": {"fx": 535.4, "fy": 539.2, "cx": 320.1, "cy": 247.6, "width": 640, "height": 480},
}


def camera_for(folder_name: str) -> str:
    """Which Freiburg camera a sequence folder name implies (``freiburg1`` when it says nothing)."""
    m = re.search(r"(?:freiburg|fr)([123])(?!\d)", folder_name.lower())
    return f"freiburg{m.group(1)}" if m else "freiburg1"


def read_list(path: Path, n_values: int | None = None) -> list[list[str]]:
    """Non-comment lines of a TUM text list, split on whitespace or commas."""
    if not path.is_file():
        raise SceneError(f"TUM sequence is missing {path}", "a TUM folder needs rgb.txt, depth.txt and groundtruth.txt")
    rows = []
    try:
        with open(path) as fh:
            for no, line in enumerate(fh, 1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                parts = line.replace(",", " ").split()
                if n_values is not None and len(parts) != n_values:
                    raise SceneError(
                        f"{path} line {no} has {len(parts)} values, expected {n_values}",
                        "groundtruth lines are 'timestamp tx ty tz qx qy qz qw'",
                    )
                rows.append(parts + [str(no)])
    except UnicodeDecodeError as e:
        raise SceneError(f"{path} is not UTF-8 text: {e}", "TUM lists are text: 'timestamp path' a line") from None
    return rows


def _times(rows: list[list[str]], path: Path) -> np.ndarray:
    try:
        return np.array([float(r[0]) for r in rows], dtype=np.float64)
    except ValueError as e:
        raise SceneError(
            f"{path}: a timestamp is not a number ({e})", "each line starts with a timestamp in seconds"
        ) from e


def associate(a: np.ndarray, b: np.ndarray, max_diff: float = MAX_ASSOC_DIFF) -> dict[int, int]:
    """Greedy one-to-one matching of timestamps ``a`` to ``b`` by increasing difference, as
    TUM's associate.py does, but only over pairs within ``max_diff`` (found by binary search)."""
    order = np.argsort(b, kind="stable")
    bs = b[order]
    lo = np.searchsorted(bs, a - max_diff, side="left")
    hi = np.searchsorted(bs, a + max_diff, side="right")
    pairs = [
        (abs(a[i] - bs[j]), i, int(order[j]))
        for i in range(len(a))
        for j in range(lo[i], hi[i])
        if abs(a[i] - bs[j]) < max_diff
    ]
    pairs.sort()
    used_a: dict[int, int] = {}
    used_b: set[int] = set()
    for _, i, j in pairs:
        if i not in used_a and j not in used_b:
            used_a[i] = j
            used_b.add(j)
    return used_a


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical interpolation of unit quaternions (N, 4) at fractions ``u`` (N,)."""
    q0 = q0 / np.linalg.norm(q0, axis=1, keepdims=True)
    q1 = q1 / np.linalg.norm(q1, axis=1, keepdims=True)
    dot = np.sum(q0 * q1, axis=1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)  # take the short way round
    dot = np.clip(np.abs(dot), -1.0, 1.0)
    theta = np.arccos(dot)
    s = np.sin(theta)
    near = s < 1e-6  # almost equal: plain lerp is exact enough and avoids 0/0
    with np.errstate(invalid="ignore", divide="ignore"):
        w0 = np.where(near, 1 - u, np.sin((1 - u) * theta) / s)
        w1 = np.where(near, u, np.sin(u * theta) / s)
    q = w0[:, None] * q0 + w1[:, None] * q1
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def interpolate_poses(
    gt_t: np.ndarray, gt: np.ndarray, t: np.ndarray, max_gap: float = MAX_GT_GAP
) -> tuple[np.ndarray, list[str | None]]:
    """Poses (N, 4, 4) at times ``t`` from groundtruth rows ``gt`` (M, 7: tx ty tz qx qy qz qw)
    at sorted times ``gt_t``; plus per time None or the reason it has no pose."""
    n = len(gt_t)
    j = np.clip(np.searchsorted(gt_t, t, side="right"), 1, n)
    i0, i1 = j - 1, np.minimum(j, n - 1)
    span = gt_t[i1] - gt_t[i0]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(span > 0, (t - gt_t[i0]) / span, 0.0)
    u = np.clip(u, 0.0, 1.0)
    trans = (1 - u)[:, None] * gt[i0, :3] + u[:, None] * gt[i1, :3]
    quat = slerp(gt[i0, 3:], gt[i1, 3:], u)
    poses = np.tile(np.eye(4), (len(t), 1, 1))
    poses[:, :3, :3] = quat_to_matrix(quat)
    poses[:, :3, 3] = trans
    reasons: list[str | None] = []
    for k in range(len(t)):
        if t[k] < gt_t[0] or t[k] > gt_t[-1]:
            reasons.append("outside groundtruth span")
        elif gt_t[i0[k]] != t[k] and span[k] > max_gap:
            reasons.append("groundtruth gap")
        else:
            reasons.append(None)
    return poses, reasons


@register_format
class TUMFormat(SceneFormat):
    """TUM RGB-D sequences (see module docstring)."""

    name = "tum"

    @staticmethod
    def detect(path: Path) -> bool:
        p = Path(path)
        return (p / "rgb.txt").is_file() and (p / "depth.txt").is_file()

    @staticmethod
    def load(path: Path) -> Scene:
        """Associate rgb, depth and groundtruth by timestamp (reads three text files, no image)."""
        root = Path(path).resolve()
        rgb_rows = read_list(root / "rgb.txt")
        check_frame_count(len(rgb_rows), str(root / "rgb.txt"))
        depth_rows = read_list(root / "depth.txt")
        gt_rows = read_list(root / "groundtruth.txt", n_values=8)
        for rows, name in ((rgb_rows, "rgb.txt"), (depth_rows, "depth.txt")):
            bad = next((r for r in rows if len(r) < 3), None)
            if bad:
                raise SceneError(f"{root / name} line {bad[-1]} has no file name", "lines are 'timestamp path'")
        if not rgb_rows:
            raise SceneError(f"{root / 'rgb.txt'} lists no images", "rgb.txt lines are 'timestamp path'")
        if not gt_rows:
            raise SceneError(f"{root / 'groundtruth.txt'} holds no poses", "Finder needs a pose per frame")
        rgb_t, depth_t = _times(rgb_rows, root / "rgb.txt"), _times(depth_rows, root / "depth.txt")
        try:
            gt = np.array([[float(x) for x in r[:8]] for r in gt_rows], dtype=np.float64)
        except ValueError as e:
            raise SceneError(
                f"{root / 'groundtruth.txt'}: a value is not a number ({e})",
                "groundtruth lines are 'timestamp tx ty tz qx qy qz qw'",
            ) from e
        gt = gt[np.argsort(gt[:, 0], kind="stable")]
        match = associate(rgb_t, depth_t)
        poses, reasons = interpolate_poses(gt[:, 0], gt[:, 1:], rgb_t)

        frames, skipped = [], []
        for i, row in enumerate(rgb_rows):
            if i not in match:
                skipped.append(SkippedFrame(i, "no depth partner", f"rgb {row[0]}: no depth within {MAX_ASSOC_DIFF} s"))
            elif reason := reasons[i]:
                skipped.append(SkippedFrame(i, reason, f"rgb {row[0]}"))
            else:
                frames.append(
                    Frame(
                        index=i,
                        color_path=root / row[1],
                        depth_path=root / depth_rows[match[i]][1],
                        pose=poses[i],
                        timestamp=float(rgb_t[i]),
                    )
                )

        cam_name = camera_for(root.name)
        cam, depth_scale, source = finder_intrinsics_override(root, CAMERAS[cam_name], DEPTH_SCALE) or (
            CAMERAS[cam_name],
            DEPTH_SCALE,
            f"TUM {cam_name} calibration",
        )
        base = Intrinsics.checked(source, **cam)
        warnings: list[str] = []
        cw, ch = header_size_or_default((f.color_path for f in frames), "color", (base.width, base.height), warnings)
        dw, dh = header_size_or_default((f.depth_path for f in frames), "depth", (base.width, base.height), warnings)
        scene = Scene(
            name=root.name,
            root=root,
            frames=frames,
            color_intrinsics=base if (cw, ch) == (base.width, base.height) else base.scaled(cw, ch),
            depth_intrinsics=base if (dw, dh) == (base.width, base.height) else base.scaled(dw, dh),
            depth_scale=depth_scale,
            source_format="tum",
            skipped=skipped,
            warnings=warnings,
            extra={"intrinsics_source": source, "camera": cam_name},
        )
        guess_up_axis(scene)
        return scene
