"""Thumbnails of a loop's routed frames with its candidates drawn: mask and box per candidate.

A LoopSnapshot keeps per-target detection counts, not the detections themselves, so the
overlay is rebuilt from the candidates: the box is the candidate's 3D box projected into the
frame (``project_aabb``), and the mask, where a detection of the candidate in that frame names
its instance (annotation-backed detectors), is that instance's region of the scene's instance
image.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from finder.models.images import encode_data_url, project_aabb
from finder.scene.model import FrameReadError

if TYPE_CHECKING:
    from finder.scene.model import Scene
    from finder.state import Candidate, LoopSnapshot

THUMB_WIDTH = 160
MAX_THUMBS = 24
COLOURS = {"primary": (255, 140, 0), "support": (0, 190, 255), "selected": (40, 220, 40)}


@dataclass
class Thumb:
    frame: int
    url: str | None  # JPEG data URL; None when the frame could not be read
    keys: list[str]  # candidates drawn on it
    note: str = ""


def loop_thumbnails(scene: Scene, snap: LoopSnapshot, limit: int = MAX_THUMBS) -> tuple[list[Thumb], int]:
    """Thumbnails of the first ``limit`` routed frames, and how many routed frames were left out."""
    selected = snap.selection.selected if snap.selection else None
    frames = snap.routed_frames[:limit]
    return [_thumb(scene, snap.candidates, f, selected) for f in frames], len(snap.routed_frames) - len(frames)


def _thumb(scene: Scene, candidates: list[Candidate], frame: int, selected: str | None) -> Thumb:
    try:
        rgb = scene.color(frame)
        inst = scene.instance(frame)
    except FrameReadError as e:
        return Thumb(frame, None, [], note=e.message)
    seen = [c for c in candidates if frame in c.frame_indices]
    scale = THUMB_WIDTH / rgb.shape[1]
    img = Image.fromarray(np.asarray(rgb)[..., :3]).resize(
        (THUMB_WIDTH, max(1, round(rgb.shape[0] * scale))), Image.Resampling.BILINEAR
    )
    for c in sorted(seen, key=lambda c: c.key == selected):  # the selected one drawn last, on top
        colour = COLOURS["selected" if c.key == selected else c.role]
        mask = _mask(c, frame, inst)
        if mask is not None:
            img = _tint(img, mask, colour)
        box = project_aabb(c.bbox_min, c.bbox_max, scene.color_intrinsics, scene.frame(frame).pose)
        if box is not None:
            _outline(img, [round(v * scale) for v in box], c.key, colour)
    return Thumb(frame, encode_data_url(np.asarray(img), max_side=THUMB_WIDTH, quality=80), [c.key for c in seen])


def _mask(c: Candidate, frame: int, inst: np.ndarray | None) -> np.ndarray | None:
    if inst is None:
        return None
    ids = {r.instance_id for r in c.provenance if r.frame_index == frame and r.instance_id is not None}
    return np.isin(inst, list(ids)) if ids else None


def _tint(img: Image.Image, mask: np.ndarray, colour: tuple[int, int, int]) -> Image.Image:
    small = Image.fromarray(mask.astype(np.uint8) * 110).resize(img.size, Image.Resampling.BILINEAR)
    return Image.composite(Image.new("RGB", img.size, colour), img, small)


def _outline(img: Image.Image, box: list[int], label: str, colour: tuple[int, int, int]) -> None:
    d = ImageDraw.Draw(img)
    x0, y0, x1, y1 = box
    d.rectangle([x0, y0, max(x0, x1 - 1), max(y0, y1 - 1)], outline=colour, width=1)
    tw = round(d.textlength(label)) + 3
    tx = max(0, min(x0, img.size[0] - tw))  # keep the label inside the thumbnail
    ty = y0 if y0 + 11 <= img.size[1] else img.size[1] - 11
    d.rectangle([tx, ty, tx + tw, ty + 10], fill=colour)
    d.text((tx + 2, ty - 1), label, fill=(0, 0, 0))
