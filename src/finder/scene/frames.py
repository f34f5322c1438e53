"""The frame index as columns, so a recording of 100,000 frames costs arrays, not objects.

``FrameTable`` holds every frame's index, pose, timestamp, room, floor and file paths in numpy
arrays (about 170 bytes a frame: the 4x4 pose is 128 of them); file paths are kept as one
template per image stream (``color/{index:06d}.jpg``) where the names follow the frame index, as
the world generator and most converters write them, else as one string per frame
(``finder.scene.columns``). A ``Frame`` is
made on access (``table[row]``, iteration) and reads its row: nothing per frame is stored.
Scene-wide queries (positions, viewing directions, timestamps) read the columns directly.

``Frame`` itself stays a plain dataclass for loaders and tests that build frames one by one;
``Scene`` turns any list of frames into a table.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, overload

import numpy as np

from finder.scene.columns import Labels, PathColumn, PathColumnBuilder


@dataclass
class Frame:
    """One posed RGB-D frame of the index. Paths are absolute; images are not read here."""

    index: int
    color_path: Path
    depth_path: Path
    pose: np.ndarray  # (4, 4) camera-to-world
    timestamp: float | None = None
    instance_path: Path | None = None
    room: str | None = None
    floor: int | None = None

    @property
    def position(self) -> np.ndarray:
        return self.pose[:3, 3]

    @property
    def forward(self) -> np.ndarray:
        return self.pose[:3, 2]


class FrameRow(Frame):
    """A frame of a FrameTable: its fields read (and writes go to) row ``row`` of the table."""

    __slots__ = ("_table", "_row")

    def __init__(self, table: FrameTable, row: int):  # no dataclass __init__: nothing is copied
        self._table = table
        self._row = row

    def __reduce__(self) -> tuple[Callable[..., Frame], tuple[Any, ...]]:  # a copy or pickle: a plain Frame
        t, r = self._table, self._row
        pose = np.array(t.poses[r])
        fields = (self.index, self.color_path, self.depth_path, pose, self.timestamp, self.instance_path)
        return Frame, (*fields, self.room, self.floor)

    index = property(
        lambda self: int(self._table.indices[self._row]), lambda self, v: self._table.set_index(self._row, v)
    )
    pose = property(lambda self: self._table.poses[self._row], lambda self, v: self._table.set_pose(self._row, v))
    timestamp = property(
        lambda self: self._table.timestamp(self._row), lambda self, v: self._table.set_timestamp(self._row, v)
    )
    room = property(
        lambda self: self._table.rooms.get(self._row), lambda self, v: self._table.set_label("rooms", self._row, v)
    )
    floor = property(
        lambda self: self._table.floors.get(self._row), lambda self, v: self._table.set_label("floors", self._row, v)
    )
    color_path = property(
        lambda self: self._table.path("color", self._row), lambda self, v: self._table.set_path("color", self._row, v)
    )
    depth_path = property(
        lambda self: self._table.path("depth", self._row), lambda self, v: self._table.set_path("depth", self._row, v)
    )
    instance_path = property(
        lambda self: self._table.path("instance", self._row),
        lambda self, v: self._table.set_path("instance", self._row, v),
    )


STREAMS = ("color", "depth", "instance")


class FrameTable(Sequence[Frame]):
    """Every frame of a scene as columns (module docstring). Rows keep the index's order.

    ``poses`` is read-only: a pose changes through ``frame.pose = ...`` (or ``set_pose``), which,
    like every write, bumps ``version`` so that caches of derived arrays (``derived``) rebuild.
    """

    def __init__(
        self,
        index: np.ndarray,
        poses: np.ndarray,
        timestamps: np.ndarray,
        has_time: np.ndarray,
        rooms: Labels,
        floors: Labels,
        paths: dict[str, PathColumn],
    ):
        self.indices = np.ascontiguousarray(index, dtype=np.int64).reshape(-1)
        self._poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 4, 4)
        self.poses = self._poses.view()
        self.poses.setflags(write=False)
        self.timestamps = np.asarray(timestamps, dtype=np.float64).reshape(-1)  # NaN where has_time is False
        self.has_time = np.asarray(has_time, dtype=bool).reshape(-1)
        self.rooms = rooms
        self.floors = floors
        self.paths = paths
        self.version = 0
        self._derived: dict[Any, tuple[int, Any]] = {}
        self._lookup: tuple[np.ndarray, np.ndarray | None, int | None] | None = None

    def __getstate__(self) -> dict[str, Any]:  # a pickle holds the columns, not the caches or views
        state = dict(self.__dict__)
        del state["poses"]
        state.update(_derived={}, _lookup=None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.poses = self._poses.view()
        self.poses.setflags(write=False)

    # ------------------------------------------------------------ building
    @classmethod
    def from_frames(cls, frames: Iterable[Frame]) -> FrameTable:
        """A table of ``frames`` (values are copied; later edits of those Frame objects are not seen)."""
        frames = list(frames)
        builders = {s: PathColumnBuilder(None) for s in STREAMS}
        for f in frames:
            idx = int(f.index)
            for s, p in (("color", f.color_path), ("depth", f.depth_path), ("instance", f.instance_path)):
                builders[s].add(None if p is None else str(p), idx)
        ts = [f.timestamp for f in frames]
        return cls(
            np.array([int(f.index) for f in frames], dtype=np.int64),
            np.array([np.asarray(f.pose, dtype=np.float64) for f in frames]).reshape(-1, 4, 4)
            if frames
            else np.zeros((0, 4, 4)),
            np.array([np.nan if t is None else float(t) for t in ts], dtype=np.float64),
            np.array([t is not None for t in ts], dtype=bool),
            Labels.encode(f.room for f in frames),
            Labels.encode(f.floor for f in frames),
            {s: b.build() for s, b in builders.items()},
        )

    def take(self, rows: Sequence[int] | np.ndarray) -> FrameTable:
        """A new table of ``rows`` (in that order)."""
        r = np.asarray(rows, dtype=np.int64).reshape(-1)
        return FrameTable(
            self.indices[r],
            self._poses[r],
            self.timestamps[r],
            self.has_time[r],
            self.rooms.take(r),
            self.floors.take(r),
            {s: c.take(r) for s, c in self.paths.items()},
        )

    # ------------------------------------------------------------ Sequence
    def __len__(self) -> int:
        return len(self.indices)

    @overload
    def __getitem__(self, row: int) -> Frame: ...
    @overload
    def __getitem__(self, row: slice) -> list[Frame]: ...
    def __getitem__(self, row: int | slice) -> Frame | list[Frame]:
        n = len(self.indices)
        if isinstance(row, slice):
            return [FrameRow(self, r) for r in range(*row.indices(n))]
        r = int(row)
        if r < 0:
            r += n
        if not 0 <= r < n:
            raise IndexError(f"frame row {row} out of range (the table has {n} rows)")
        return FrameRow(self, r)

    def __iter__(self) -> Iterator[Frame]:
        for r in range(len(self.indices)):
            yield FrameRow(self, r)

    def __repr__(self) -> str:
        return f"FrameTable({len(self)} frames)"

    # ------------------------------------------------------------ lookups
    def row_of(self, index: Any) -> int:
        """The row of frame ``index`` (the last one when listed twice), -1 when there is none."""
        try:
            i = int(index)
        except (TypeError, ValueError, OverflowError):
            return -1
        if i != index:
            return -1
        srt, order, first = self._sorted()
        if first is not None:  # indices first, first + 1, ...: the row is arithmetic
            r = i - first
            return r if 0 <= r < len(srt) else -1
        if not -(2**63) <= i < 2**63:
            return -1
        k = int(srt.searchsorted(i, side="right")) - 1
        if k < 0 or srt[k] != i:
            return -1
        return k if order is None else int(order[k])

    def rows_of(self, indices: Sequence[int] | np.ndarray) -> np.ndarray:
        """Rows of many frame indices at once (-1 where there is no such frame)."""
        want = np.asarray(indices, dtype=np.int64).reshape(-1)
        srt, order, _ = self._sorted()
        if len(srt) == 0:
            return np.full(len(want), -1, dtype=np.int64)
        k = np.searchsorted(srt, want, side="right") - 1
        kk = np.maximum(k, 0)
        ok = (k >= 0) & (srt[kk] == want)
        rows = kk if order is None else order[kk]
        return np.where(ok, rows, -1)

    def _sorted(self) -> tuple[np.ndarray, np.ndarray | None, int | None]:
        """(sorted indices, their rows or None when already sorted, the first index when the
        indices run without a gap)."""
        if self._lookup is None:
            idx = self.indices
            if len(idx) < 2 or bool(np.all(idx[1:] > idx[:-1])):
                run = len(idx) > 0 and int(idx[-1]) - int(idx[0]) == len(idx) - 1
                self._lookup = (idx, None, int(idx[0]) if run else None)
            else:
                order = np.argsort(idx, kind="stable")
                self._lookup = (idx[order], order, None)
        return self._lookup

    def timestamp(self, row: int) -> float | None:
        return float(self.timestamps[row]) if self.has_time[row] else None

    def path(self, stream: str, row: int) -> Path | None:
        return self.paths[stream].path(row, int(self.indices[row]))

    @property
    def positions(self) -> np.ndarray:
        """(N, 3) camera positions (a read-only view)."""
        return self.poses[:, :3, 3]

    @property
    def forwards(self) -> np.ndarray:
        """(N, 3) viewing directions, the cameras' z axes (a read-only view)."""
        return self.poses[:, :3, 2]

    def derived(self, key: Any, build: Callable[[FrameTable], Any]) -> Any:
        """``build(self)``, cached under ``key`` until the table changes (``version``)."""
        hit = self._derived.get(key)
        if hit is not None and hit[0] == self.version:
            return hit[1]
        value = build(self)
        self._derived[key] = (self.version, value)
        return value

    # ------------------------------------------------------------ writes (through FrameRow)
    def _changed(self) -> None:
        self.version += 1
        self._derived.clear()

    def set_index(self, row: int, value: int) -> None:
        self.indices[row] = int(value)
        self._lookup = None
        self._changed()

    def set_pose(self, row: int, value: np.ndarray) -> None:
        self._poses[row] = np.asarray(value, dtype=np.float64).reshape(4, 4)
        self._changed()

    def set_timestamp(self, row: int, value: float | None) -> None:
        self.has_time[row] = value is not None
        self.timestamps[row] = np.nan if value is None else float(value)
        self._changed()

    def set_label(self, column: str, row: int, value: Any) -> None:
        getattr(self, column).set(row, value)
        self._changed()

    def set_path(self, stream: str, row: int, value: Path | str | None) -> None:
        col = self.paths[stream]
        if col.strings is None:  # spell the template out: this row's name no longer follows it
            col.strings, col.template = col.values(self.indices), None
        assert col.strings is not None
        col.strings[row] = None if value is None else str(value)  # absolute stays absolute under root
        self._changed()
