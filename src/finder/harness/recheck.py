"""Re-checking a session's earlier answers in frames that arrived since ("the mug moved", issue 30).

A session's answers (``HistoryEntry`` with a position) stay valid while a live scene grows; when
new frames show an answer's place they re-check it:

1. a new frame shows the place when the answer's position projects into its image within
   ``max_range`` metres and the frame's depth there is not in front of it (no occluder: depth
   >= distance - (half the answer's box diagonal + ``depth_tol``)); a pixel without a depth
   reading shows nothing;
2. in those frames the detector (the annotation detector by default) looks for the answer's
   category; a detection whose box holds the projected position (widened by ``box_margin``
   pixels) confirms the answer there;
3. the verdict: "confirmed" when a frame confirms it; "moved" when ``min_views`` or more frames
   show the place and none finds it there (the object is gone from where it was); none when too
   few frames show the place (the answer is left as it was).

``recheck_session`` writes the verdict into the entries (``HistoryEntry.recheck`` and
``recheck_frame``, the last frame that showed the place) and returns one ``Recheck`` per entry
it re-checked. An entry marked "moved" keeps its position: it is a hint of where the object was,
and the next query about it searches again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from finder import geometry as geo

if TYPE_CHECKING:
    from finder.harness.session import HistoryEntry, Session
    from finder.scene import Scene
    from finder.stages import Detector


@dataclass
class Recheck:
    """The verdict on one history entry (``Session.history[entry]``)."""

    entry: int
    name: str
    status: Literal["confirmed", "moved"]
    frames: list[int] = field(default_factory=list)  # the new frames that show its place
    confirming: list[int] = field(default_factory=list)  # those whose detections hold it


def _radius(entry: HistoryEntry) -> float:
    if entry.bbox_min is None or entry.bbox_max is None:
        return 0.05
    return 0.5 * float(np.linalg.norm(np.subtract(entry.bbox_max, entry.bbox_min)))


def frames_showing(
    scene: Scene,
    point: Sequence[float] | np.ndarray,
    frames: Sequence[int],
    *,
    radius: float = 0.05,
    max_range: float = 6.0,
    depth_tol: float = 0.1,
) -> list[int]:
    """The frames of ``frames`` that show ``point`` (step 1 of the module docstring)."""
    from finder.scene.views import in_view

    usable = [f for f in frames if scene.has_frame(f)]
    if not usable:
        return []
    pts = np.asarray(point, dtype=np.float64).reshape(1, 3)
    poses = scene.table.poses[scene.table.rows_of(usable)]
    ahead = in_view(poses, scene.color_intrinsics, pts, np.zeros(1), np.full(1, max_range))[:, 0]
    out = []
    for f, pose in zip(np.asarray(usable)[ahead].tolist(), poses[ahead]):
        uv, z = geo.project(pts, scene.depth_intrinsics, pose)
        if not geo.in_image(uv, scene.depth_intrinsics)[0]:
            continue
        col, row = np.rint(uv[0]).astype(int)
        d = float(scene.depth(f)[row, col])
        if d > 0 and d >= float(z[0]) - (radius + depth_tol):
            out.append(int(f))
    return out


def _confirms(scene: Scene, f: int, point: np.ndarray, boxes: list[tuple[int, int, int, int]], margin: int) -> bool:
    uv, _ = geo.project(point.reshape(1, 3), scene.color_intrinsics, scene.frame(f).pose)
    u, v = uv[0]
    return any(x0 - margin <= u < x1 + margin and y0 - margin <= v < y1 + margin for x0, y0, x1, y1 in boxes)


def recheck_entry(
    scene: Scene,
    entry: HistoryEntry,
    new_frames: Sequence[int],
    detector: Detector,
    *,
    min_views: int = 2,
    max_range: float = 6.0,
    depth_tol: float = 0.1,
    box_margin: int = 4,
) -> tuple[str | None, list[int], list[int]]:
    """(verdict or None, frames showing the entry's place, frames confirming it)."""
    from finder.stages import PhraseQuery

    if entry.position is None:
        return None, [], []
    point = np.asarray(entry.position, dtype=np.float64)
    showing = frames_showing(scene, point, new_frames, radius=_radius(entry), max_range=max_range, depth_tol=depth_tol)
    if not showing:
        return None, [], []
    dets = detector.detect(scene, showing, [PhraseQuery(target=entry.name, role="primary", phrase=entry.name)])
    boxes: dict[int, list[tuple[int, int, int, int]]] = {}
    for d in dets:
        boxes.setdefault(d.frame_index, []).append(d.box)
    confirming = [f for f in showing if _confirms(scene, f, point, boxes.get(f, []), box_margin)]
    if confirming:
        return "confirmed", showing, confirming
    return ("moved" if len(showing) >= min_views else None), showing, []


def recheck_session(
    session: Session,
    scene: Scene,
    new_frames: Sequence[int],
    detector: Detector | None = None,
    **options: float,
) -> list[Recheck]:
    """Re-check every answer of ``session`` with a position in ``new_frames`` of ``scene`` (a live
    scene, or its snapshot) and mark the entries (module docstring); ``options`` are those of
    ``recheck_entry`` (min_views, max_range, depth_tol, box_margin)."""
    from finder.registry import create

    scene = scene.snapshot()
    det: Detector = detector if detector is not None else create("detector", "annotation")
    out = []
    for i, entry in enumerate(session.history):
        status, showing, confirming = recheck_entry(scene, entry, new_frames, det, **options)  # type: ignore[arg-type]
        if status is None:
            continue
        entry.recheck, entry.recheck_frame = status, max(showing)
        out.append(Recheck(i, entry.name, status, showing, confirming))  # type: ignore[arg-type]
    return out
