"""The answer step of "what is on Y?": which small objects rest on a grounded piece of furniture.

The loop grounds Y as usual (one request). This step then looks, in Y's own views inside the
question's time window, for the household's portable objects: the detector is asked for every
*small* category of the shared vocabulary (``finder.language.vocab``: the open-vocabulary list a real
detector would be prompted with too), its masks are lifted by the configured candidate builder,
and a candidate counts when the evidence stage's ``on`` relation (tolerant: contact with Y's top,
or a shelf level inside Y's box, footprint over Y) holds against Y's box; when none does, the
objects Y's box holds (``held_in``: a shoe on a rack's bottom shelf, a towel in the tub), which
the ``on`` relation leaves out at Y's foot (there it cannot tell them from things under a table).
Candidates that are one object seen under two names (a mug also read as a cup: boxes with IoU >=
0.5) keep the better scored name. Nothing here changes the inner loop: it reuses its detector and builder between
episodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from finder.evidence.relations import RelationThresholds, on, same_object
from finder.language import vocab as V
from finder.scene.views import frames_viewing
from finder.stages import PhraseQuery
from finder.state import Candidate, FinderResult, TimeWindow

if TYPE_CHECKING:
    from finder.api import Finder
    from finder.scene import Scene

# how many frames around Y to look at, and how far around its top surface
VIEW_BUDGET = 24
VIEW_RADIUS = 0.3
INSIDE_TOL = 0.05  # m: how far a held object may stick out of the box's height range


@dataclass
class OnSurface:
    category: str
    score: float  # the candidate's detection score times its view support
    candidate: Candidate


def portable_categories() -> list[str]:
    """The vocabulary's small (portable) object categories, the phrases the detector is asked for."""
    return sorted(name for name, c in V.CATEGORIES.items() if c.size == "small")


def _support_box(res: FinderResult) -> Candidate | None:
    if res.bbox_min is None or res.bbox_max is None or res.centroid is None:
        return None
    return Candidate(
        key="support",
        target="support",
        role="support",
        label=res.label or "support",
        centroid=res.centroid,
        bbox_min=res.bbox_min,
        bbox_max=res.bbox_max,
        n_points=0,
        n_views=0,
        score=1.0,
    )


def held_in(c: Candidate, y: Candidate, tol: float = INSIDE_TOL) -> bool:
    """``c`` lies inside ``y``'s box: its footprint's centre over ``y``'s footprint and its whole
    height between ``y``'s bottom and top (within ``tol`` metres)."""
    lo, hi = np.asarray(c.bbox_min, float), np.asarray(c.bbox_max, float)
    ylo, yhi = np.asarray(y.bbox_min, float), np.asarray(y.bbox_max, float)
    mid = (lo[:2] + hi[:2]) / 2
    over = bool(np.all(mid >= ylo[:2]) and np.all(mid <= yhi[:2]))
    return over and lo[2] >= ylo[2] - tol and hi[2] <= yhi[2] + tol


def surface_views(scene: Scene, res: FinderResult, window: TimeWindow | None) -> list[int]:
    """Frames inside ``window`` that see the top of the grounded support, its card's views first."""
    lo, hi = np.asarray(res.bbox_min, float), np.asarray(res.bbox_max, float)
    xs, ys = np.linspace(lo[0], hi[0], 3), np.linspace(lo[1], hi[1], 3)
    top = np.array([[x, y, hi[2] + 0.05] for x in xs for y in ys])

    t = scene.table  # the window over the timestamp column (a frame without a time stays in)
    keep = np.ones(len(t), dtype=bool)
    if window is not None and window.start is not None:
        keep &= ~t.has_time | (t.timestamps >= window.start)
    if window is not None and window.end is not None:
        keep &= ~t.has_time | (t.timestamps <= window.end)
    inside = t.indices[keep].tolist()
    card = res.evidence.views if res.evidence is not None else []
    views = [v for v in card if scene.has_frame(v) and keep[t.row_of(v)]]
    near = frames_viewing(scene, top, VIEW_RADIUS, VIEW_BUDGET, only=inside)
    return list(dict.fromkeys([*views, *near]))[:VIEW_BUDGET]


def objects_on(finder: Finder, scene: Scene, support: FinderResult, window: TimeWindow | None) -> list[OnSurface]:
    """The small objects found resting on ``support`` (a found FinderResult), best first."""
    box = _support_box(support)
    if box is None:
        return []
    frames = surface_views(scene, support, window)
    if not frames:
        return []
    skip = V.canonical(support.label or "") or support.label
    queries = [PhraseQuery(c, "primary", c) for c in portable_categories() if c != skip]
    stages = finder.stages
    dets = stages.detector.detect(scene, frames, queries)
    stages.candidates.reset()  # between episodes: the builder's per-episode memory starts clean
    cands = stages.candidates.build(scene, dets, finder.config, 0)
    stages.candidates.reset()
    thresholds = RelationThresholds()
    found = [
        OnSurface(c.target, c.score * min(1.0, c.n_views / 2), c) for c in cands if on(c, box, thresholds)[0] is True
    ]
    if not found:  # nothing on its top: what its box holds (a rack's bottom shelf, a tub's floor)
        found = [OnSurface(c.target, c.score * min(1.0, c.n_views / 2), c) for c in cands if held_in(c, box)]
    found.sort(key=lambda o: -o.score)
    kept: list[OnSurface] = []
    for o in found:  # one object read under two names keeps the better-scored one
        if not any(same_object(o.candidate, k.candidate) for k in kept):
            kept.append(o)
    return kept
