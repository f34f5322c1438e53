"""Candidate formation: lift detection masks to 3D, denoise, merge across frames (Appendix A).

Per detection (a per-frame *proposal*): decode the colour-resolution mask (only the window of
its box, ``finder.perceive.masks``), map it onto the depth grid, backproject its depth pixels
(up to ``depth_max``), voxel-downsample (``voxel_size``) and keep the largest density cluster
(``cluster_eps``, ``cluster_min_points``) - the ConceptGraphs recipe. Proposals of one target
are then merged by geometry-aware deduplication: only pairs whose boxes overlap are compared
(as HOV-SG), a pair merges when its voxel-overlap ratio exceeds ``merge_overlap`` or its
centroids lie within ``merge_distance``, and merged sets are the connected components of those
pairs. Lifting and merging are timed as ``candidates.lift`` and ``candidates.merge``.

Against a real detector's faults (issue 27; ``finder.perceive.votes`` defines each rule): a
candidate's label is the score-weighted vote of its views, kept in ``Candidate.label_votes``;
two proposals of one frame and label whose surfaces are continuous merge (a split mask); a
merged set whose points form two clusters that its views confirm is cut in two (a merged mask).
Lifting honours the run's lift faults (``finder.perceive.faults.LiftFaults``: depth holes, pose
jitter), read from the detector options; with none set it is the plain recipe.

Candidate points (arrays) stay out of the pydantic ``Candidate``: the builder keeps them in
``GeometricCandidateBuilder.points`` (key -> (N, 3) world points), and
``build_with_points`` returns them alongside the candidates.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from finder import geometry as geo
from finder.config import StageOptions, configure
from finder.errors import FinderError
from finder.perceive.faults import LiftFaults, detector_fault_options
from finder.perceive.lift_cache import LiftCache
from finder.perceive.masks import MaskRuns, MaskWindow
from finder.perceive.votes import SameView, continuous, label_votes, split_group
from finder.registry import register
from finder.stages import CandidateBuilder
from finder.state import Candidate, Detection, DetectionRef
from finder.timing import section

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene


@dataclass
class Proposal:
    """One detection lifted to 3D: its cleaned, voxelised points and what it came from."""

    detection: Detection
    points: np.ndarray  # (N, 3) world, one per occupied voxel
    mask_area: int  # colour-resolution mask pixels
    touches_border: bool  # mask reaches the image edge: the object may be cut off
    bbox_min: np.ndarray
    bbox_max: np.ndarray
    centroid: np.ndarray


def target_slug(target: str) -> str:
    """A key-safe form of a target name: "coffee mug" -> "coffee_mug"."""
    return re.sub(r"[^A-Za-z0-9]+", "_", target).strip("_") or "target"


def robust_box(points: np.ndarray, trim: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Axis box (min, max) of points (N, 3) between the ``trim`` and ``100 - trim`` percentiles.

    Clouds of fewer than 100 points use the plain min/max (a percentile of a few points
    would just cut the object).
    """
    if len(points) < 100 or trim <= 0:
        return geo.aabb(points)
    lo, hi = np.percentile(points, [trim, 100 - trim], axis=0)
    return lo, hi


class _UnionFind:
    def __init__(self, n: int):
        self.parent = np.arange(n)

    def find(self, i: int) -> int:
        p = self.parent
        while p[i] != i:
            p[i] = p[p[i]]
            i = p[i]
        return int(i)

    def join_all(self, i: np.ndarray, j: np.ndarray) -> None:
        """Union every pair i[k]-j[k] at once (vectorised; roots stay the smallest member)."""
        p = self.parent
        while True:  # every node points at its root
            up = p[p]
            if np.array_equal(up, p):
                break
            p = up
        ri, rj = p[i], p[j]
        cross = ri != rj
        if cross.any():
            p = geo.graph_components(len(p), ri[cross], rj[cross])[p]
        self.parent = p

    def union(self, i: int, j: int) -> bool:
        a, b = self.find(i), self.find(j)
        if a == b:
            return False
        self.parent[max(a, b)] = min(a, b)
        return True


@register("candidates", "geometric")
class GeometricCandidateBuilder(CandidateBuilder):
    """Mask -> 3D proposals -> merged canonical candidates.

    Options:
      ``max_views``: representative views kept per candidate (best first, diverse poses).
      ``view_spacing``: metres between the cameras of two representative views; closer
      views are only used when too few distinct ones exist (neighbouring frames look alike).
      ``overlap_voxel_factor``: the voxel-overlap ratio is measured on a grid this many times
      coarser than ``voxel_size``, so a registration error of about one voxel between frames
      does not hide that two proposals share surface.
      ``box_trim``: percentile trimmed from each side of a candidate's box (stray points).
      ``fragment_merge``: "auto" (default), "on" or "off": merge same-frame proposals by
      surface continuity (``finder.perceive.votes.continuous``; see ``_fragments``).

    ``score`` of a candidate is the **maximum** of its detections' scores: the detector's
    best evidence that this object is the target. How often it was seen is ``n_views``.
    """

    class Options(StageOptions):
        max_views: int = 5
        view_spacing: float = 0.3
        overlap_voxel_factor: float = 2.0
        box_trim: float = 1.0
        fragment_merge: Literal["auto", "on", "off"] = "auto"

    def __init__(self, config: GeometricCandidateBuilder.Options | None = None, /, **options: Any):
        c = configure(GeometricCandidateBuilder.Options, config, options)
        self.max_views = int(c.max_views)
        self.view_spacing = float(c.view_spacing)
        self.overlap_voxel_factor = float(c.overlap_voxel_factor)
        self.box_trim = float(c.box_trim)
        self.fragment_merge = c.fragment_merge
        self.points: dict[str, np.ndarray] = {}  # candidate key -> (N, 3) merged world points
        self.skipped: list[tuple[int, str, str]] = []  # (frame, target, reason) of the last build
        # Lifting is the costly part and the loop rebuilds a target from all its detections every
        # loop; the same mask on the same frame (another phrase or target, a later loop, a later
        # query on the same scene) is lifted once.
        self._lifted = LiftCache()

    def reset(self) -> None:
        """Forget the previous episode's points (called by the loop). Lifted proposals stay, for
        the next episode on the same scene (``LiftCache``), except skipped ones."""
        self.points.clear()
        self._lifted.forget_skips()

    # ------------------------------------------------------------ public
    def build(
        self, scene: Scene, detections: list[Detection], config: FinderConfig, loop_index: int
    ) -> list[Candidate]:
        """Candidates of every target in ``detections``; their points land in ``self.points``.

        ``self.points`` keeps every candidate this builder made in the episode (the loop calls
        ``build`` once per target and per loop), so a later stage can look any key up; a
        rebuild of a target in the same loop replaces that target's entries.
        """
        cands, pts = self.build_with_points(scene, detections, config, loop_index)
        for target in {d.target for d in detections}:  # replace this loop's earlier build of a target
            prefix = f"L{loop_index}-{target_slug(target)}-"
            for k in [k for k in self.points if k.startswith(prefix)]:
                del self.points[k]
        self.points.update(pts)
        return cands

    def build_with_points(
        self, scene: Scene, detections: list[Detection], config: FinderConfig, loop_index: int
    ) -> tuple[list[Candidate], dict[str, np.ndarray]]:
        """Like ``build`` but stateless: returns (candidates, key -> (N, 3) points)."""
        self.skipped = []
        by_target: dict[str, list[Proposal]] = {}
        faults = LiftFaults.of(config)
        with section("candidates.lift"):
            self._lifted.bind(scene)
            for det in detections:
                prop = self._lift_once(scene, det, config, faults)
                if prop is not None:
                    by_target.setdefault(det.target, []).append(prop)
        out: list[Candidate] = []
        points: dict[str, np.ndarray] = {}
        slugs: dict[str, str] = {}
        with section("candidates.merge"):
            for target in sorted(by_target):
                slug = target_slug(target)
                if slug in slugs.values():  # two names with one slug: keep keys unique
                    slug = f"{slug}_{len(slugs)}"
                slugs[target] = slug
                cands = self._merge(scene, by_target[target], config)
                for n, (cand, pts) in enumerate(cands):
                    ckey = f"L{loop_index}-{slug}-{n}"
                    out.append(cand.model_copy(update={"key": ckey, "loop_index": loop_index}))
                    points[ckey] = pts
        return out, points

    def rekey(self, old_key: str, new_key: str) -> None:
        """Follow a key renamed by the loop (candidates keep their key across loops)."""
        if old_key in self.points:
            self.points[new_key] = self.points.pop(old_key)

    # ------------------------------------------------------------ per-frame proposals
    def _lift_once(self, scene: Scene, det: Detection, config: FinderConfig, faults: LiftFaults) -> Proposal | None:
        """``lift`` through the cache: a detection of the same mask, box and frame was lifted
        before (a skipped one's reason is recorded again, under this detection's target)."""
        key = (
            det.frame_index,
            det.box,
            (tuple(det.mask.size), hash(tuple(det.mask.counts))) if det.mask else None,
            config.voxel_size,
            config.cluster_eps,
            config.cluster_min_points,
            config.depth_max,
            config.min_mask_pixels,
            det.instance_id if faults.active else None,
            faults.key(),
        )
        hit = self._lifted.get(key)
        if hit is None:
            n = len(self.skipped)
            prop = self.lift(scene, det, config, faults)
            reason = self.skipped[n][2] if prop is None and len(self.skipped) > n else ""
            self._lifted.put(key, prop, reason)
        else:
            prop, reason = hit
            if prop is None:
                self.skipped.append((det.frame_index, det.target, reason))
        if prop is not None and prop.detection is not det:
            prop = replace(prop, detection=det)
        return prop

    def lift(
        self, scene: Scene, det: Detection, config: FinderConfig, faults: LiftFaults | None = None
    ) -> Proposal | None:
        """One detection as a 3D proposal, or None (with a reason in ``self.skipped``).

        Works on the mask's runs (``finder.perceive.masks``): the mask is not decoded, its pixels
        on the depth grid are read from the runs and backprojected.
        """

        def skip(reason: str) -> None:
            self.skipped.append((det.frame_index, det.target, reason))

        window = self._colour_window(scene, det)
        if window is None:
            skip("mask does not decode")
            return None
        area = window.area
        if area < config.min_mask_pixels:
            skip(f"mask of {area} px < min_mask_pixels")
            return None
        try:
            depth = scene.depth(det.frame_index)
            frame = scene.frame(det.frame_index)
        except (FinderError, OSError, ValueError) as e:
            skip(f"no depth ({e})")
            return None
        dk = scene.depth_intrinsics
        src = scene.color_intrinsics
        if window.shape != (src.height, src.width):  # detector ran on a resized image
            src = src.scaled(window.shape[1], window.shape[0])
        if not np.isfinite(frame.pose).all():
            skip("non-finite pose")
            return None
        faults = LiftFaults.of(config) if faults is None else faults
        # the mask's depth pixels, row-major
        ys, xs = window.pixels() if window.shape == depth.shape else window.pixels_on(src, dk)
        pose = frame.pose
        if faults.active:  # depth holes under the mask, this frame's pose error
            drop = faults.hole(scene, det, ys, xs)
            if drop is not None:
                keep = np.ones(len(ys), dtype=bool)
                keep[drop] = False
                ys, xs = ys[keep], xs[keep]
            pose = faults.pose(scene, det.frame_index, pose)
        # as backproject_window on the mask's window, then voxel_downsample, column by column
        cols = geo.backproject_columns(depth, dk, pose, ys, xs, config.depth_max)
        if len(cols[0]) == 0:
            skip("no valid depth under the mask")
            return None
        pts = geo.largest_cluster(
            geo.voxel_downsample_columns(cols, config.voxel_size), config.cluster_eps, config.cluster_min_points
        )
        if len(pts) == 0:
            skip("no dense cluster")
            return None
        lo, hi = geo.aabb(pts)
        return Proposal(det, pts, area, window.touches_border, lo, hi, pts.mean(axis=0))

    @staticmethod
    def _colour_window(scene: Scene, det: Detection) -> MaskRuns | MaskWindow | None:
        """The mask in colour resolution, as its runs; a box-only detection uses the box's
        central half, as a window.

        The central half of a box is mostly object, its rim mostly background, and the
        largest-cluster step removes what background remains.
        """
        if det.mask is not None:
            try:
                return MaskRuns.from_rle(det.mask.size, det.mask.counts)
            except ValueError:
                return None
        k = scene.color_intrinsics
        x0, y0, x1, y1 = det.box
        w, h = x1 - x0, y1 - y0
        m = np.zeros((k.height, k.width), dtype=bool)
        m[max(0, y0 + h // 4) : max(0, y1 - h // 4), max(0, x0 + w // 4) : max(0, x1 - w // 4)] = True
        return MaskWindow.from_mask(m)

    # ------------------------------------------------------------ merging
    def _merge(self, scene: Scene, props: list[Proposal], config: FinderConfig) -> list[tuple[Candidate, np.ndarray]]:
        """Connected components of mergeable proposal pairs -> candidates, best first."""
        n = len(props)
        lo = np.stack([p.bbox_min for p in props])
        hi = np.stack([p.bbox_max for p in props])
        cen = np.stack([p.centroid for p in props])
        uf = _UnionFind(n)
        coarse = config.voxel_size * self.overlap_voxel_factor
        fragments = self._fragments(config)
        keys: dict[int, np.ndarray] = {}

        def vkeys(i: int) -> np.ndarray:
            if i not in keys:
                keys[i] = geo.voxel_keys(props[i].points, coarse)
            return keys[i]

        # pairs to compare: boxes overlap or touch (within one voxel) on every axis, found by a sweep
        # (memory linear in proposals). A pair merges when near or overlapping; the merged sets are
        # the connected components of those pairs, whatever the order pairs are met in: join each
        # block's near pairs at once, then test overlap only on pairs not joined yet (the costly test).
        # Without fragment merging, two distinct masks of one view never join (votes.SameView): pairs
        # are then joined one by one, in the sweep's order
        views = None if fragments else SameView(props)

        def join(i: int, j: int) -> None:
            a, b = uf.find(i), uf.find(j)
            if a == b or (views is not None and not views.allows(a, b)):
                return
            uf.union(a, b)
            if views is not None:
                views.joined(min(a, b), max(a, b))

        for ii, jj in geo.close_box_pairs(lo, hi, config.voxel_size):
            near = np.linalg.norm(cen[ii] - cen[jj], axis=1) < config.merge_distance
            if views is None:
                uf.join_all(ii[near], jj[near])
            else:
                for i, j in zip(ii[near].tolist(), jj[near].tolist()):
                    join(i, j)
            for i, j in zip(ii[~near].tolist(), jj[~near].tolist()):
                if uf.find(i) == uf.find(j):
                    continue
                a, b = vkeys(i), vkeys(j)
                shared = np.intersect1d(a, b, assume_unique=True).size
                if shared / max(1, min(a.size, b.size)) > config.merge_overlap:
                    join(i, j)
                elif fragments and continuous(props[i], props[j], config.voxel_size):  # one split mask
                    join(i, j)
        groups: dict[int, list[int]] = {}
        for i in range(n):
            groups.setdefault(uf.find(i), []).append(i)
        parts = [part for g in groups.values() for part in split_group([props[i] for i in g], config.voxel_size)]
        merged = [self._candidate(scene, part, config) for part in parts]
        # best first; the centroid breaks exact ties so keys never depend on input order
        merged.sort(key=lambda cp: (-cp[0].score, -cp[0].n_views, -cp[0].n_points, cp[0].centroid))
        return merged

    def _fragments(self, config: FinderConfig) -> bool:
        """Whether same-frame proposals merge by surface continuity: ``fragment_merge`` "on", or
        "auto" when the run's detector is known to split masks (the annotation detector's
        ``split_rate`` > 0). Off otherwise: from one view, a split mask and two touching objects
        of one category (two kitchen counters side by side) look alike, and exact masks never split."""
        if self.fragment_merge != "auto":
            return self.fragment_merge == "on"
        return float(detector_fault_options(config).get("split_rate", 0) or 0) > 0

    def _candidate(self, scene: Scene, group: list[Proposal], config: FinderConfig) -> tuple[Candidate, np.ndarray]:
        pts = geo.voxel_downsample(np.concatenate([p.points for p in group]), config.voxel_size)
        lo, hi = robust_box(pts, self.box_trim)
        # the box centre, not the point mean: surfaces face the cameras, so the mean of
        # the seen points is pulled toward them, while the box spans the object's extent
        centre = (lo + hi) / 2
        dets = [p.detection for p in group]
        label, votes = label_votes(dets)
        phrases = Counter(d.phrase for d in dets)
        first = dets[0]
        cand = Candidate(
            key="pending",
            target=first.target,
            role=first.role,
            label=label,
            centroid=tuple(float(x) for x in centre),
            bbox_min=tuple(float(x) for x in lo),
            bbox_max=tuple(float(x) for x in hi),
            n_points=int(len(pts)),
            n_views=len({d.frame_index for d in dets}),
            score=float(max(d.score for d in dets)),
            frame_indices=sorted({d.frame_index for d in dets}),
            representative_views=self._views(scene, group),
            phrases=sorted(phrases, key=lambda s: (-phrases[s], s)),
            provenance=[
                DetectionRef(frame_index=d.frame_index, phrase=d.phrase, score=d.score, instance_id=d.instance_id)
                for d in sorted(dets, key=lambda d: (d.frame_index, d.phrase))
            ],
            label_votes=votes,
        )
        return cand, pts

    def _views(self, scene: Scene, group: list[Proposal]) -> list[int]:
        """Best views first: quality = score * sqrt(mask area), halved when the mask is cut off
        by the image border; then greedily keep views whose cameras are ``view_spacing`` apart."""
        best: dict[int, float] = {}
        for p in group:
            q = p.detection.score * np.sqrt(p.mask_area) * (0.5 if p.touches_border else 1.0)
            f = p.detection.frame_index
            best[f] = max(best.get(f, 0.0), float(q))
        order = sorted(best, key=lambda f: (-best[f], f))
        chosen: list[int] = []
        for f in order:
            if len(chosen) >= self.max_views:
                break
            pos = scene.frame(f).position
            if all(np.linalg.norm(pos - scene.frame(c).position) >= self.view_spacing for c in chosen):
                chosen.append(f)
        for f in order:  # too few distinct cameras: fill with the best remaining views
            if len(chosen) >= self.max_views:
                break
            if f not in chosen:
                chosen.append(f)
        return chosen
