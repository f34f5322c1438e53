"""A top-down map of one loop, as plain numbers for the template's inline SVG.

World x goes right and the other horizontal axis up (z-up scenes: y; y-up scenes: z), so the
map is the floor plan seen from above. Without a scene the map holds what the trace alone has:
the candidates' boxes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from finder.errors import SceneError

if TYPE_CHECKING:
    from finder.scene.model import GTObject, Scene
    from finder.state import LoopSnapshot

MAP_WIDTH = 520  # px
PAD = 16  # px
SCALE_BAR = 14  # px below the map for the scale bar


@dataclass
class MapBox:
    key: str
    x: float
    y: float
    w: float
    h: float
    cls: str  # CSS class: primary | support | selected | truth
    title: str


@dataclass
class MapModel:
    width: int
    height: int
    metres_px: float  # pixels per metre, for the scale bar
    rooms: list[dict] = field(default_factory=list)  # name, points ("x,y x,y ..."), lx, ly (label)
    trajectory: str = ""  # polyline points of every camera position
    routed: list[dict] = field(default_factory=list)  # frame, x, y
    boxes: list[MapBox] = field(default_factory=list)


def _axes(scene: Scene | None) -> tuple[int, int]:
    up = str((scene.up_axis or "z") if scene is not None else "z").lstrip("+-").lower()
    return {"x": (1, 2), "y": (0, 2)}.get(up, (0, 1))


def build_map(snap: LoopSnapshot, scene: Scene | None, truth: GTObject | None) -> MapModel | None:
    """The loop's map, or None when there is nothing to place (no scene and no candidate)."""
    a, b = _axes(scene)
    rooms = []
    for r in scene.rooms if scene is not None else []:
        try:
            rooms.append((r.name, r.footprint()))
        except SceneError:  # a room without geometry: no outline to draw
            continue
    cams = scene.poses()[:, :3, 3][:, [a, b]] if scene is not None else np.zeros((0, 2))
    boxes = [
        (c, np.array([c.bbox_min[a], c.bbox_min[b]]), np.array([c.bbox_max[a], c.bbox_max[b]])) for c in snap.candidates
    ]
    pts = [cams, *(fp for _, fp in rooms), *(p for _, lo, hi in boxes for p in (lo[None], hi[None]))]
    if truth is not None:
        pts.append(np.array([[truth.bbox_min[a], truth.bbox_min[b]], [truth.bbox_max[a], truth.bbox_max[b]]]))
    allp = np.concatenate([p for p in pts if len(p)]) if any(len(p) for p in pts) else None
    if allp is None:
        return None
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    s = (MAP_WIDTH - 2 * PAD) / max(hi[0] - lo[0], hi[1] - lo[1], 1e-3)
    height = int(round((hi[1] - lo[1]) * s + 2 * PAD + SCALE_BAR))

    def xy(p) -> tuple[float, float]:
        return round(PAD + (p[0] - lo[0]) * s, 1), round(height - PAD - SCALE_BAR - (p[1] - lo[1]) * s, 1)

    def rect(key, bmin, bmax, cls, title) -> MapBox:
        (x0, y1), (x1, y0) = xy(bmin), xy(bmax)
        return MapBox(key, x0, y0, max(x1 - x0, 2.0), max(y1 - y0, 2.0), cls, title)

    m = MapModel(MAP_WIDTH, height, s)
    for name, fp in rooms:
        lx, ly = xy((fp[:, 0].min(), fp[:, 1].max()))  # label in the room's top-left corner
        m.rooms.append(
            {"name": name, "points": " ".join("{},{}".format(*xy(p)) for p in fp), "lx": lx + 4, "ly": ly + 13}
        )
    m.trajectory = " ".join("{},{}".format(*xy(p)) for p in cams)
    if scene is not None:
        for f in snap.routed_frames:
            x, y = xy(scene.frame(f).position[[a, b]])
            m.routed.append({"frame": f, "x": x, "y": y})
    selected = snap.selection.selected if snap.selection else None
    for c, bmin, bmax in sorted(boxes, key=lambda t: t[0].key == selected):
        cls = "selected" if c.key == selected else c.role
        m.boxes.append(rect(c.key, bmin, bmax, cls, f"{c.key}: {c.label}, score {c.score:.2f}"))
    if truth is not None:
        m.boxes.append(
            rect(
                f"truth #{truth.id}",
                (truth.bbox_min[a], truth.bbox_min[b]),
                (truth.bbox_max[a], truth.bbox_max[b]),
                "truth",
                f"ground truth #{truth.id}: {truth.category}",
            )
        )
    return m
