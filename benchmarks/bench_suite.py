"""Build a benchmark suite (or its first N scenes) and print generation time and Table 6 figures.

    python benchmarks/bench_suite.py                       # the whole household-v1 suite
    python benchmarks/bench_suite.py --scenes 2 --out /tmp/hh   # a subset, with an extrapolation

Scenes already built with the same spec hash are reused; pass --fresh to time a build from scratch.
A subset keeps the suite's name, so its scenes are reused by a later full build in the same folder.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

from finder.world.queries.stats import collect_stats, stats_markdown
from finder.world.suites import build_suite, default_cache_dir, get_suite_spec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default="household-v1")
    ap.add_argument("--scenes", type=int, default=None, help="build only the first N scenes")
    ap.add_argument("--out", type=Path, default=None, help="suite folder (default: the suite's cache folder)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--fresh", action="store_true", help="delete the folder first (time a cold build)")
    args = ap.parse_args()

    spec = get_suite_spec(args.suite)
    n_all = len(spec.scenes)
    if args.scenes:
        spec = spec.model_copy(update={"scenes": spec.scenes[: args.scenes]})
    out = args.out or default_cache_dir(spec)
    if args.fresh:
        shutil.rmtree(out, ignore_errors=True)
    with tempfile.TemporaryDirectory() as td:
        spec_file = Path(td) / "spec.json"
        spec_file.write_text(spec.model_dump_json())
        t0 = time.perf_counter()
        root = build_suite(str(spec_file), out, workers=args.workers, progress=print)
        wall = time.perf_counter() - t0

    manifest = json.loads((root / "suite.json").read_text())
    print(f"\n## {spec.name} v{spec.version}: {len(spec.scenes)} of {n_all} scenes, {args.workers} worker(s)\n")
    print("| scene | rooms | views | objects | retrievable | simple | hard | tasks | world s | queries s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    per_scene = []
    for s in manifest["scenes"]:
        sec = s["seconds"]
        per_scene.append(sec["world"] + sec["queries"])
        print(
            f"| {s['name']} | {s['rooms']} | {s['views']} | {s['objects']} | {s['retrievable']} | {s['simple']} "
            f"| {s['hard']} | {s['tasks']} | {sec['world']:.1f} | {sec['queries']:.1f} |"
        )
    total = sum(per_scene)
    print(f"\nwall time of this run: {wall:.1f} s (scenes reused from the cache cost ~0 here)")
    print(
        f"recorded build time: {total:.1f} s over {len(per_scene)} scenes ({total / max(1, len(per_scene)):.1f} s/scene)"
    )
    if len(per_scene) < n_all:
        est = total / len(per_scene) * n_all / max(1, args.workers)
        print(
            f"extrapolated full suite ({n_all} scenes, {args.workers} worker(s)): ~{est / 60:.1f} min "
            "(scenes differ in size; a rough figure)"
        )
    print()
    print(stats_markdown(collect_stats(root)))


if __name__ == "__main__":
    main()
