"""Scene and frame validation, shared by ``finder find`` and ``finder scene check``.

Two levels: ``validate_index`` runs at load time and reads no image (depth scale, unique frame
indices, pose sanity, files that exist, are regular files and lie inside the scene folder: one
folder listing per image folder and array passes over the poses, so 100,000 frames take a
fraction of a second, with the per-file check only for the frames the listing cannot clear);
``frame_problem`` is the deep per-frame check: it decodes the images. ``check_frames`` runs it on
every frame for ``finder scene check`` (with depth percentiles and a depth-scale plausibility
warning); ``Scene.check_frame`` runs it when a frame is first read during a search.
"""

from __future__ import annotations

import math
import os
import shlex
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from finder.errors import SceneError
from finder.scene.columns import PathColumn
from finder.scene.frames import STREAMS
from finder.scene.model import Frame, Intrinsics, Scene, SkippedFrame


def pose_problem(pose: np.ndarray, tol: float = 1e-3) -> str | None:
    """Why ``pose`` is not a usable camera-to-world rigid transform, or None."""
    pose = np.asarray(pose, dtype=np.float64)
    if pose.shape != (4, 4):
        return "bad pose shape"
    if not np.all(np.isfinite(pose)):
        return "non-finite pose"
    R = pose[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=tol) or abs(np.linalg.det(R) - 1.0) > tol:
        return "non-rigid pose"
    if not np.allclose(pose[3], [0, 0, 0, 1], atol=tol):
        return "non-rigid pose"
    return None


OUTSIDE = "path outside the scene folder"


def path_problem(what: str, path: Path, root: Path | None) -> tuple[str, str] | None:
    """Why a frame file must not be opened: it resolves (symlinks too) outside ``root`` (None:
    anywhere is allowed), is missing, or is not a regular file (a FIFO or a device)."""
    try:
        real = path.resolve()
    except (OSError, RuntimeError, ValueError) as e:  # a symlink loop, a NUL in the name
        return "unresolvable path", f"{path}: {e}"
    if root is not None and not real.is_relative_to(root):
        return OUTSIDE, f"{path} resolves to {real}, outside {root}"
    try:
        if not real.exists():
            return f"missing {what} file", str(path)
        if not real.is_file():
            return "not a regular file", str(path)
    except PermissionError as e:  # a folder on the way without permission (EACCES is not "missing")
        return f"no permission to read {what} file", f"{path}: {e.strerror or e}"
    except OSError as e:  # e.g. a name too long
        return f"unreadable {what} file", f"{path}: {e.strerror or e}"
    return None


def frame_index_problem(frame: Frame, root: Path | None) -> tuple[str, str] | None:
    """Cheap checks that read no image: the pose, and each file (see ``path_problem``)."""
    p = pose_problem(frame.pose)
    if p:
        return p, ""
    for what, path in (("color", frame.color_path), ("depth", frame.depth_path), ("instance", frame.instance_path)):
        prob = path_problem(what, Path(path), root) if path is not None else None
        if prob:
            return prob
    return None


def _regular_files(folder: Path) -> tuple[str, set[str]] | None:
    """(real path, names of its regular files, symlinks excluded) of ``folder``; None when it
    cannot be listed (missing, not a folder, unreadable)."""
    try:
        real = os.path.realpath(folder)
        with os.scandir(real) as it:
            return real, {e.name for e in it if e.is_file(follow_symlinks=False)}
    except (OSError, ValueError):  # ValueError: a NUL in the name
        return None


def _files_pass(col: PathColumn, indices: np.ndarray, root: Path | None) -> np.ndarray:
    """(N,) bool: files certain to pass ``path_problem`` (a regular file, not a symlink, in a folder
    that resolves inside ``root``), found with one listing per folder instead of a resolve and two
    stats per file. Rows left False get the exact per-file check; None (no file) passes."""
    base = col.root or Path()
    if col.template is not None and "/" not in col.template[2]:  # one folder, names from the index
        head, pad, tail = col.template
        d, sep, stem = head.rpartition("/")
        listing = _regular_files(base / (d or ("/" if sep else "")))
        if listing is None or not (root is None or Path(listing[0]).is_relative_to(root)):
            return np.zeros(len(indices), dtype=bool)
        names = (f"{stem}{i:0{pad}d}{tail}" for i in indices.tolist())
        return np.fromiter(map(listing[1].__contains__, names), dtype=bool, count=len(indices))
    values = col.values(indices)
    ok = np.zeros(len(values), dtype=bool)
    folders: dict[str, tuple[str, set[str]] | None] = {}
    inside: dict[str, bool] = {}
    for r, v in enumerate(values):
        if v is None:
            ok[r] = True
            continue
        d, sep, name = v.rpartition("/")
        if name in ("", ".", ".."):
            continue
        d = d or ("/" if sep else "")
        if d not in folders:
            listing = folders[d] = _regular_files(base / d)
            inside[d] = listing is not None and (root is None or Path(listing[0]).is_relative_to(root))
        if inside[d] and name in folders[d][1]:  # type: ignore[index]  # inside: listed
            ok[r] = True
    return ok


def pose_problems(poses: np.ndarray, tol: float = 1e-3) -> dict[int, str]:
    """Row -> ``pose_problem`` of every pose of (N, 4, 4) ``poses`` that has one. The vectorised
    test only finds the suspects (errors above 90% of ``tol``); ``pose_problem`` decides each."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 4, 4)
    sure = np.zeros(len(poses), dtype=bool)
    for s in range(0, len(poses), 16384):  # in slices: temporaries stay small however many frames
        P = poses[s : s + 16384]
        with np.errstate(invalid="ignore", over="ignore"):
            R = P[:, :3, :3]
            orth = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max(axis=(1, 2), initial=0.0)
            det = np.abs(np.linalg.det(R) - 1.0)
            bottom = np.abs(P[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1, initial=0.0)
            finite = np.isfinite(P).all(axis=(1, 2))
            sure[s : s + 16384] = finite & (orth < 0.9 * tol) & (det < 0.9 * tol) & (bottom < 0.9 * tol)
    out = {}
    P = poses
    for r in np.flatnonzero(~sure).tolist():
        prob = pose_problem(P[r], tol)
        if prob:
            out[r] = prob
    return out


def index_problems(scene: Scene) -> dict[int, tuple[str, str]]:
    """Row -> (reason, detail) of every frame failing ``frame_index_problem``, the same answer
    for the same frames, at a cost of a few array passes and one folder listing per image folder."""
    table, root = scene.table, containment_root(scene)
    bad = {r: (p, "") for r, p in pose_problems(table.poses).items()}
    for stream in STREAMS:  # the order frame_index_problem checks them in: a frame's first problem wins
        col = table.paths[stream]
        ok = _files_pass(col, table.indices, root)
        for r in np.flatnonzero(~ok).tolist():
            path = table.path(stream, r)
            if r in bad or path is None:
                continue
            prob = path_problem(stream, path, root)
            if prob:
                bad[r] = prob
    return bad


def containment_root(scene: Scene) -> Path | None:
    """The folder frame files must resolve into, or None when the user allowed any path."""
    return None if scene.allow_outside_paths else Path(scene.root).resolve()


def check_scene_index(scene: Scene) -> None:
    """SceneError for what no frame skip can fix: a depth scale that is not a positive number,
    frame indices listed twice."""
    if not (math.isfinite(scene.depth_scale) and scene.depth_scale > 0):
        raise SceneError(
            f"scene {scene.root}: depth_scale is {scene.depth_scale:g}, not a positive number",
            "set depth_scale to the raw depth units per metre, e.g. 1000 for millimetres",
        )
    values, counts = np.unique(scene.table.indices, return_counts=True)
    dups = values[counts > 1].tolist()
    if dups:
        more = f" ({len(dups) - 1} more indices are duplicated too)" if len(dups) > 1 else ""
        raise SceneError(
            f"scene {scene.root}: frame index {dups[0]} is listed {int(counts[counts > 1][0])} times{more}",
            "give every frame its own index",
        )


def no_usable_frames(path: Path, skipped: list[SkippedFrame], fix: str) -> SceneError:
    """The one error both commands give for a scene without a usable frame, counting reasons."""
    counts = Counter(s.reason for s in skipped).most_common()
    why = ", ".join(f"{n} {r}" for r, n in counts) or "the index lists no frames"
    if any(s.reason == OUTSIDE for s in skipped):
        fix += "; pass --allow-outside-paths if the files are meant to live elsewhere"
    if any(s.reason.startswith("no permission") for s in skipped):
        fix += f"; let the user running finder read the scene's files: chmod -R a+rX {shlex.quote(str(path))}"
    return SceneError(f"scene at {path} has no usable frames ({why})", fix)


def dropped_at_load(scene: Scene, path: Path | str) -> str | None:
    """One line counting the frames of ``scene`` dropped while loading it (the index checks, and
    the deep check of the frames ``load_scene`` read), by reason, as ``finder scene check`` counts
    them; None when none was dropped. ``finder find`` prints it as a warning."""
    dropped = [*scene.skipped, *(s for i, s in scene.unreadable.items() if scene.has_frame(i))]
    if not dropped:
        return None
    total = len(scene.frames) + len(scene.skipped)
    why = ", ".join(f"{n} {r}" for r, n in Counter(s.reason for s in dropped).most_common())
    line = f"{len(dropped)} of {total} frames dropped at load: {why}; run `finder scene check {shlex.quote(str(path))}`"
    line += " for each frame's problem"
    if any(s.reason == OUTSIDE for s in dropped):
        line += "; pass --allow-outside-paths if the files are meant to live elsewhere"
    return line


def validate_index(scene: Scene) -> Scene:
    """Cheap load-time checks: ``check_scene_index``, then frames failing ``frame_index_problem``
    move to ``scene.skipped`` (in place)."""
    check_scene_index(scene)
    bad = index_problems(scene)
    if bad:
        index = scene.table.indices
        scene.skipped.extend(SkippedFrame(int(index[r]), *bad[r]) for r in sorted(bad))
        scene.frames = scene.table.take(np.setdiff1d(np.arange(len(index)), list(bad)))
    return scene


# ---------------------------------------------------------------- deep check
PLAUSIBLE_DEPTH_M = (0.1, 20.0)  # median valid depth of an indoor RGB-D frame set
COMMON_DEPTH_SCALES = (1000.0, 5000.0, 6553.5, 4000.0, 1.0)  # mm, TUM, Replica, some RealSense, metres
_SAMPLES_PER_FRAME = 4096  # valid depth values kept per frame for the percentiles


@dataclass
class CheckReport:
    """What ``check_frames`` found. ``skipped`` holds both the frames skipped while loading and
    those failing the deep check; ``depth_percentiles`` are metres over the checked frames."""

    total: int
    checked: int
    skipped: list[SkippedFrame] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    depth_percentiles: dict[str, float] = field(default_factory=dict)
    color_sizes: dict[str, int] = field(default_factory=dict)
    depth_sizes: dict[str, int] = field(default_factory=dict)

    @property
    def usable(self) -> int:
        return self.total - len(self.skipped)

    @property
    def reason_counts(self) -> dict[str, int]:
        """Number of skipped frames per reason, most frequent first."""
        return dict(Counter(s.reason for s in self.skipped).most_common())

    @property
    def ok(self) -> bool:
        return self.usable > 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "total": self.total,
            "checked": self.checked,
            "usable": self.usable,
            "skipped": self.reason_counts,
            "skipped_frames": [{"index": s.index, "reason": s.reason, "detail": s.detail} for s in self.skipped],
            "warnings": list(self.warnings),
            "depth_percentiles": dict(self.depth_percentiles),
            "color_sizes": dict(self.color_sizes),
            "depth_sizes": dict(self.depth_sizes),
        }


@dataclass
class _FrameResult:
    problem: tuple[str, str] | None = None
    depth_values: np.ndarray | None = None
    color_size: str | None = None
    depth_size: str | None = None


def _size_problem(what: str, shape: tuple[int, ...], k: Intrinsics, path: Path) -> tuple[str, str] | None:
    h, w = shape[:2]
    if (w, h) != (k.width, k.height):
        return f"wrong {what} size", f"{path} is {w}x{h}, intrinsics say {k.width}x{k.height}"
    return None


ImageReader = Callable[[str, Frame], np.ndarray]  # ("color" | "depth" | "instance", frame) -> image


def _check_one(scene: Scene, f: Frame, read: ImageReader) -> _FrameResult:
    """Read one frame's images with ``read`` and check them against the intrinsics."""
    res = _FrameResult()
    try:
        rgb = read("color", f)
    except SceneError as e:
        res.problem = ("unreadable color file", e.message)
        return res
    res.color_size = f"{rgb.shape[1]}x{rgb.shape[0]}"
    try:
        depth = read("depth", f)
    except SceneError as e:
        res.problem = ("unreadable depth file", e.message)
        return res
    res.depth_size = f"{depth.shape[1]}x{depth.shape[0]}"
    valid = depth[depth > 0]
    res.problem = _size_problem("color", rgb.shape, scene.color_intrinsics, f.color_path) or _size_problem(
        "depth", depth.shape, scene.depth_intrinsics, f.depth_path
    )
    if res.problem:
        return res
    if valid.size == 0:
        res.problem = ("empty depth", f"{f.depth_path} has no pixel with a depth reading")
        return res
    step = max(1, valid.size // _SAMPLES_PER_FRAME)
    res.depth_values = valid[::step]
    if f.instance_path is not None:
        try:
            inst = read("instance", f)
        except SceneError as e:
            res.problem = ("unreadable instance file", e.message)
            return res
        res.problem = _size_problem("instance", inst.shape, scene.color_intrinsics, f.instance_path)
    return res


def frame_problem(scene: Scene, f: Frame, read: ImageReader) -> tuple[str, str] | None:
    """The deep per-frame check: (reason, detail) when frame ``f`` is unusable, else None."""
    return _check_one(scene, f, read).problem


def depth_scale_warning(median_m: float, depth_scale: float) -> str | None:
    """A warning when the median valid depth is implausible for indoor RGB-D, naming a common
    depth scale that would make it plausible."""
    lo, hi = PLAUSIBLE_DEPTH_M
    if lo <= median_m <= hi:
        return None
    raw = median_m * depth_scale
    fits = [s for s in COMMON_DEPTH_SCALES if lo <= raw / s <= hi]
    msg = (
        f"median valid depth is {median_m:.3g} m with depth_scale {depth_scale:g}, outside the plausible "
        f"{lo:g}-{hi:g} m: the depth scale is probably wrong"
    )
    if fits:
        best = min(fits, key=lambda s: abs(np.log(raw / s / 2.0)))  # indoor scenes sit around 2 m
        return msg + f"; depth_scale {best:g} would give {raw / best:.3g} m"
    return msg + "; no common scale (1000, 5000, 6553.5, 4000, 1) fits, check the depth images' units"


def _sample(frames: Sequence[Frame], sample: int | None) -> list[Frame]:
    if sample is None or sample >= len(frames):
        return list(frames)
    if sample <= 0:
        return []
    idx = np.unique(np.linspace(0, len(frames) - 1, sample).round().astype(int))
    return [frames[i] for i in idx]


def check_frames(
    scene: Scene, sample: int | None = None, *, drop: bool = False, workers: int | None = None
) -> CheckReport:
    """Deep check: read the images of every frame (or of ``sample`` evenly spaced frames).

    Flags missing/unreadable files, colour/depth/instance sizes that do not match the
    intrinsics, depth images without any valid pixel, plus the cheap pose/file checks of
    ``frame_index_problem`` (run on every frame). Warns when the median valid depth suggests
    a wrong depth scale. With ``drop=True`` failing frames move to ``scene.skipped``.
    """
    report = CheckReport(
        total=len(scene.frames) + len(scene.skipped),
        checked=0,
        skipped=list(scene.skipped),
        warnings=list(scene.warnings),
    )
    index = scene.table.indices
    bad = {int(index[r]): SkippedFrame(int(index[r]), *p) for r, p in sorted(index_problems(scene).items())}
    todo = [f for f in _sample(scene.frames, sample) if f.index not in bad]
    n_workers = workers or min(4, os.cpu_count() or 1)
    # Decoding releases the GIL in PIL, so threads overlap file reads and decodes; images bypass
    # the scene's cache, which a full pass would flush.
    with ThreadPoolExecutor(max_workers=n_workers) as pool:
        results = list(pool.map(lambda fr: _check_one(scene, fr, scene.read_image), todo))
    report.checked = len(todo)
    depth_values = []
    for f, res in zip(todo, results):
        if res.color_size:
            report.color_sizes[res.color_size] = report.color_sizes.get(res.color_size, 0) + 1
        if res.depth_size:
            report.depth_sizes[res.depth_size] = report.depth_sizes.get(res.depth_size, 0) + 1
        if res.problem:
            bad[f.index] = SkippedFrame(f.index, *res.problem)
        if res.depth_values is not None:
            depth_values.append(res.depth_values)
    report.skipped.extend(sorted(bad.values(), key=lambda s: s.index))
    if depth_values:
        d = np.concatenate(depth_values)
        report.depth_percentiles = {
            f"p{q}": round(float(v), 4) for q, v in zip((1, 5, 50, 95, 99), np.percentile(d, [1, 5, 50, 95, 99]))
        }
        w = depth_scale_warning(float(np.median(d)), scene.depth_scale)
        if w:
            report.warnings.append(w)
    if drop and bad:
        scene.skipped.extend(sorted(bad.values(), key=lambda s: s.index))
        scene.frames = scene.table.take(np.flatnonzero(~np.isin(index, list(bad))))
    return report
