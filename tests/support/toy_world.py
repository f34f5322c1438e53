"""The toy household of the world tests (no tests here): two rooms, 13 objects (one towel never
seen), walls; ``toy_frames`` writes its instance masks, ``toy_scene`` is that scene in memory."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from finder.scene.imageio import write_color, write_depth, write_instance
from finder.scene.model import Frame, GTObject, Intrinsics, Room, Scene
from finder.scene.native import write_scene_index
from finder.scene.parts import split_metadata


def _obj(i, cat, lo, hi, room, kind="object", support=None, rel=None, **attrs):
    c = tuple((a + b) / 2 for a, b in zip(lo, hi))
    return GTObject(
        id=i,
        category=cat,
        attributes=attrs,
        room=room,
        support=support,
        support_relation=rel,
        centroid=c,
        bbox_min=lo,
        bbox_max=hi,
        kind=kind,
    )


OBJECTS = [
    # office_1 (x 0..4): a desk against the south wall with two blue mugs, a laptop and a book under a table
    _obj(1, "desk", (1.0, 0.05, 0.0), (2.2, 0.8, 0.75), "office_1", "furniture", color="white"),
    _obj(2, "mug", (1.1, 0.2, 0.75), (1.2, 0.3, 0.85), "office_1", support=1, rel="on", color="blue"),
    _obj(3, "mug", (1.9, 0.5, 0.75), (2.0, 0.6, 0.85), "office_1", support=1, rel="on", color="blue"),
    _obj(4, "laptop", (1.25, 0.2, 0.75), (1.6, 0.45, 0.78), "office_1", support=1, rel="on", color="gray"),
    _obj(5, "chair", (1.8, 1.8, 0.0), (2.3, 2.3, 0.9), "office_1", "furniture", color="black"),
    _obj(6, "coffee table", (2.8, 2.5, 0.0), (3.6, 3.3, 0.45), "office_1", "furniture", color="brown"),
    _obj(7, "book", (3.0, 2.7, 0.0), (3.2, 2.9, 0.05), "office_1", support=6, rel="under", color="green"),
    # kitchen (x 4..8): a counter with a red mug, a chair against the east wall, an unseen towel
    _obj(8, "counter", (4.1, 3.3, 0.0), (6.0, 3.95, 0.9), "kitchen", "furniture", color="gray"),
    _obj(9, "mug", (5.0, 3.5, 0.9), (5.1, 3.6, 1.0), "kitchen", support=8, rel="on", color="red"),
    _obj(10, "chair", (7.4, 1.0, 0.0), (7.95, 1.5, 0.9), "kitchen", "furniture", color="black"),
    _obj(11, "towel", (6.5, 0.1, 0.8), (6.7, 0.2, 1.2), "kitchen", color="white"),
    _obj(12, "sofa", (4.5, 0.5, 0.0), (6.0, 1.3, 0.8), "kitchen", "furniture", color="blue"),
    _obj(13, "pillow", (4.8, 0.7, 0.4), (5.1, 1.0, 0.6), "kitchen", support=12, rel="on", color="yellow"),
]
INVISIBLE = {11}
ROOMS = [Room(name="office_1", category="office", box=(0, 0, 4, 4)), Room(name="kitchen", box=(4, 0, 8, 4))]
WALLS = [
    {"a": a, "b": b, "floor": 0}
    for a, b in (([0, 0], [8, 0]), ([8, 0], [8, 4]), ([8, 4], [0, 4]), ([0, 4], [0, 0]), ([4, 0], [4, 4]))
]


K = Intrinsics.from_fov(64, 48, 60)


def toy_frames(root: Path, objects=OBJECTS, invisible=INVISIBLE, n_frames=3) -> list[Frame]:
    """Frames whose instance masks (written under ``root``/instance) show every object except ``invisible``;
    colour and depth are ``root``/c.jpg and ``root``/d.png for every frame (not written here)."""
    (root / "instance").mkdir(parents=True)
    frames = []
    for f in range(n_frames):
        ids = np.zeros((48, 64), np.uint16)
        for k, o in enumerate(objects):
            if o.id not in invisible:
                r, c = divmod(k, 8)
                ids[r * 8 : (r * 8) + 6, c * 8 : (c * 8) + 6] = o.id  # 36 px each (threshold 2 px here)
        write_instance(root / "instance" / f"{f:06d}.png", ids)
        frames.append(
            Frame(
                index=f,
                color_path=root / "c.jpg",
                depth_path=root / "d.png",
                pose=np.eye(4),
                instance_path=root / "instance" / f"{f:06d}.png",
            )
        )
    return frames


def toy_scene(root: Path, objects=OBJECTS, invisible=INVISIBLE, n_frames=3) -> Scene:
    """The toy scene in memory, its instance masks written under ``root``."""
    frames = toy_frames(root, objects, invisible, n_frames)
    return Scene(
        name="toy",
        root=root,
        frames=frames,
        color_intrinsics=K,
        depth_intrinsics=K,
        depth_scale=1000.0,
        rooms=ROOMS,
        objects=list(objects),
        **split_metadata({"walls": WALLS}),
    )


def write_toy_scene(root: Path, name: str, objects=OBJECTS, rooms=ROOMS, invisible=INVISIBLE, n_frames=3) -> Path:
    """The toy household (or ``objects`` in ``rooms``) as a scene folder ``root``: instance masks
    (``toy_frames``), one blank colour and depth image, the scene index."""
    frames = toy_frames(root, objects=objects, invisible=invisible, n_frames=n_frames)
    write_color(root / "c.jpg", np.zeros((48, 64, 3), np.uint8))
    write_depth(root / "d.png", np.ones((48, 64)), 1000.0)
    write_scene_index(
        root, name=name, frames=frames, color_intrinsics=K, rooms=rooms, objects=objects, metadata={"walls": WALLS}
    )
    return root


def stand_in_generator(calls: list[int], prefix: str = "toy", **scene):
    """A stand-in for finder.world.scenes.generate (``suites._load_generator``): writes
    ``write_toy_scene(..., **scene)`` named ``<prefix>-<seed>``, recording each seed in ``calls``."""

    def generate_scene(seed, out_dir, spec, **_speed_and_name):
        calls.append(seed)
        return write_toy_scene(Path(out_dir), f"{prefix}-{seed}", n_frames=spec["frames"], **scene)

    return lambda: (generate_scene, lambda overrides: dict(overrides))


def outputs_under_hash_seeds(code: str, *args: str, seeds=("3", "4")) -> set[str]:
    """The distinct stdouts of ``python -c code *args`` run with each PYTHONHASHSEED of ``seeds``."""
    return {
        subprocess.run(
            [sys.executable, "-c", code, *args],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": s},
        ).stdout
        for s in seeds
    }
