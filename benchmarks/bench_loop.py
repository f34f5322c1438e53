"""The loop's own overhead per query, excluding detector (and model) time.

Generates (once, cached) household scenes, routes 200 frames per loop (frame stride 1, so a
250-frame scene yields the 200-frame cap), runs generated hard queries (no room prior, so each
loop routes the full budget) and prints per-query medians of: total time, detector time, and
overhead = total - detector time (planning, routing, depth reading and lifting masks to 3D,
merging, evidence cards, selection, judging), plus candidate formation per loop and its parts.
Each case runs twice over its queries: the first pass with a cold image cache, the second warm.
The candidate builder keeps lifted proposals across queries on one scene (``LiftCache``,
``finder.perceive.lift_cache``): in the first pass a query reuses what earlier, different
queries lifted (a mask seen again); in the second, every query's masks are lifted already.

Cases (``--cases``, comma-separated; default ``main,hires``):

- ``main``: seed 7, 5 rooms, 250 frames, colour and depth 640x480 (the original benchmark's scene);
- ``second``: another scene (seed 11, 6 rooms), same sensor, so a check is not one scene only;
- ``hires``: colour 1296x968 over depth 640x480 as ScanNet records, large-furniture queries
  (sofa, table, bed, cabinet, ...): full-resolution masks are decoded and resampled onto the
  depth grid, and large clouds are clustered (generating it takes a few minutes, once).

Text similarity is pinned (``--similarity``, default lexical: the same on every install, and
no embedding model's time is counted as overhead) and printed. ``--outcomes FILE`` writes each
query's outcome (status, label, candidate key, centroid in mm, loops); ``--compare FILE``
checks them query by query against an earlier run's file (e.g. of the unchanged code, run with
``PYTHONPATH=/tmp/base-src``).

    .venv/bin/python benchmarks/bench_loop.py [--cases main,second,hires] [--queries 20]
        [--outcomes out.json] [--compare before.json] [--passes 2] [--similarity lexical]
        [--noise realistic] [--clock cpu]

Targets (issue 16): overhead under 0.25 s median per query (main); candidate formation under
0.5 s per loop (hires). With ``--noise realistic`` (a real detector's faults, issue 27: split and
merged masks, depth holes, pose jitter; more fragments and candidates): candidate formation on
``hires`` under 0.3 s median and 0.5 s p90 per loop.

``--clock cpu`` times every stage in this process's CPU time (``time.process_time``) instead of
wall time: on a machine shared with other work a stage's wall time grows with the load, its CPU
time much less (numpy may use more than one core, so CPU time can exceed wall time). Compare two
runs on the same clock, back to back.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Case:
    name: str
    seed: int
    rooms: int
    frames: int
    width: int
    height: int
    depth_width: int | None = None
    depth_height: int | None = None
    query_seed: int = 1
    large_only: bool = False  # large-furniture targets only

    @property
    def folder(self) -> str:
        d = f"-d{self.depth_width}x{self.depth_height}" if self.depth_width else ""
        return f"scene-s{self.seed}-r{self.rooms}-f{self.frames}-{self.width}x{self.height}{d}"


CASES = {
    "main": Case("main", 7, 5, 250, 640, 480),
    "second": Case("second", 11, 6, 250, 640, 480, query_seed=3),
    "hires": Case("hires", 5, 4, 220, 1296, 968, 640, 480, query_seed=2, large_only=True),
}


def scene_for(case: Case, cache: Path):
    from finder.scene import load_scene
    from finder.world.scenes.generate import WorldSpec, generate_scene

    scene_dir = cache / case.folder
    if not (scene_dir / "frames.jsonl").exists():
        t0 = time.perf_counter()
        spec = WorldSpec(
            rooms=case.rooms,
            frames=case.frames,
            width=case.width,
            height=case.height,
            depth_width=case.depth_width,
            depth_height=case.depth_height,
        )
        generate_scene(case.seed, scene_dir, spec)
        print(f"generated {case.folder} in {time.perf_counter() - t0:.1f}s -> {scene_dir}")
    return load_scene(scene_dir)


def queries_for(case: Case, scene, n: int) -> list:
    from finder.world.queries.basic import generate_queries

    if not case.large_only:
        return generate_queries(scene, seed=case.query_seed, n_simple=0, n_hard=n)
    pool = generate_queries(scene, seed=case.query_seed, n_simple=0, n_hard=8 * n)
    return [q for q in pool if q.object_type == "large_fixed"][:n]


def outcome(res) -> dict[str, Any]:
    return {
        "status": res.status,
        "label": res.label,
        "key": res.candidate_key,
        "centroid_mm": [round(1000 * c) for c in res.centroid] if res.centroid is not None else None,
        "loops": res.loops_used,
    }


class _CpuClock:  # stands in for the ``time`` module where stages are timed (``--clock cpu``)
    perf_counter = staticmethod(time.process_time)


def use_cpu_clock() -> None:
    """Time the loop's stages (``finder.timing``, the loop's total, the annotation detector's
    decode) and this script's per-query totals in process CPU time."""
    import finder.loop
    import finder.perceive.annotation
    import finder.timing

    global clock
    for mod in (finder.timing, finder.loop, finder.perceive.annotation):
        if getattr(mod, "time", None) is time:
            mod.time = _CpuClock  # type: ignore[attr-defined]
    clock = time.process_time


clock = time.perf_counter


def pct(xs: list[float], q: float) -> float:
    return sorted(xs)[min(len(xs) - 1, int(q * len(xs)))]


def run_case(case: Case, args) -> dict[str, dict[str, Any]]:
    from finder.api import Finder
    from finder.bench.runner import request_for
    from finder.config import FinderConfig
    from finder.timing import stages_of

    scene = scene_for(case, args.cache)
    queries = queries_for(case, scene, args.queries)
    ck, dk = scene.color_intrinsics, scene.depth_intrinsics
    print(
        f"== case {case.name}: {scene.name}, {len(scene)} frames, colour {ck.width}x{ck.height}, "
        f"depth {dk.width}x{dk.height}, {len(queries)} queries"
        + (" (large furniture: " + ", ".join(sorted({q.category for q in queries})) + ")" if case.large_only else "")
    )
    cfg = FinderConfig(frame_stride=1, frame_cap=200, detection_cache=False)
    if args.noise:  # a real detector's faults (finder.perceive.faults): more fragments, more candidates
        cfg = cfg.with_(detector=cfg.detector.with_(noise=args.noise))
    finder = Finder(cfg)
    outcomes: dict[str, dict[str, Any]] = {}
    for pass_i in range(args.passes):
        label = "cold image cache" if pass_i == 0 else "warm image cache"
        rows: dict[str, list[float]] = {}
        routed, loops = [], []
        for q in queries:
            t0 = clock()
            res = finder.find(scene, request_for(q))
            total = clock() - t0
            t = res.timings
            n_loops = max(1, res.loops_used)
            # per query: total, detector, overhead and each other stage; per loop: candidate formation
            per_query = {"total": total, "detector": t.get("detect", 0.0), "overhead": total - t.get("detect", 0.0)}
            per_query |= {f"  {k}": v for k, v in stages_of(t).items() if k not in ("detect", "total")}
            parts = ("candidates", "candidates.lift", "candidates.merge", "candidates.sightings")
            per_loop = {k: t.get(k, 0.0) / n_loops for k in parts}
            per_loop["detect.decode"] = t.get("detect.decode", 0.0) / n_loops
            for k, v in [*per_query.items(), *((f"{k} /loop", v) for k, v in per_loop.items())]:
                rows.setdefault(k, []).append(v)
            routed.append(max((len(s.routed_frames) for s in res.trace), default=0))
            loops.append(res.loops_used)
            got = outcome(res)
            if pass_i > 0 and outcomes[q.id] != got:
                print(f"  ! {q.id}: pass {pass_i + 1} differs from pass 1: {got} vs {outcomes[q.id]}")
            outcomes.setdefault(q.id, got)
        print(
            f"{label}: routed frames per loop max {max(routed)} (median {statistics.median(routed):.0f}), "
            f"loops mean {statistics.mean(loops):.2f}"
        )
        for k, xs in rows.items():
            print(f"  {k:<22} median {statistics.median(xs):.3f}s  p90 {pct(xs, 0.9):.3f}s  max {max(xs):.3f}s")
    return outcomes


def compare(before: dict, after: dict) -> None:
    for case, outs in after.items():
        old = before.get(case)
        if old is None:
            print(f"compare {case}: no earlier outcomes")
            continue
        same = [q for q in outs if old.get(q) == outs[q]]
        print(f"compare {case}: {len(same)} of {len(outs)} queries identical")
        for q in outs:
            if old.get(q) != outs[q]:
                print(f"  {q}: before {old.get(q)}\n  {' ' * len(q)}  after  {outs[q]}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="main,hires", help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--passes", type=int, default=2, help="passes over the queries (1st cold, later warm)")
    ap.add_argument("--similarity", choices=("lexical", "minilm"), default="lexical")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "finder-bench-loop")
    ap.add_argument("--noise", default="", help="a detector noise preset (realistic): its faults in every case")
    ap.add_argument("--outcomes", type=Path, help="write per-query outcomes to this JSON file")
    ap.add_argument("--compare", type=Path, help="compare outcomes with this earlier --outcomes file")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall", help="time stages in wall or CPU time")
    args = ap.parse_args()
    os.environ["FINDER_TEXT_SIMILARITY"] = args.similarity  # before any stage picks "auto"
    import finder

    if args.clock == "cpu":
        use_cpu_clock()

    print(
        f"text similarity: {args.similarity}; noise: {args.noise or 'none'}; clock: {args.clock}; "
        f"finder from {Path(finder.__file__).parent}"
    )
    results = {}
    for name in args.cases.split(","):
        if name not in CASES:
            raise SystemExit(f"unknown case {name!r}: use {', '.join(CASES)}")
        results[name] = run_case(CASES[name], args)
    if args.outcomes:
        args.outcomes.write_text(json.dumps(results, indent=1, sort_keys=True))
        print(f"outcomes -> {args.outcomes}")
    if args.compare:
        compare(json.loads(args.compare.read_text()), results)
    print(
        "targets: overhead median < 0.25 s per query (main); candidates < 0.5 s per loop (hires); "
        "with --noise realistic, candidates median < 0.3 s and p90 < 0.5 s per loop (hires)"
    )


if __name__ == "__main__":
    main()
