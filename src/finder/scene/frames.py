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

import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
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

    A table grows with ``append`` (a live scene, ``finder.scene.live``): the columns are the first
    rows of buffers that double when full (amortised O(1) a frame), and ``head(n)`` is a read-only
    table of the first ``n`` rows (views: no copy), what a query on a growing scene works on. A
    value derived with ``extend`` (``derived(key, build, extend)``) is shared by the table and its
    heads and extended by the new rows only, instead of built again for each append.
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
        self._grown = GrownValues()  # values derived with ``extend``, shared with this table's heads
        self._buffers: dict[str, np.ndarray] | None = None  # ``append``'s buffers (None: not grown)
        self._shared = False  # a head views these buffers: a write copies them first

    def __getstate__(self) -> dict[str, Any]:  # a pickle holds the columns, not the caches or views
        state = dict(self.__dict__)
        del state["poses"]
        state.update(_derived={}, _lookup=None, _grown=None, _buffers=None, _shared=False)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._grown = GrownValues()
        self._poses = np.array(self._poses)  # a head's read-only view comes back as a table of its own
        self.indices, self.timestamps, self.has_time = (
            np.array(a) for a in (self.indices, self.timestamps, self.has_time)
        )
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

    def derived(
        self, key: Any, build: Callable[[FrameTable], Any], extend: Callable[[Any, FrameTable, int], Any] | None = None
    ) -> Any:
        """``build(self)``, cached under ``key`` until the table changes (``version``).

        With ``extend(value, table, m)`` (the value of the first ``m`` rows made the value of all
        of ``table``'s rows) the value is shared with the table's heads and, when the table grows,
        extended by the new rows instead of built again (``GrownValues``)."""
        if extend is not None:
            return self._grown.get(key, self, build, extend)
        hit = self._derived.get(key)
        if hit is not None and hit[0] == self.version:
            return hit[1]
        value = build(self)
        self._derived[key] = (self.version, value)
        return value

    # ------------------------------------------------------------ growth (a live scene)
    def append(
        self,
        index: int,
        pose: np.ndarray,
        timestamp: float | None,
        room: Any,
        floor: Any,
        paths: Mapping[str, str | None],
    ) -> None:
        """Add a row at the end in amortised O(1) (buffers double when full; a head taken before
        keeps viewing the old rows, which never change). The caller serialises appends (the live
        scene's lock) and gives an ``index`` above every index so far, so the rows stay sorted."""
        n = len(self.indices)
        in_order = n == 0 or self._sorted()[1] is None  # the rows so far sorted by index
        buf = self._buffers
        if buf is None or n == len(buf["indices"]):
            cap = max(64, 2 * n)
            old = {"indices": self.indices, "poses": self._poses, "timestamps": self.timestamps}
            buf = {k: np.empty((cap, *v.shape[1:]), dtype=v.dtype) for k, v in old.items()}
            buf["has_time"] = np.empty(cap, dtype=bool)
            for k, v in (*old.items(), ("has_time", self.has_time)):
                buf[k][:n] = v
            self._buffers = buf
        buf["indices"][n] = index
        buf["poses"][n] = pose
        buf["timestamps"][n] = np.nan if timestamp is None else timestamp
        buf["has_time"][n] = timestamp is not None
        for stream, col in self.paths.items():
            col.append(paths.get(stream), index, self.indices)
        self.rooms.append(room)
        self.floors.append(floor)
        first = int(buf["indices"][0])
        self.indices, self._poses = buf["indices"][: n + 1], buf["poses"][: n + 1]
        self.timestamps, self.has_time = buf["timestamps"][: n + 1], buf["has_time"][: n + 1]
        self.poses = self._poses.view()
        self.poses.setflags(write=False)
        self._lookup = (self.indices, None, first if index - first == n else None) if in_order else None
        self.version += 1
        self._derived.clear()  # values derived without ``extend`` build again; those with it extend

    def head(self, n: int | None = None) -> FrameTable:
        """A read-only table of the first ``n`` rows (all by default): views of this table's columns,
        so it costs no copy, and later appends are not seen. It shares the values derived with
        ``extend``. Serialise it with ``append`` (the live scene's lock)."""
        n = len(self) if n is None else n
        idx, poses, ts, has = self.indices[:n], self._poses[:n], self.timestamps[:n], self.has_time[:n]
        for v in (idx, poses, ts, has):
            v.setflags(write=False)
        out = FrameTable(
            idx,
            poses,
            ts,
            has,
            self.rooms.head(n),
            self.floors.head(n),
            {s: c.head(n) for s, c in self.paths.items()},
        )
        if self._lookup is not None and self._lookup[1] is None:  # sorted: so is the head
            first = int(idx[0]) if n and int(idx[-1]) - int(idx[0]) == n - 1 else None
            out._lookup = (out.indices, None, first)
        out._grown = self._grown
        self._shared = True
        return out

    # ------------------------------------------------------------ writes (through FrameRow)
    def _changed(self) -> None:
        self.version += 1
        self._derived.clear()
        self._grown = GrownValues()  # a row changed: nothing derived from the rows so far holds

    def _write(self) -> None:
        """Before a write to a row: a table whose buffers a head views copies them first, so that
        the head (a query running on it) never sees the change."""
        if self._shared:
            self._shared = False
            self._buffers = None
            self.indices, self._poses = self.indices.copy(), self._poses.copy()
            self.timestamps, self.has_time = self.timestamps.copy(), self.has_time.copy()
            self.rooms, self.floors = self.rooms.take(np.arange(len(self))), self.floors.take(np.arange(len(self)))
            self.poses = self._poses.view()
            self.poses.setflags(write=False)
            self._lookup = None

    def set_index(self, row: int, value: int) -> None:
        self._write()
        self.indices[row] = int(value)
        self._lookup = None
        self._changed()

    def set_pose(self, row: int, value: np.ndarray) -> None:
        self._write()
        self._poses[row] = np.asarray(value, dtype=np.float64).reshape(4, 4)
        self._changed()

    def set_timestamp(self, row: int, value: float | None) -> None:
        self._write()
        self.has_time[row] = value is not None
        self.timestamps[row] = np.nan if value is None else float(value)
        self._changed()

    def set_label(self, column: str, row: int, value: Any) -> None:
        self._write()
        getattr(self, column).set(row, value)
        self._changed()

    def set_path(self, stream: str, row: int, value: Path | str | None) -> None:
        self._write()
        col = self.paths[stream]
        if col.strings is None:  # spell the template out: this row's name no longer follows it
            col.strings, col.template = col.values(self.indices), None
        assert col.strings is not None
        col.strings[row] = None if value is None else str(value)  # absolute stays absolute under root
        self._changed()


class GrownValues:
    """Values derived from a table's rows with ``extend`` (``FrameTable.derived``), shared by a
    growing table and its heads: per key the last few (row count, value), so a head of ``n`` rows
    takes the value of ``n`` rows, else extends the value of the most rows below ``n`` by the
    rest, else builds it. Rows never change once appended (a write starts a new store), so the
    value of the first ``m`` rows holds for every table of this store with ``m`` or more rows."""

    KEEP = 4  # values kept per key: a few queries at different row counts

    def __init__(self) -> None:
        self._items: dict[Any, list[tuple[int, Any]]] = {}
        self._lock = threading.Lock()

    def get(
        self,
        key: Any,
        table: FrameTable,
        build: Callable[[FrameTable], Any],
        extend: Callable[[Any, FrameTable, int], Any],
    ) -> Any:
        n = len(table)
        with self._lock:
            have = list(self._items.get(key, ()))
        for m, value in have:
            if m == n:
                return value
        below = [(m, v) for m, v in have if m < n]
        if below:
            m, base = max(below, key=lambda e: e[0])
            value = extend(base, table, m)
        else:
            value = build(table)
        with self._lock:
            kept = [e for e in self._items.get(key, ()) if e[0] != n] + [(n, value)]
            self._items[key] = sorted(kept, key=lambda e: e[0])[-self.KEEP :]
        return value
