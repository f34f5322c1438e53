"""Regenerate the demo scene shipped in ``src/finder/data/demo/`` (deterministic).

    python scripts/make_demo_scene.py [--out DIR]

A 4-room flat (living room, kitchen, bedroom, bathroom), 144 frames at 320x240 with JPEG
colour. Frame images and scene.json/frames.jsonl are rewritten in place; other files in
the folder (e.g. a queries.jsonl made from this scene) are left alone - regenerate those
afterwards if the generator changed.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

from finder.world.generate import WorldSpec, generate_scene

DEMO_SEED = 7
DEMO_SPEC = WorldSpec(
    rooms=4, frames=144, width=320, height=240, color_format="jpg", jpeg_quality=90, objects_per_room=10.0
)


def main() -> None:
    default = Path(__file__).resolve().parents[1] / "src" / "finder" / "data" / "demo"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=default)
    a = ap.parse_args()
    out = generate_scene(DEMO_SEED, a.out, DEMO_SPEC, name="demo")
    meta = json.loads((out / "scene.json").read_text())
    kinds = Counter(o["kind"] for o in meta["objects"])
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    rooms = ", ".join(r["name"] for r in meta["rooms"])
    print(
        f"demo scene: {DEMO_SPEC.frames} frames, rooms: {rooms}; {kinds['furniture']} furniture, "
        f"{kinds['object']} objects; {size / 2**20:.2f} MiB at {out}"
    )


if __name__ == "__main__":
    main()
