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
from array import array
from collections.abc import Iterable
from itertools import islice
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from pydantic import ValidationError

from finder import limits
from finder.errors import SceneError
from finder.scene.columns import Labels, PathColumnBuilder
from finder.scene.formats._common import check_frame_count
from finder.scene.frames import STREAMS, FrameTable
from finder.scene.model import Frame, GTObject, Intrinsics, Room, Scene
from finder.scene.parts import split_metadata
from finder.scene.scene_format import SceneFormat, register_format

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


_FIELDS = frozenset({"index", "timestamp", "color", "depth", "instance", "pose", "room", "floor"})


def _floor(value: Any, root: Path, line_no: int) -> int | None:
    """A frame's floor: a whole number or None (a SceneError naming the line otherwise)."""
    if value is None or type(value) is int:
        return value
    if type(value) is float and value.is_integer():
        return int(value)
    raise SceneError(
        f"{root / 'frames.jsonl'} line {line_no}: floor is {value!r:.40}, not a whole number",
        "give each frame's floor as a whole number (0 for the ground floor) or null",
    )


def _bad_record(root: Path, line_no: int, e: Exception) -> SceneError:
    return SceneError(
        f"{root / 'frames.jsonl'} line {line_no}: bad frame record ({e})",
        "each line needs index, color, depth and a pose (16 values row-major camera-to-world)",
    )


def _parse_frame(rec: dict[str, Any], root: Path, line_no: int) -> Frame:
    """One record as a Frame (what ``FrameIndexReader`` stores as columns, for one line)."""
    try:
        from finder.scene.formats._common import pose_from_values

        # 16 values (4x4) documented; 12 (3x4) and 7 (tx ty tz qx qy qz qw) accepted too
        pose = pose_from_values(rec["pose"], f"frames.jsonl line {line_no}")
        index = rec["index"]
        if isinstance(index, float) and not index.is_integer():
            raise ValueError(f"index {index} is not a whole number")
        return Frame(
            index=int(index),
            color_path=root / rec["color"],
            depth_path=root / rec["depth"],
            pose=pose,
            timestamp=None if rec.get("timestamp") is None else float(rec["timestamp"]),
            instance_path=(root / rec["instance"]) if rec.get("instance") else None,
            room=rec.get("room"),
            floor=_floor(rec.get("floor"), root, line_no),
        )
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise _bad_record(root, line_no, e) from e


class FrameIndexReader:
    """Reads ``frames.jsonl`` into a FrameTable, ``CHUNK`` lines at a time: one ``json.loads`` per
    chunk, the poses of a chunk as one array, paths kept as templates while names follow the frame
    index. Memory is the table plus one chunk, however long the recording. A record the fast path
    cannot take (a 12- or 7-value pose, a bad value) goes through ``_parse_frame``, which accepts the
    same records and names the line of a bad one."""

    CHUNK = 2048

    def __init__(self, root: Path):
        self.root = root
        # compact columns while reading (no Python object per frame is kept)
        self.index = array("q")
        self.poses = np.zeros((0, 4, 4))  # sized once the lines are counted (no copy per chunk)
        self.n = 0
        self.timestamps = array("d")
        self.has_time = array("b")
        self.rooms = Labels.empty()
        self.floors = Labels.empty()
        self.paths = {s: PathColumnBuilder(root) for s in STREAMS}

    def read(self) -> FrameTable:
        path = self.root / "frames.jsonl"
        try:
            with open(path, "rb") as fb:  # every line holds at most one frame: size the poses once
                n_lines = sum(b.count(b"\n") for b in iter(lambda: fb.read(1 << 20), b""))
                fb.seek(max(0, fb.tell() - 1))
                n_lines += fb.read(1) not in (b"\n", b"")
                if n_lines > limits.MAX_FRAMES:  # refused before a pose is allocated; blank lines are no frames
                    fb.seek(0)
                    check_frame_count(sum(1 for line in fb if line.strip()), str(path))
            self.poses = np.empty((n_lines, 4, 4))
            with open(path) as fh:
                first = 1  # line number of the chunk's first line
                while lines := list(islice(fh, self.CHUNK)):
                    numbered = list(zip(range(first, first + len(lines)), lines))
                    if any(map(str.isspace, lines)):  # rare: drop blank lines, keep the numbers
                        numbered = [(n, line) for n, line in numbered if line.strip()]
                    if numbered:
                        self._chunk(numbered)
                    first += len(lines)
        except UnicodeDecodeError as e:
            raise SceneError(f"{path} is not UTF-8 text: {e}", "write frames.jsonl as UTF-8 text") from e
        return FrameTable(
            np.frombuffer(self.index, dtype=np.int64).copy(),
            self.poses if self.n == len(self.poses) else self.poses[: self.n].copy(),
            np.frombuffer(self.timestamps, dtype=np.float64).copy(),
            np.frombuffer(self.has_time, dtype=np.int8).astype(bool),
            self.rooms.frozen(),
            self.floors.frozen(),
            {s: b.build() for s, b in self.paths.items()},
        )

    def _chunk(self, block: list[tuple[int, str]]) -> None:
        try:
            recs = json.loads("[" + ",".join(line for _, line in block) + "]")
        except (json.JSONDecodeError, RecursionError):  # RecursionError: a line too deep, or lines left open
            recs = None
        if recs is None or len(recs) != len(block) or not all(type(r) is dict for r in recs):
            recs = [_json_line(line, self.root, n) for n, line in block]  # line by line: names a bad line
        else:  # the known fields are flat, or refused below: only a line with other fields may nest deeper
            for (n, line), r in zip(block, recs):
                if not _FIELDS.issuperset(r) and line.count("[") + line.count("{") > limits.MAX_JSON_DEPTH:
                    _json_line(line, self.root, n)  # refuses it naming the limit (or reads it again)
        try:
            cols = _columns(recs)
        except (AttributeError, KeyError, TypeError, ValueError, OverflowError):
            cols = None
        if cols is None:  # a record the fast path does not take: each through _parse_frame
            cols = self._checked_columns(recs, [n for n, _ in block])
        idx, poses, ts, colors, depths, insts = cols
        check_frame_count(self.n + len(poses), str(self.root / "frames.jsonl"))  # lines ending in a lone \r
        try:
            self.index.extend(idx)
        except OverflowError:
            k = next(i for i, v in enumerate(idx) if not -(2**63) <= v < 2**63)
            raise SceneError(
                f"{self.root / 'frames.jsonl'} line {block[k][0]}: frame index {idx[k]} is out of range",
                "number frames from 0 (indices must fit in 64 bits)",
            ) from None
        if self.n + len(poses) > len(self.poses):  # more lines than newlines counted (lone \r endings)
            grown = np.empty((max(2 * len(self.poses), self.n + len(poses)), 4, 4))
            grown[: self.n] = self.poses[: self.n]
            self.poses = grown
        self.poses[self.n : self.n + len(poses)] = poses.reshape(-1, 4, 4)
        self.n += len(poses)
        self.timestamps.extend(np.nan if t is None else t for t in ts)
        self.has_time.extend(t is not None for t in ts)
        self._labels(self.rooms, [r.get("room") for r in recs], block, "room")
        floors = [r.get("floor") for r in recs]
        if not all(v is None or type(v) is int for v in floors):
            floors = [_floor(v, self.root, n) for v, (n, _) in zip(floors, block)]
        self._labels(self.floors, floors, block, "floor")
        self.paths["color"].add_many(colors, idx)
        self.paths["depth"].add_many(depths, idx)
        self.paths["instance"].add_many(insts, idx)

    def _labels(self, column: Labels, values: list[Any], block: list[tuple[int, str]], what: str) -> None:
        try:
            column.extend(values)
        except TypeError:
            k = next(i for i, v in enumerate(values) if not isinstance(v, str | int | float | None))
            raise SceneError(
                f"{self.root / 'frames.jsonl'} line {block[k][0]}: {what} is {values[k]!r:.60}",
                f"give each frame's {what} as a string, a number or null",
            ) from None

    def _checked_columns(self, recs: list[Any], lines: list[int]) -> _Columns:
        frames = [_parse_frame(r, self.root, n) for r, n in zip(recs, lines)]
        return (
            [f.index for f in frames],
            np.stack([f.pose for f in frames]).reshape(-1, 16),
            [f.timestamp for f in frames],
            [r["color"] for r in recs],
            [r["depth"] for r in recs],
            [r.get("instance") or None for r in recs],
        )


_Columns = tuple[list[int], np.ndarray, list[float | None], list[str], list[str], list[str | None]]


def _columns(recs: list[dict[str, Any]]) -> _Columns | None:
    """A chunk's columns when every record is the documented kind (a 16-value pose, string paths),
    else None (``_parse_frame`` then decides, record by record)."""
    if not all(type(p := r.get("pose")) is list and len(p) == 16 for r in recs):
        return None
    poses = np.array([r["pose"] for r in recs], dtype=np.float64)
    if not all(type(r["index"]) is int for r in recs):
        return None
    idx = [r["index"] for r in recs]
    colors, depths = [r["color"] for r in recs], [r["depth"] for r in recs]
    insts = [r.get("instance") or None for r in recs]
    ts = [None if (t := r.get("timestamp")) is None else float(t) for r in recs]
    strings = all(type(v) is str for v in colors) and all(type(v) is str for v in depths)
    if poses.shape != (len(recs), 16) or not strings or not all(v is None or type(v) is str for v in insts):
        return None
    return idx, poses, ts, colors, depths, insts


@register_format
class NativeFormat(SceneFormat):
    """Finder's own documented format (see module docstring)."""

    name = "native"

    @staticmethod
    def detect(path: Path) -> bool:
        return (Path(path) / "scene.json").is_file() and (Path(path) / "frames.jsonl").is_file()

    @staticmethod
    def load(path: Path) -> Scene:
        """Parse the index; frames are not validated here (see ``finder.scene.validate``)."""
        from finder.scene.formats._common import read_json_object

        root = Path(path).resolve()
        meta_file = root / "scene.json"
        meta = read_json_object(meta_file)
        if meta.get("format") != FORMAT_TAG:
            raise SceneError(
                f"{meta_file}: 'format' is {meta.get('format')!r}, expected {FORMAT_TAG!r}",
                f'a native scene.json starts {{"format": "{FORMAT_TAG}", "version": {VERSION}, ...}}',
            )
        try:
            color_k = _intrinsics(meta, "color", meta_file)
            depth_k = _intrinsics(meta, "depth", meta_file) if "depth" in meta["intrinsics"] else color_k
            rooms = _models(Room, meta.get("rooms", []), "rooms", meta_file, _ROOM_FIX)
            objects = _models(GTObject, meta.get("objects", []), "objects", meta_file, _OBJECT_FIX)
            labels = {int(k): str(v) for k, v in meta.get("instance_labels", {}).items()}
            depth_scale = float(meta.get("depth_scale", 1000.0))
            metadata = dict(meta.get("metadata", {}))
        except (AttributeError, KeyError, TypeError, ValueError, OverflowError) as e:
            raise SceneError(
                f"{meta_file}: invalid metadata ({e})",
                "scene.json needs intrinsics.color (fx, fy, cx, cy, width, height); rooms and objects are "
                "lists of objects, instance_labels an object of id: label",
            ) from e
        _unique(meta_file, "rooms", [r.name for r in rooms], "name", "give every room its own name")
        _unique(meta_file, "objects", [o.id for o in objects], "id", "give every object its own id")
        name = root.name if meta.get("name") is None else meta["name"]
        if not isinstance(name, str):
            raise SceneError(f"{meta_file}: name is {name!r:.40}, not a string", 'write the name as "name": "my_flat"')
        if not isinstance(metadata.get("up_axis", ""), str):
            raise SceneError(
                f"{meta_file}: metadata.up_axis is {metadata['up_axis']!r:.40}, not a string",
                'write it as "+z" (the world axis that points up), or leave it out for Finder to guess',
            )
        parts = split_metadata(metadata, str(meta_file))
        frames = FrameIndexReader(root).read()
        return Scene(
            name=name,
            root=root,
            frames=frames,
            color_intrinsics=color_k,
            depth_intrinsics=depth_k,
            depth_scale=depth_scale,
            source_format="native",
            rooms=rooms,
            objects=objects,
            instance_labels=labels,
            **parts,
        )


_ROOM_FIX = (
    'each room is {"name": ..., "floor": 0, "polygon": [[x, y], ...]} or {"name": ..., "box": [xmin, ymin, xmax, ymax]}'
)
_OBJECT_FIX = 'each object is {"id": 1, "category": ..., "centroid": [x, y, z], "bbox_min": [...], "bbox_max": [...]}'
_M = TypeVar("_M", Room, GTObject)


def _models(cls: type[_M], items: Any, what: str, meta_file: Path, fix: str) -> list[_M]:
    """``scene.json``'s rooms or objects, with a one-line SceneError naming the entry and the field."""
    if not isinstance(items, list):
        raise SceneError(f"{meta_file}: {what} is a JSON {type(items).__name__}, not a list", fix)
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise SceneError(f"{meta_file}: {what}[{i}] is a JSON {type(item).__name__}, not an object", fix)
        try:
            out.append(cls(**item))
        except ValidationError as e:
            err = e.errors()[0]
            loc = ".".join(map(str, err["loc"]))
            name = f" ({item['name']!r:.40})" if isinstance(item.get("name"), str) else ""
            msg = err["msg"].removeprefix("Value error, ")
            raise SceneError(f"{meta_file}: {what}[{i}]{name}: {loc + ': ' if loc else ''}{msg}", fix) from None
    return out


def _unique(meta_file: Path, what: str, keys: list[Any], key: str, fix: str) -> None:
    seen: set[Any] = set()
    for i, k in enumerate(keys):
        if k in seen:
            raise SceneError(f"{meta_file}: {what}[{i}] repeats the {key} {k!r}", fix)
        seen.add(k)


def _intrinsics(meta: dict[str, Any], which: str, meta_file: Path) -> Intrinsics:
    values = meta["intrinsics"][which]
    if not isinstance(values, dict):
        raise SceneError(
            f"{meta_file}: intrinsics.{which} must be an object of fx, fy, cx, cy, width, height",
            f'write intrinsics.{which} as {{"fx": ..., "fy": ..., "cx": ..., "cy": ..., "width": ..., "height": ...}}',
        )
    return Intrinsics.checked(f"{meta_file} intrinsics.{which}", **values)


def _json_line(line: str, root: Path, line_no: int) -> Any:
    """One line of frames.jsonl, parsed under ``finder.limits.MAX_JSON_DEPTH``."""
    from finder.scene.formats._common import loads_scene_json

    return loads_scene_json(
        line,
        f"{root / 'frames.jsonl'} line {line_no}",
        'write each line as one JSON object: {"index": 0, "color": ..., "depth": ..., "pose": [16 numbers]}',
    )
