"""Sightings: the searched views that show a candidate's place (issue 27).

A real detector misses an object in some views and reports another object under the target's
name in a few. Both show in one number, the *view agreement*: of the views the loop searched for
the target (any phrase) that show the candidate's place, the share that detected it
(``Candidate.n_views / Candidate.n_sightings``). An object the detector sees is detected in most
views that show it (recall about two in three under the ``realistic`` faults); a desk reported
as a table on a tenth of its views, or a false positive, is detected in few of the views that
show its place.

A searched view *shows* a candidate's place when at least ``SHARE`` of a sample of its 3D points
(``SAMPLE`` points, evenly strided) are in front of the camera, inside the image, within the
depth range, and agree with the view's measured depth (``finder.geometry.visible``: a point behind
the measured surface is occluded), and the visible points' projected box covers at least
``min_mask_pixels`` pixels (a detector drops smaller masks). The views that detected the
candidate always count. The test reads a coarse copy of each depth map (``COARSE_WIDTH``
columns, kept across episodes: a scene's depth maps are decoded once, not once per query); views
whose frustum holds too few of the points are skipped before any depth is read. All candidates
of a target are tested in one projection per view.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Iterable, Sequence

import numpy as np

from finder import geometry as geo
from finder.errors import FinderError
from finder.scene import Scene
from finder.scene.model import Intrinsics

SAMPLE = 32  # candidate points tested per view
SHARE = 0.25  # share of them that must be visible for the view to show the candidate's place
DEPTH_TOL = 0.08  # |z - d| / max(1, z) still counted as the measured surface
COARSE_WIDTH = 160  # columns of the depth maps the test reads (every n-th pixel of the depth map)
COARSE_FRAMES = 4096  # coarse depth maps kept across episodes (about 77 KB each at 160 x 120)


def _stride(K: Intrinsics) -> int:
    return max(1, K.width // COARSE_WIDTH)


def _coarse_intrinsics(K: Intrinsics) -> Intrinsics:
    s = _stride(K)
    return K.scaled(K.width // s, K.height // s) if s > 1 else K


_COARSE: OrderedDict[tuple, np.ndarray | None] = OrderedDict()
_COARSE_LOCK = threading.Lock()


def _coarse_depth(scene: Scene, frame: int) -> np.ndarray | None:
    """The frame's depth map at ``COARSE_WIDTH`` columns (every ``stride``-th pixel, the centre of
    each block), kept for ``COARSE_FRAMES`` frames across episodes; None: unreadable."""
    f = scene.frame(frame)
    key = (str(scene.root), scene.name, str(f.depth_path), frame)  # a live scene's root names it alone
    with _COARSE_LOCK:
        if key in _COARSE:
            _COARSE.move_to_end(key)
            return _COARSE[key]
    try:
        full = scene.depth(frame)
    except FinderError:
        small = None
    else:
        s = _stride(scene.depth_intrinsics)
        K = _coarse_intrinsics(scene.depth_intrinsics)
        small = np.ascontiguousarray(full[s // 2 :: s, s // 2 :: s][: K.height, : K.width]) if s > 1 else full
    with _COARSE_LOCK:
        _COARSE[key] = small
        while len(_COARSE) > COARSE_FRAMES:
            _COARSE.popitem(last=False)
    return small


def _sample(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return pts[:: max(1, len(pts) // SAMPLE)][:SAMPLE]


def _showing(
    scene: Scene, frame: int, pts: np.ndarray, owner: np.ndarray, which: np.ndarray, depth_max: float, min_pixels: int
) -> list[int]:
    """Of the candidates ``which`` (indices into the samples ``pts``, ``owner`` naming each point's
    candidate), those whose place searched view ``frame`` shows (module docstring)."""
    K = _coarse_intrinsics(scene.depth_intrinsics)
    pose = scene.frame(frame).pose
    uv, z = geo.project(pts, K, pose)
    near = (z > 0) & (z < depth_max) & geo.in_image(uv, K)
    n = np.bincount(owner, minlength=len(which)).astype(np.float64)
    share = np.bincount(owner, weights=near, minlength=len(which)) / np.maximum(n, 1)
    maybe = which & (share >= SHARE)
    if not maybe.any():
        return []
    depth = _coarse_depth(scene, frame)
    if depth is None:  # an unreadable frame shows nothing
        return []
    test = near & maybe[owner]
    seen = np.zeros(len(pts), dtype=bool)
    seen[test] = geo.visible(pts[test], K, pose, depth, tol=DEPTH_TOL)
    # colour-resolution pixels: the detector's masks are in colour resolution
    sx, sy = scene.color_intrinsics.width / K.width, scene.color_intrinsics.height / K.height
    out = []
    for c in np.flatnonzero(maybe):
        mine = seen & (owner == c)
        if mine.sum() < SHARE * n[c]:
            continue
        box = uv[mine]
        w = (box[:, 0].max() - box[:, 0].min() + 1) * sx
        h = (box[:, 1].max() - box[:, 1].min() + 1) * sy
        if w * h >= min_pixels:
            out.append(int(c))
    return out


def sightings_of(
    scene: Scene,
    points: Sequence[np.ndarray | None],
    searched: Iterable[int],
    detected: Sequence[Iterable[int]],
    depth_max: float,
    min_pixels: int,
) -> list[int]:
    """For each candidate (its ``points`` and the views that ``detected`` it), how many views show
    its place: the searched views that show it and those that detected it; 0 for a candidate
    without points (not measured). One projection per searched view for all candidates."""
    seen = [set(d) for d in detected]
    samples = [_sample(p) if p is not None and len(p) else np.zeros((0, 3)) for p in points]
    owner = np.repeat(np.arange(len(samples)), [len(x) for x in samples])
    if len(owner) == 0:
        return [0] * len(samples)
    pts = np.concatenate(samples)
    has = np.asarray([len(x) > 0 for x in samples])
    for fi in sorted(set(searched)):
        which = has & np.asarray([fi not in s for s in seen])
        if which.any() and scene.has_frame(fi):
            for c in _showing(scene, fi, pts, owner, which, depth_max, min_pixels):
                seen[c].add(fi)
    return [len(s) if h else 0 for s, h in zip(seen, has)]


def shows(scene: Scene, frame: int, sample: np.ndarray, depth_max: float, min_pixels: int) -> bool:
    """Whether searched view ``frame`` shows the place of the points ``sample`` (module docstring)."""
    owner = np.zeros(len(sample), dtype=np.int64)
    return bool(
        _showing(scene, frame, np.asarray(sample, dtype=np.float64), owner, np.ones(1, bool), depth_max, min_pixels)
    )


def sightings(
    scene: Scene,
    points: np.ndarray | None,
    searched: Iterable[int],
    detected: Iterable[int],
    depth_max: float,
    min_pixels: int,
) -> int:
    """``sightings_of`` for one candidate."""
    return sightings_of(scene, [points], searched, [detected], depth_max, min_pixels)[0]


def agreement(n_views: int, n_sightings: int) -> float | None:
    """The view agreement ``n_views / n_sightings``; None when not measured."""
    return min(1.0, n_views / n_sightings) if n_sightings > 0 else None
