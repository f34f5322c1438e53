"""Candidate merging at scale: time and peak memory of ``GeometricCandidateBuilder._merge`` (issue 28).

N proposals of K objects (N / K views each, as a long recording gives: the demo's views repeated
700 times gave 59,186 towel proposals). Before the sweep of ``geometry.close_box_pairs`` merging
built an N x N x 3 array of box gaps (the ``N^2 array MB`` column: 84 GB at 59,186); now memory
is linear in N. ``peak MB`` is tracemalloc's peak over the merge (numpy allocations included).

    .venv/bin/python benchmarks/bench_merge.py [--sizes 1000,10000,60000] [--objects 30]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from types import SimpleNamespace

import numpy as np

from finder.config import FinderConfig
from finder.perceive.candidates import GeometricCandidateBuilder, Proposal
from finder.state import Detection


def proposals(n: int, objects: int, seed: int = 0) -> list[Proposal]:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        obj = k % objects
        centre = np.array([obj * 0.8, (obj % 5) * 0.9, 0.5]) + rng.normal(0, 0.02, 3)
        pts = centre + rng.uniform(-0.1, 0.1, (40, 3))
        det = Detection(
            frame_index=k, target="towel", role="primary", phrase="towel", label="towel", score=0.9, box=(0, 0, 9, 9)
        )
        out.append(Proposal(det, pts, 400, False, pts.min(0), pts.max(0), pts.mean(0)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,60000")
    ap.add_argument("--objects", type=int, default=30)
    args = ap.parse_args()
    cameras = SimpleNamespace(frame=lambda f: SimpleNamespace(position=np.array([f * 0.01, 0.0, 1.5])))
    builder, cfg = GeometricCandidateBuilder(), FinderConfig()
    print(f"{'proposals':>10} {'candidates':>10} {'merge s':>8} {'peak MB':>8} {'N^2 array MB':>13}")
    for n in (int(s) for s in args.sizes.split(",")):
        props = proposals(n, args.objects)
        tracemalloc.start()
        t0 = time.perf_counter()
        cands = builder._merge(cameras, props, cfg)
        dt = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        print(f"{n:>10} {len(cands):>10} {dt:>8.2f} {peak:>8.1f} {n * n * 3 * 8 / 2**20:>13.0f}")


if __name__ == "__main__":
    main()
