"""Bad scenes: `finder find` and `finder scene check` give the same verdict, from one validation."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from finder.cli import main
from finder.config import preset
from finder.errors import SceneError
from finder.find_cli import demo_scene_path
from finder.loop import FinderLoop, Stages
from finder.scene import FrameReadError, imageio, load_scene
from finder.state import FinderRequest
from support.scenes import TINY_K, matrix_text, tiny_native_scene

K = TINY_K
N = 3


def native(root: Path) -> Path:
    """A clean native scene: 3 upright cameras, 8x6 colour, depth and instance masks."""
    return tiny_native_scene(root, N)


def edit_meta(root: Path, change: Callable[[dict], object]) -> None:
    meta = json.loads((root / "scene.json").read_text())
    out = change(meta)
    (root / "scene.json").write_text(json.dumps(meta if out is None else out))


def edit_frames(root: Path, change: Callable[[int, dict], None]) -> None:
    recs = [json.loads(line) for line in (root / "frames.jsonl").read_text().splitlines()]
    for i, rec in enumerate(recs):
        change(i, rec)
    (root / "frames.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))


def intrinsic(which: str, name: str, value: float) -> Callable[[Path], None]:
    def mutate(root: Path) -> None:
        def change(meta: dict) -> None:
            meta["intrinsics"][which][name] = value

        edit_meta(root, change)

    return mutate


def every_frame(write: Callable[[Path, int], None]) -> Callable[[Path], None]:
    return lambda root: [write(root, i) for i in range(N)]


def frame_paths(kind: str, path_for: Callable[[Path, int], str]) -> Callable[[Path], None]:
    def mutate(root: Path) -> None:
        def change(i: int, rec: dict) -> None:
            rec[kind] = path_for(root, i)

        edit_frames(root, change)

    return mutate


def outside_file(root: Path, i: int) -> str:
    p = root.parent / f"outside_{i}.png"
    shutil.copy(root / f"color/{i}.png", p)
    return str(p)


def symlink_out(root: Path, i: int) -> str:
    link = root / f"color/link_{i}.png"
    link.symlink_to(outside_file(root, i))
    return f"color/link_{i}.png"


def fifo(root: Path, i: int) -> str:
    os.mkfifo(root / f"color/fifo_{i}")
    return f"color/fifo_{i}"


def duplicate_index(root: Path) -> None:
    def change(i: int, rec: dict) -> None:
        rec["index"] = min(i, 1)

    edit_frames(root, change)


BAD_SCENES = [
    ("depth_scale 0", lambda r: edit_meta(r, lambda m: m.update(depth_scale=0)), "depth_scale is 0"),
    ("depth_scale negative", lambda r: edit_meta(r, lambda m: m.update(depth_scale=-1000)), "depth_scale is -1000"),
    ("depth_scale NaN", lambda r: edit_meta(r, lambda m: m.update(depth_scale=math.nan)), "depth_scale is nan"),
    ("colour cx NaN", intrinsic("color", "cx", math.nan), "intrinsics.color: invalid intrinsics, cx"),
    ("colour fx inf", intrinsic("color", "fx", math.inf), "intrinsics.color: invalid intrinsics, fx"),
    ("colour fy 0", intrinsic("color", "fy", 0.0), "intrinsics.color: invalid intrinsics, fy"),
    ("colour width 0", intrinsic("color", "width", 0), "intrinsics.color: invalid intrinsics, width"),
    ("depth cy inf", intrinsic("depth", "cy", math.inf), "intrinsics.depth: invalid intrinsics, cy"),
    ("depth fx negative", intrinsic("depth", "fx", -4.0), "intrinsics.depth: invalid intrinsics, fx"),
    ("depth height negative", intrinsic("depth", "height", -6), "intrinsics.depth: invalid intrinsics, height"),
    ("duplicate frame index", duplicate_index, "frame index 1 is listed 2 times"),
    (
        "all colour zero-byte",
        every_frame(lambda r, i: (r / f"color/{i}.png").write_bytes(b"")),
        "no usable frames (3 unreadable color file)",
    ),
    (
        "all depth 8-bit",
        every_frame(lambda r, i: Image.new("L", (8, 6), 2).save(r / f"depth/{i}.png")),
        "no usable frames (3 unreadable depth file)",
    ),
    (
        "all depth of the wrong size",
        every_frame(lambda r, i: imageio.write_depth(r / f"depth/{i}.png", np.ones((3, 4)), 1000.0)),
        "no usable frames (3 wrong depth size)",
    ),
    ("scene.json a list", lambda r: edit_meta(r, lambda m: [m]), "must hold a JSON object, not a JSON list"),
    ("scene.json a number", lambda r: (r / "scene.json").write_text("3"), "must hold a JSON object, not a JSON int"),
    (
        "frames outside via ..",
        frame_paths("color", lambda r, i: "../../etc/passwd"),
        "no usable frames (3 path outside the scene folder)",
    ),
    (
        "frames at absolute paths outside",
        frame_paths("color", outside_file),
        "no usable frames (3 path outside the scene folder)",
    ),
    (
        "frames symlinked outside",
        frame_paths("color", symlink_out),
        "no usable frames (3 path outside the scene folder)",
    ),
    ("frames that are FIFOs", frame_paths("color", fifo), "no usable frames (3 not a regular file)"),
]


def bad_scene(tmp_path: Path, mutate: Callable[[Path], None]) -> Path:
    root = native(tmp_path / "scene")
    mutate(root)
    return root


def assert_user_error(code: int, err: str, expected: str) -> None:
    assert code == 2, err
    assert err.startswith("error: ") and expected in " ".join(err.split()), err
    assert "Traceback" not in err


@pytest.mark.parametrize("name, mutate, expected", BAD_SCENES, ids=[b[0] for b in BAD_SCENES])
def test_find_and_scene_check_agree(tmp_path, capsys, name, mutate, expected):
    root = bad_scene(tmp_path, mutate)
    with pytest.raises(SceneError, match=re.escape(expected)):
        load_scene(root)
    code = main(["scene", "check", str(root)])
    assert_user_error(code, capsys.readouterr().err, expected)
    code = main(["find", "--scene", str(root), "--query", "the mug"])
    assert_user_error(code, capsys.readouterr().err, expected)


@pytest.mark.parametrize("name, mutate, expected", BAD_SCENES, ids=[b[0] for b in BAD_SCENES])
def test_scene_check_json_is_one_document(tmp_path, capsys, name, mutate, expected):
    root = bad_scene(tmp_path, mutate)
    assert main(["scene", "check", str(root), "--json"]) == 2
    cap = capsys.readouterr()
    doc = json.loads(cap.out)  # exactly one JSON document, even when the scene is unusable
    assert doc["status"] == "error" and expected in doc["error"]["message"]
    if "no usable frames" in expected:  # frame problems: the full report, every frame's reason
        assert doc["frames"]["usable"] == 0 and len(doc["skipped_frames"]) == N
    assert "Traceback" not in cap.err


def test_allow_outside_paths_accepts_them(tmp_path, capsys):
    root = bad_scene(tmp_path, frame_paths("color", symlink_out))
    assert main(["scene", "check", str(root), "--allow-outside-paths", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["frames"]["usable"] == N
    assert len(load_scene(root, allow_outside_paths=True)) == N
    code = main(["find", "--scene", str(root), "--query", "the mug", "--allow-outside-paths"])
    assert code in (0, 1) and "error" not in capsys.readouterr().err


def test_one_fifo_is_a_per_frame_problem(tmp_path, capsys):
    root = native(tmp_path / "scene")
    (root / "color/1.png").unlink()
    os.mkfifo(root / "color/1.png")
    s = load_scene(root)
    assert s.frame_indices == [0, 2] and s.skipped[0].reason == "not a regular file"
    assert main(["scene", "check", str(root), "--json"]) == 0  # never opened, so it cannot hang
    assert json.loads(capsys.readouterr().out)["skipped"] == {"not a regular file": 1}


def test_frame_failing_the_deep_check_is_skipped_when_read(tmp_path):
    root = native(tmp_path / "scene")
    Image.new("L", (8, 6), 2).save(root / "depth/2.png")  # 8-bit depth
    s = load_scene(root)
    assert len(s) == N  # the index checks read no image
    with pytest.raises(FrameReadError, match="frame 2 skipped: unreadable depth file"):
        s.instance(2)  # any image of the frame: the whole frame fails, as scene check says
    assert s.unreadable[2].reason == "unreadable depth file"
    assert s.instance(0) is not None and s.depth(1).shape == (6, 8)


def scannet(root: Path, K: np.ndarray) -> Path:
    """Two ScanNet frames, 8x6 colour and depth."""
    for sub in ("color", "depth", "pose", "intrinsic"):
        (root / sub).mkdir(parents=True)
    for i in range(2):
        imageio.write_color(root / f"color/{i}.jpg", np.full((6, 8, 3), 90, np.uint8))
        imageio.write_depth(root / f"depth/{i}.png", np.full((6, 8), 2.0), 1000.0)
        (root / f"pose/{i}.txt").write_text(matrix_text(np.eye(4), "{}"))
    for name in ("intrinsic_color.txt", "intrinsic_depth.txt"):
        (root / "intrinsic" / name).write_text(matrix_text(K, "{}"))
    return root


def tum(root: Path) -> Path:
    """Two TUM frames, 8x6, identity ground truth."""
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    for t in (1, 2):
        imageio.write_color(root / f"rgb/{t}.png", np.full((6, 8, 3), 90, np.uint8))
        imageio.write_depth(root / f"depth/{t}.png", np.full((6, 8), 2.0), 5000.0)
    (root / "rgb.txt").write_text("1 rgb/1.png\n2 rgb/2.png\n")
    (root / "depth.txt").write_text("1 depth/1.png\n2 depth/2.png\n")
    (root / "groundtruth.txt").write_text("".join(f"{t} 0 0 0 0 0 0 1\n" for t in (1, 2)))
    (root / "finder_intrinsics.json").write_text('{"width": 8, "height": 6, "cx": 3.5, "cy": 2.5}')
    return root


def test_other_formats_validate_intrinsics_and_paths(tmp_path):
    K = np.array([[4.0, 0, math.nan], [0, 4.0, 2.5], [0, 0, 1]])
    root = scannet(tmp_path / "scannet", K)
    with pytest.raises(SceneError, match="intrinsic_color.txt: invalid intrinsics, cx"):
        load_scene(root)
    K[0, 2] = 3.5
    for name in ("intrinsic_color.txt", "intrinsic_depth.txt"):
        (root / "intrinsic" / name).write_text(matrix_text(K, "{}"))
    assert len(load_scene(root)) == 2
    shutil.move(root / "color/1.jpg", tmp_path / "elsewhere.jpg")
    (root / "color/1.jpg").symlink_to(tmp_path / "elsewhere.jpg")
    s = load_scene(root)
    assert s.frame_indices == [0] and s.skipped[0].reason == "path outside the scene folder"

    root = tum(tmp_path / "rgbd_dataset_freiburg1_xyz")
    assert len(load_scene(root)) == 2
    (root / "finder_intrinsics.json").write_text('{"width": 8, "height": 6, "fx": Infinity}')
    with pytest.raises(SceneError, match="finder_intrinsics.json: invalid intrinsics, fx"):
        load_scene(root)
    (root / "finder_intrinsics.json").write_text('{"width": 8, "height": 6, "cx": 3.5, "cy": 2.5, "depth_scale": 0}')
    with pytest.raises(SceneError, match="depth_scale is 0"):
        load_scene(root)


@pytest.fixture
def demo_copy(tmp_path):
    """The demo scene with frame 45's instance mask corrupt and frame 25's colour truncated;
    "the potted plant in the bedroom" routes frames 25, 35, 45 and 84."""
    root = Path(shutil.copytree(demo_scene_path(), tmp_path / "demo"))
    (root / "instance/000045.png").write_bytes(b"garbage")
    data = (root / "color/000025.jpg").read_bytes()
    (root / "color/000025.jpg").write_bytes(data[: len(data) // 3])
    return root


def test_unreadable_routed_frames_are_skipped_with_warnings(demo_copy, capsys):
    scene = load_scene(demo_copy)
    cfg = preset("adaptive")
    loop = FinderLoop(cfg, Stages.from_config(cfg))
    request = FinderRequest(query="find the potted plant in the bedroom")
    for _ in range(2):  # a later episode on the same scene reports the frames it meets again
        res = loop.run(scene, request)
        assert res.status == "found" and res.loops_used >= 1
        assert any(w.startswith("frame 45 skipped: unreadable instance file") for w in res.warnings)
        assert any(w.startswith("frame 25 skipped: unreadable color file") for w in res.warnings)
        assert res.warnings == [w for s in res.trace for w in s.warnings]
        assert len(set(res.warnings)) == len(res.warnings)
    assert main(["scene", "check", str(demo_copy), "--json"]) == 0  # scene check skips the same frames
    skipped = {s["index"] for s in json.loads(capsys.readouterr().out)["skipped_frames"]}
    assert {25, 45} <= skipped


def test_a_skipped_frame_is_not_cached_as_searched(demo_copy):
    """The detection cache keeps "nothing found" for frames it searched, not for frames it could not read."""
    from finder.perceive.cache import CachedDetector
    from finder.registry import create
    from finder.stages import PhraseQuery

    scene = load_scene(demo_copy)
    det = CachedDetector(create("detector", "annotation"))
    det.detect(scene, [25, 26], [PhraseQuery("plant", "primary", "potted plant")])
    assert 25 in scene.unreadable and 26 not in scene.unreadable
    assert {k[1] for k in det._mem} == {26}
