"""The fast paths of candidate formation give exactly the results of the plain computations.

Windowed backprojection and resampling against the full-size versions, the dense-grid voxel
index against the sorted one, DBSCAN against a brute-force definition, and the vectorised
graph components against scipy's.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from finder import geometry as g
from finder.scene.model import Intrinsics

DEPTH_K = Intrinsics(fx=577.87, fy=577.87, cx=319.5, cy=239.5, width=640, height=480)
COLOR_K = Intrinsics(fx=1170.19, fy=1170.19, cx=647.75, cy=483.75, width=1296, height=968)


def _random_window_mask(rng, shape):
    """A full-size mask that is random inside a random box and False outside."""
    h, w = shape
    y0, x0 = int(rng.integers(0, h)), int(rng.integers(0, w))
    y1, x1 = int(rng.integers(y0 + 1, h + 1)), int(rng.integers(x0 + 1, w + 1))
    m = np.zeros(shape, bool)
    m[y0:y1, x0:x1] = rng.random((y1 - y0, x1 - x0)) < rng.uniform(0.2, 1.0)
    return m


def _window(mask):
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return mask[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1], int(rows[0]), int(cols[0])


def _random_depth_view(seed):
    """(depth with holes and nan, pose, a random window mask) of a seed."""
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.3, 9.0, (480, 640)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.1] = 0.0
    depth[rng.random(depth.shape) < 0.01] = np.nan
    pose = g.camera_pose_look_at(rng.uniform(-2, 2, 3), rng.uniform(3, 6, 3))
    return depth, pose, _random_window_mask(rng, depth.shape)


@pytest.mark.parametrize("seed", range(6))
def test_backproject_window_is_the_full_masked_backprojection_to_the_bit(seed):
    depth, pose, mask = _random_depth_view(seed)
    crop, top, left = _window(mask)
    for depth_max in (None, 8.0, 2.0):
        full = g.backproject(depth, DEPTH_K, pose, mask=mask, depth_max=depth_max)
        win = g.backproject_window(depth, DEPTH_K, pose, crop, top, left, depth_max=depth_max)
        assert full.shape == win.shape and np.array_equal(full, win)
    with pytest.raises(ValueError, match="leaves"):
        g.backproject_window(depth, DEPTH_K, pose, np.ones((10, 10), bool), 475, 0)


@pytest.mark.parametrize("seed", range(6))
def test_backproject_columns_and_voxel_columns_are_the_window_recipe_to_the_bit(seed):
    depth, pose, mask = _random_depth_view(seed)
    crop, top, left = _window(mask)
    ys, xs = np.nonzero(crop)
    for depth_max in (None, 8.0, 2.0):
        win = g.backproject_window(depth, DEPTH_K, pose, crop, top, left, depth_max=depth_max)
        cols = g.backproject_columns(depth, DEPTH_K, pose, ys + top, xs + left, depth_max=depth_max)
        assert all(c.dtype == np.float64 and np.array_equal(c, win[:, k]) for k, c in enumerate(cols))
        for voxel in (0.025, 0.3):  # the dense-grid and the sorted voxel index
            assert np.array_equal(g.voxel_downsample_columns(cols, voxel), g.voxel_downsample(win, voxel))
    none = g.backproject_columns(depth, DEPTH_K, pose, ys[:0], xs[:0])
    assert all(len(c) == 0 for c in none) and g.voxel_downsample_columns(none, 0.025).shape == (0, 3)
    with pytest.raises(ValueError, match="intrinsics expect"):
        g.backproject_columns(depth[:10], DEPTH_K, pose, ys, xs)


@pytest.mark.parametrize("seed", range(6))
def test_resample_window_is_the_full_resample(seed):
    rng = np.random.default_rng(seed)
    mask = _random_window_mask(rng, (COLOR_K.height, COLOR_K.width))
    crop, top, left = _window(mask)
    full = g.resample_mask(mask, COLOR_K, DEPTH_K)
    win, r0, c0 = g.resample_window(crop, top, left, COLOR_K, DEPTH_K)
    placed = np.zeros_like(full)
    placed[r0 : r0 + win.shape[0], c0 : c0 + win.shape[1]] = win
    assert np.array_equal(placed, full)
    # a box no destination ray hits (between two sampled columns) gives an empty window
    tiny = np.zeros((COLOR_K.height, COLOR_K.width), bool)
    vs, us = g.resample_maps(COLOR_K, DEPTH_K)
    gap = int(us[100]) + 1  # a source column that no depth column samples
    assert gap not in set(us.tolist())
    tiny[500, gap] = True
    win, _, _ = g.resample_window(tiny[500:501, gap : gap + 1], 500, gap, COLOR_K, DEPTH_K)
    assert win.size == 0 and not g.resample_mask(tiny, COLOR_K, DEPTH_K).any()


def test_voxel_downsample_dense_grid_and_sorted_paths_agree():
    rng = np.random.default_rng(3)
    blob = rng.normal([1.0, 2.0, 0.5], 0.2, (4000, 3))  # a compact cloud: the dense-grid path
    far = np.array([[900.0, 0.0, 0.0]])  # stretches the box: the sorted path
    a = g.voxel_downsample(blob, 0.025)
    b = g.voxel_downsample(np.concatenate([blob, far]), 0.025)
    assert np.array_equal(b[:-1], a) and np.array_equal(b[-1], far[0])
    # against the definition: one point per occupied voxel, the mean of its points
    keys = np.floor(blob / 0.025).astype(np.int64)
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    ref = np.stack([blob[inv.ravel() == k].mean(axis=0) for k in range(len(uniq))])
    assert np.allclose(a, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_voxel_cells_of_the_dense_grid_and_of_sorted_codes_are_the_same(seed):
    """Both ways of numbering a cloud's voxels give every point the same voxel number, in the
    voxels' lexicographic order, and the same counts (so ``voxel_downsample`` gives the same bits)."""
    from finder.pointcloud import _voxel_cells

    rng = np.random.default_rng(seed)
    for n, spread in ((1, 0.1), (50, 0.02), (3000, 0.3), (2000, 3.0)):
        pts = rng.normal(rng.uniform(-5, 5, 3), spread, (n, 3))
        cols = [pts[:, k] for k in range(3)]
        (a, na), (b, nb) = _voxel_cells(cols, 0.025, dense=True), _voxel_cells(cols, 0.025, dense=False)
        assert np.array_equal(a, b) and np.array_equal(na, nb) and na.sum() == n
        keys = np.floor(pts / 0.025).astype(np.int64)
        order = np.lexsort(keys.T[::-1])  # points by voxel, x first
        assert np.all(np.diff(a[order]) >= 0)


def _dbscan_reference(points, eps, min_points):
    """DBSCAN by its definition on a full distance matrix, numbered as ``cluster_labels`` documents."""
    n = len(points)
    near = np.linalg.norm(points[:, None] - points[None], axis=-1) <= eps
    core = near.sum(axis=1) >= min_points
    comp = np.full(n, -1)
    for s in np.flatnonzero(core):
        if comp[s] >= 0:
            continue
        stack, comp[s] = [s], s
        while stack:
            p = stack.pop()
            for q in np.flatnonzero(near[p] & core & (comp < 0)):
                comp[q] = s
                stack.append(q)
    raw = comp.copy()
    for p in np.flatnonzero(~core):
        cores = np.flatnonzero(near[p] & core)
        if len(cores):
            raw[p] = comp[cores[0]]
    ids = sorted({int(r) for r in raw if r >= 0}, key=lambda r: (-(raw == r).sum(), np.flatnonzero(raw == r)[0]))
    return np.array([ids.index(r) if r >= 0 else -1 for r in raw])


@pytest.mark.parametrize("seed", range(8))
def test_cluster_labels_match_the_dbscan_definition(seed):
    rng = np.random.default_rng(seed)
    parts = [
        rng.normal(rng.uniform(-1, 1, 3), rng.uniform(0.02, 0.15), (int(rng.integers(5, 120)), 3)) for _ in range(4)
    ]
    points = np.concatenate([*parts, rng.uniform(-1.5, 1.5, (30, 3))])
    for eps, min_points in ((0.08, 10), (0.15, 4), (0.05, 1), (0.3, 40)):
        assert np.array_equal(g.cluster_labels(points, eps, min_points), _dbscan_reference(points, eps, min_points))


def _surfaces(rng, n_sheets=2):
    """Voxelised sheets (as lifted masks are: one point per 2.5 cm voxel, most of them core) with a
    sparse fringe of border and noise points."""
    sheets = []
    for _ in range(n_sheets):
        u, v = rng.uniform(0, rng.uniform(0.1, 0.4), (2, 400))
        normal_tilt = rng.normal(0, 0.2, 2)
        sheets.append(np.stack([u, v, normal_tilt[0] * u + normal_tilt[1] * v], axis=1) + rng.uniform(-0.3, 0.3, 3))
    fringe = sheets[0][:30] + rng.normal(0, 0.06, (30, 3))
    return g.voxel_downsample(np.concatenate([*sheets, fringe]), 0.025)


@pytest.mark.parametrize("seed", range(6))
def test_cluster_labels_of_voxelised_surfaces_match_the_dbscan_definition(seed):
    rng = np.random.default_rng(seed)
    points = _surfaces(rng, n_sheets=1 + seed % 3)
    for eps, min_points in ((0.08, 10), (0.06, 6), (0.2, 3)):
        assert np.array_equal(g.cluster_labels(points, eps, min_points), _dbscan_reference(points, eps, min_points))
    sheet = points[g.cluster_labels(points, 0.2, 3) == 0]  # one dense sheet: every point is core
    assert np.array_equal(g.cluster_labels(sheet, 0.2, 3), np.zeros(len(sheet), np.int64))


@pytest.mark.parametrize("seed", range(5))
def test_graph_components_partition_like_scipy(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    m = int(rng.integers(0, 2 * n))
    i, j = rng.integers(0, n, m), rng.integers(0, n, m)
    comp = g.graph_components(n, i, j)
    _, ref = connected_components(coo_matrix((np.ones(m), (i, j)), shape=(n, n)), directed=False)
    # same partition, each component named by its smallest member
    assert len(set(zip(comp.tolist(), ref.tolist()))) == len(set(ref.tolist())) == len(set(comp.tolist()))
    for c in set(comp.tolist()):
        assert c == np.flatnonzero(comp == c).min()
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    strict = lo < hi  # ordered edges (i < j), as query_pairs gives them; self-loops join nothing
    assert np.array_equal(g.graph_components(n, lo[strict], hi[strict], ordered=True), comp)
