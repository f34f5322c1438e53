"""``finder ingest BAG --out DIR --follow``: keep ingesting a bag that is still being recorded.

The first ingest writes the scene as usual; then every ``poll`` seconds, when the bag's files have
grown, the bag is read again (the first pass over all of it: TF that arrived since can give
earlier images their poses) and the frames not yet written are written: their images first, then
a new ``frames.jsonl`` renamed over the old one, so a reader of the folder sees the old index or
the new one, never half a line, and never a frame whose images are not there yet.

A bag can be followed while it grows only where its storage can be read before it is closed: a
ROS 2 sqlite3 bag (a folder or a bare ``.db3``; ``ros2 bag record -s sqlite3``). An MCAP file gets its
index at the end and a ROS 1 bag is ``.bag.active`` until closed: both read as truncated until then,
so following them waits until the recording ends. Stops on Ctrl-C, at ``--max-frames``, or after
``idle_exit`` seconds without growth.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from finder.errors import SceneError
from finder.ingest.bag import open_bag
from finder.ingest.pipeline import IngestOptions, IngestReport, ingest_bag, plan, write_frames
from finder.scene.model import Frame
from finder.scene.native import write_scene_index


def _signature(path: Path) -> tuple[int, int]:
    """(total size, latest mtime) of a bag's files: what changes while it is recorded."""
    files = [path] if path.is_file() else [p for p in path.iterdir() if p.is_file()]
    stats = [f.stat() for f in files]
    return sum(s.st_size for s in stats), max((s.st_mtime_ns for s in stats), default=0)


def _relative(frames: list[Frame], root: Path) -> list[Frame]:
    out = []
    for f in frames:
        inst = None if f.instance_path is None else Path(f.instance_path).relative_to(root)
        out.append(
            Frame(
                f.index,
                Path(f.color_path).relative_to(root),
                Path(f.depth_path).relative_to(root),
                f.pose,
                f.timestamp,
                inst,
            )  # fmt: skip
        )
    return out


def replace_index(root: Path, frames: list[Frame]) -> None:
    """Write ``frames.jsonl`` for ``frames`` (sorted by index) next to the old one and rename it into place."""
    from finder.scene import load_scene

    sc = load_scene(root, validate=False)
    with tempfile.TemporaryDirectory(dir=root, prefix=".index.") as tmp:
        write_scene_index(
            Path(tmp),
            name=sc.name,
            frames=_relative(sorted(frames, key=lambda f: f.index), root),
            color_intrinsics=sc.color_intrinsics,
            depth_intrinsics=sc.depth_intrinsics,
            depth_scale=sc.depth_scale,
            rooms=sc.rooms,
            objects=sc.objects,
            instance_labels=sc.instance_labels,
            metadata=sc.metadata,
        )
        os.replace(Path(tmp) / "frames.jsonl", root / "frames.jsonl")


def _grow(bag_path: Path, root: Path, opts: IngestOptions, frames: list[Frame]) -> int:
    """Write the frames of the bag not yet in ``frames``; how many were new."""
    from finder.ingest.writer import SceneWriter

    have = {f.index for f in frames}
    report = IngestReport(str(bag_path), "", str(root))
    with open_bag(bag_path) as bag:
        pl = plan(bag, opts, report)
        pl.wanted.frames = {c: v for c, v in pl.wanted.frames.items() if v[0] not in have}
        if opts.max_frames is not None:
            keep = sorted(pl.wanted.frames, key=lambda c: pl.wanted.frames[c][0])[: max(0, opts.max_frames - len(have))]
            pl.wanted.frames = {c: pl.wanted.frames[c] for c in keep}
        if not pl.wanted.frames:
            return 0
        writer = SceneWriter(root, opts.color_format, opts.workers)
        write_frames(bag, pl, writer, report)
    frames += writer.frames
    replace_index(root, frames)
    return len(writer.frames)


def _first(
    bag_path: Path,
    out: Path | str,
    opts: IngestOptions,
    poll: float,
    idle_exit: float | None,
    say: Callable[[str], None],
) -> IngestReport | None:
    """The first ingest, tried again while the bag holds no usable frame yet (a recording just begun)."""
    waited, told = 0.0, False
    while True:
        try:
            return ingest_bag(bag_path, out, opts)
        except SceneError as e:
            if not bag_path.exists() or (idle_exit is not None and waited >= idle_exit):
                raise
            if not told:
                say(f"waiting for the bag's first frames ({e.message})")
                told = True
        time.sleep(poll)
        waited += poll


def follow_bag(
    bag_path: Path | str,
    out: Path | str,
    opts: IngestOptions,
    *,
    poll: float = 1.0,
    idle_exit: float | None = None,
    say: Callable[[str], None] = print,
) -> int:
    """Ingest ``bag_path`` into ``out`` and keep adding its new frames (see the module docstring);
    returns the number of frames in the scene when it stops."""
    bag_path = Path(bag_path)
    report = _first(bag_path, out, opts, poll, idle_exit, say)
    if report is None:
        return 0
    for line in report.lines():
        say(line)
    root = Path(report.out)
    from finder.scene import load_scene

    frames = [
        Frame(f.index, f.color_path, f.depth_path, f.pose, f.timestamp, f.instance_path)
        for f in load_scene(root, validate=False).frames
    ]
    sig, idle = _signature(bag_path), 0.0
    while opts.max_frames is None or len(frames) < opts.max_frames:
        time.sleep(poll)
        now = _signature(bag_path)
        if now == sig:
            idle += poll
            if idle_exit is not None and idle >= idle_exit:
                break
            continue
        sig, idle = now, 0.0
        try:
            added = _grow(bag_path, root, opts, frames)
        except SceneError as e:  # a bag caught mid-write: try again at the next change
            say(f"warning: {e.message}; trying again")
            continue
        if added:
            say(f"added {added} frames ({len(frames)} in {root})")
    return len(frames)
