"""``finder scene check`` on scenes written here."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from finder.cli import main
from finder.scene import imageio
from finder.scene.model import Intrinsics, Room
from support.scenes import View, upright_pose, write_native_scene

K = Intrinsics(fx=4.0, fy=4.0, cx=3.5, cy=2.5, width=8, height=6)


def scene(root: Path, n: int = 3, scale: float = 1000.0) -> Path:
    """Native scene: cameras at x = 0, 1, 3, 6 ... (trajectory 1 + 2 + 3 ... m), upright, z-up world."""
    views, x = [], 0.0
    for i in range(n):
        x += i
        views.append(
            View(
                upright_pose(t=(x, 0, 1.2)),
                color=np.zeros((6, 8, 3), np.uint8),
                depth=np.linspace(1.0, 3.0, 48).reshape(6, 8),
                room="kitchen",
                floor=0,
            )
        )
    return write_native_scene(
        root,
        views,
        color_intrinsics=K,
        name="demo",
        stem="{i}",
        color_ext="jpg",
        depth_scale=scale,
        rooms=[Room(name="kitchen", floor=0, box=(0, 0, 4, 4)), Room(name="attic", floor=1, box=(0, 0, 2, 2))],
    )


def test_check_table(tmp_path, capsys):
    root = scene(tmp_path / "s")
    assert main(["scene", "check", str(root)]) == 0
    out = capsys.readouterr().out
    for text in (
        "scene demo (native)",
        "3 usable of 3",
        "8x6",
        "fx 4 fy 4 cx 3.5 cy 2.5",
        "hfov 90.0 deg",
        "median 2.00 m",
        "3.00 m",
        "kitchen (floor 0), attic (floor 1)",
        "+z",
        "none",
    ):
        assert text in out, text


def test_check_json_counts_skips_and_trajectory(tmp_path, capsys):
    root = scene(tmp_path / "s", n=5)
    (root / "depth/4.png").unlink()
    (root / "color/1.jpg").write_bytes(b"broken")
    assert main(["scene", "check", str(root), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["frames"] == {"total": 5, "usable": 3, "checked": 4}
    assert s["skipped"] == {"missing depth file": 1, "unreadable color file": 1}
    assert s["trajectory_m"] == 6.0  # usable frames 0, 2, 3 at x = 0, 3, 6
    assert s["color"]["hfov_deg"] == 90.0 and s["depth_m"]["p50"] > 1.9
    assert s["rooms"][1] == {"name": "attic", "floor": 1} and s["objects"] == 0 and s["instance_masks"] is False
    assert s["up_axis"] == "+z" and s["warnings"] == []


def test_check_warns_on_depth_scale(tmp_path, capsys):
    root = scene(tmp_path / "s", scale=10.0)
    assert main(["scene", "check", str(root)]) == 0
    out = " ".join(capsys.readouterr().out.split())  # rich wraps long lines
    assert "warning:" in out and "depth_scale 1000 would give 2 m" in out


def test_quick_reads_a_sample(tmp_path, capsys):
    root = scene(tmp_path / "s", n=25)
    assert main(["scene", "check", str(root), "--quick", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["frames"]["checked"] == 20


def test_explicit_and_unknown_format(tmp_path, capsys):
    root = scene(tmp_path / "s")
    assert main(["scene", "check", str(root), "--format", "native", "--json"]) == 0
    capsys.readouterr()
    assert main(["scene", "check", str(root), "--format", "kinect"]) == 2
    err = capsys.readouterr().err
    assert "unknown scene format 'kinect'" in err and "scannet" in err
    assert main(["scene", "check", str(root), "--format", "tum"]) == 2
    assert "rgb.txt" in capsys.readouterr().err


def test_unusable_scene_one_error_line(tmp_path, capsys):
    root = scene(tmp_path / "s", n=2)
    lines = (root / "frames.jsonl").read_text().replace('"pose": [0.0', '"pose": [NaN')
    (root / "frames.jsonl").write_text(lines)
    assert main(["scene", "check", str(root)]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    first = cap.err.splitlines()[0]
    assert first.startswith("error: ") and "no usable frames (2 non-finite pose)" in first


def test_deep_check_unusable_exits_nonzero(tmp_path, capsys):
    root = scene(tmp_path / "s", n=2)
    for i in range(2):
        imageio.write_depth(root / f"depth/{i}.png", np.zeros((6, 8)), 1000.0)
    assert main(["scene", "check", str(root)]) == 2
    assert "no usable frames (2 empty depth)" in capsys.readouterr().err


def test_missing_folder(tmp_path, capsys):
    assert main(["scene", "check", str(tmp_path / "nowhere")]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "does not exist" in cap.err and "Traceback" not in cap.err


def test_missing_folder_from_a_real_process(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    p = subprocess.run(
        [sys.executable, "-m", "finder.cli", "scene", "check", str(tmp_path / "nonexistent")],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert p.returncode == 2 and p.stdout == ""
    lines = p.stderr.splitlines()
    assert lines[0] == f"error: scene path {tmp_path / 'nonexistent'} does not exist"
    assert "Traceback" not in p.stderr and len(lines) <= 2  # the message, then main()'s "fix:" line
