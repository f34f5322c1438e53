"""Record3D exports (``.r3d`` zipped, or unzipped: ``metadata`` + ``rgbd/``) ingested as native scenes."""

from __future__ import annotations

import io
import json
import sys
import zipfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from finder.cli import main
from finder.errors import ConfigError
from finder.ingest.record3d import GL_TO_CV, Y_UP_TO_Z_UP, decompress, ingest_record3d, pose_of
from finder.scene import load_scene
from support.scenes import TINY_K, upright_pose


def test_arkit_axes_become_finders():
    """Independently of the module's matrices: ARKit's camera looks along its -z with y up in a
    y-up world, so the identity pose is an upright camera looking along Finder's +y (z-up world)."""
    assert np.allclose(pose_of(np.array([0, 0, 0, 1, 0, 0, 0.0])), upright_pose(np.pi / 2, t=(0, 0, 0)))
    assert np.allclose(pose_of(np.array([0, 0, 0, 1, 1, 2, 3.0]))[:3, 3], [1, -3, 2])  # ARKit y (up) is z


def export(root: Path, n: int = 4) -> tuple[Path, list[np.ndarray], list[np.ndarray], list[bytes]]:
    """A Record3D export of ``n`` upright frames at TINY_K: depth raw float32 (no LZFSE needed),
    confidence 0 in the first row (that depth must be dropped)."""
    w, h = TINY_K.width, TINY_K.height
    (root / "rgbd").mkdir(parents=True)
    poses, depths, jpgs, rows = [], [], [], []
    for i in range(n):
        P = upright_pose(0.3 * i, t=(0.5 * i, 1.0, 1.4))
        arkit = np.linalg.inv(Y_UP_TO_Z_UP) @ P @ np.linalg.inv(GL_TO_CV)
        rows.append([*Rotation.from_matrix(arkit[:3, :3]).as_quat(), *arkit[:3, 3]])
        buf = io.BytesIO()
        Image.fromarray(np.full((h, w, 3), 40 * i, np.uint8)).save(buf, format="JPEG")
        (root / "rgbd" / f"{i}.jpg").write_bytes(buf.getvalue())
        d = np.full((h, w), 1.0 + 0.25 * i, np.float32)
        (root / "rgbd" / f"{i}.depth").write_bytes(d.tobytes())
        conf = np.full((h, w), 2, np.uint8)
        conf[0] = 0
        (root / "rgbd" / f"{i}.conf").write_bytes(conf.tobytes())
        poses.append(P)
        depths.append(np.where(conf > 0, d, 0.0))
        jpgs.append(buf.getvalue())
    K = TINY_K.K
    meta = {"w": w, "h": h, "dw": w, "dh": h, "K": K.T.reshape(-1).tolist(), "fps": 30, "poses": rows}
    (root / "metadata").write_text(json.dumps(meta))
    return root, poses, depths, jpgs


def check(scene_dir: Path, poses, depths, jpgs) -> None:
    sc = load_scene(scene_dir)
    assert sc.frame_indices == list(range(len(poses)))
    assert sc.color_intrinsics == TINY_K and sc.depth_scale == 1000.0
    for i, f in enumerate(sc.frames):
        assert np.allclose(f.pose, poses[i], atol=1e-6)
        assert Path(f.color_path).read_bytes() == jpgs[i]
        assert np.allclose(sc.depth(i), depths[i], atol=5e-4)
        assert f.timestamp == pytest.approx(i / 30)


def test_an_unzipped_export_through_the_cli(tmp_path):
    root, poses, depths, jpgs = export(tmp_path / "capture")
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(["ingest", str(root), "--out", str(tmp_path / "scene")])
    assert code == 0, err.getvalue()
    assert "record3d" in out.getvalue() and "4 frames" in out.getvalue()
    check(tmp_path / "scene", poses, depths, jpgs)
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        assert main(["scene", "check", str(tmp_path / "scene")]) == 0


def test_an_r3d_zip_and_every(tmp_path):
    root, poses, depths, jpgs = export(tmp_path / "capture")
    r3d = tmp_path / "capture.r3d"
    with zipfile.ZipFile(r3d, "w") as z:
        for p in sorted(root.rglob("*")):
            if p.is_file():
                z.write(p, str(p.relative_to(root)))
    report = ingest_record3d(r3d, tmp_path / "scene", every=2)
    assert report.frames == 2
    sc = load_scene(tmp_path / "scene")
    assert sc.frame_indices == [0, 2] and np.allclose(sc.frame(2).pose, poses[2], atol=1e-6)


def test_lzfse_depth_without_the_module_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "liblzfse", None)
    with pytest.raises(ConfigError, match="LZFSE") as e:
        decompress(b"bvx2 not raw", 48 * 4, "rgbd/0.depth")
    assert "pip install pyliblzfse" in (e.value.fix or "")
