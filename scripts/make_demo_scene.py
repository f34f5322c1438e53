"""Regenerate the demo scenes shipped in ``src/finder/data/`` (deterministic).

    python scripts/make_demo_scene.py [--out DIR]          # demo/: the static flat
    python scripts/make_demo_scene.py --day [--out DIR]    # demo-day/: the same flat over a day

``demo``: a 4-room flat (living room, kitchen, bedroom, bathroom), 144 frames at 320x240 with JPEG
colour. ``demo-day``: the flat recorded in three visits (08:00, 12:30, 19:00; objects moved,
removed and added in between: ``finder.world.days.visits``), 48 frames per visit at 256x192, the scene
of ``finder demo --tasks``. Frame images and scene.json/frames.jsonl are rewritten in place; other files in
the folder (e.g. a queries.jsonl made from this scene) are left alone - regenerate those
afterwards if the generator changed.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

from finder.world.days.visits import DaySpec, generate_day_scene
from finder.world.scenes.generate import WorldSpec, generate_scene

DEMO_SEED = 7
DEMO_SPEC = WorldSpec(
    rooms=4, frames=144, width=320, height=240, color_format="jpg", jpeg_quality=90, objects_per_room=10.0
)
DAY_SPEC = WorldSpec(
    rooms=4, frames=48, width=256, height=192, color_format="jpg", jpeg_quality=85, objects_per_room=10.0
)


def main() -> None:
    data = Path(__file__).resolve().parents[1] / "src" / "finder" / "data"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--day", action="store_true", help="the day recording (demo-day) instead of the static demo")
    a = ap.parse_args()
    if a.day:
        out = generate_day_scene(DEMO_SEED, a.out or data / "demo-day", DAY_SPEC, DaySpec(), name="demo-day")
    else:
        out = generate_scene(DEMO_SEED, a.out or data / "demo", DEMO_SPEC, name="demo")
    meta = json.loads((out / "scene.json").read_text())
    kinds = Counter(o["kind"] for o in meta["objects"])
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    rooms = ", ".join(r["name"] for r in meta["rooms"])
    n_frames = len((out / "frames.jsonl").read_text().splitlines())
    print(
        f"{out.name} scene: {n_frames} frames, rooms: {rooms}; {kinds['furniture']} furniture, "
        f"{kinds['object']} objects; {size / 2**20:.2f} MiB at {out}"
    )


if __name__ == "__main__":
    main()
