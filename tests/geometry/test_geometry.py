"""Geometry: projection round trips, visibility, cloud cleanup, rooms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from finder import geometry as g
from finder.scene.model import Intrinsics, Room

K = Intrinsics(fx=300.0, fy=310.0, cx=79.5, cy=59.5, width=160, height=120)
COLOR_K = Intrinsics(fx=1170.19, fy=1170.19, cx=647.75, cy=483.75, width=1296, height=968)
DEPTH_K = Intrinsics(fx=577.87, fy=577.87, cx=319.5, cy=239.5, width=640, height=480)

coord = st.floats(-5, 5, allow_nan=False)


def _pose(eye, target):
    return g.camera_pose_look_at(eye, target)


@settings(max_examples=40, deadline=None)
@given(ex=coord, ey=coord, ez=st.floats(0.2, 3), tx=coord, ty=coord, tz=st.floats(0, 2), seed=st.integers(0, 2**31 - 1))
def test_backproject_project_round_trip(ex, ey, ez, tx, ty, tz, seed):
    if np.linalg.norm([ex - tx, ey - ty, ez - tz]) < 0.1:
        return  # eye and target must differ (straight-down views are included)
    pose = _pose([ex, ey, ez], [tx, ty, tz])
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.3, 7.0, size=(K.height, K.width)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.2] = 0.0  # holes
    pts, uv = g.backproject_pixels(depth, K, pose)
    assert len(pts) == np.count_nonzero(depth)
    uv2, z = g.project(pts, K, pose)
    np.testing.assert_allclose(uv2, uv, atol=1e-3)  # float32 ray math
    np.testing.assert_allclose(z, depth[uv[:, 1], uv[:, 0]], rtol=1e-5)
    assert g.visible(pts, K, pose, depth).all()


def test_pose_is_rotation_and_looks_at_target():
    pose = _pose([1, 2, 1.5], [3, 2, 1.5])
    R = pose[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(pose[:3, 2], [1, 0, 0])  # forward
    np.testing.assert_allclose(pose[:3, 1], [0, 0, -1])  # image down is world down
    uv, z = g.project(np.array([[3, 2, 1.5]]), K, pose)
    np.testing.assert_allclose(uv[0], [K.cx, K.cy])
    assert np.isclose(z[0], 2.0)
    # straight down is still well defined
    down = _pose([0, 0, 3], [0, 0, 0])
    np.testing.assert_allclose(down[:3, 2], [0, 0, -1])


def test_mask_stride_and_depth_max():
    pose = np.eye(4)
    depth = np.full((K.height, K.width), 2.0, np.float32)
    depth[:, :40] = 9.0
    mask = np.zeros_like(depth, bool)
    mask[10:20, 30:50] = True
    assert len(g.backproject(depth, K, pose, mask=mask)) == 200
    assert len(g.backproject(depth, K, pose, mask=mask, depth_max=8.0)) == 100
    pts, uv = g.backproject_pixels(depth, K, pose, stride=4)
    assert len(pts) == (K.height // 4) * (K.width // 4)
    assert (uv % 4 == 0).all()
    with pytest.raises(ValueError, match="resample_mask"):
        g.backproject(depth, K, pose, mask=np.ones((5, 5), bool))


def test_visibility_with_occluder():
    pose = _pose([0, 0, 1], [5, 0, 1])
    target = np.array([[4.0, 0.0, 1.0], [4.0, 0.5, 1.0]])
    # render a depth map: background 5 m, an occluder at 2 m covering the first target's ray
    depth = np.full((K.height, K.width), 5.0, np.float32)
    uv, _ = g.project(target, K, pose)
    u0, v0 = np.rint(uv[0]).astype(int)
    depth[v0 - 5 : v0 + 5, u0 - 5 : u0 + 5] = 2.0
    u1, v1 = np.rint(uv[1]).astype(int)
    depth[v1, u1] = 4.02  # the second target is itself the measured surface
    vis = g.visible(target, K, pose, depth)
    assert vis.tolist() == [False, True]
    assert g.visible(target, K, pose).all()  # no depth map: frustum test only
    behind = g.visible(np.array([[-4.0, 0, 1]]), K, pose)
    assert not behind[0]
    outside = g.visible(np.array([[4.0, 40.0, 1]]), K, pose)
    assert not outside[0]
    holes = np.zeros_like(depth)
    assert not g.visible(target, K, pose, holes).any()
    assert g.visible(target, K, pose, holes, missing_ok=True).all()


def test_resample_mask_colour_to_depth():
    mask = np.zeros((968, 1296), bool)
    mask[300:600, 400:900] = True  # a box in colour pixels
    out = g.resample_mask(mask, COLOR_K, DEPTH_K)
    assert out.shape == (480, 640)
    # box corners map through the rays: u_d = (u_c - cx_c) * fx_d / fx_c + cx_d
    s = DEPTH_K.fx / COLOR_K.fx
    rows, cols = np.nonzero(out)
    assert abs(cols.min() - ((400 - COLOR_K.cx) * s + DEPTH_K.cx)) <= 1
    assert abs(cols.max() - ((899 - COLOR_K.cx) * s + DEPTH_K.cx)) <= 1
    assert abs(rows.min() - ((300 - COLOR_K.cy) * s + DEPTH_K.cy)) <= 1
    # area scales with the squared focal ratio
    assert abs(out.sum() / mask.sum() - s * s) < 0.02
    back = g.resample_mask(out, DEPTH_K, COLOR_K)
    assert back.shape == (968, 1296)
    assert (back & mask).sum() / mask.sum() > 0.97
    assert g.resample_mask(mask, COLOR_K, COLOR_K).sum() == mask.sum()


def test_voxel_downsample_means():
    pts = np.array([[0.01, 0.01, 0.01], [0.03, 0.03, 0.03], [1.01, 0, 0]])
    out = g.voxel_downsample(pts, 0.1)
    assert len(out) == 2
    np.testing.assert_allclose(out[0], [0.02, 0.02, 0.02])
    rng = np.random.default_rng(0)
    cloud = rng.uniform(0, 1, (20000, 3))
    ds = g.voxel_downsample(cloud, 0.1)
    assert len(ds) == 1000
    assert len(g.voxel_keys(cloud, 0.1)) == 1000
    assert g.voxel_downsample(np.zeros((0, 3)), 0.1).shape == (0, 3)


def _blob(rng, center, n, r):
    return center + rng.normal(0, r, (n, 3))


def test_cluster_labels_two_blobs_and_noise():
    rng = np.random.default_rng(1)
    a = _blob(rng, [0, 0, 0], 300, 0.05)
    b = _blob(rng, [2, 0, 0], 150, 0.05)
    noise = rng.uniform(-10, 10, (20, 3)) + [0, 30, 0]
    pts = np.vstack([b, noise, a])
    labels = g.cluster_labels(pts, eps=0.08, min_points=10)
    assert set(labels[150:170]) == {-1}
    assert (labels[170:] == 0).mean() > 0.95  # larger blob is label 0
    assert (labels[:150] == 1).mean() > 0.9
    big = g.largest_cluster(pts, 0.08, 10)
    assert np.linalg.norm(big.mean(axis=0)) < 0.05
    assert len(g.largest_cluster(noise, 0.08, 10)) == 0


def test_cluster_chain_and_border():
    # a line of points 5 cm apart is one cluster at eps 6 cm; an isolated far point is noise
    line = np.stack([np.arange(30) * 0.05, np.zeros(30), np.zeros(30)], axis=1)
    pts = np.vstack([line, [[10, 0, 0]]])
    labels = g.cluster_labels(pts, eps=0.06, min_points=3)
    assert (labels[:30] == 0).all() and labels[30] == -1  # line ends are border points


def test_remove_outliers():
    rng = np.random.default_rng(2)
    cloud = _blob(rng, [0, 0, 0], 500, 0.1)
    far = np.array([[3.0, 0, 0], [0, -3.0, 0]])
    pts = np.vstack([cloud, far])
    kept = g.remove_outliers(pts, k=10, std_ratio=2.0)
    assert not any(np.all(np.isclose(kept, f), axis=1).any() for f in far)
    assert len(kept) > 480


def test_boxes():
    rng = np.random.default_rng(3)
    pts = rng.uniform([0, 0, 0], [1, 2, 3], (1000, 3))
    lo, hi = g.aabb(pts)
    assert np.all(lo >= 0) and np.all(hi <= [1, 2, 3]) and np.all(hi > [0.95, 1.95, 2.95])
    # a rotated 2 x 0.5 slab: the OBB recovers its size regardless of yaw
    th = 0.6
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    slab = rng.uniform([-1, -0.25, 0], [1, 0.25, 0.8], (4000, 3)) @ R.T + [5, 5, 0]
    c, axes, ext = g.obb(slab)
    np.testing.assert_allclose(np.sort(ext), [0.5, 0.8, 2.0], atol=0.03)
    np.testing.assert_allclose(c, [5, 5, 0.4], atol=0.03)
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(g.centroid(pts), pts.mean(0))
    assert g.box_distance([0, 0, 0], [1, 1, 1], [2, 0, 0], [3, 1, 1]) == pytest.approx(1.0)
    assert g.box_distance([0, 0, 0], [1, 1, 1], [0.5, 0.5, 0.5], [3, 1, 1]) == 0.0
    assert g.xy_overlap([0, 0, 0], [1, 1, 1], [0.5, 0, 0], [3, 1, 1]) == pytest.approx(0.5)


L_SHAPE = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], float)


def test_point_in_concave_polygon():
    xy = np.array([[0.5, 0.5], [3, 0.5], [0.5, 2.5], [3, 2.5], [2, 2], [-1, 0.5], [5, 0.5]])
    assert g.point_in_polygon(xy, L_SHAPE).tolist() == [True, True, True, False, False, False, False]
    # orientation does not matter
    assert g.point_in_polygon(xy, L_SHAPE[::-1]).tolist() == g.point_in_polygon(xy, L_SHAPE).tolist()
    # agreement with area: random points in the 4x3 box, inside fraction ~ 6/12
    rng = np.random.default_rng(4)
    pts = rng.uniform([0, 0], [4, 3], (20000, 2))
    assert abs(g.point_in_polygon(pts, L_SHAPE).mean() - 0.5) < 0.02


def test_point_segment_distance():
    a, b = g.polygon_edges(np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float))
    d = g.point_segment_distance(np.array([[1, 0.3], [3, 3]]), a, b)
    assert d.shape == (2, 4)
    assert d[0].min() == pytest.approx(0.3)
    assert d[1].min() == pytest.approx(np.sqrt(2))


def test_room_of_footprints_and_floors():
    rooms = [
        Room(name="hall", polygon=[tuple(p) for p in L_SHAPE], z_range=(0.0, 2.6)),
        Room(name="study", box=(1, 1, 4, 3), z_range=(0.0, 2.6)),
        Room(name="attic", floor=1, box=(0, 0, 4, 3), z_range=(2.8, 5.0)),
        Room(name="shed", box=(10, 10, 12, 12)),  # no z_range: any height
    ]
    pts = np.array([[0.5, 2.5, 1.0], [3, 2, 0.5], [3, 2, 3.5], [11, 11, 40], [20, 20, 0], [4.1, 2, 1.0]])
    assert g.room_of(pts, rooms) == ["hall", "study", "attic", "shed", None, None]
    assert g.room_of(pts, rooms, max_distance=0.2)[5] == "study"
    assert g.room_of(np.zeros((0, 3)), rooms) == []


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), stride=st.integers(1, 3))
def test_masked_round_trip(seed, stride):
    rng = np.random.default_rng(seed)
    pose = _pose(rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3) + [0, 0, 10])
    depth = rng.uniform(0.3, 7.0, size=(K.height, K.width)).astype(np.float32)
    mask = np.zeros(depth.shape, bool)
    r, c = rng.integers(0, 100, 2)
    mask[r : r + 15, c : c + 25] = True  # a small mask takes the sparse (gather) path
    pts, uv = g.backproject_pixels(depth, K, pose, mask=mask, stride=stride)
    assert mask[uv[:, 1], uv[:, 0]].all() and (uv % stride == 0).all()
    uv2, z = g.project(pts, K, pose)
    np.testing.assert_allclose(uv2, uv, atol=1e-3)
    np.testing.assert_allclose(z, depth[uv[:, 1], uv[:, 0]], rtol=1e-5)


def test_rect_segment_distance():
    a = np.array([[3, 0], [-1, 0.5], [0.5, 0.5], [2, 2]], float)
    b = np.array([[3, 1], [2, 0.5], [0.6, 0.6], [3, 3]], float)
    d = g.rect_segment_distance([0, 0], [1, 1], a, b)
    np.testing.assert_allclose(d, [2.0, 0.0, 0.0, np.sqrt(2)])
