"""Candidates that vote across views, fragments merged by surface continuity, merged neighbours
split (issue 27). Used by ``GeometricCandidateBuilder`` (``finder.perceive.candidates``).

- **Label vote** (``label_votes``): every view (frame) that saw the candidate votes for each label
  it reported with the best score of that label in that view; a label's vote is the sum over
  views; the candidate's label is the label with the largest vote (ties: more detections, then
  the name). With one label per candidate - exact perception - this is that label.
- **Fragment merge by surface continuity** (``continuous``): two proposals of the *same frame*
  and the *same label* whose 2D boxes touch (within ``touch_px`` pixels) merge when their
  surfaces are continuous in 3D: at least ``contact_share`` of the smaller proposal's points lie
  within ``contact_voxels`` voxels of the other's (a split mask cuts one surface: its two parts
  touch along the cut). Proposals of different views that share surface are merged by the 3D
  overlap rule the builder already has.
- **Merged-neighbour split** (``split_group``): a merged set of proposals is cut in two when its
  points form two clusters and its views confirm it. The 2-cluster test: project the set's
  points on their principal axis; in a histogram of bins of ``2 * voxel_size`` between the 15th
  and 85th percentile, the emptiest bin (the valley) holds less than ``valley_ratio`` of the
  median bin. Confirmation by views: each proposal is one-sided when >= 90 % of its points lie
  on one side of the valley; the split needs one-sided proposals from >= 2 frames on each side
  and at least one proposal covering both sides (the merged mask) but fewer such frames than on
  either side (an object that is itself two blobs - a lamp's shade and base - is seen whole in
  most views, and is kept). A covering proposal goes to the side holding most of its points,
  cut to that side's points.
- **Two masks of one view are two objects** (``SameView``): unless fragments merge (a detector that
  splits masks), proposals of one frame whose masks share less than ``DISTINCT_OVERLAP`` of the
  smaller mask (not one object detected under two phrases, nor a part of it inside its mask; boxes
  by IoU for a detector without masks) never end up in one candidate, however near their 3D parts
  come: two kitchen counters side by side, each seen cut off at the image edge in some view, lift
  to parts within the merge distance of each other, but a view that shows both shows two masks.
  Proposals are joined pair by pair in the builder's order; a join that would put two such
  proposals in one set is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from finder import geometry as geo
from finder.perceive.masks import MaskWindow

if TYPE_CHECKING:
    from finder.perceive.candidates import Proposal
    from finder.state import Detection

TOUCH_PX = 2
DISTINCT_OVERLAP = 0.5
CONTACT_VOXELS = 1.5
CONTACT_SHARE = 0.05
VALLEY_RATIO = 0.2
ONE_SIDED = 0.9


def label_votes(dets: Sequence[Detection]) -> tuple[str, dict[str, float]]:
    """(the voted label, label -> vote) of a candidate's detections (see the module docstring)."""
    best: dict[tuple[int, str], float] = {}
    count: dict[str, int] = {}
    for d in dets:
        k = (d.frame_index, d.label)
        best[k] = max(best.get(k, 0.0), d.score)
        count[d.label] = count.get(d.label, 0) + 1
    votes: dict[str, float] = {}
    for (_, lab), s in best.items():
        votes[lab] = votes.get(lab, 0.0) + s
    label = min(votes, key=lambda s: (-votes[s], -count[s], s))
    order = sorted(votes, key=lambda s: (-votes[s], s))
    return label, {s: round(votes[s], 4) for s in order}


def _boxes_touch(a: tuple[int, int, int, int], b: tuple[int, int, int, int], px: int) -> bool:
    return a[0] <= b[2] + px and b[0] <= a[2] + px and a[1] <= b[3] + px and b[1] <= a[3] + px


def continuous(a: Proposal, b: Proposal, voxel: float) -> bool:
    """Whether two proposals are fragments of one surface (see the module docstring)."""
    da, db = a.detection, b.detection
    if da.frame_index != db.frame_index or da.label != db.label or not _boxes_touch(da.box, db.box, TOUCH_PX):
        return False
    small, big = (a.points, b.points) if len(a.points) <= len(b.points) else (b.points, a.points)
    if len(small) == 0:
        return False
    dist, _ = cKDTree(big).query(small, k=1, distance_upper_bound=CONTACT_VOXELS * voxel)
    return int(np.isfinite(dist).sum()) >= max(3, CONTACT_SHARE * len(small))


def _valley(points: np.ndarray, voxel: float) -> tuple[np.ndarray, float, float] | None:
    """(axis, threshold, valley ratio) of the 2-cluster test, or None when it cannot be run."""
    if len(points) < 20:
        return None
    c = points - points.mean(axis=0)
    sample = c[:: max(1, len(c) // 4000)]
    _, _, vt = np.linalg.svd(sample, full_matrices=False)
    t = c @ vt[0]
    lo, hi = np.percentile(t, [15, 85])
    width = 2 * voxel
    if hi - lo < 3 * width:
        return None
    edges = np.arange(lo, hi + width, width)
    counts, _ = np.histogram(t, bins=edges)
    full = counts[counts > 0]
    if len(full) == 0:
        return None
    k = int(np.argmin(counts))
    thr = float((edges[k] + edges[k + 1]) / 2) + float(points.mean(axis=0) @ vt[0])
    return vt[0], thr, float(counts[k] / np.median(full))


def split_group(group: list[Proposal], voxel: float) -> list[list[Proposal]]:
    """``group`` as one or two groups of proposals (see the module docstring)."""
    if len(group) < 3:
        return [group]
    pts = geo.voxel_downsample(np.concatenate([p.points for p in group]), voxel)
    v = _valley(pts, voxel)
    if v is None or v[2] >= VALLEY_RATIO:
        return [group]
    axis, thr, _ = v
    sides: list[list[Proposal]] = [[], []]
    frames: list[set[int]] = [set(), set()]
    bridges: list[Proposal] = []
    for p in group:
        low = float(np.mean(p.points @ axis < thr))
        if low >= ONE_SIDED or low <= 1 - ONE_SIDED:
            s = 0 if low >= ONE_SIDED else 1
            sides[s].append(p)
            frames[s].add(p.detection.frame_index)
        else:
            bridges.append(p)
    bridge_frames = {p.detection.frame_index for p in bridges}
    if min(len(frames[0]), len(frames[1])) < 2 or not bridges:
        return [group]
    if len(bridge_frames) >= min(len(frames[0]), len(frames[1])):
        return [group]
    for p in bridges:
        low = p.points @ axis < thr
        keep = low if low.mean() >= 0.5 else ~low
        sub = p.points[keep]
        lo, hi = geo.aabb(sub)
        sides[0 if low.mean() >= 0.5 else 1].append(
            replace(p, points=sub, bbox_min=lo, bbox_max=hi, centroid=sub.mean(axis=0))
        )
    return sides


def _box_iou(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    return inter / float((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def _window_overlap(a: MaskWindow, b: MaskWindow) -> float:
    """Pixels two masks share over the smaller mask's area: 1 for a part inside the whole."""
    (ha, wa), (hb, wb) = a.crop.shape, b.crop.shape
    top, left = max(a.top, b.top), max(a.left, b.left)
    bottom, right = min(a.top + ha, b.top + hb), min(a.left + wa, b.left + wb)
    if bottom <= top or right <= left or min(a.area, b.area) == 0:
        return 0.0
    ca = a.crop[top - a.top : bottom - a.top, left - a.left : right - a.left]
    cb = b.crop[top - b.top : bottom - b.top, left - b.left : right - b.left]
    return int(np.count_nonzero(ca & cb)) / float(min(a.area, b.area))


class SameView:
    """The proposals each set holds per frame, to refuse a join of two sets that hold two distinct
    masks of one view (module docstring). Sets are named by their union-find roots."""

    def __init__(self, props: Sequence[Proposal]):
        self.props = props
        self.members: dict[int, dict[int, list[int]]] = {i: {p.detection.frame_index: [i]} for i, p in enumerate(props)}
        self._windows: dict[int, MaskWindow | None] = {}

    def _window(self, i: int) -> MaskWindow | None:
        if i not in self._windows:
            m = self.props[i].detection.mask
            try:
                self._windows[i] = MaskWindow.from_rle(m.size, m.counts) if m is not None else None
            except ValueError:
                self._windows[i] = None
        return self._windows[i]

    def distinct(self, i: int, j: int) -> bool:
        """Whether proposals ``i`` and ``j`` (of one frame) are two objects: their masks share less
        than ``DISTINCT_OVERLAP`` of the smaller one (their boxes, by IoU, without masks)."""
        iou = _box_iou(self.props[i].detection.box, self.props[j].detection.box)
        if iou == 0.0:
            return True
        wa, wb = self._window(i), self._window(j)
        if wa is None or wb is None or wa.shape != wb.shape:
            return iou < DISTINCT_OVERLAP
        return _window_overlap(wa, wb) < DISTINCT_OVERLAP

    def allows(self, a: int, b: int) -> bool:
        """Whether the sets of roots ``a`` and ``b`` may join."""
        va, vb = self.members[a], self.members[b]
        if len(va) > len(vb):
            va, vb = vb, va
        for f, mine in va.items():
            other = vb.get(f)
            if other and any(self.distinct(x, y) for x in mine for y in other):
                return False
        return True

    def joined(self, root: int, gone: int) -> None:
        """The set of root ``gone`` is now part of the set of ``root``."""
        mine = self.members[root]
        for f, ids in self.members.pop(gone).items():
            mine.setdefault(f, []).extend(ids)
