"""A frame's instance image as runs: every instance's mask found in one pass over the pixels.

The annotation detector answers many phrases on the same frames, query after query. Comparing
the whole instance image with each matching id (``ids == iid``) and run-length encoding the
result costs a full-resolution pass per instance x phrase; ``InstanceRuns`` splits the image
into runs of equal id once and reads each instance's pixel count, box, border contact and RLE
counts (exactly ``MaskRLE.encode(ids == iid)``'s) from its runs. ``InstanceRunCache`` keeps
the runs of recently read frames per scene, bounded in bytes, so later queries neither decode
the instance image again nor push the scene's image cache out.
"""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from finder.scene import Scene


@dataclass(frozen=True)
class InstanceMask:
    """One instance's mask in a frame, from its runs."""

    pixels: int
    box: tuple[int, int, int, int]  # x0, y0, x1, y1, exclusive max
    touches_border: bool
    counts: list[int]  # MaskRLE counts (runs alternate 0, 1, 0, ...)


@dataclass
class InstanceRuns:
    """The runs of equal instance id of one (H, W) frame, grouped by id (ids > 0 only)."""

    shape: tuple[int, int]
    ids: np.ndarray  # (K,) sorted distinct instance ids present
    pixels: np.ndarray  # (K,) pixel count of each
    offsets: np.ndarray  # (K + 1,) id k's runs are starts/ends[offsets[k]:offsets[k + 1]]
    starts: np.ndarray  # flat start of each run, grouped by id, in image order within an id
    ends: np.ndarray

    @classmethod
    def of(cls, ids: np.ndarray) -> InstanceRuns:
        ids = np.asarray(ids)
        h, w = ids.shape
        flat = ids.ravel()
        change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [flat.size]])
        run_id = flat[starts]
        keep = run_id > 0
        starts, ends, run_id = starts[keep], ends[keep], run_id[keep]
        order = np.argsort(run_id, kind="stable")  # grouped by id, image order within each id
        starts, ends, run_id = starts[order], ends[order], run_id[order]
        uniq, first = np.unique(run_id, return_index=True)
        offsets = np.append(first, len(run_id))
        pixels = np.add.reduceat(ends - starts, first) if len(first) else np.zeros(0, np.int64)
        return cls((h, w), uniq, pixels, offsets, starts, ends)

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in (self.ids, self.pixels, self.offsets, self.starts, self.ends))

    def image(self) -> np.ndarray:
        """The (H, W) instance image again, in the smallest unsigned dtype that holds its ids (ids
        <= 0 read as 0, none): what the faults that reshape masks read (a few ms, no decoding)."""
        h, w = self.shape
        top = int(self.ids.max()) if len(self.ids) else 0
        dtype = np.uint8 if top < 2**8 else np.uint16 if top < 2**16 else np.uint32
        run_id = np.repeat(self.ids, np.diff(self.offsets)).astype(dtype)
        order = np.argsort(self.starts, kind="stable")
        starts, ends = self.starts[order], self.ends[order]
        bounds = np.empty(2 * len(starts) + 2, dtype=np.int64)  # background gap, run, gap, run, ..., gap
        bounds[0], bounds[-1] = 0, h * w
        bounds[1:-1:2], bounds[2:-1:2] = starts, ends
        values = np.zeros(2 * len(starts) + 1, dtype=dtype)
        values[1::2] = run_id[order]
        return np.repeat(values, np.diff(bounds)).reshape(h, w)

    def mask_pixels(self, iid: int) -> int:
        """Pixel count of instance ``iid`` (0 when it is not in the frame)."""
        k = int(np.searchsorted(self.ids, iid))
        return int(self.pixels[k]) if k < len(self.ids) and self.ids[k] == iid else 0

    def box(self, iid: int) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1), exclusive max, of instance ``iid`` (present in the frame)."""
        k = int(np.searchsorted(self.ids, iid))
        if k >= len(self.ids) or self.ids[k] != iid:
            raise KeyError(f"instance {iid} is not in this frame")
        s = self.starts[self.offsets[k] : self.offsets[k + 1]]
        e = self.ends[self.offsets[k] : self.offsets[k + 1]]
        w = self.shape[1]
        one_row = s // w == (e - 1) // w  # a run that wraps rows spans the first and last column
        x0 = int(np.where(one_row, s % w, 0).min())
        x1 = int(np.where(one_row, (e - 1) % w, w - 1).max()) + 1
        return x0, int(s.min() // w), x1, int((e.max() - 1) // w) + 1

    def visible(self) -> dict[int, int]:
        """Instance id -> pixel count of every instance in the frame."""
        return dict(zip(self.ids.tolist(), self.pixels.tolist()))

    def mask(self, iid: int) -> InstanceMask:
        """Pixel count, box, border contact and RLE counts of instance ``iid`` (present in the frame)."""
        k = int(np.searchsorted(self.ids, iid))
        if k >= len(self.ids) or self.ids[k] != iid:
            raise KeyError(f"instance {iid} is not in this frame")
        s = self.starts[self.offsets[k] : self.offsets[k + 1]]
        e = self.ends[self.offsets[k] : self.offsets[k + 1]]
        h, w = self.shape
        y0, y1 = int(s[0] // w), int((e[-1] - 1) // w) + 1
        one_row = s // w == (e - 1) // w  # a run that wraps rows spans the first and last column
        x0 = int(np.where(one_row, s % w, 0).min())
        x1 = int(np.where(one_row, (e - 1) % w, w - 1).max()) + 1
        counts = np.empty(2 * len(s), dtype=np.int64)
        counts[0::2] = s - np.concatenate([[0], e[:-1]])  # the gap before each run
        counts[1::2] = e - s
        out = counts.tolist()
        if e[-1] < h * w:
            out.append(h * w - int(e[-1]))
        return InstanceMask(int(self.pixels[k]), (x0, y0, x1, y1), y0 == 0 or x0 == 0 or y1 == h or x1 == w, out)


class InstanceRunCache:
    """``InstanceRuns`` of frames per scene object, least recently used dropped past ``max_bytes``.

    Entries belong to the Scene instance (dropped when it is garbage-collected), as its decoded
    images do: a scene folder rewritten on disk is a new Scene.
    """

    def __init__(self, max_bytes: int = 256 * 2**20):
        self.max_bytes = max_bytes
        self._items: OrderedDict[tuple[int, int], InstanceRuns] = OrderedDict()
        self._bytes = 0
        self._scenes: set[int] = set()
        self._lock = threading.RLock()  # a finalizer may run inside a locked block (GC)

    def get(self, scene: Scene, frame_index: int) -> InstanceRuns | None:
        key = (id(getattr(scene, "origin", scene)), frame_index)  # a live scene's snapshots share its entries
        with self._lock:
            runs = self._items.get(key)
            if runs is not None:
                self._items.move_to_end(key)
            return runs

    def put(self, scene: Scene, frame_index: int, runs: InstanceRuns) -> None:
        scene = getattr(scene, "origin", scene)  # a live scene's snapshots: entries live as long as it
        sid = id(scene)
        with self._lock:
            if sid not in self._scenes:
                self._scenes.add(sid)
                weakref.finalize(scene, self._forget, sid)
            key = (sid, frame_index)
            if key in self._items:
                self._bytes -= self._items.pop(key).nbytes
            self._items[key] = runs
            self._bytes += runs.nbytes
            while self._bytes > self.max_bytes and len(self._items) > 1:
                _, old = self._items.popitem(last=False)
                self._bytes -= old.nbytes

    def _forget(self, sid: int) -> None:
        with self._lock:
            self._scenes.discard(sid)
            for key in [k for k in self._items if k[0] == sid]:
                self._bytes -= self._items.pop(key).nbytes

    def __len__(self) -> int:
        return len(self._items)
