"""TUM RGB-D loader: timestamp association, pose interpolation, quaternions, camera choice."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from finder.errors import SceneError
from finder.scene import detect_format, load_scene
from finder.scene.formats.tum import associate, camera_for

AXIS = np.array([1.0, 2.0, 2.0]) / 3.0


def gt_pose(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Ground truth used by the fixture: rotation angle and translation linear in time."""
    return AXIS * 2.0 * (t - 1.0), np.array([t, 2 * t, 0.5])


def write_tum(root: Path, rgb_t, depth_t, gt_t, size=(640, 480)) -> Path:
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    w, h = size
    rgb_lines, depth_lines = ["# color images", "# timestamp filename"], ["# depth maps"]
    for t in rgb_t:
        Image.fromarray(np.full((h, w, 3), 90, np.uint8)).save(root / "rgb" / f"{t:.6f}.png")
        rgb_lines.append(f"{t:.6f} rgb/{t:.6f}.png")
    for t in depth_t:
        Image.fromarray(np.full((h, w), 10000, np.uint16)).save(root / "depth" / f"{t:.6f}.png")
        depth_lines.append(f"{t:.6f} depth/{t:.6f}.png")
    gt_lines = ["# ground truth trajectory", "# timestamp tx ty tz qx qy qz qw"]
    for t in gt_t:
        rotvec, p = gt_pose(t)
        angle = np.linalg.norm(rotvec)
        q = np.r_[AXIS * np.sin(angle / 2), np.cos(angle / 2)]  # qx qy qz qw, written by hand
        gt_lines.append(f"{t:.6f} " + " ".join(f"{v:.9f}" for v in np.r_[p, q]))
    (root / "rgb.txt").write_text("\n".join(rgb_lines) + "\n")
    (root / "depth.txt").write_text("\n".join(depth_lines) + "\n")
    (root / "groundtruth.txt").write_text("\n".join(gt_lines) + "\n")
    return root


RGB_T = [1.000, 1.033, 1.066, 1.100, 1.400, 1.500, 1.700]
# 0.995 is nearer to rgb 1.000 than 1.010 is; nothing is within 0.02 s of 1.066 once 1.045 is taken.
DEPTH_T = [0.995, 1.010, 1.045, 1.105, 1.405, 1.505, 1.705]
# 100 Hz groundtruth with a dropout between 1.30 and 1.45 s and nothing after 1.60 s.
GT_T = list(np.round(np.arange(0.99, 1.305, 0.01), 3)) + list(np.round(np.arange(1.45, 1.605, 0.01), 3))


@pytest.fixture
def tum_root(tmp_path):
    return write_tum(tmp_path / "rgbd_dataset_freiburg3_long_office", RGB_T, DEPTH_T, GT_T)


def test_tum_association_and_skips(tum_root):
    assert detect_format(tum_root) == "tum"
    s = load_scene(tum_root)
    assert s.frame_indices == [0, 1, 3, 5]
    assert [f.timestamp for f in s.frames] == pytest.approx([1.0, 1.033, 1.1, 1.5])
    assert s.frame(0).depth_path.name == "0.995000.png"  # greedy nearest, not first found
    assert s.frame(1).depth_path.name == "1.045000.png"
    assert {k.index: k.reason for k in s.skipped} == {
        2: "no depth partner",
        4: "groundtruth gap",
        6: "outside groundtruth span",
    }


def test_tum_pose_interpolation_matches_known_motion(tum_root):
    s = load_scene(tum_root)
    for idx in (1, 5):  # 1.033 lies between samples: slerp + lerp must reproduce the motion
        f = s.frame(idx)
        rotvec, p = gt_pose(f.timestamp)
        np.testing.assert_allclose(f.pose[:3, :3], Rotation.from_rotvec(rotvec).as_matrix(), atol=1e-6)
        np.testing.assert_allclose(f.pose[:3, 3], p, atol=1e-6)
        np.testing.assert_allclose(f.pose[3], [0, 0, 0, 1])


def test_tum_camera_depth_scale_and_metadata(tum_root):
    s = load_scene(tum_root)
    k = s.color_intrinsics
    assert (k.fx, k.fy, k.cx, k.cy, k.width, k.height) == (535.4, 539.2, 320.1, 247.6, 640, 480)
    assert s.depth_intrinsics == k and s.depth_scale == 5000.0
    assert s.depth(0)[100, 100] == pytest.approx(2.0)
    assert s.metadata["camera"] == "freiburg3"
    assert camera_for("rgbd_dataset_freiburg2_desk") == "freiburg2"
    assert camera_for("fr1_room") == "freiburg1"
    assert camera_for("my_recording") == "freiburg1"


def test_tum_rotation_about_z_from_quaternion(tmp_path):
    root = tmp_path / "seq"
    write_tum(root, [1.0], [1.0], [0.99, 1.01], size=(8, 6))
    q = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]  # 90 degrees about z
    (root / "groundtruth.txt").write_text("".join(f"{t} 1 2 3 {' '.join(map(str, q))}\n" for t in (0.99, 1.01)))
    s = load_scene(root)
    np.testing.assert_allclose(s.frame(0).pose[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-9)
    np.testing.assert_allclose(s.frame(0).pose[:3, 3], [1, 2, 3])
    assert s.color_intrinsics.width == 8 and s.color_intrinsics.fx == pytest.approx(517.3 * 8 / 640)


def test_associate_is_one_to_one_and_bounded():
    a = np.array([0.0, 0.01, 0.5])
    b = np.array([0.012, 0.3])
    assert associate(a, b) == {1: 0}  # 0.01 is nearer to 0.012 than 0.0 is; 0.5 has nobody


def test_tum_bad_inputs_name_the_file(tum_root):
    gt = tum_root / "groundtruth.txt"
    text = gt.read_text()
    gt.write_text(text + "2.0 1 2 3\n")
    with pytest.raises(SceneError, match=r"groundtruth.txt line \d+ has 4 values, expected 8"):
        load_scene(tum_root)
    gt.write_text(text + "2.0 1 2 3 0 0 zero 1\n")
    with pytest.raises(SceneError, match="groundtruth.txt: a value is not a number"):
        load_scene(tum_root)
    gt.unlink()
    with pytest.raises(SceneError, match="missing .*groundtruth.txt") as e:
        load_scene(tum_root)
    assert "rgb.txt, depth.txt and groundtruth.txt" in e.value.fix
