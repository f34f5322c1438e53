"""Writing ingested frames as Finder's native scene (``finder.scene.native``).

Images are encoded on a small thread pool (Pillow releases the GIL while it encodes), at most
``2 * workers`` frames in flight, so memory stays a few frames however long the bag:

- colour: a compressed message's JPEG or PNG bytes are written as they are (no re-encoding); a raw
  one as JPEG at quality 95 (``color_format="jpg"``, the default, as the world generator writes) or
  as lossless PNG (``"png"``, slower);
- depth: 16-bit PNG in millimetres (``depth_scale`` 1000), what the native reader reads, encoded by
  ``finder.ingest.png`` (zlib level 1, which releases the GIL: the threads encode in parallel);
- instance ids (optional): 16-bit PNG, the same way.

``scene.json`` and ``frames.jsonl`` are written last (``finish``), so a folder an interrupted ingest
left behind is no scene: ``finder scene check`` and the loaders refuse it.
"""

from __future__ import annotations

import time
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from finder.errors import ConfigError
from finder.ingest.images import ColorImage
from finder.ingest.png import png_bytes
from finder.scene.model import Frame, Intrinsics
from finder.scene.native import write_scene_index

JPEG_QUALITY = 95
PNG_LEVEL = 1


def prepare_out(out: Path) -> Path:
    """``out`` as an empty folder (created); a ConfigError when it holds anything already."""
    from finder.errors import check_output_folder

    check_output_folder(out, "--out")
    out = Path(out).expanduser()
    if out.is_dir() and any(out.iterdir()):
        raise ConfigError(f"--out {out} is not empty", "give a new or empty folder for the ingested scene")
    out.mkdir(parents=True, exist_ok=True)
    return out.resolve()


class SceneWriter:
    """Frames added one by one (``add``), written in the background, indexed by ``finish``."""

    def __init__(self, root: Path, color_format: str = "jpg", workers: int = 2):
        if color_format not in ("jpg", "png"):
            raise ConfigError(f"--color-format {color_format!r} is not jpg or png", "use jpg (default) or png")
        self.root = root
        self.color_format = color_format
        self.frames: list[Frame] = []
        self.pool = ThreadPoolExecutor(max(1, workers), thread_name_prefix="finder-ingest")
        self.inflight: deque[Future[float]] = deque()
        self.limit = 2 * max(1, workers)
        self.encode_s = 0.0  # summed over the workers
        self.wait_s = 0.0  # the reader waiting for the workers
        for sub in ("color", "depth"):
            (root / sub).mkdir(exist_ok=True)

    def add(
        self,
        index: int,
        timestamp: float,
        color: ColorImage,
        depth_mm: np.ndarray,
        pose: np.ndarray,
        instance: np.ndarray | None = None,
    ) -> None:
        stem = f"{index:06d}"
        ext = color.ext if color.encoded is not None else self.color_format
        cpath, dpath = self.root / "color" / f"{stem}.{ext}", self.root / "depth" / f"{stem}.png"
        ipath = None
        if instance is not None:
            (self.root / "instance").mkdir(exist_ok=True)
            ipath = self.root / "instance" / f"{stem}.png"
        self.frames.append(Frame(index, cpath, dpath, np.asarray(pose), timestamp, ipath))
        self.inflight.append(self.pool.submit(self._write, color, cpath, depth_mm, dpath, instance, ipath))
        while len(self.inflight) > self.limit:
            self._drain_one()

    def _drain_one(self) -> None:
        t = time.perf_counter()
        self.encode_s += self.inflight.popleft().result()
        self.wait_s += time.perf_counter() - t

    @staticmethod
    def _write(
        color: ColorImage,
        cpath: Path,
        depth_mm: np.ndarray,
        dpath: Path,
        instance: np.ndarray | None,
        ipath: Path | None,
    ) -> float:
        t = time.perf_counter()
        if color.encoded is not None:
            cpath.write_bytes(color.encoded)
        elif cpath.suffix == ".jpg":
            Image.fromarray(color.pixels()).save(cpath, quality=JPEG_QUALITY)
        else:
            cpath.write_bytes(png_bytes(color.pixels(), PNG_LEVEL))
        dpath.write_bytes(png_bytes(np.asarray(depth_mm, dtype=np.uint16), PNG_LEVEL))
        if instance is not None and ipath is not None:
            if int(instance.max(initial=0)) > 65535 or int(instance.min(initial=0)) < 0:
                raise ConfigError(f"instance ids of {ipath.name} leave 0..65535", "number instances 1..65535")
            ipath.write_bytes(png_bytes(instance.astype(np.uint16), PNG_LEVEL))
        return time.perf_counter() - t

    def close(self) -> None:
        """Wait for every frame's files (raising the first error of a worker)."""
        try:
            while self.inflight:
                self._drain_one()
        finally:
            self.pool.shutdown(wait=True, cancel_futures=True)

    def finish(self, name: str, color_k: Intrinsics, depth_k: Intrinsics, **index: Any) -> None:
        """Wait for the images, then write ``scene.json`` and ``frames.jsonl``."""
        self.close()
        write_scene_index(
            self.root, name=name, frames=self.frames, color_intrinsics=color_k, depth_intrinsics=depth_k, **index
        )
