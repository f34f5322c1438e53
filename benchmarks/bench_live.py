"""A live scene (issue 30 item 4): appending frames, and queries on a scene that grew.

On a low-resolution recording of a day (the scene of ``bench_scale.py``: ``finder world generate
--long``, 80x60, cached under the system temp folder, generated when missing) it measures:

- ``append ms``: ``Scene.append_frame`` (validation as ``finder scene check``, the table's row,
  the images kept in memory) per frame while a live scene grows from 0 to ``--frames`` frames
  (the recording's frames, then again under new indices), the median, 99th percentile and
  maximum over each block of 1000 frames; images are decoded before the clock starts;
- ``append ms (folder)``: the same with the scene writing each frame into a folder (PNG, a
  ``frames.jsonl`` line), over ``--folder-frames`` frames;
- ``T_q``: one query's wall time on the recording loaded from disk (``load_scene``) and on a
  live scene grown to the same frames, median over ``--queries`` generated hard queries, first
  pass (image caches cold) and the median of four more (warm; which scene goes first alternates),
  and whether the answers are the same.

    .venv/bin/python benchmarks/bench_live.py [--scene-frames 5000] [--frames 10000] [--queries 3]
        [--folder-frames 1000] [--width 80 --height 60] [--seed 5] [--cache DIR]

Targets: an append under 20 ms at 10,000 frames; a query on the live scene of 5,000 frames as
fast as on the same frames loaded from disk.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_scale  # noqa: E402  (its cached day recording and generated queries)


def live_like(disk: Any, **kw: Any) -> Any:
    from finder.scene.live import new_live_scene

    return new_live_scene(
        disk.name,
        disk.color_intrinsics,
        depth_intrinsics=disk.depth_intrinsics,
        depth_scale=disk.depth_scale,
        rooms=disk.rooms,
        objects=disk.objects,
        instance_labels=disk.instance_labels,
        up_axis=disk.up_axis,
        up_vector=disk.up_vector,
        walls=disk.walls,
        day=disk.day,
        timeline=disk.timeline,
        extra=dict(disk.extra),
        **kw,
    )


def frames_of(disk: Any) -> list[dict[str, Any]]:
    """Every frame of ``disk`` decoded, as ``append_frame``'s arguments."""
    out = []
    for f in disk.frames:
        i = f.index
        out.append(
            {
                "color": disk.color(i),
                "depth": disk.depth(i),
                "pose": np.array(f.pose),
                "timestamp": f.timestamp,
                "instance": disk.instance(i),
                "room": f.room,
                "floor": f.floor,
                "index": i,
            }
        )
    return out


def grow(live: Any, frames: list[dict[str, Any]], total: int, cpu: list[float] | None = None) -> list[float]:
    """Append ``total`` frames (``frames`` again and again under new indices and times); wall ms
    each (and the thread's CPU ms each into ``cpu``: what other processes' load does not change)."""
    span = (frames[-1]["timestamp"] or 0.0) + 1.0
    ms = []
    for n in range(total):
        src = frames[n % len(frames)]
        lap = n // len(frames)
        kw = dict(src, index=src["index"] + lap * (frames[-1]["index"] + 1))
        if src["timestamp"] is not None:
            kw["timestamp"] = src["timestamp"] + lap * span
        c0, t0 = time.thread_time(), time.perf_counter()
        live.append_frame(kw.pop("color"), kw.pop("depth"), kw.pop("pose"), depth_scale=1.0, **kw)
        ms.append(1000 * (time.perf_counter() - t0))
        if cpu is not None:
            cpu.append(1000 * (time.thread_time() - c0))
    return ms


def blocks(ms: list[float], size: int = 1000) -> list[tuple[int, float, float, float]]:
    out = []
    for s in range(0, len(ms), size):
        b = sorted(ms[s : s + size])
        out.append((s + len(b), statistics.median(b), b[min(len(b) - 1, int(0.99 * len(b)))], b[-1]))
    return out


def queries_timed(finder: Any, scenes: dict[str, Any], queries: list[Any], passes: int = 5) -> dict[str, Any]:
    from finder.bench.runner import request_for

    t: dict[str, list[list[float]]] = {k: [[], []] for k in scenes}
    same = True
    for q in queries:
        answers = {}
        for p in range(passes):  # the first pass cold, later ones warm; which scene goes first alternates
            for k, scene in list(scenes.items())[:: 1 if p % 2 == 0 else -1]:
                t0 = time.perf_counter()
                r = finder.find(scene, request_for(q))
                t[k][min(p, 1)].append(time.perf_counter() - t0)
                answers[k] = (r.status, r.label, r.centroid, r.views)
        same &= len(set(map(json.dumps, answers.values()))) == 1
    return {k: [statistics.median(v[0]), statistics.median(v[1])] for k, v in t.items()} | {"same": same}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene-frames", type=int, default=5000, help="frames of the recording (the query scene)")
    ap.add_argument("--frames", type=int, default=10_000, help="frames a live scene grows to (append timing)")
    ap.add_argument("--folder-frames", type=int, default=1000, help="frames appended into a folder (0: skip)")
    ap.add_argument("--queries", type=int, default=3)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--width", type=int, default=80)
    ap.add_argument("--height", type=int, default=60)
    ap.add_argument("--workers", type=int, default=0, help="render processes when generating (0 = all cores)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "finder-bench-scale")
    args = ap.parse_args()
    os.environ.setdefault("FINDER_TEXT_SIMILARITY", "lexical")
    args.cache.mkdir(parents=True, exist_ok=True)
    path = bench_scale.ensure_scene(args, args.scene_frames)
    qfile = bench_scale.query_file(args, path)

    from finder.api import Finder
    from finder.config import FinderConfig
    from finder.scene import load_scene
    from finder.world.queries.basic import Query

    disk = load_scene(path)
    frames = frames_of(disk)
    print(f"recording {path.name}: {len(disk)} frames {args.width}x{args.height}")
    grow(live_like(disk), frames, 2)  # the first append imports the checks: not a frame's cost
    live, cpu = live_like(disk), []
    ms = grow(live, frames, args.frames, cpu)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall ms include waits for a core)")
    print(f"{'frames':>8} {'append wall ms p50':>19} {'p99':>7} {'max':>7} {'cpu ms p50':>11} {'p99':>7} {'max':>7}")
    for (n, p50, p99, top), (_, c50, c99, ctop) in zip(blocks(ms), blocks(cpu)):
        print(f"{n:>8} {p50:>19.3f} {p99:>7.3f} {top:>7.3f} {c50:>11.3f} {c99:>7.3f} {ctop:>7.3f}")
    if args.folder_frames:
        with tempfile.TemporaryDirectory() as tmp:
            fms = grow(live_like(disk, folder=Path(tmp) / "rec"), frames, args.folder_frames)
        print(f"append ms (folder, {len(fms)} frames): p50 {statistics.median(fms):.3f}, max {max(fms):.3f}")
    live = live_like(disk)  # the recording's frames, no more: the same scene as the one on disk
    grow(live, frames, len(frames))
    del frames
    queries = [Query.model_validate(q) for q in json.loads(qfile.read_text())]
    finder = Finder(FinderConfig(detection_cache=False))
    t = queries_timed(finder, {"disk": disk, "live": live}, queries)
    print(f"T_q s over {len(queries)} queries, {len(disk)} frames (first pass cold, median of 4 warm passes):")
    for k in ("disk", "live"):
        print(f"  {k:<5} {t[k][0]:.3f} {t[k][1]:.3f}")
    print(f"  live / disk: {t['live'][0] / t['disk'][0]:.2f} cold, {t['live'][1] / t['disk'][1]:.2f} warm")
    print(f"  same answers: {t['same']}")


if __name__ == "__main__":
    main()
