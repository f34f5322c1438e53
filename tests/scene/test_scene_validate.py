"""Index validation and the deep frame check on native scenes written here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from finder.scene import imageio, load_scene
from finder.scene.model import Intrinsics
from finder.scene.validate import check_frames, depth_scale_warning, pose_problem
from support.scenes import View, upright_pose, write_native_scene

K = Intrinsics.from_fov(8, 6, 60.0)


def native_scene(root: Path, n: int = 4, depth_m: float = 1.5, scale: float = 1000.0, instances: bool = False) -> Path:
    """A tiny native scene: 8x6 colour and depth, cameras 1 m apart along x."""
    views = [
        View(
            upright_pose(t=(i, 0, 1.5)),  # upright camera looking along +x
            color=np.full((6, 8, 3), (30 * i) % 256, np.uint8),
            depth=np.full((6, 8), depth_m) * np.r_[1, 1, 1, 1, 1, 1, 1, 0][None, :],
            instance=np.ones((6, 8), np.int32) if instances else None,
            timestamp=float(i),
        )
        for i in range(n)
    ]
    return write_native_scene(root, views, color_intrinsics=K, name=root.name, color_ext="jpg", depth_scale=scale)


def test_pose_problem_reasons():
    P = np.eye(4)
    assert pose_problem(P) is None
    assert pose_problem(np.full((4, 4), np.nan)) == "non-finite pose"
    assert pose_problem(np.diag([2.0, 2.0, 2.0, 1.0])) == "non-rigid pose"
    assert pose_problem(np.eye(3)) == "bad pose shape"


def test_clean_scene_reports_sizes_and_depth(tmp_path):
    s = load_scene(native_scene(tmp_path / "ok"))
    r = check_frames(s)
    assert (r.total, r.checked, r.usable, r.ok) == (4, 4, 4, True)
    assert r.skipped == [] and r.reason_counts == {}
    assert r.color_sizes == {"8x6": 4} and r.depth_sizes == {"8x6": 4}
    assert r.depth_percentiles["p50"] == pytest.approx(1.5)  # the zero column is not a reading
    assert not any("depth scale" in w for w in r.warnings)


def test_index_problems_are_skipped_at_load(tmp_path):
    root = native_scene(tmp_path / "s", n=5)
    lines = (root / "frames.jsonl").read_text().splitlines()
    lines[1] = lines[1].replace('"pose": [0.0', '"pose": [NaN')
    lines[2] = lines[2].replace('"pose": [0.0, 0.0, 1.0', '"pose": [0.0, 0.0, 3.0')  # scaled column
    (root / "frames.jsonl").write_text("\n".join(lines) + "\n")
    (root / "depth/000003.png").unlink()
    s = load_scene(root)
    assert s.frame_indices == [0, 4]
    assert {k.index: k.reason for k in s.skipped} == {
        1: "non-finite pose",
        2: "non-rigid pose",
        3: "missing depth file",
    }
    assert "000003.png" in next(k.detail for k in s.skipped if k.index == 3)
    r = check_frames(s)
    assert r.total == 5 and r.usable == 2
    assert r.reason_counts == {"non-finite pose": 1, "non-rigid pose": 1, "missing depth file": 1}


def test_deep_problems_each_flagged(tmp_path):
    root = native_scene(tmp_path / "s", n=6, instances=True)
    imageio.write_depth(root / "depth/000001.png", np.zeros((6, 8)), 1000.0)  # empty
    imageio.write_depth(root / "depth/000002.png", np.ones((3, 4)), 1000.0)  # wrong size
    (root / "color/000003.jpg").write_bytes(b"\xff\xd8 garbage, not a jpeg")  # corrupt
    data = (root / "depth/000004.png").read_bytes()
    (root / "depth/000004.png").write_bytes(data[: len(data) // 2])  # truncated
    imageio.write_instance(root / "instance/000005.png", np.ones((3, 4), np.int32))
    s = load_scene(root)
    assert len(s) == 6  # the index check reads no image, so all pass it
    r = check_frames(s)
    got = {k.index: k.reason for k in r.skipped}
    assert got == {
        1: "empty depth",
        2: "wrong depth size",
        3: "unreadable color file",
        4: "unreadable depth file",
        5: "wrong instance size",
    }
    detail = {k.index: k.detail for k in r.skipped}
    assert "4x3, intrinsics say 8x6" in detail[2] and "000003.jpg" in detail[3]
    assert r.usable == 1 and r.depth_sizes == {"8x6": 3, "4x3": 1}  # frames 3 and 4 give no size
    assert len(s) == 6  # reporting only, unless asked to drop
    check_frames(s, drop=True)
    assert s.frame_indices == [0] and len(s.skipped) == 5


def test_implausible_depth_scale_warns_with_fix(tmp_path):
    # millimetre depth declared as metres: median reads 1500 m
    s = load_scene(native_scene(tmp_path / "s", scale=1.0))
    r = check_frames(s)
    w = [x for x in r.warnings if "depth scale is probably wrong" in x]
    assert len(w) == 1 and "1.5e+03 m" in w[0] and "depth_scale 1000 would give 1.5 m" in w[0]
    assert r.ok  # a warning, not a skip


def test_depth_scale_warning_rules():
    assert depth_scale_warning(2.0, 1000) is None
    assert "depth_scale 6553.5 would give 4.58 m" in depth_scale_warning(30.0, 1000)  # the fit nearest 2 m
    assert "no common scale" in depth_scale_warning(1e-6, 1.0)


def test_sample_reads_only_some_frames(tmp_path):
    root = native_scene(tmp_path / "s", n=10)
    (root / "color/000005.jpg").write_bytes(b"junk")
    s = load_scene(root)
    r = check_frames(s, sample=3)  # frames 0, 4 (rounded from 4.5) and 9
    assert r.checked == 3 and r.total == 10 and r.skipped == []
    assert [k.index for k in check_frames(s).skipped] == [5]


def test_check_runs_index_checks_when_loaded_without_validation(tmp_path):
    root = native_scene(tmp_path / "s", n=3)
    (root / "color/000002.jpg").unlink()
    s = load_scene(root, validate=False)
    r = check_frames(s, sample=1)
    assert r.reason_counts == {"missing color file": 1}


def test_has_frame_follows_the_frames_list_when_validation_replaces_it():
    from finder.scene.model import Intrinsics
    from support.scenes import fake_scene, upright_pose

    K = Intrinsics(fx=100.0, fy=100.0, cx=31.5, cy=23.5, width=64, height=48)
    scene = fake_scene([upright_pose() for _ in range(3)], K)
    assert [scene.has_frame(i) for i in (0, 1, 2, 3)] == [True, True, True, False]
    scene.frames = [f for f in scene.frames if f.index != 1]  # as validation drops a bad frame
    assert [scene.has_frame(i) for i in (0, 1, 2)] == [True, False, True]
    assert all(scene.has_frame(i) == (i in scene.frame_indices) for i in range(4))


def test_index_checks_give_what_the_per_frame_check_gives(tmp_path):
    """The folder-listing and array fast paths of ``index_problems`` agree with
    ``frame_index_problem`` run frame by frame, over every kind of problem."""
    import json
    import os

    from finder.scene.native import NativeFormat
    from finder.scene.validate import containment_root, frame_index_problem, index_problems

    root = native_scene(tmp_path / "s", n=12, instances=True)
    outside = tmp_path / "outside.jpg"
    outside.write_bytes((root / "color/000000.jpg").read_bytes())
    (root / "color/000001.jpg").unlink()
    (root / "color/000002.jpg").unlink()
    (root / "color/000002.jpg").symlink_to(root / "color/000000.jpg")  # a symlink inside: fine
    (root / "color/000003.jpg").unlink()
    (root / "color/000003.jpg").symlink_to(outside)  # resolves outside the scene
    (root / "depth/000004.png").unlink()
    (root / "depth/000004.png").mkdir()  # not a regular file
    (root / "instance/000005.png").unlink()
    os.mkfifo(root / "instance/000005.png")  # a FIFO would block a read
    recs = [json.loads(line) for line in (root / "frames.jsonl").read_text().splitlines()]
    for k in (0, 4, 8):  # x axis 0.0475 % long: within the tolerance, near it (only a suspect)
        recs[6]["pose"][k] *= 1.000475
    recs[7]["pose"][0] = 1.01  # non-rigid
    recs[8]["pose"][3] = float("nan")
    recs[9]["depth"] = "../s/depth/000009.png"  # a folder path that leaves and re-enters the scene
    recs[10]["color"] = str(outside)  # an absolute path outside
    (root / "frames.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    for allow in (False, True):
        scene = NativeFormat.load_raw(root)
        scene.allow_outside_paths = allow
        want = {}
        for row, f in enumerate(scene.frames):
            prob = frame_index_problem(f, containment_root(scene))
            if prob:
                want[row] = prob
        assert index_problems(scene) == want
        assert {1, 4, 5, 7, 8} <= set(want) and not {2, 6, 9} & set(want)
        assert (3 in want) != allow and (10 in want) != allow  # outside the scene folder
