"""Record3D captures (iPhone / iPad LiDAR): the ``.r3d`` export, zipped or unzipped.

Layout (what the app's "Export as .r3d" writes; an ``.r3d`` file is a zip of it)::

    metadata (or metadata.json)   JSON: "w", "h" colour size, "dw", "dh" depth size, "K" (3x3,
                                  column-major, for the colour size), "fps", "poses" (one
                                  [qx, qy, qz, qw, tx, ty, tz] camera-to-world per frame),
                                  optional "frameTimestamps" (s)
    rgbd/0.jpg, rgbd/1.jpg ...    colour
    rgbd/0.depth ...              depth, float32 metres at dw x dh, LZFSE-compressed
    rgbd/0.conf ...               optional confidence, uint8 0 (low) / 1 / 2 (high), LZFSE-compressed

LZFSE is Apple's compressor; it is read through the optional ``liblzfse`` module (``pip install
pyliblzfse``). A ``.depth`` (or ``.conf``) file that is already the raw array (its size is exactly
``dw * dh * 4`` bytes, ``dw * dh`` for confidence) is read without it.

Conventions converted explicitly: Record3D poses are ARKit's, camera axes x right, y up, z backward
(OpenGL) in a y-up world. Finder's native scene wants OpenCV camera axes (x right, y down, z
forward) in a z-up world, so ``pose = Y_UP_TO_Z_UP @ pose_arkit @ GL_TO_CV``. Depth of low
confidence (0) is dropped (0 = no reading). Colour JPEGs are copied as they are.
"""

from __future__ import annotations

import json
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from finder.errors import ConfigError, SceneError
from finder.ingest.images import ColorImage
from finder.ingest.pipeline import IngestReport
from finder.scene.model import Intrinsics

GL_TO_CV = np.diag([1.0, -1.0, -1.0, 1.0])
Y_UP_TO_Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


def _metadata_name(names: set[str]) -> str | None:
    return next((n for n in ("metadata", "metadata.json") if n in names), None)


def detect(path: Path) -> bool:
    """A ``.r3d`` file, or a folder holding ``metadata`` (or ``metadata.json``) and ``rgbd/``."""
    if path.is_file():
        return path.suffix.lower() == ".r3d"
    return path.is_dir() and (path / "rgbd").is_dir() and _metadata_name({p.name for p in path.iterdir()}) is not None


class _Export:
    """Reads the files of an export, from a folder or straight out of the zip."""

    def __init__(self, path: Path):
        self.path = path
        self.zip: zipfile.ZipFile | None = None
        if path.is_file():
            try:
                self.zip = zipfile.ZipFile(path)
            except (zipfile.BadZipFile, OSError) as e:
                raise SceneError(f"{path} is not a readable .r3d (zip) file ({e})", "export it again") from None
            self.names = set(self.zip.namelist())
        else:
            self.names = {str(p.relative_to(path)) for p in path.rglob("*") if p.is_file()}

    def read(self, name: str) -> bytes:
        try:
            return self.zip.read(name) if self.zip is not None else (self.path / name).read_bytes()
        except (KeyError, OSError, zipfile.BadZipFile) as e:
            raise SceneError(f"{self.path}: cannot read {name} ({e})", "export the capture again") from None


def decompress(data: bytes, size: int, what: str) -> bytes:
    """LZFSE-decompressed ``data`` (or ``data`` itself when it already is ``size`` bytes)."""
    if len(data) == size:
        return data
    try:
        import liblzfse
    except ImportError:
        raise ConfigError(
            f"Record3D {what} is LZFSE-compressed and the liblzfse module is not installed",
            "pip install pyliblzfse",
        ) from None
    out = bytes(liblzfse.decompress(data))
    if len(out) != size:
        raise SceneError(f"Record3D {what} holds {len(out)} bytes, expected {size}", "export the capture again")
    return out


def _read_meta(ex: _Export) -> dict[str, Any]:
    name = _metadata_name(ex.names)
    if name is None:
        raise SceneError(f"{ex.path} has no metadata file", "an .r3d export holds metadata and rgbd/")
    try:
        meta = json.loads(ex.read(name))
        meta["_K"] = np.asarray(meta["K"], dtype=np.float64).reshape(3, 3).T  # column-major
        meta["_poses"] = np.asarray(meta["poses"], dtype=np.float64).reshape(-1, 7)
        for k in ("w", "h", "dw", "dh"):
            meta[k] = int(meta[k])
    except (ValueError, KeyError, TypeError) as e:
        raise SceneError(
            f"{ex.path}/{name}: not Record3D metadata ({type(e).__name__}: {e})",
            'it needs "w", "h", "dw", "dh", "K" (9 numbers) and "poses" ([qx, qy, qz, qw, tx, ty, tz] each)',
        ) from None
    return meta


def pose_of(row: np.ndarray) -> np.ndarray:
    """Finder's camera-to-world (OpenCV axes, z-up world) from one Record3D pose row."""
    P = np.eye(4)
    P[:3, :3] = Rotation.from_quat(row[:4]).as_matrix()
    P[:3, 3] = row[4:]
    return Y_UP_TO_Z_UP @ P @ GL_TO_CV


def _depth_mm(ex: _Export, i: int, dw: int, dh: int) -> np.ndarray:
    raw = np.frombuffer(decompress(ex.read(f"rgbd/{i}.depth"), dw * dh * 4, f"rgbd/{i}.depth"), np.float32)
    m = raw.reshape(dh, dw).astype(np.float64)
    if f"rgbd/{i}.conf" in ex.names:
        conf = np.frombuffer(decompress(ex.read(f"rgbd/{i}.conf"), dw * dh, f"rgbd/{i}.conf"), np.uint8)
        m[conf.reshape(dh, dw) == 0] = 0.0
    m[~np.isfinite(m) | (m < 0) | (m > 65.535)] = 0.0
    return np.rint(m * 1000.0).astype(np.uint16)


def ingest_record3d(
    path: Path | str, out: Path | str, *, every: int = 1, max_frames: int | None = None
) -> IngestReport:
    """Ingest a Record3D export into the native scene folder ``out`` (see the module docstring)."""
    from finder.ingest.writer import SceneWriter, prepare_out

    if every < 1 or (max_frames is not None and max_frames < 1):
        raise SceneError("--every and --max-frames must be at least 1", "e.g. --every 3 --max-frames 500")
    start = time.perf_counter()
    ex = _Export(Path(path))
    meta = _read_meta(ex)
    poses, w, h, dw, dh = meta["_poses"], meta["w"], meta["h"], meta["dw"], meta["dh"]
    stamps = meta.get("frameTimestamps") or [i / float(meta.get("fps") or 30) for i in range(len(poses))]
    have = [i for i in range(len(poses)) if f"rgbd/{i}.jpg" in ex.names and f"rgbd/{i}.depth" in ex.names]
    if not have:
        raise SceneError(f"{path} has no frame with both rgbd/N.jpg and rgbd/N.depth", "export the capture again")
    keep = have[::every][:max_frames]
    report = IngestReport(str(path), "record3d", str(out), pose_source="Record3D (ARKit) poses")
    root = prepare_out(Path(out))
    report.out = str(root)
    writer = SceneWriter(root)
    try:
        for i in keep:
            color = ColorImage(w, h, encoded=ex.read(f"rgbd/{i}.jpg"), ext="jpg")
            writer.add(i, float(stamps[i]), color, _depth_mm(ex, i, dw, dh), pose_of(poses[i]))
    finally:
        writer.close()
    if len(poses) > len(have):
        report.skipped["no colour or depth file"] = len(poses) - len(have)
    color_k = Intrinsics.checked(f"{path} metadata K", fx=meta["_K"][0, 0], fy=meta["_K"][1, 1],
                                 cx=meta["_K"][0, 2], cy=meta["_K"][1, 2], width=w, height=h)  # fmt: skip
    writer.finish(
        Path(path).stem, color_k, color_k.scaled(dw, dh), depth_scale=1000.0, metadata={"ingest": {"source": str(path)}}
    )
    report.frames = len(writer.frames)
    report.timings = {"total": time.perf_counter() - start}
    return report
