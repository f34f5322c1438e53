"""Batched view tests (finder.scene.views) answer what projecting into one frame at a time does."""

import numpy as np
import pytest

from finder.geometry import camera_pose_look_at, project
from finder.scene.model import Intrinsics
from finder.scene.views import CHUNK, frames_viewing, looking_at
from support.scenes import fake_scene


def _random_scene(seed: int, n: int):
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        eye = rng.uniform([-4, -4, 0.5], [4, 4, 2.0])
        poses.append(camera_pose_look_at(eye, eye + rng.normal(size=3) + [0, 0, -0.3], (0.0, 0.0, 1.0)))
    K = Intrinsics.from_fov(int(rng.integers(16, 80)), int(rng.integers(12, 60)), float(rng.uniform(50, 100)))
    return fake_scene(poses, K), rng


def _looks_at_one_by_one(scene, frames, centers, radii, max_range):
    """The router's test before it was batched: ``project`` into each frame in turn."""
    out = set()
    K = scene.color_intrinsics
    for fi in frames:
        uv, z = project(centers, K, scene.frame(fi).pose)
        with np.errstate(invalid="ignore", divide="ignore"):
            margin = np.minimum(K.fx * radii / np.maximum(z, 1e-6), K.width / 2)
            ok = (
                (z > 0)
                & (z <= max_range + radii)
                & (uv[:, 0] >= -margin)
                & (uv[:, 0] < K.width + margin)
                & (uv[:, 1] >= -margin)
                & (uv[:, 1] < K.height + margin)
            )
        if ok.any():
            out.add(fi)
    return out


def _local_frames_one_by_one(scene, points, radius, budget, exclude=None, max_range=6.0):
    """``finder.stages.local_frames`` as it was before it was batched: one frame at a time."""

    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if budget <= 0 or len(pts) == 0:
        return []
    skip = set(exclude or ())
    K = scene.color_intrinsics
    per_point: list[list[tuple[float, int]]] = [[] for _ in pts]
    for f in scene.frames:
        if f.index in skip:
            continue
        uv, z = project(pts, K, f.pose)
        with np.errstate(invalid="ignore", divide="ignore"):
            margin = np.minimum(K.fx * radius / np.maximum(z, 1e-6), K.width / 2)
            ok = (
                (z > 0)
                & (z <= max_range)
                & (uv[:, 0] >= -margin)
                & (uv[:, 0] < K.width + margin)
                & (uv[:, 1] >= -margin)
                & (uv[:, 1] < K.height + margin)
            )
        dist = np.linalg.norm(pts - f.position, axis=1)
        for p in np.flatnonzero(ok).tolist():
            per_point[p].append((float(dist[p]), f.index))
    for lst in per_point:
        lst.sort()
    out: list[int] = []
    taken: set[int] = set()
    cursors = [0] * len(pts)
    while len(out) < budget and any(c < len(lst) for c, lst in zip(cursors, per_point)):
        for p, lst in enumerate(per_point):
            while cursors[p] < len(lst) and lst[cursors[p]][1] in taken:
                cursors[p] += 1
            if cursors[p] < len(lst) and len(out) < budget:
                fi = lst[cursors[p]][1]
                out.append(fi)
                taken.add(fi)
    return sorted(out)


@pytest.mark.parametrize("seed", range(6))
def test_frames_viewing_is_local_frames(seed):
    from finder.stages import local_frames  # now the batched one: both must answer as before

    scene, rng = _random_scene(seed, 300)
    for n_pts in (1, 2, 5):
        pts = rng.uniform([-4, -4, 0], [4, 4, 1.5], size=(n_pts, 3))
        radius = float(rng.uniform(0.1, 2.5))
        exclude = set(rng.choice(300, size=int(rng.integers(0, 150)), replace=False).tolist())
        for budget in (0, 1, 7, 40, 300):
            want = _local_frames_one_by_one(scene, pts, radius, budget, exclude=exclude, max_range=4.0)
            assert frames_viewing(scene, pts, radius, budget, exclude=exclude, max_range=4.0) == want
            assert local_frames(scene, pts, radius, budget, exclude=exclude, max_range=4.0) == want
        keep = set(range(300)) - exclude
        assert frames_viewing(scene, pts, radius, 50, only=keep) == _local_frames_one_by_one(
            scene, pts, radius, 50, exclude
        )


@pytest.mark.parametrize("seed", range(4))
def test_looking_at_is_the_per_frame_test(seed):
    scene, rng = _random_scene(100 + seed, 250)
    rows = np.arange(250)
    for n_pts in (0, 1, 3, 8):
        centers = rng.uniform([-4, -4, 0], [4, 4, 1.5], size=(n_pts, 3))
        radii = rng.uniform(0.0, 1.5, size=n_pts)
        got = looking_at(scene, rows, centers, radii, 3.0)
        assert set(np.flatnonzero(got).tolist()) == _looks_at_one_by_one(scene, range(250), centers, radii, 3.0)


def test_batches_do_not_change_the_answer(monkeypatch):
    scene, rng = _random_scene(7, 97)
    centers, radii = rng.uniform(-3, 3, size=(4, 3)), np.full(4, 0.5)
    whole = looking_at(scene, np.arange(97), centers, radii, 5.0)
    monkeypatch.setattr("finder.scene.views.CHUNK", 10)
    assert CHUNK > 97 and np.array_equal(looking_at(scene, np.arange(97), centers, radii, 5.0), whole)
