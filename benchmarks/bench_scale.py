"""A robot's day: how Finder scales with the number of frames (issue 16 item 2).

Per scene size (default 1k, 10k, 100k frames) it generates, once, a low-resolution recording
of a day of visits of one apartment (``finder world generate --long``: 80x60 colour and depth,
one visit per 4000 frames or fewer, cached under the system temp folder) and then, in a fresh
child process per size, measures:

- ``index s``: ``load_scene`` (parse frames.jsonl, the cheap checks of every frame, the deep
  check of the first one), median of ``--repeats`` loads;
- ``peak RSS MB``: the child's peak resident memory (``VmHWM``) after everything below; the
  child's ``import`` baseline is printed beside it, and ``image cache MB``, what the scene's
  image cache holds at the end (decoded images of the frames the queries read, bounded by
  ``ImageCache.max_bytes``, 512 MiB): the rest is what must stay flat in the number of frames;
- ``route s/loop``: the scope router's time (``route`` plus ``support_frames``) per loop, over
  ``--queries`` generated hard queries (of the smallest size's scene: every size is a day of
  the same apartment, so all sizes answer the same questions) run with the default stages;
- ``T_q s``: one query's wall time (median over the queries), first pass, image cache cold.

    .venv/bin/python benchmarks/bench_scale.py [--sizes 1k,10k,100k] [--queries 3] [--repeats 3]
        [--width 80 --height 60] [--seed 5] [--cache DIR] [--workers N] [--routes FILE]

``--routes FILE`` writes every loop's routed frames per size (JSON), to compare two code
trees: run once with ``PYTHONPATH=/tmp/base-src`` and once without, then diff the files.
Targets: index under 5 s for 100k frames; peak RSS flat in the number of frames.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def parse_size(s: str) -> int:
    s = s.strip().lower()
    mult = 1000 if s.endswith("k") else 1
    return int(float(s.rstrip("k")) * mult)


def scene_dir(args, frames: int) -> Path:
    return args.cache / f"day-s{args.seed}-f{frames}-{args.width}x{args.height}"


def ensure_scene(args, frames: int) -> Path:
    """The cached scene of ``frames`` frames, generated when missing (or left half-written)."""
    out = scene_dir(args, frames)
    if (out / "frames.jsonl").is_file() and (out / ".complete").is_file():
        return out
    from finder.world.days.long_day import generate_long_day
    from finder.world.scenes.generate import WorldSpec

    spec = WorldSpec(frames=frames, width=args.width, height=args.height)
    t0 = time.perf_counter()
    generate_long_day(args.seed, out, spec, workers=args.workers or None)
    dt = time.perf_counter() - t0
    (out / ".complete").write_text(f"{dt:.1f}\n")
    du = subprocess.run(["du", "-sh", str(out)], capture_output=True, text=True).stdout.split()[0]
    print(f"generated {out.name} in {dt:.1f} s ({frames / dt:.0f} frames/s, {du} on disk)", flush=True)
    return out


def query_file(args, path: Path) -> Path:
    """``--queries`` generated hard queries of the scene at ``path`` (made here, in the parent, so
    the child's peak memory is the search's, not the query generator's). Every size is a day of
    the same apartment, so the smallest size's queries serve them all: each size answers the
    same questions, and memory and time compare like for like."""
    out = args.cache / f"queries-s{args.seed}-{args.width}x{args.height}-{path.name}-q{args.queries}.json"
    if not out.is_file():
        from finder.scene import load_scene
        from finder.world.queries.basic import generate_queries

        qs = generate_queries(load_scene(path), seed=1, n_simple=0, n_hard=args.queries)
        out.write_text(json.dumps([q.model_dump(mode="json") for q in qs]))
    return out


def vm_hwm_mb() -> float:
    """Peak resident set size of this process (Linux ``VmHWM``; elsewhere ``ru_maxrss``)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child(path: Path, args) -> dict[str, Any]:
    """Everything measured on one scene, in this (fresh) process."""
    base_rss = vm_hwm_mb()
    from finder.api import Finder
    from finder.bench.runner import request_for
    from finder.config import FinderConfig
    from finder.scene import load_scene
    from finder.world.queries.basic import Query

    import_rss = vm_hwm_mb()
    times = []
    scene = None
    for _ in range(args.repeats):
        scene = None  # the previous load is freed first: peak memory is one scene's
        t0 = time.perf_counter()
        scene = load_scene(path)
        times.append(time.perf_counter() - t0)
    assert scene is not None
    index_rss = vm_hwm_mb()
    queries = [Query.model_validate(q) for q in json.loads(args.query_file.read_text())]
    finder = Finder(FinderConfig(detection_cache=False))
    router = finder.stages.router
    route_s = [0.0]
    calls: list[float] = []  # each route call (the first one places every frame: once a scene)

    def timed(fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                route_s[0] += time.perf_counter() - t0
                if fn.__name__ == "route":
                    calls.append(time.perf_counter() - t0)

        return wrapper

    router.route = timed(router.route)  # type: ignore[method-assign]
    router.support_frames = timed(router.support_frames)  # type: ignore[method-assign]
    t_q, loops, routes = [], 0, {}
    for q in queries:
        t0 = time.perf_counter()
        res = finder.find(scene, request_for(q))
        t_q.append(time.perf_counter() - t0)
        loops += max(1, res.loops_used)
        routes[q.id] = {"query": q.query, "loops": [s.routed_frames for s in res.trace], "status": res.status}
    return {
        "frames": len(scene),
        "visits": len(scene.metadata.get("day", {}).get("visits", [])) or 1,
        "index_s": statistics.median(times),
        "index_all": times,
        "base_rss": base_rss,
        "import_rss": import_rss,
        "index_rss": index_rss,
        "peak_rss": vm_hwm_mb(),
        "image_cache_mb": scene.cache.nbytes / 2**20,
        "image_cache_limit_mb": scene.cache.max_bytes / 2**20,
        "route_s_per_loop": route_s[0] / max(1, loops),
        "route_first": calls[0] if calls else float("nan"),
        "route_median": statistics.median(calls) if calls else float("nan"),
        "loops": loops,
        "t_q": statistics.median(t_q) if t_q else float("nan"),
        "routes": routes,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1k,10k,100k", help="comma-separated frame counts (1k = 1000)")
    ap.add_argument("--queries", type=int, default=3, help="generated hard queries per size")
    ap.add_argument("--repeats", type=int, default=3, help="loads per size for the index time")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--width", type=int, default=80)
    ap.add_argument("--height", type=int, default=60)
    ap.add_argument("--workers", type=int, default=0, help="render processes when generating (0 = all cores)")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "finder-bench-scale")
    ap.add_argument("--routes", type=Path, help="write each size's routed frames per query and loop (JSON)")
    ap.add_argument("--generate-only", action="store_true", help="only make sure the scenes exist")
    ap.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--query-file", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    os.environ.setdefault("FINDER_TEXT_SIMILARITY", "lexical")  # no embedding model's time in T_q
    if args.child:
        print(json.dumps(child(args.child, args)))
        return
    sizes = [parse_size(s) for s in args.sizes.split(",") if s.strip()]
    args.cache.mkdir(parents=True, exist_ok=True)
    paths = {n: ensure_scene(args, n) for n in sizes}
    if args.generate_only:
        return
    import finder

    print(f"finder from {Path(finder.__file__).parent}; scenes {args.width}x{args.height} in {args.cache}")
    print(
        f"{'frames':>8} {'visits':>6} {'index s':>8} {'peak RSS MB':>12} {'image cache MB':>15} "
        f"{'route s/loop':>13} {'T_q s':>7}"
    )
    all_routes = {}
    qfile = query_file(args, paths[min(paths)])
    for n, path in paths.items():
        cmd = [sys.executable, __file__, "--child", str(path), "--query-file", str(qfile)]
        cmd += ["--repeats", str(args.repeats)]
        out = subprocess.run(cmd, capture_output=True, text=True, env=os.environ.copy())
        if out.returncode != 0:
            print(f"{n:>8} child failed:\n{out.stderr[-3000:]}")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        all_routes[str(n)] = r.pop("routes")
        print(
            f"{r['frames']:>8} {r['visits']:>6} {r['index_s']:>8.2f} {r['peak_rss']:>12.0f} "
            f"{r['image_cache_mb']:>15.0f} {r['route_s_per_loop']:>13.3f} {r['t_q']:>7.2f}   "
            f"(imports {r['import_rss']:.0f} MB, after index {r['index_rss']:.0f} MB; loads "
            + ", ".join(f"{t:.2f}" for t in r["index_all"])
            + f" s; {r['loops']} loops; route first {r['route_first']:.3f} s, median {r['route_median']:.3f} s)",
            flush=True,
        )
    if args.routes:
        args.routes.write_text(json.dumps(all_routes, indent=0, sort_keys=True))
        print(f"routed frames -> {args.routes}")
    print("targets: index < 5 s at 100k frames; peak RSS flat in the number of frames")


if __name__ == "__main__":
    main()
