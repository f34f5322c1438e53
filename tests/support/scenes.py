"""Scene factories shared by the tests (no tests here).

- ``fake_scene``: a ``Scene`` held in memory, frames at given poses whose files are never read
  (the planner, router, selector and loop-mechanics tests);
- ``write_native_scene``: a native scene folder (``scene.json``, ``frames.jsonl``, colour, depth and
  instance images) from one ``View`` per frame; each test module still draws its own images;
- ``tiny_scene``: real PNG frames on a circle looking at the box ``BOX_MIN..BOX_MAX`` (model stages);
- ``upright_pose`` and ``matrix_text``: camera poses and ScanNet-style matrix files;
- the shipped demo scene as a benchmark suite: ``demo_suite`` (in memory), ``demo_suite_folder``
  (what ``finder world suite`` writes).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from finder.geometry import camera_pose_look_at
from finder.scene import imageio
from finder.scene.model import Frame, Intrinsics, Room, Scene
from finder.scene.native import write_scene_index

BOX_MIN, BOX_MAX = (-0.2, -0.2, 0.6), (0.2, 0.2, 1.0)  # the object every tiny_scene frame looks at


# ---------------------------------------------------------------- poses and matrix files
def upright_pose(yaw: float = 0.0, t=(0.0, 0.0, 1.5)) -> np.ndarray:
    """Camera-to-world of an OpenCV camera looking horizontally in a z-up world (yaw 0: along +x)."""
    fwd = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    down = np.array([0.0, 0.0, -1.0])
    P = np.eye(4)
    P[:3, :3] = np.column_stack([np.cross(down, fwd), down, fwd])
    P[:3, 3] = t
    return P


def matrix_text(M: np.ndarray, fmt: str = "{:.6f}") -> str:
    """A matrix as ScanNet writes poses and intrinsics: one row a line, values split by spaces."""
    return "\n".join(" ".join(fmt.format(v) for v in row) for row in M) + "\n"


# ---------------------------------------------------------------- scenes in memory
def fake_scene(
    poses: Iterable[np.ndarray],
    K: Intrinsics,
    *,
    name: str = "fake",
    frame_fields: Sequence[dict] | None = None,
    **scene_fields,
) -> Scene:
    """A scene held in memory: one frame per pose, placeholder file names (``c<i>.png``,
    ``d<i>.png``, never read), the same intrinsics for colour and depth, millimetre depth.
    ``frame_fields[i]`` adds fields to frame i (``room``, ``floor``); ``scene_fields`` to the scene."""
    frames = [
        Frame(
            index=i,
            color_path=Path(f"c{i}.png"),
            depth_path=Path(f"d{i}.png"),
            pose=pose,
            **(frame_fields[i] if frame_fields else {}),
        )
        for i, pose in enumerate(poses)
    ]
    return Scene(
        name=name,
        root=Path("."),
        frames=frames,
        color_intrinsics=K,
        depth_intrinsics=K,
        depth_scale=1000.0,
        **scene_fields,
    )


def tiny_scene(tmp: Path, n: int = 3, size=(64, 48)) -> Scene:
    """``n`` frames on a circle of radius 2 m, all looking at the box BOX_MIN..BOX_MAX."""
    w, h = size
    K = Intrinsics.from_fov(w, h, 70)
    frames = []
    for i in range(n):
        a = 2 * np.pi * i / n
        pose = camera_pose_look_at((2 * np.cos(a), 2 * np.sin(a), 1.2), (0, 0, 0.8))
        rgb = np.full((h, w, 3), 40 + 30 * i, np.uint8)
        cp, dp = tmp / f"c{i}.png", tmp / f"d{i}.png"
        Image.fromarray(rgb).save(cp)
        Image.fromarray(np.full((h, w), 2000, np.uint16)).save(dp)
        frames.append(Frame(index=i, color_path=cp, depth_path=dp, pose=pose, room="kitchen_1", floor=0))
    rooms = [
        Room(name="kitchen_1", category="kitchen", box=(-3, -3, 3, 3)),
        Room(name="bedroom_1", category="bedroom", box=(3, -3, 6, 3)),
    ]
    return Scene(
        name="tiny", root=tmp, frames=frames, color_intrinsics=K, depth_intrinsics=K, depth_scale=1000.0, rooms=rooms
    )


# ---------------------------------------------------------------- native scene folders
@dataclass
class View:
    """One frame of ``write_native_scene``: its pose and images (depth in metres)."""

    pose: np.ndarray
    color: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (h, w) metres, 0 = invalid
    instance: np.ndarray | None = None  # (H, W) instance ids
    timestamp: float | None = None
    room: str | None = None
    floor: int | None = None


def write_native_scene(
    root: Path,
    views: Iterable[View],
    *,
    color_intrinsics: Intrinsics,
    name: str,
    stem: str = "{i:06d}",
    color_ext: str = "png",
    depth_png_scale: float = 1000.0,
    **index,
) -> Path:
    """Write ``views`` as a native scene under ``root``: ``color/<stem>.<color_ext>``,
    ``depth/<stem>.png`` (at ``depth_png_scale`` units per metre) and, for views with one,
    ``instance/<stem>.png``; then the index (``index``: ``write_scene_index``'s other arguments,
    e.g. ``depth_intrinsics``, ``depth_scale``, ``rooms``, ``instance_labels``)."""
    root, views = Path(root), list(views)
    subs = ["color", "depth"] + (["instance"] if any(v.instance is not None for v in views) else [])
    for sub in subs:
        (root / sub).mkdir(parents=True, exist_ok=True)
    frames = []
    for i, v in enumerate(views):
        s = stem.format(i=i)
        c, d = root / f"color/{s}.{color_ext}", root / f"depth/{s}.png"
        imageio.write_color(c, v.color)
        imageio.write_depth(d, v.depth, depth_png_scale)
        m = None
        if v.instance is not None:
            m = root / f"instance/{s}.png"
            imageio.write_instance(m, v.instance)
        frames.append(
            Frame(
                index=i,
                color_path=c,
                depth_path=d,
                pose=v.pose,
                timestamp=v.timestamp,
                instance_path=m,
                room=v.room,
                floor=v.floor,
            )
        )
    write_scene_index(root, name=name, frames=frames, color_intrinsics=color_intrinsics, **index)
    return root


# ---------------------------------------------------------------- the demo scene as a suite
def demo_suite():
    """The shipped demo scene as a one-scene benchmark suite, in memory."""
    from finder.find_cli import demo_scene_path
    from finder.world.queries.basic import read_queries
    from finder.world.suites import Suite, SuiteSceneData

    root = demo_scene_path()
    data = SuiteSceneData("demo", root, read_queries(root / "queries.jsonl"), [])
    return Suite("demo-suite", 1, root, [data])


def demo_suite_folder(root: Path) -> Path:
    """A one-scene suite folder over the shipped demo scene (what `finder world suite` writes)."""
    from finder.find_cli import demo_scene_path

    root.mkdir()
    (root / "demo").symlink_to(demo_scene_path(), target_is_directory=True)
    (root / "suite.json").write_text(json.dumps({"name": "demo-suite", "version": 1, "scenes": [{"name": "demo"}]}))
    return root


TINY_K = Intrinsics(fx=4.0, fy=4.0, cx=3.5, cy=2.5, width=8, height=6)


def tiny_native_scene(root: Path, n: int = 3) -> Path:
    """A clean native scene of ``n`` upright cameras: 8x6 colour, depth at 2 m and an instance mask
    of one mug per frame (the base that bad-input tests break one part of)."""
    views = [
        View(
            upright_pose(t=(i, 0, 1.2)),
            color=np.full((6, 8, 3), 90, np.uint8),
            depth=np.full((6, 8), 2.0),
            instance=np.ones((6, 8), np.int32),
        )
        for i in range(n)
    ]
    return write_native_scene(root, views, color_intrinsics=TINY_K, name="bad", stem="{i}", instance_labels={1: "mug"})
