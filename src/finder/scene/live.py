"""A live scene: a Scene that grows while queries run (issue 30).

``new_live_scene(name, intrinsics)`` makes an empty scene; ``append_frame`` (``Scene.append_frame``)
validates one posed RGB-D frame as ``finder scene check`` does (a finite rigid pose, image sizes
against the intrinsics, some depth reading, 16-bit or float depth, ...: ``finder.scene.validate``)
and appends it, or raises ``FrameRejected`` (a SceneError naming the input at fault and the fix).
The frame table grows in amortised O(1) (``FrameTable.append``); values derived from the frame
set with ``extend`` (the router's coverage features, the frames' places) grow by the new rows;
a frame appended is deep-checked once, here, never again when read. Frame indices increase
(the next index by default); any scene, one loaded from disk too, can grow this way.

Images. Without a folder they stay in memory, decoded (colour uint8, depth float32 metres, as
``Scene.color`` / ``Scene.depth`` give them: about 2 MB a 640x480 frame, 33 KB at 80x60). With a
``folder`` each frame is written there as Finder's native scene (``color/000012.png``,
``depth/000012.png`` 16-bit at ``depth_scale``, a ``frames.jsonl`` line; ``scene.json`` at
creation) and read back through the bounded image cache, so memory stays flat however long the
recording, and the folder is a finished native scene once recording stops (``finder scene check``
passes it; ``load_scene`` answers as the live scene did).

Snapshots. A query works on ``snapshot()``: a Scene whose frame table is a read-only head of the
frames arrived so far (views, no copy), sharing the images, the image cache and the deep-check
record. Appends and snapshots hold the scene's lock, so a query never sees a half-written frame,
nor one that arrives while it runs; ``Finder.find`` takes the snapshot itself and reports the
last frame it saw (``Scene.seen_until``) as ``FinderResult.seen_until``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
import uuid
from pathlib import Path
from typing import Any

import numpy as np

from finder import limits
from finder.errors import SceneError
from finder.scene.columns import Labels, PathColumn
from finder.scene.frames import FrameTable
from finder.scene.model import Frame, Intrinsics, Scene

__all__ = ["FrameRejected", "LiveState", "append_frame", "new_live_scene", "snapshot"]

_NEW_STATE = threading.Lock()  # making a scene live (its first append) happens once


class FrameRejected(SceneError):
    """A frame ``append_frame`` refused; ``field`` names the input at fault ("color", "depth",
    "pose", "intrinsics", "index", "timestamp", ...)."""

    def __init__(self, message: str, fix: str, field: str):
        super().__init__(message, fix)
        self.field = field


@dataclasses.dataclass
class LiveState:
    """A live scene's lock (appends and snapshots) and its folder (None: images in memory)."""

    folder: Path | None = None
    lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)


def _templates(root: Path) -> dict[str, PathColumn]:
    return {s: PathColumn(root, (f"{s}/", 6, ".png"), None) for s in ("color", "depth", "instance")}


def new_live_scene(
    name: str,
    color_intrinsics: Intrinsics,
    *,
    depth_intrinsics: Intrinsics | None = None,
    depth_scale: float = 1000.0,
    folder: Path | str | None = None,
    **fields: Any,
) -> Scene:
    """An empty live scene. ``fields``: other Scene fields (rooms, objects, instance_labels,
    up_axis ...). Without ``folder`` its ``root`` is ``live:NAME:ID``, no folder (caches keyed on
    the root never mix two recordings); with one, ``folder`` (created; it must not hold a scene)."""
    if not (math.isfinite(depth_scale) and depth_scale > 0):
        raise SceneError(
            f"depth_scale is {depth_scale:g}, not a positive number",
            "give the raw depth units per metre, e.g. 1000 for millimetres",
        )
    state = LiveState(Path(folder).resolve() if folder is not None else None)
    root = state.folder or Path(f"live:{name}:{uuid.uuid4().hex[:12]}")
    table = FrameTable(
        np.zeros(0, dtype=np.int64),
        np.zeros((0, 4, 4)),
        np.zeros(0),
        np.zeros(0, dtype=bool),
        Labels.empty().frozen(),
        Labels.empty().frozen(),
        _templates(root),
    )
    scene = Scene(
        name=name,
        root=root,
        frames=table,
        color_intrinsics=color_intrinsics,
        depth_intrinsics=depth_intrinsics or color_intrinsics,
        depth_scale=float(depth_scale),
        source_format="live",
        live=True,
        **fields,
    )
    if state.folder is not None:
        _start_folder(scene, state.folder)
    else:
        scene._memory = {}
    scene._live = state
    return scene


def _start_folder(scene: Scene, folder: Path) -> None:
    from finder.scene.native import write_scene_index

    if (folder / "scene.json").exists() or (folder / "frames.jsonl").exists():
        raise SceneError(
            f"{folder} already holds a scene",
            "give a new or empty folder for the live scene (load a finished one with load_scene)",
        )
    try:
        for sub in ("color", "depth", "instance"):
            (folder / sub).mkdir(parents=True, exist_ok=True)
        write_scene_index(
            folder,
            name=scene.name,
            frames=[],
            color_intrinsics=scene.color_intrinsics,
            depth_intrinsics=scene.depth_intrinsics,
            depth_scale=scene.depth_scale,
            rooms=scene.rooms,
            objects=scene.objects,
            instance_labels=scene.instance_labels,
            metadata=scene.metadata,
        )
    except OSError as e:
        raise SceneError(
            f"cannot write the live scene's folder {folder}: {e.strerror or e}", "give a writable folder"
        ) from None
    (folder / "frames.jsonl").touch()


def _state(scene: Scene) -> LiveState:
    """The scene's LiveState; a scene that was not live becomes live, its new frames in memory."""
    with _NEW_STATE:
        if scene._live is None:
            scene._live = LiveState()
            if scene._memory is None:
                scene._memory = {}
            scene.live = True
        return scene._live


# ---------------------------------------------------------------- checks of one frame
def _reject(where: str, what: str, fix: str, field: str) -> FrameRejected:
    return FrameRejected(f"{where} is refused: {what}", fix, field)


def _pose(pose: Any, where: str) -> np.ndarray:
    from finder.scene.validate import pose_problem

    try:
        p = np.asarray(pose, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise _reject(where, f"the pose is not numbers ({e})", _POSE_FIX, "pose") from None
    if p.size == 16:
        p = p.reshape(4, 4)
    problem = pose_problem(p)
    if problem:
        got = f"shape {p.shape}" if problem == "bad pose shape" else "values " + np.array2string(p, precision=3)
        raise _reject(where, f"{problem} ({got})", _POSE_FIX, "pose")
    return p


_POSE_FIX = (
    "send the camera-to-world pose as a rigid 4x4 matrix (16 numbers, row-major, a rotation and a translation "
    "in metres, bottom row 0 0 0 1) in OpenCV camera axes (x right, y down, z forward)"
)


def _color(color: Any, where: str) -> np.ndarray:
    rgb = np.asarray(color)
    if rgb.ndim == 3 and rgb.shape[2] == 4:  # RGBA: the alpha channel is no colour
        rgb = rgb[:, :, :3]
    if rgb.ndim != 3 or rgb.shape[2] != 3 or 0 in rgb.shape:
        raise _reject(where, f"the colour image has shape {rgb.shape}", "send an (height, width, 3) RGB image", "color")
    if rgb.dtype != np.uint8:
        raise _reject(where, f"the colour image holds {rgb.dtype} values", "send 8-bit RGB (uint8)", "color")
    out = np.array(rgb, order="C")  # a copy: the caller may reuse its buffer for the next frame
    out.setflags(write=False)
    return out


def _depth(depth: Any, scale: float, where: str) -> np.ndarray:
    """Metres as float32 (0 = no reading), as ``imageio.read_depth`` makes them."""
    raw = np.asarray(depth)
    fix = "send one (height, width) depth image: 16-bit integers (e.g. millimetres, depth_scale 1000) or float"
    if raw.ndim != 2 or 0 in raw.shape:
        raise _reject(where, f"the depth image has shape {raw.shape}", fix, "depth")
    if raw.dtype.kind not in "iuf" or (raw.dtype.kind in "iu" and raw.dtype.itemsize == 1):
        raise _reject(where, f"the depth image holds {raw.dtype} values; 8-bit cannot hold indoor depth", fix, "depth")
    if not (math.isfinite(scale) and scale > 0):
        raise _reject(where, f"depth_scale is {scale:g}", "give the raw depth units per metre (1 for metres)", "depth")
    d = raw.astype(np.float32)
    d /= np.float32(scale)
    d[~np.isfinite(d)] = 0.0
    d[d < 0] = 0.0
    return d


def _instance(instance: Any, where: str) -> np.ndarray | None:
    if instance is None:
        return None
    ids = np.asarray(instance)
    if ids.ndim != 2 or ids.dtype.kind not in "biu" or 0 in ids.shape:
        raise _reject(
            where,
            f"the instance image is {ids.dtype} of shape {ids.shape}",
            "send one (height, width) image of integer instance ids (0 = none) in colour resolution",
            "instance",
        )
    out = ids.astype(np.int32)
    out.setflags(write=False)
    return out


def _same_camera(scene: Scene, given: Intrinsics | None, which: str, where: str) -> None:
    have = scene.color_intrinsics if which == "color" else scene.depth_intrinsics
    if given is None:
        return
    a, b = given.model_dump(), have.model_dump()
    if any(abs(float(a[k]) - float(b[k])) > 1e-6 * max(1.0, abs(float(b[k]))) for k in b):
        raise _reject(
            where,
            f"its {which} intrinsics {a} differ from the scene's {b}",
            "a live scene has one camera: send frames of that camera, or create another scene for this one",
            "intrinsics" if which == "color" else "depth_intrinsics",
        )


def _labels(where: str, room: Any, floor: Any, timestamp: Any) -> float | None:
    if room is not None and not isinstance(room, str):
        raise _reject(where, f"room is {room!r:.40}", "give the room as a name (a string) or leave it out", "room")
    if floor is not None and type(floor) is not int:
        raise _reject(where, f"floor is {floor!r:.40}", "give the floor as a whole number or leave it out", "floor")
    if timestamp is None:
        return None
    try:
        t = float(timestamp)
    except (TypeError, ValueError):
        t = math.nan
    if not math.isfinite(t):
        raise _reject(
            where, f"timestamp is {timestamp!r:.40}", "give the time in seconds, a finite number", "timestamp"
        )
    return t


# ---------------------------------------------------------------- append, snapshot
def append_frame(
    scene: Scene,
    color: Any,
    depth: Any,
    pose: Any,
    *,
    timestamp: float | None = None,
    index: int | None = None,
    instance: Any = None,
    room: str | None = None,
    floor: int | None = None,
    intrinsics: Intrinsics | None = None,
    depth_intrinsics: Intrinsics | None = None,
    depth_scale: float | None = None,
) -> int:
    """Validate one frame (module docstring) and append it; returns its index. ``depth`` is raw:
    metres = raw / ``depth_scale`` (the scene's by default); ``intrinsics`` / ``depth_intrinsics``,
    when given, must be the scene's."""
    from finder.scene.validate import frame_problem

    state = _state(scene)
    where = f"frame {index}" if index is not None else "the frame"
    ts = _labels(where, room, floor, timestamp)
    _same_camera(scene, intrinsics, "color", where)
    _same_camera(scene, depth_intrinsics, "depth", where)
    p = _pose(pose, where)
    images = {
        "color": _color(color, where),
        "depth": _depth(depth, scene.depth_scale if depth_scale is None else depth_scale, where),
    }
    inst = _instance(instance, where)
    if inst is not None:
        images["instance"] = inst
    if state.folder is not None:  # what the folder will hold: depth at the scene's depth scale
        s = scene.depth_scale
        images["depth"] = (np.clip(np.round(images["depth"] * s), 0, 65535) / s).astype(np.float32)
    images["depth"].setflags(write=False)
    named = {s: Path(f"{where}'s {s} image") for s in images}  # what the check's messages name
    probe = Frame(0, named["color"], named["depth"], p, ts, named.get("instance"))
    problem = frame_problem(scene, probe, lambda kind, _f: images[kind])
    if problem:
        reason, detail = problem
        raise _reject(where, f"{reason}: {detail}", _PROBLEM_FIX.get(reason, _SIZE_FIX), _field(reason))
    with state.lock:
        idx = _next_index(scene, index)
        paths = {s: f"{s}/{idx:06d}.png" for s in images}
        if state.folder is not None:
            _write(state.folder, scene, idx, images, p, ts, paths, room, floor)
        else:
            assert scene._memory is not None
            scene._memory[idx] = images
        scene.table.append(idx, p, ts, room, floor, paths)
        scene._checked.add(idx)
    return idx


_SIZE_FIX = "send images of the sizes of the scene's intrinsics, or create a scene with this camera's intrinsics"
_PROBLEM_FIX = {
    "empty depth": "send a depth image with readings (0 means none); check its units against depth_scale",
}


def _field(reason: str) -> str:
    for name in ("color", "depth", "instance"):
        if name in reason:
            return name
    return "frame"


def _next_index(scene: Scene, index: int | None) -> int:
    """``index``, or the one after the last; it must come after every frame so far."""
    table = scene.table
    last = int(table.indices[-1]) if len(table) else None
    if len(table) + 1 > limits.MAX_FRAMES:
        raise _reject(
            f"frame {index if index is not None else len(table)}",
            f"scene {scene.name!r} holds {len(table):,} frames, the limit (finder.limits.MAX_FRAMES)",
            "start another live scene",
            "index",
        )
    if index is None:
        return 0 if last is None else last + 1
    if type(index) is not int and not (isinstance(index, np.integer)):
        raise _reject("the frame", f"index is {index!r:.40}", "give a whole number, or leave it out", "index")
    if last is not None and int(index) <= last:
        raise _reject(
            f"frame {index}",
            f"its index is not after the last frame's ({last})",
            f"frames of a live scene arrive in order: give an index above {last}, or leave it out",
            "index",
        )
    if not 0 <= int(index) < 2**62:
        raise _reject(f"frame {index}", "the index is out of range", "number frames from 0", "index")
    return int(index)


def _write(
    folder: Path,
    scene: Scene,
    idx: int,
    images: dict[str, np.ndarray],
    pose: np.ndarray,
    ts: float | None,
    paths: dict[str, str],
    room: str | None,
    floor: int | None,
) -> None:
    """Write one frame into the live scene's folder (PNG, fast compression) and its index line."""
    from PIL import Image

    try:
        Image.fromarray(images["color"]).save(folder / paths["color"], compress_level=1)
        raw = np.clip(np.round(images["depth"] * scene.depth_scale), 0, 65535).astype(np.uint16)
        Image.fromarray(raw).save(folder / paths["depth"], compress_level=1)
        if "instance" in images:
            Image.fromarray(np.clip(images["instance"], 0, 65535).astype(np.uint16)).save(
                folder / paths["instance"], compress_level=1
            )
        rec: dict[str, Any] = {"index": idx, "timestamp": ts, "pose": [float(x) for x in pose.reshape(-1)]}
        rec.update({s: p for s, p in paths.items()})
        rec.update({k: v for k, v in (("room", room), ("floor", floor)) if v is not None})
        with open(folder / "frames.jsonl", "a") as fh:
            fh.write(json.dumps(rec, sort_keys=True) + "\n")
    except OSError as e:
        raise SceneError(
            f"cannot write frame {idx} into the live scene's folder {folder}: {e.strerror or e}",
            "free disk space or give the scene a writable folder",
        ) from None


def snapshot(scene: Scene) -> Scene:
    """The frames of ``scene`` arrived so far, as a Scene that does not grow (module docstring)."""
    state = _state(scene)
    with state.lock:
        table = scene.table.head()
        skipped = list(scene.skipped)
    snap = dataclasses.replace(scene, frames=table, live=False, skipped=skipped, warnings=list(scene.warnings))
    snap._checked = scene._checked
    snap._memory = scene._memory
    snap._origin = scene.origin
    return snap
