"""The loop's own overhead per query, excluding detector (and model) time.

Generates (once, cached) a 640x480 household scene, routes 200 frames per loop
(frame stride 1 so that a 250-frame scene yields the 200-frame cap), runs a set of
generated queries, and prints per-query medians of: total time, detector time, and
overhead = total - detector time (planning, routing, depth reading and lifting masks
to 3D, merging, evidence cards, selection, judging). Run twice over the queries: the
first pass with a cold image cache, the second warm. Hard queries only (no room prior),
so each loop routes the full 200-frame budget.

    .venv/bin/python benchmarks/bench_loop.py [--frames 250] [--queries 20]

Target: overhead under 0.5 s median per query on 2 cores.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from finder.api import Finder
from finder.bench.runner import request_for
from finder.config import FinderConfig
from finder.scene import load_scene
from finder.world.generate import WorldSpec, generate_scene
from finder.world.queries import generate_queries


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=250)
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "finder-bench-loop")
    args = ap.parse_args()
    scene_dir = args.cache / f"scene-{args.frames}"
    if not (scene_dir / "frames.jsonl").exists():
        t0 = time.perf_counter()
        generate_scene(7, scene_dir, WorldSpec(rooms=5, frames=args.frames, width=640, height=480))
        print(f"generated {args.frames}-frame 640x480 scene in {time.perf_counter() - t0:.1f}s -> {scene_dir}")
    scene = load_scene(scene_dir)
    # hard queries carry no room prior, so every loop routes the full 200-frame budget
    queries = generate_queries(scene, seed=1, n_simple=0, n_hard=args.queries)
    cfg = FinderConfig(frame_stride=1, frame_cap=200, detection_cache=False)
    finder = Finder(cfg)
    for label in ("cold image cache", "warm image cache"):
        tot, det, over, routed, loops = [], [], [], [], []
        for q in queries:
            t0 = time.perf_counter()
            res = finder.find(scene, request_for(q))
            total = time.perf_counter() - t0
            d = res.timings.get("detect", 0.0)
            tot.append(total)
            det.append(d)
            over.append(total - d)
            routed.append(max((len(s.routed_frames) for s in res.trace), default=0))
            loops.append(res.loops_used)
        print(
            f"{label}: {len(queries)} queries, routed frames per loop max {max(routed)} "
            f"(median {statistics.median(routed):.0f}), loops mean {statistics.mean(loops):.2f}"
        )
        print(f"  total    median {statistics.median(tot):.3f}s  max {max(tot):.3f}s")
        print(f"  detector median {statistics.median(det):.3f}s")
        print(
            f"  overhead median {statistics.median(over):.3f}s  p90 {sorted(over)[int(0.9 * len(over))]:.3f}s "
            f"(target < 0.5 s)"
        )


if __name__ == "__main__":
    main()
