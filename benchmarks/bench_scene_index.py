"""How long building a scene's frame index takes (``load_scene``: parse + cheap validation).

Target: under 2 s for a 3,500-frame scene (the paper's average scene has 3,502 indexed views).
Each layout is written into a temp folder with one real tiny image per stream (the header a
loader reads for the resolution) and empty placeholder files for the rest: building the index
must not read them, and validation only checks that they exist.

    python benchmarks/bench_scene_index.py [--frames 3500] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

from finder.scene import load_scene
from finder.scene.model import Frame, Intrinsics
from finder.scene.native import write_scene_index


def _pose(i: int) -> np.ndarray:
    P = np.eye(4)
    P[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    P[:3, 3] = [0.01 * i, 0.0, 1.5]
    return P


def _mat(M: np.ndarray) -> str:
    return "\n".join(" ".join(f"{v:.6f}" for v in row) for row in M) + "\n"


def _images(color: Path, depth: Path, first: bool, size=(8, 6)) -> None:
    if first:  # the one header per stream a loader may read
        Image.fromarray(np.zeros((size[1], size[0], 3), np.uint8)).save(color)
        Image.fromarray(np.full((size[1], size[0]), 1000, np.uint16)).save(depth)
    else:
        color.touch()
        depth.touch()


def write_native(root: Path, n: int) -> None:
    (root / "color").mkdir(parents=True)
    (root / "depth").mkdir()
    frames = []
    for i in range(n):
        c, d = root / f"color/{i:06d}.jpg", root / f"depth/{i:06d}.png"
        _images(c, d, i == 0)
        frames.append(Frame(i, c, d, _pose(i), timestamp=i / 30))
    write_scene_index(root, name="bench", frames=frames, color_intrinsics=Intrinsics.from_fov(8, 6, 60))


def write_scannet(root: Path, n: int) -> None:
    for sub in ("color", "depth", "pose", "intrinsic"):
        (root / sub).mkdir(parents=True)
    for i in range(n):
        _images(root / f"color/{i}.jpg", root / f"depth/{i}.png", i == 0)
        (root / f"pose/{i}.txt").write_text(_mat(_pose(i)))
    K = np.array([[7.0, 0, 3.5, 0], [0, 7.0, 2.5, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    (root / "intrinsic/intrinsic_color.txt").write_text(_mat(K))
    (root / "intrinsic/intrinsic_depth.txt").write_text(_mat(K))


def write_posed_images(root: Path, n: int) -> None:
    root.mkdir(parents=True)
    for i in range(n):
        _images(root / f"{i:05d}.jpg", root / f"{i:05d}.png", i == 0)
        (root / f"{i:05d}.txt").write_text(_mat(_pose(i)))
    (root / "intrinsic.txt").write_text(_mat(np.diag([7.0, 7.0, 1.0, 1.0])))


def write_replica(root: Path, n: int) -> None:
    (root / "results").mkdir(parents=True)
    for i in range(n):
        _images(root / f"results/frame{i:06d}.jpg", root / f"results/depth{i:06d}.png", i == 0)
    (root / "traj.txt").write_text("".join(" ".join(f"{v:.6e}" for v in _pose(i).reshape(-1)) + "\n" for i in range(n)))


def write_tum(root: Path, n: int) -> None:
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    rgb, depth, gt = [], [], []
    for i in range(n):
        t = 1000.0 + i / 30
        _images(root / f"rgb/{t:.6f}.png", root / f"depth/{t + 0.005:.6f}.png", i == 0)
        rgb.append(f"{t:.6f} rgb/{t:.6f}.png\n")
        depth.append(f"{t + 0.005:.6f} depth/{t + 0.005:.6f}.png\n")
    for j in range(int(n / 30 * 100) + 20):  # 100 Hz groundtruth covering the sequence
        t = 999.95 + j / 100
        gt.append(f"{t:.4f} {0.01 * j:.4f} 0 1.5 -0.5 0.5 -0.5 0.5\n")
    (root / "rgb.txt").write_text("".join(rgb))
    (root / "depth.txt").write_text("".join(depth))
    (root / "groundtruth.txt").write_text("".join(gt))


LAYOUTS = {
    "native": write_native,
    "scannet": write_scannet,
    "posed_images": write_posed_images,
    "replica": write_replica,
    "tum": write_tum,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=3500)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"load_scene (index + validate_index), {args.frames} frames, median of {args.repeats} runs")
    print(f"{'format':<14}{'median ms':>10}{'min ms':>10}{'frames':>8}{'skipped':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, write in LAYOUTS.items():
            root = Path(tmp) / name / "scene"
            write(root, args.frames)
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                s = load_scene(root, "auto")
                times.append((time.perf_counter() - t0) * 1000)
            assert s.source_format == name, (name, s.source_format)
            med = statistics.median(times)
            flag = "" if med < 2000 else "  OVER 2 s TARGET"
            print(f"{name:<14}{med:>10.1f}{min(times):>10.1f}{len(s):>8}{len(s.skipped):>9}{flag}")


if __name__ == "__main__":
    main()
