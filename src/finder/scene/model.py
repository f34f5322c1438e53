"""The scene model: a stream of posed RGB-D frames, rooms and (optional) ground truth.

Conventions (all loaders convert to these):
- metres; the native format and the world generator use a z-up world, while the ScanNet,
  Replica and TUM loaders keep the dataset's own world frame and record their guess of
  the up axis in ``scene.up_axis``;
- ``Frame.pose`` is camera-to-world, 4x4, OpenCV camera axes (x right, y down, z forward);
- depth images are stored raw; ``depth_m = raw / scene.depth_scale`` and 0 means no reading;
- colour and depth may have different resolutions, each with its own intrinsics;
- instance masks (optional) are integer images in colour resolution, 0 = background,
  with a scene-wide id -> label table.

Images load lazily through a bounded LRU cache, so building the frame index of a
scene of thousands of frames reads no image at all. The index itself is a ``FrameTable``
(``finder.scene.frames``): columns of numpy arrays, a ``Frame`` made on access, so a day-long
recording of 100,000 frames holds no Python object per frame. The first read of a frame runs the
deep per-frame check of ``finder scene check`` (``Scene.check_frame``); a frame failing it
is recorded in ``Scene.unreadable`` and its image accessors raise ``FrameReadError``.

A scene can grow while queries run (``Scene.append_frame``, ``finder.scene.live``): a query
works on ``Scene.snapshot()``, the frames arrived so far, which later appends never change.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from finder.errors import SceneError
from finder.scene.frames import Frame, FrameRow, FrameTable
from finder.scene.parts import DayInfo, Interval, Wall, join_metadata

__all__ = ["Frame", "FrameTable", "GTObject", "ImageCache", "Intrinsics", "Room", "Scene", "SkippedFrame"]


class Intrinsics(BaseModel):
    """Pinhole intrinsics for an image of ``width`` x ``height`` pixels."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    fx: float = Field(gt=0, allow_inf_nan=False)
    fy: float = Field(gt=0, allow_inf_nan=False)
    cx: float = Field(allow_inf_nan=False)
    cy: float = Field(allow_inf_nan=False)
    width: int = Field(gt=0)
    height: int = Field(gt=0)

    @classmethod
    def checked(cls, source: str, **values: Any) -> Intrinsics:
        """``Intrinsics(**values)``, or a SceneError naming ``source`` and the bad field."""
        try:
            return cls(**values)
        except ValidationError as e:
            err = e.errors()[0]
            got = "" if err["type"] == "missing" else f" (got {err['input']!r})"
            raise SceneError(
                f"{source}: invalid intrinsics, {'.'.join(map(str, err['loc']))}: {err['msg']}{got}",
                "fx and fy must be finite and > 0, cx and cy finite, width and height > 0",
            ) from None

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1]], dtype=np.float64)

    @classmethod
    def from_matrix(cls, K: np.ndarray, width: int, height: int) -> Intrinsics:
        K = np.asarray(K, dtype=np.float64)
        return cls(fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2], width=int(width), height=int(height))

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_deg: float) -> Intrinsics:
        fx = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
        return cls(fx=fx, fy=fx, cx=(width - 1) / 2, cy=(height - 1) / 2, width=width, height=height)

    def scaled(self, width: int, height: int) -> Intrinsics:
        sx, sy = width / self.width, height / self.height
        return Intrinsics(
            fx=self.fx * sx,
            fy=self.fy * sy,
            cx=(self.cx + 0.5) * sx - 0.5,
            cy=(self.cy + 0.5) * sy - 0.5,
            width=width,
            height=height,
        )

    @property
    def hfov_deg(self) -> float:
        return math.degrees(2 * math.atan(self.width / (2 * self.fx)))


class Room(BaseModel):
    """A room: name, floor and footprint (polygon in the x-y plane, or an axis box)."""

    model_config = ConfigDict(extra="forbid")

    name: str
    floor: int = 0
    category: str | None = None  # e.g. "kitchen" when name is "kitchen_1"
    polygon: list[tuple[float, float]] | None = None
    box: tuple[float, float, float, float] | None = None  # xmin, ymin, xmax, ymax
    z_range: tuple[float, float] | None = None  # floor height, ceiling height

    @model_validator(mode="after")
    def _check_shape(self) -> Room:
        """A footprint that can hold a point: 3 or more finite corners, a box of positive size, a
        finite height range (a NaN corner or a one-point polygon would make every test false)."""
        if self.polygon is not None and (len(self.polygon) < 3 or not np.isfinite(self.polygon).all()):
            raise ValueError("polygon needs 3 or more corners [x, y] of finite numbers")
        if self.box is not None:
            x0, y0, x1, y1 = self.box
            if not (np.isfinite(self.box).all() and x0 < x1 and y0 < y1):
                raise ValueError("box must be finite [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax")
        if self.z_range is not None and not (np.isfinite(self.z_range).all() and self.z_range[0] < self.z_range[1]):
            raise ValueError("z_range must be finite [floor height, ceiling height] with floor < ceiling")
        return self

    def footprint(self) -> np.ndarray:
        """Footprint polygon as an (N, 2) array (a box becomes its 4 corners)."""
        if self.polygon:
            return np.asarray(self.polygon, dtype=np.float64)
        if self.box:
            x0, y0, x1, y1 = self.box
            return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)
        raise SceneError(
            f"room {self.name!r} has neither a polygon nor a box",
            'give the room a "polygon" of [x, y] corners or a "box" [xmin, ymin, xmax, ymax] in scene.json',
        )


class GTObject(BaseModel):
    """A ground-truth object (known for synthetic and annotated scenes)."""

    model_config = ConfigDict(extra="forbid")

    id: int
    category: str
    attributes: dict[str, str] = Field(default_factory=dict)  # color, material, size ...
    room: str | None = None
    support: int | None = None  # id of the object it stands on / in
    support_relation: str | None = None  # "on", "under", "inside", "against_wall" ...
    centroid: tuple[float, float, float]
    bbox_min: tuple[float, float, float]
    bbox_max: tuple[float, float, float]
    kind: str = "object"  # "furniture" | "object" | "structure"


@dataclass
class SkippedFrame:
    index: int
    reason: str  # short category, e.g. "non-finite pose", "missing depth file"
    detail: str = ""

    @property
    def warning(self) -> str:
        """One line for a result's warnings, e.g. "frame 12 skipped: unreadable color file (...)"."""
        return f"frame {self.index} skipped: {self.reason}" + (f" ({self.detail})" if self.detail else "")


class FrameReadError(SceneError):
    """A frame failed the deep check when first read (``Scene.check_frame``): skip that frame."""

    def __init__(self, skip: SkippedFrame):
        self.skip = skip
        super().__init__(skip.warning, "run `finder scene check` for every frame's problem")


class ImageCache:
    """Thread-safe LRU of decoded images bounded in bytes per kind of image.

    A key's kind is its first part (``("depth", 12)`` -> "depth"); each kind has its own LRU of
    at most ``max_bytes``, so one kind never pushes another out: at ScanNet resolution a colour
    image and an instance map (1296x968) are 3-4 times a depth map (640x480), and a detector
    reading them would otherwise evict the depth maps candidate formation reads every loop.
    """

    def __init__(self, max_bytes: int = 512 * 2**20):
        self.max_bytes = max_bytes
        self._kinds: dict[Any, OrderedDict[Any, np.ndarray]] = {}
        self._bytes: dict[Any, int] = {}
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    @staticmethod
    def _kind(key: Any) -> Any:
        return key[0] if isinstance(key, tuple) and key else None

    def get(self, key: Any, load: Callable[[], np.ndarray]) -> np.ndarray:
        kind = self._kind(key)
        with self._lock:
            items = self._kinds.get(kind)
            if items is not None and key in items:
                items.move_to_end(key)
                self.hits += 1
                return items[key]
        value = load()
        value.setflags(write=False)
        with self._lock:
            self.misses += 1
            items = self._kinds.setdefault(kind, OrderedDict())
            if key not in items:
                items[key] = value
                self._bytes[kind] = self._bytes.get(kind, 0) + value.nbytes
            while self._bytes[kind] > self.max_bytes and len(items) > 1:
                _, old = items.popitem(last=False)
                self._bytes[kind] -= old.nbytes
        return value

    @property
    def nbytes(self) -> int:
        return sum(self._bytes.values())

    def __len__(self) -> int:
        return sum(len(items) for items in self._kinds.values())


@dataclass
class Scene:
    """A posed RGB-D stream with rooms and optional ground truth.

    ``frames`` is always a ``FrameTable``: a list of frames given to the constructor, or assigned
    later (validation drops bad frames that way), is turned into one.

    The optional parts (``up_axis`` ... ``timeline``, see ``finder.scene.parts``) are what
    ``scene.json``'s ``"metadata"`` object holds; ``extra`` keeps the rest of it as written, and
    ``metadata`` shows the whole object again.
    """

    name: str
    root: Path
    frames: Sequence[Frame]
    color_intrinsics: Intrinsics
    depth_intrinsics: Intrinsics
    depth_scale: float  # raw depth units per metre (1000 for mm)
    source_format: str = "native"
    rooms: list[Room] = field(default_factory=list)
    objects: list[GTObject] = field(default_factory=list)
    instance_labels: dict[int, str] = field(default_factory=dict)
    skipped: list[SkippedFrame] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    up_axis: str | None = None  # the world axis pointing up ("+z", "-y", "oblique", "unknown"); None: not said
    up_vector: list[float] | None = None  # the loader's guess of the up direction (unit, 3 values)
    walls: list[Wall] | None = None  # physical wall pieces (the world generator's, doors cut out)
    day: DayInfo | None = None  # a recorded day: clock, visits, changes between them
    timeline: dict[int, list[Interval]] | None = None  # a recorded day: per object id where it was when
    extra: dict[str, Any] = field(default_factory=dict)  # the rest of scene.json's "metadata", as written
    allow_outside_paths: bool = False  # frame files may resolve outside ``root``
    unreadable: dict[int, SkippedFrame] = field(default_factory=dict)  # frames that failed the deep check
    cache: ImageCache = field(default_factory=ImageCache, repr=False)
    live: bool = False  # frames may be appended while queries run (``finder.scene.live``)
    _checked: set[int] = field(default_factory=set, init=False, repr=False)  # frames that passed it
    _memory: dict[int, dict[str, np.ndarray]] | None = field(default=None, init=False, repr=False)  # live images
    _live: Any = field(default=None, init=False, repr=False)  # a live scene's lock and folder (LiveState)
    _origin: Scene | None = field(default=None, init=False, repr=False)  # the live scene a snapshot is of

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "frames" and not isinstance(value, FrameTable):
            value = FrameTable.from_frames(value)
        object.__setattr__(self, name, value)

    def __post_init__(self) -> None:
        """Nothing to rebuild: lookups live in the table (kept so callers that replaced frames may call it)."""

    @property
    def metadata(self) -> dict[str, Any]:
        """``scene.json``'s ``"metadata"`` object: the typed parts and ``extra`` joined (a new dict, so
        read-only: set the fields themselves)."""
        return join_metadata(
            up_axis=self.up_axis,
            up_vector=self.up_vector,
            walls=self.walls,
            day=self.day,
            timeline=self.timeline,
            extra=self.extra,
        )

    @property
    def table(self) -> FrameTable:
        """The frame index as columns (``finder.scene.frames``): what scene-wide queries read."""
        assert isinstance(self.frames, FrameTable)
        return self.frames

    # ------------------------------------------------------------ index
    def __len__(self) -> int:
        return len(self.frames)

    def frame(self, index: int) -> Frame:
        table: FrameTable = self.frames  # type: ignore[assignment]  # always a table (__setattr__)
        row = table.row_of(index)
        if row < 0:
            raise SceneError(
                f"scene {self.name!r} has no usable frame {index}",
                "give a frame index the scene lists; `finder scene check` lists the frames it skipped",
            )
        return FrameRow(table, row)

    @property
    def frame_indices(self) -> list[int]:
        return self.table.indices.tolist()

    def has_frame(self, index: int) -> bool:
        """``index in frame_indices`` without building the list (a binary search of the table)."""
        return self.frames.row_of(index) >= 0  # type: ignore[attr-defined]  # always a table

    def poses(self) -> np.ndarray:
        """(N, 4, 4) camera-to-world poses of the usable frames (a copy)."""
        return np.array(self.table.poses)

    @property
    def has_instances(self) -> bool:
        return len(self.frames) > 0 and self.table.paths["instance"].complete

    def room(self, name: str) -> Room:
        for r in self.rooms:
            if r.name == name:
                return r
        known = ", ".join(r.name for r in self.rooms) or "none"
        raise SceneError(f"unknown room {name!r} in scene {self.name!r}", f"rooms in this scene: {known}")

    def object(self, obj_id: int) -> GTObject:
        for o in self.objects:
            if o.id == obj_id:
                return o
        known = f"ids {min(o.id for o in self.objects)}..{max(o.id for o in self.objects)}" if self.objects else "none"
        raise SceneError(
            f"scene {self.name!r} has no ground-truth object {obj_id}",
            f"give the id of one of the scene's objects (scene.json objects: {known})",
        )

    # ------------------------------------------------------------ images
    def read_image(self, kind: str, frame: Frame) -> np.ndarray:
        """Decode one image of ``frame`` ("color", "depth" or "instance"), bypassing the cache."""
        from finder.scene import imageio

        held = self._memory.get(frame.index) if self._memory is not None else None
        if held is not None and kind in held:  # a live frame kept in memory
            return held[kind]
        if kind == "color":
            return imageio.read_color(frame.color_path)
        if kind == "depth":
            return imageio.read_depth(frame.depth_path, self.depth_scale)
        if frame.instance_path is None:
            raise ValueError(f"frame {frame.index} has no instance image")
        return imageio.read_instance(frame.instance_path)

    def _cached(self, kind: str, frame: Frame) -> np.ndarray:
        held = self._memory.get(frame.index) if self._memory is not None else None
        if held is not None:  # a frame appended to a live scene without a folder: already decoded
            return held[kind]
        return self.cache.get((kind, frame.index), lambda: self.read_image(kind, frame))

    # ------------------------------------------------------------ a live scene (finder.scene.live)
    @classmethod
    def new_live(cls, name: str, color_intrinsics: Intrinsics, **options: Any) -> Scene:
        """An empty scene that grows with ``append_frame`` (``finder.scene.live.new_live_scene``)."""
        from finder.scene.live import new_live_scene

        return new_live_scene(name, color_intrinsics, **options)

    def append_frame(self, color: Any, depth: Any, pose: Any, **frame: Any) -> int:
        """Validate one posed RGB-D frame as ``finder scene check`` does and append it (a SceneError
        naming what is wrong otherwise); returns its index (``finder.scene.live.append_frame``)."""
        from finder.scene.live import append_frame

        return append_frame(self, color, depth, pose, **frame)

    def snapshot(self) -> Scene:
        """The frames arrived so far, fixed: what a query works on (``self`` when not live)."""
        from finder.scene.live import snapshot

        return snapshot(self) if self.live else self

    @property
    def origin(self) -> Scene:
        """The scene per-scene caches belong to: the live scene of a snapshot, else this one."""
        return self._origin if self._origin is not None else self

    def seen_until(self) -> dict[str, Any] | None:
        """A live scene or a snapshot of one: its last frame (index, timestamp) and frame count."""
        if not (self.live or self._origin is not None) or len(self.frames) == 0:
            return None
        last = self.table[len(self.frames) - 1]
        return {"frame": last.index, "timestamp": last.timestamp, "frames": len(self.frames)}

    def check_frame(self, index: int) -> None:
        """Run the deep check of ``finder scene check`` on frame ``index`` once, through the cache;
        raise FrameReadError (and record the frame in ``unreadable``) when it fails."""
        if index in self.unreadable:
            raise FrameReadError(self.unreadable[index])
        if index in self._checked:
            return
        from finder.scene.validate import frame_problem

        problem = frame_problem(self, self.frame(index), self._cached)
        if problem:
            self.unreadable[index] = SkippedFrame(index, *problem)
            raise FrameReadError(self.unreadable[index])
        self._checked.add(index)

    def color(self, index: int) -> np.ndarray:
        """(H, W, 3) uint8 RGB colour image of frame ``index``."""
        self.check_frame(index)
        return self._cached("color", self.frame(index))

    def depth(self, index: int) -> np.ndarray:
        """(H, W) float32 depth in metres (0 = no reading) in depth resolution."""
        self.check_frame(index)
        return self._cached("depth", self.frame(index))

    def instance(self, index: int) -> np.ndarray | None:
        """(H, W) int32 instance ids in colour resolution, or None when the scene has none."""
        if self.frame(index).instance_path is None:
            return None
        self.check_frame(index)
        return self._cached("instance", self.frame(index))
