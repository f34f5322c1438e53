"""Benchmark: time to generate a synthetic household scene (default 300 frames at 640x480).

    python benchmarks/bench_world.py [--frames 300] [--width 640 --height 480] [--workers N] [--out DIR]

Prints the planning and total wall time, frames per second, and what the scene holds
(rooms, furniture and objects, categories). Target: 300 frames at 640x480 in under 2
minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from collections import Counter
from pathlib import Path

from finder.world.scenes.generate import WorldSpec, build_world, default_workers, generate_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--rooms", type=int, default=6)
    ap.add_argument("--workers", type=int, default=0, help="0 = all usable cores")
    ap.add_argument("--out", type=Path, default=None, help="keep the scene here (default: a temp folder)")
    a = ap.parse_args()
    spec = WorldSpec(rooms=a.rooms, frames=a.frames, width=a.width, height=a.height)
    workers = a.workers or default_workers()

    t0 = time.perf_counter()
    world = build_world(a.seed, spec)
    t_plan = time.perf_counter() - t0

    tmp = None
    out = a.out
    if out is None:
        tmp = tempfile.mkdtemp(prefix="bench_world_")
        out = Path(tmp) / "scene"
    t0 = time.perf_counter()
    generate_scene(a.seed, out, spec, workers=workers)
    total = time.perf_counter() - t0

    meta = json.loads((out / "scene.json").read_text())
    objs = meta["objects"]
    kinds = Counter(o["kind"] for o in objs)
    cats = {k: {o["category"] for o in objs if o["kind"] == k} for k in ("furniture", "object")}
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(f"scene: seed {a.seed}, {a.frames} frames {a.width}x{a.height}, {workers} worker(s)")
    print(f"planning (layout, furniture, objects, tour, mesh): {t_plan:.2f} s, {len(world.mesh.faces)} triangles")
    print(f"total generation: {total:.1f} s  ->  {a.frames / total:.2f} frames/s")
    print(f"rooms: {len(meta['rooms'])} ({', '.join(r['name'] for r in meta['rooms'])})")
    print(f"furniture: {kinds['furniture']} pieces in {len(cats['furniture'])} categories")
    print(f"objects: {kinds['object']} in {len(cats['object'])} categories")
    print(f"output size: {size / 2**20:.1f} MiB")
    if tmp:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
