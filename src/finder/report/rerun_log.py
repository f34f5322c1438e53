"""An episode as a Rerun recording: the scene's points at the routed frames, a camera per routed
frame, each loop's candidate boxes (keys as labels) and the answer, on a ``loop`` timeline.

Entities: ``world/points/frame_<i>`` (back-projected depth, subsampled, static),
``world/cameras/frame_<i>`` (Transform3D + Pinhole + image, static), ``world/routed`` (camera
positions routed in the loop), ``world/candidates`` (Boxes3D per loop), ``world/answer`` and
``world/truth`` (Boxes3D), ``summary`` and ``log/judge`` (text).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from finder.errors import ConfigError
from finder.geometry import backproject_pixels
from finder.scene.model import FrameReadError

if TYPE_CHECKING:
    from finder.scene.model import Scene
    from finder.state import FinderResult

INSTALL_FIX = 'pip install "finder-grounding[viz]"'
POINT_STRIDE = 6  # every 6th depth row and column: ~2,000 points per 320x240 frame
COLOURS = {"primary": (255, 140, 0), "support": (0, 160, 224), "selected": (40, 200, 40), "truth": (192, 57, 43)}


def require_rerun():
    """The rerun module, or a ConfigError saying how to install it (check this before a run)."""
    try:
        import rerun
    except ImportError:
        raise ConfigError("a Rerun recording needs rerun-sdk, which is not installed", INSTALL_FIX) from None
    return rerun


def viewer_binary() -> str | None:
    """The Rerun viewer executable: ``rerun`` on PATH, else the one rerun-sdk bundles; None if neither."""
    found = shutil.which("rerun")
    if found:
        return found
    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin:
        bundled = Path(spec.origin).with_name("rerun")
        return str(bundled) if bundled.is_file() else None
    return None


def require_viewer() -> str:
    """The viewer executable, or a ConfigError when there is none or no display to show it on."""
    exe = viewer_binary()
    if exe is None:
        raise ConfigError(
            "--rerun-spawn needs the Rerun viewer, and no `rerun` executable was found",
            f"{INSTALL_FIX}, or write a file with --rerun out.rrd and open it elsewhere",
        )
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ConfigError(
            "--rerun-spawn needs a display for the Rerun viewer; neither DISPLAY nor WAYLAND_DISPLAY is set",
            "write a file with --rerun out.rrd and open it with `rerun out.rrd` where there is a display",
        )
    return exe


def log_episode(
    result: FinderResult, scene: Scene, path: str | Path | None = None, spawn: bool = False, truth_id: int | None = None
) -> None:
    """Log ``result`` on ``scene`` to the file ``path`` and/or a spawned viewer."""
    rr = require_rerun()
    rec = rr.RecordingStream("finder")
    sinks = [rr.FileSink(str(Path(path).expanduser()))] if path is not None else []
    if spawn:
        rr.spawn(connect=False, executable_path=require_viewer(), recording=rec)
        sinks.append(rr.GrpcSink())
    rec.set_sinks(*sinks)
    up = str(scene.up_axis or "z").lstrip("+-").lower()
    rec.log(
        "world", rr.ViewCoordinates.RIGHT_HAND_Y_UP if up == "y" else rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True
    )
    rec.log("summary", rr.TextDocument(f"{result.query!r}: {result.status} ({result.reason})"), static=True)
    for f in sorted({f for s in result.trace for f in s.routed_frames}):
        _log_frame(rr, rec, scene, f)
    for snap in result.trace:
        rec.set_time("loop", sequence=snap.loop_index)
        pos = [scene.frame(f).position for f in snap.routed_frames]
        rec.log("world/routed", rr.Points3D(pos, radii=0.05, labels=[str(f) for f in snap.routed_frames]))
        selected = snap.selection.selected if snap.selection else None
        cands = snap.candidates
        rec.log(
            "world/candidates",
            _boxes(
                rr,
                [(c.bbox_min, c.bbox_max) for c in cands],
                [c.key for c in cands],
                ["selected" if c.key == selected else c.role for c in cands],
            ),
        )
        if snap.decision:
            rec.log(
                "log/judge", rr.TextLog(f"loop {snap.loop_index + 1}: {snap.decision.action}: {snap.decision.reason}")
            )
    if result.bbox_min is not None and result.bbox_max is not None:
        rec.log(
            "world/answer",
            _boxes(
                rr,
                [(result.bbox_min, result.bbox_max)],
                [f"answer: {result.label} ({result.candidate_key})"],
                ["selected"],
            ),
        )
        rec.log("world/answer/centroid", rr.Points3D([result.centroid], radii=0.08, colors=[COLOURS["selected"]]))
    if truth_id is not None:
        t = scene.object(truth_id)
        rec.log(
            "world/truth",
            _boxes(rr, [(t.bbox_min, t.bbox_max)], [f"truth #{t.id} {t.category}"], ["truth"]),
            static=True,
        )
    try:
        rec.flush()
    except RuntimeError as e:  # the spawned viewer never came up
        raise ConfigError(
            f"could not stream to the Rerun viewer: {e}",
            "write a file with --rerun out.rrd and open it with `rerun out.rrd`",
        ) from None
    finally:
        rec.disconnect()


def _boxes(rr, boxes, labels, kinds):
    lo = np.array([b[0] for b in boxes], dtype=np.float64).reshape(-1, 3)
    hi = np.array([b[1] for b in boxes], dtype=np.float64).reshape(-1, 3)
    return rr.Boxes3D(
        centers=(lo + hi) / 2,
        half_sizes=(hi - lo) / 2,
        labels=labels,
        colors=[COLOURS[k] for k in kinds],
        show_labels=True,
    )


def _log_frame(rr, rec, scene: Scene, f: int) -> None:
    try:
        rgb, depth = np.asarray(scene.color(f)), scene.depth(f)
    except FrameReadError:  # an unreadable frame: the loop skipped it too
        return
    pose, K, Kd = scene.frame(f).pose, scene.color_intrinsics, scene.depth_intrinsics
    pts, uv = backproject_pixels(depth, Kd, pose, stride=POINT_STRIDE)
    cu = np.clip(uv[:, 0] * K.width // Kd.width, 0, K.width - 1)
    cv = np.clip(uv[:, 1] * K.height // Kd.height, 0, K.height - 1)
    rec.log(f"world/points/frame_{f}", rr.Points3D(pts, colors=rgb[cv, cu, :3], radii=0.01), static=True)
    cam = f"world/cameras/frame_{f}"
    rec.log(cam, rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3]), static=True)
    rec.log(
        cam,
        rr.Pinhole(
            image_from_camera=K.K,
            resolution=[K.width, K.height],
            camera_xyz=rr.ViewCoordinates.RDF,
            image_plane_distance=0.3,
        ),
        static=True,
    )
    rec.log(f"{cam}/image", rr.Image(rgb[..., :3]).compress(jpeg_quality=75), static=True)
