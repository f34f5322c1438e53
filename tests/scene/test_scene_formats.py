"""Loaders for ScanNet, posed_images and Replica on tiny scenes written here in each layout."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from finder.errors import SceneError
from finder.scene import detect_format, load_scene
from finder.scene.formats._common import pose_from_values, quat_to_matrix
from support.scenes import matrix_text, upright_pose


def jpg(path: Path, w: int, h: int) -> None:
    Image.fromarray(np.full((h, w, 3), 120, np.uint8)).save(path)


def png16(path: Path, raw: np.ndarray | int, w: int = 8, h: int = 6) -> None:
    arr = np.full((h, w), raw, np.uint16) if np.isscalar(raw) else np.asarray(raw, np.uint16)
    Image.fromarray(arr).save(path)


K_COLOR = np.array([[14.0, 0, 7.5, 0], [0, 14.0, 5.5, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
K_DEPTH = np.array([[7.2, 0, 3.6, 0], [0, 7.1, 2.6, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def write_scannet(root: Path, n: int = 4) -> Path:
    """Colour 16x12, depth 8x6 (ScanNet's colour/depth resolution difference, scaled down)."""
    for sub in ("color", "depth", "pose", "intrinsic"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    for i in range(n):
        jpg(root / "color" / f"{i}.jpg", 16, 12)
        png16(root / "depth" / f"{i}.png", 1500)
        (root / "pose" / f"{i}.txt").write_text(matrix_text(upright_pose(0.3 * i, (i, 0, 1.5))))
    (root / "intrinsic" / "intrinsic_color.txt").write_text(matrix_text(K_COLOR))
    (root / "intrinsic" / "intrinsic_depth.txt").write_text(matrix_text(K_DEPTH))
    return root


def test_scannet_loads_two_resolutions_and_millimetres(tmp_path):
    root = write_scannet(tmp_path / "scene0000_00")
    assert detect_format(root) == "scannet"
    s = load_scene(root)
    assert s.source_format == "scannet" and len(s) == 4
    assert (s.color_intrinsics.width, s.color_intrinsics.height, s.color_intrinsics.fx) == (16, 12, 14.0)
    assert (s.depth_intrinsics.width, s.depth_intrinsics.height, s.depth_intrinsics.fy) == (8, 6, 7.1)
    assert s.depth(2).shape == (6, 8) and s.depth(2)[0, 0] == pytest.approx(1.5)
    assert s.color(2).shape == (12, 16, 3)
    np.testing.assert_allclose(s.frame(3).pose, upright_pose(0.9, (3, 0, 1.5)), atol=1e-6)
    assert s.metadata["up_axis"] == "+z"


def test_scannet_numeric_order_and_bad_poses_flagged(tmp_path):
    root = write_scannet(tmp_path / "s", n=12)
    (root / "pose" / "2.txt").write_text("-inf -inf -inf -inf\n" * 4)  # ScanNet's lost-tracking pose
    (root / "pose" / "3.txt").unlink()
    (root / "pose" / "4.txt").write_text("1 2 3 4 5\n")
    s = load_scene(root)
    assert s.frame_indices == [0, 1, 5, 6, 7, 8, 9, 10, 11]  # 10 after 9, not after 1
    reasons = {k.index: k.reason for k in s.skipped}
    assert reasons == {2: "non-finite pose", 3: "missing pose file", 4: "bad pose file"}
    assert "5 numbers" in next(k.detail for k in s.skipped if k.index == 4)


def test_scannet_accepts_seven_value_pose(tmp_path):
    root = write_scannet(tmp_path / "s", n=2)
    (root / "pose" / "1.txt").write_text("1 2 3 0 0 0.7071068 0.7071068\n")  # tx ty tz qx qy qz qw
    P = load_scene(root).frame(1).pose
    np.testing.assert_allclose(P[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-6)
    np.testing.assert_allclose(P[:3, 3], [1, 2, 3])


def test_scannet_missing_intrinsics_message(tmp_path):
    root = write_scannet(tmp_path / "s", n=1)
    (root / "intrinsic" / "intrinsic_color.txt").unlink()
    s = load_scene(root)  # colour K derived from the depth one, with a warning
    assert s.color_intrinsics.fx == pytest.approx(7.2 * 2) and any("intrinsic_color.txt" in w for w in s.warnings)
    kd = root / "intrinsic" / "intrinsic_depth.txt"
    kd.write_text(matrix_text(np.diag([0.0, 7.0, 1.0, 1.0])))
    with pytest.raises(SceneError, match=r"intrinsic_depth.txt: invalid intrinsics, fx"):
        load_scene(root)
    kd.write_text("1 2 3\n")
    with pytest.raises(SceneError, match="intrinsic_depth.txt has 3 numbers"):
        load_scene(root)
    kd.unlink()
    with pytest.raises(SceneError, match="intrinsic_color.txt and intrinsic_depth.txt"):
        load_scene(root)


def test_scannet_corrupt_first_header_uses_the_next_one(tmp_path):
    root = write_scannet(tmp_path / "s", n=2)
    (root / "color" / "0.jpg").write_bytes(b"not a jpeg")
    s = load_scene(root)  # the size comes from 1.jpg; frame 0 fails the deep check when read
    assert (s.color_intrinsics.width, s.color_intrinsics.height) == (16, 12)
    assert s.unreadable[0].reason == "unreadable color file"
    for i in range(2):
        (root / "color" / f"{i}.jpg").write_bytes(b"not a jpeg")
    with pytest.raises(SceneError, match="no usable frames"):  # no header reads: 1296x968 assumed
        load_scene(root)
    s = load_scene(root, validate=False)
    assert (s.color_intrinsics.width, s.color_intrinsics.height) == (1296, 968)
    assert any("1.jpg" not in w and "0.jpg" in w and "1296x968" in w for w in s.warnings)


def write_posed_images(scene: Path, n: int = 3) -> Path:
    scene.mkdir(parents=True)
    for i in range(n):
        jpg(scene / f"{i:05d}.jpg", 16, 12)
        png16(scene / f"{i:05d}.png", 2000)
        (scene / f"{i:05d}.txt").write_text(matrix_text(upright_pose(0.1 * i)))
    (scene / "intrinsic.txt").write_text(matrix_text(K_COLOR))  # COLOUR intrinsics only
    return scene


def test_posed_images_scales_colour_intrinsics_to_depth(tmp_path):
    scene = write_posed_images(tmp_path / "posed_images" / "scene0001_00")
    for path in (scene, scene.parent):  # the scene folder or its parent holding one scene
        assert detect_format(path) == "posed_images"
        s = load_scene(path)
        assert s.name == "scene0001_00" and s.frame_indices == [0, 1, 2]
        assert (s.color_intrinsics.width, s.color_intrinsics.fx, s.color_intrinsics.cx) == (16, 14.0, 7.5)
        d = s.depth_intrinsics
        assert (d.width, d.height) == (8, 6)
        assert (d.fx, d.fy, d.cx, d.cy) == pytest.approx((7.0, 7.0, 3.5, 2.5))  # pixel-centre scaling
        assert s.depth(1)[3, 3] == pytest.approx(2.0)
        assert s.frame(2).depth_path.name == "00002.png"


def test_posed_images_parent_with_two_scenes_names_them(tmp_path):
    write_posed_images(tmp_path / "pi" / "sceneA")
    write_posed_images(tmp_path / "pi" / "sceneB")
    with pytest.raises(SceneError, match="holds 2 scenes: sceneA, sceneB") as e:
        load_scene(tmp_path / "pi")
    assert "pass one scene folder" in e.value.fix


def write_replica(root: Path, n: int = 3, size=(1200, 680), raw: int = 13107) -> Path:
    (root / "results").mkdir(parents=True)
    rows = []
    for i in range(n):
        jpg(root / "results" / f"frame{i:06d}.jpg", *size)
        png16(root / "results" / f"depth{i:06d}.png", raw, *size)
        P = np.eye(4)  # camera y (down) along world +y: a y-down world, as Replica's often is
        P[:3, 3] = [0.5 * i, 0, 0]
        rows.append(" ".join(f"{v:.6e}" for v in P.reshape(-1)))
    (root / "traj.txt").write_text("\n".join(rows) + "\n")
    return root


def test_replica_default_camera_and_scale(tmp_path):
    root = write_replica(tmp_path / "Replica" / "room0")
    assert detect_format(root) == "replica"
    s = load_scene(root)
    k = s.color_intrinsics
    assert (k.width, k.height, k.fx, k.fy, k.cx, k.cy) == (1200, 680, 600.0, 600.0, 599.5, 339.5)
    assert s.depth_intrinsics == k and s.depth_scale == 6553.5
    assert s.depth(1)[10, 10] == pytest.approx(2.0, abs=1e-4)  # 13107 / 6553.5
    np.testing.assert_allclose(s.frame(2).position, [1.0, 0, 0])
    assert s.metadata["up_axis"] == "-y" and any("-y" in w for w in s.warnings)


def test_replica_cam_params_override_and_bad_row(tmp_path):
    root = write_replica(tmp_path / "Replica" / "office0", n=3, size=(8, 6), raw=1000)
    cam = {"camera": {"w": 8, "h": 6, "fx": 4.0, "fy": 4.5, "cx": 3.5, "cy": 2.5, "scale": 500.0}}
    (root.parent / "cam_params.json").write_text(json.dumps(cam))  # NICE-SLAM keeps it beside the scenes
    with open(root / "traj.txt", "a") as fh:
        fh.write("1 2 3\n")
    s = load_scene(root)
    assert (s.color_intrinsics.fx, s.color_intrinsics.fy, s.depth_scale) == (4.0, 4.5, 500.0)
    assert s.depth(0)[0, 0] == pytest.approx(2.0)
    assert [(k.index, k.reason) for k in s.skipped] == [(3, "bad pose row")]
    assert "line 4" in s.skipped[0].detail
    # Finder's own file in the scene folder wins
    (root / "finder_intrinsics.json").write_text(json.dumps({"fx": 5.0, "width": 8, "height": 6, "depth_scale": 1000}))
    s = load_scene(root)  # keys not given (fy, cx, cy) keep the NICE-SLAM defaults
    assert (s.color_intrinsics.fx, s.color_intrinsics.fy, s.depth_scale) == (5.0, 600.0, 1000.0)
    (root / "finder_intrinsics.json").write_text(json.dumps({"focal": 5.0}))
    with pytest.raises(SceneError, match="unknown keys"):
        load_scene(root)
    (root / "finder_intrinsics.json").write_text("{broken")
    with pytest.raises(SceneError, match="finder_intrinsics.json"):
        load_scene(root)


def test_replica_resized_images_scale_intrinsics_with_warning(tmp_path):
    s = load_scene(write_replica(tmp_path / "r", n=1, size=(600, 340)))
    assert (s.color_intrinsics.width, s.color_intrinsics.fx) == (600, 300.0)
    assert any("600x340" in w for w in s.warnings)


def test_detection_of_unknown_and_missing_folders(tmp_path):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("hello")
    with pytest.raises(SceneError, match="no known scene layout") as e:
        detect_format(tmp_path / "junk")
    assert "scannet" in e.value.fix and "tum" in e.value.fix
    with pytest.raises(SceneError, match="does not exist"):
        load_scene(tmp_path / "nope")


def test_pose_value_forms():
    R = quat_to_matrix(np.array([0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]))
    np.testing.assert_allclose(R, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix(np.array([0, 0, 2.0, 0])), np.diag([-1, -1, 1]), atol=1e-12)
    M = upright_pose(0.4, (1, 2, 3))
    np.testing.assert_allclose(pose_from_values(M.reshape(-1), "x"), M)
    np.testing.assert_allclose(pose_from_values(M[:3].reshape(-1), "x"), M)
    np.testing.assert_allclose(pose_from_values([9.0, 1, 2, 3, 0, 0, 0, 1], "x")[:3, 3], [1, 2, 3])  # TUM line
    assert np.isnan(pose_from_values([0, 0, 0, 0, 0, 0, 0], "x")).any()  # zero quaternion: flagged later
    with pytest.raises(SceneError, match="f.txt: pose has 5 numbers"):
        pose_from_values([1, 2, 3, 4, 5], "f.txt")
