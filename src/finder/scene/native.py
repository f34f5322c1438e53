"""Finder's native scene format: what the world generator and user converters write.

Layout (all paths relative to the scene folder)::

    scene.json          metadata, intrinsics, rooms, objects, instance labels
    frames.jsonl        one JSON object per frame (the frame index)
    color/000000.jpg    RGB (jpg or png)
    depth/000000.png    16-bit depth, raw / depth_scale = metres, 0 = invalid
    instance/000000.png optional 16-bit instance ids (colour resolution), 0 = none

``scene.json``::

    {"format": "finder-scene", "version": 1, "name": "...",
     "depth_scale": 1000.0,
     "intrinsics": {"color": {fx, fy, cx, cy, width, height}, "depth": {...}},
     "rooms": [Room...], "objects": [GTObject...],
     "instance_labels": {"17": "mug", ...}, "metadata": {...}}

``frames.jsonl`` lines::

    {"index": 0, "timestamp": 0.0, "color": "color/000000.jpg", "depth": "depth/000000.png",
     "instance": "instance/000000.png", "pose": [16 floats, row-major camera-to-world],
     "room": "kitchen", "floor": 0}

Poses are camera-to-world in the OpenCV camera convention, world z-up, metres.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from finder.errors import SceneError
from finder.registry import register
from finder.scene.model import Frame, GTObject, Intrinsics, Room, Scene

FORMAT_TAG = "finder-scene"
VERSION = 1


def _frame_record(f: Frame, root: Path) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "index": f.index,
        "timestamp": f.timestamp,
        "color": str(Path(f.color_path).relative_to(root)) if Path(f.color_path).is_absolute() else str(f.color_path),
        "depth": str(Path(f.depth_path).relative_to(root)) if Path(f.depth_path).is_absolute() else str(f.depth_path),
        "pose": [round(float(x), 7) for x in np.asarray(f.pose).reshape(-1)],
    }
    if f.instance_path is not None:
        p = Path(f.instance_path)
        rec["instance"] = str(p.relative_to(root)) if p.is_absolute() else str(p)
    if f.room is not None:
        rec["room"] = f.room
    if f.floor is not None:
        rec["floor"] = f.floor
    return rec


def write_scene_index(
    root: Path,
    *,
    name: str,
    frames: Iterable[Frame],
    color_intrinsics: Intrinsics,
    depth_intrinsics: Intrinsics | None = None,
    depth_scale: float = 1000.0,
    rooms: Iterable[Room] = (),
    objects: Iterable[GTObject] = (),
    instance_labels: dict[int, str] | None = None,
    metadata: dict[str, Any] | None = None,
) -> None:
    """Write ``scene.json`` and ``frames.jsonl`` (images are written by the caller)."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    meta = {
        "format": FORMAT_TAG,
        "version": VERSION,
        "name": name,
        "depth_scale": depth_scale,
        "intrinsics": {
            "color": color_intrinsics.model_dump(),
            "depth": (depth_intrinsics or color_intrinsics).model_dump(),
        },
        "rooms": [r.model_dump(exclude_none=True) for r in rooms],
        "objects": [o.model_dump() for o in objects],
        "instance_labels": {str(k): v for k, v in sorted((instance_labels or {}).items())},
        "metadata": metadata or {},
    }
    (root / "scene.json").write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    with open(root / "frames.jsonl", "w") as fh:
        for f in frames:
            fh.write(json.dumps(_frame_record(f, root), sort_keys=True) + "\n")


def _parse_frame(rec: dict[str, Any], root: Path, line_no: int) -> Frame:
    try:
        from finder.scene.formats._common import pose_from_values

        # 16 values (4x4) documented; 12 (3x4) and 7 (tx ty tz qx qy qz qw) accepted too
        pose = pose_from_values(rec["pose"], f"frames.jsonl line {line_no}")
        return Frame(
            index=int(rec["index"]),
            color_path=root / rec["color"],
            depth_path=root / rec["depth"],
            pose=pose,
            timestamp=None if rec.get("timestamp") is None else float(rec["timestamp"]),
            instance_path=(root / rec["instance"]) if rec.get("instance") else None,
            room=rec.get("room"),
            floor=rec.get("floor"),
        )
    except (KeyError, TypeError, ValueError) as e:
        raise SceneError(
            f"{root / 'frames.jsonl'} line {line_no}: bad frame record ({e})",
            "each line needs index, color, depth and a pose (16 values row-major camera-to-world)",
        ) from e


@register("scene_format", "native")
class NativeFormat:
    """Finder's own documented format (see module docstring)."""

    name = "native"

    @staticmethod
    def detect(path: Path) -> bool:
        return (Path(path) / "scene.json").is_file() and (Path(path) / "frames.jsonl").is_file()

    @staticmethod
    def load_raw(path: Path) -> Scene:
        """Parse the index; frames are not validated here (see ``finder.scene.validate``)."""
        from finder.scene.formats._common import read_json_object

        root = Path(path).resolve()
        meta_file = root / "scene.json"
        meta = read_json_object(meta_file)
        if meta.get("format") != FORMAT_TAG:
            raise SceneError(f"{meta_file}: 'format' is {meta.get('format')!r}, expected {FORMAT_TAG!r}")
        try:
            color_k = _intrinsics(meta, "color", meta_file)
            depth_k = _intrinsics(meta, "depth", meta_file) if "depth" in meta["intrinsics"] else color_k
            rooms = [Room(**r) for r in meta.get("rooms", [])]
            objects = [GTObject(**o) for o in meta.get("objects", [])]
            labels = {int(k): str(v) for k, v in meta.get("instance_labels", {}).items()}
            depth_scale = float(meta.get("depth_scale", 1000.0))
            metadata = dict(meta.get("metadata", {}))
        except (AttributeError, KeyError, TypeError, ValueError) as e:
            raise SceneError(f"{meta_file}: invalid metadata ({e})") from e
        frames = []
        try:
            with open(root / "frames.jsonl") as fh:
                for i, line in enumerate(fh, 1):
                    if line.strip():
                        frames.append(_parse_frame(_json_line(line, root, i), root, i))
        except UnicodeDecodeError as e:
            raise SceneError(f"{root / 'frames.jsonl'} is not UTF-8 text: {e}") from e
        return Scene(
            name=meta.get("name", root.name),
            root=root,
            frames=frames,
            color_intrinsics=color_k,
            depth_intrinsics=depth_k,
            depth_scale=depth_scale,
            source_format="native",
            rooms=rooms,
            objects=objects,
            instance_labels=labels,
            metadata=metadata,
        )


def _intrinsics(meta: dict[str, Any], which: str, meta_file: Path) -> Intrinsics:
    values = meta["intrinsics"][which]
    if not isinstance(values, dict):
        raise SceneError(f"{meta_file}: intrinsics.{which} must be an object of fx, fy, cx, cy, width, height")
    return Intrinsics.checked(f"{meta_file} intrinsics.{which}", **values)


def _json_line(line: str, root: Path, line_no: int) -> Any:
    try:
        return json.loads(line)
    except json.JSONDecodeError as e:
        raise SceneError(f"{root / 'frames.jsonl'} line {line_no} is not valid JSON: {e}") from e
