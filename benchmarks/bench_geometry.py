"""Benchmark: backprojecting one 640x480 depth frame (full and masked). Target: under 10 ms.

Also the windowed forms candidate formation uses (``backproject_window``, ``resample_window``,
``MaskWindow`` read from run-length counts): the same results as the full-size calls, at the
cost of the mask's box.

Run: ``python benchmarks/bench_geometry.py [--repeats N]``; prints the median milliseconds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from finder import geometry as g
from finder.perceive.masks import MaskWindow
from finder.scene.model import Intrinsics
from finder.state import MaskRLE


def _median_ms(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=50)
    args = ap.parse_args()
    K = Intrinsics(fx=577.87, fy=577.87, cx=319.5, cy=239.5, width=640, height=480)
    color_K = Intrinsics(fx=1170.19, fy=1170.19, cx=647.75, cy=483.75, width=1296, height=968)
    rng = np.random.default_rng(0)
    pose = g.camera_pose_look_at([0, 0, 1.5], [3, 1, 1.0])
    mask = np.zeros((480, 640), bool)
    mask[150:330, 200:440] = True  # ~14% of the frame, a typical object mask
    # a wall at 4 m with an object at 2 m inside the mask, 1 cm noise, 5% holes
    depth = np.where(mask, 2.0, 4.0) + rng.normal(0, 0.01, (480, 640))
    depth = depth.astype(np.float32)
    depth[rng.random(depth.shape) < 0.05] = 0.0
    color_mask = np.zeros((968, 1296), bool)
    color_mask[300:660, 400:880] = True
    rle = MaskRLE.encode(color_mask)
    win = MaskWindow.from_mask(mask)
    cases = {
        "backproject full 640x480": lambda: g.backproject(depth, K, pose, depth_max=8.0),
        "backproject masked (14%)": lambda: g.backproject(depth, K, pose, mask=mask, depth_max=8.0),
        "resample_mask 1296x968 -> 640x480": lambda: g.resample_mask(color_mask, color_K, K),
        "backproject_window masked (14%)": lambda: g.backproject_window(
            depth, K, pose, win.crop, win.top, win.left, depth_max=8.0
        ),
        "resample_window 1296x968 -> 640x480": lambda: g.resample_window(
            color_mask[300:660, 400:880], 300, 400, color_K, K
        ),
        "decode RLE 1296x968 + resample (full)": lambda: g.resample_mask(rle.decode(), color_K, K),
        "MaskWindow.from_rle + on_grid": lambda: MaskWindow.from_rle(rle.size, rle.counts).on_grid(color_K, K),
        "masked + voxel 2.5cm + largest cluster": lambda: g.largest_cluster(
            g.voxel_downsample(g.backproject(depth, K, pose, mask=mask), 0.025), 0.08, 10
        ),
    }
    for name, fn in cases.items():
        print(f"{name:42s} median {_median_ms(fn, args.repeats):8.2f} ms  ({args.repeats} repeats)")


if __name__ == "__main__":
    main()
