"""A real detector's faults, for the annotation detector and the candidate lifting (issue 27).

The annotation detector (``finder.perceive.annotation``) reads exact instance masks; its noise
options make it fail as open-vocabulary detectors do. This module holds what those faults share:

- ``confusion_table``: the categories an instance may be reported as under ``confusion_rate``,
  derived from the vocabulary's ``confusable`` lists (``finder.language.vocab``, read only):
  desk <-> table, cabinet <-> bookshelf, sofa <-> chair / armchair, trash can <-> basket / cabinet,
  mug <-> cup, ...;
- ``phrase_miss``: the extra miss rate of one (category, phrase) pair under
  ``phrase_recall_spread`` (a phrase and its synonym miss at different, fixed rates);
- ``split_mask``: one instance mask cut into 2-3 fragments along its principal axis;
- ``LiftFaults``: the faults applied where masks are lifted to 3D (depth holes, pose jitter),
  read by ``GeometricCandidateBuilder`` from the run's detector options; the scene is never
  modified;
- ``REALISTIC``: the preset ``realistic`` (``finder bench noise --preset-noise realistic``).

Every draw is seeded by ``stable_rng`` over (detector seed, scene, frame, instance, phrase, fault),
so a run repeats exactly whatever order frames and phrases are asked in.

The ``realistic`` rates and where they come from (estimates are marked as such):

- ``miss_rate`` 0.2 + ``phrase_recall_spread`` 0.3 (mean extra 0.15 per phrase): a detection of an
  object in view is missed about a third of the time. Zero-shot LVIS box AP on rare classes is
  31.2 for OWL-ViT L/14 and 44.6 for OWLv2 L/14 (Minderer et al. 2022, 2023), 18.1 for Grounding
  DINO-T (Liu et al. 2023, LVIS minival); AP mixes recall and precision, so the recall of one
  (view, object, phrase) is an estimate: 0.65-0.75 for household categories seen at ScanNet
  resolution, with partial views and motion blur. The spread: prompt ensembles move LVIS AP by
  several points per class (OWL-ViT reports prompt ensembling +1-3 AP overall, far more per class),
  so "couch" and "sofa" may differ by tens of recall points (estimate).
- ``confusion_rate`` 0.1: a confusable category on a tenth of the views (issue 27's run; LVIS
  confusion analyses of open-vocabulary detectors put most false positives on a similar class,
  e.g. the OWLv2 and Grounding DINO error breakdowns; the rate itself is an estimate).
- ``false_positive_rate`` 0.05, ``score_noise`` 0.05: clutter reported as the category on one
  frame x phrase in twenty; scores that carry calibration noise (estimate).
- ``split_rate`` 0.1: ConceptGraphs (Gu et al. 2024) and HOV-SG report over-segmentation of large
  objects by SAM into parts (the reason both merge in 3D); 2-3 fragments on a tenth of the views
  (estimate; SAM-style class-agnostic masks over-segment more, a phrase-grounded model less).
- ``merge_rate`` 0.15 within ``merge_distance_px`` 6: adjacent instances of one class (chairs
  at a table, books on a shelf) are a known failure of phrase-grounded masks (SAM3 reports
  instance-separation errors in crowded scenes; estimate).
- ``mask_jitter`` 2: mask borders off by up to 2 px at 640x480 (boundary IoU of SAM masks;
  estimate).
- ``depth_hole_rate`` 0.15: a sixth of an object's pixels without depth (structured-light and ToF
  sensors lose dark, shiny and thin surfaces; ScanNet depth maps have holes of this order on
  monitors, windows and metal; estimate).
- ``pose_jitter_deg`` 0.5, ``pose_jitter_m`` 0.01: BundleFusion-style registration error of
  ScanNet trajectories, about a centimetre and half a degree per frame (estimate).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.language import vocab as V

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene
    from finder.state import Detection

REALISTIC: dict[str, float | int] = {
    "miss_rate": 0.2,
    "phrase_recall_spread": 0.3,
    "confusion_rate": 0.1,
    "false_positive_rate": 0.05,
    "score_noise": 0.05,
    "split_rate": 0.1,
    "merge_rate": 0.15,
    "merge_distance_px": 6,
    "mask_jitter": 2,
    "depth_hole_rate": 0.15,
    "pose_jitter_deg": 0.5,
    "pose_jitter_m": 0.01,
}
NOISE_PRESETS: dict[str, dict[str, float | int]] = {"realistic": REALISTIC}

# the preset's faults by kind, for a sweep that turns one kind on at a time (``fault_options``;
# ``finder bench noise --preset-noise realistic --per-fault``)
FAULT_KINDS: dict[str, tuple[str, ...]] = {
    "misses": ("miss_rate", "phrase_recall_spread"),
    "confusion": ("confusion_rate",),
    "false_positives": ("false_positive_rate", "score_noise"),
    "split": ("split_rate",),
    "merge": ("merge_rate", "merge_distance_px"),
    "mask_border": ("mask_jitter",),
    "depth_holes": ("depth_hole_rate",),
    "pose_jitter": ("pose_jitter_deg", "pose_jitter_m"),
}


def fault_options(preset: str, kind: str) -> dict[str, float | int]:
    """The detector options of one fault ``kind`` at preset ``preset``'s rates (KeyError: unknown)."""
    rates = NOISE_PRESETS[preset]
    return {k: rates[k] for k in FAULT_KINDS[kind] if k in rates}


def preset_options(name: str) -> dict[str, float | int]:
    """The detector options of noise preset ``name`` ({} for ""); ValueError for an unknown name."""
    if not name:
        return {}
    if name not in NOISE_PRESETS:
        raise ValueError(f"noise preset {name!r} is not one of: {', '.join(NOISE_PRESETS)}")
    return dict(NOISE_PRESETS[name])


def detector_fault_options(config: FinderConfig) -> dict[str, Any]:
    """The annotation detector's options of a run, its ``noise`` preset filled in ({} for
    another detector, whose faults are its own)."""
    det = config.detector
    if getattr(det, "name", "") != "annotation":
        return {}
    opts = det.options()
    return {**preset_options(str(opts.get("noise", "") or "")), **opts}


# the detector options of the faults added by issue 27 (all off at 0)
FAULT_OPTIONS = (
    "confusion_rate",
    "phrase_recall_spread",
    "split_rate",
    "merge_rate",
    "merge_distance_px",
    "depth_hole_rate",
    "pose_jitter_deg",
    "pose_jitter_m",
)


def stable_rng(*parts: object) -> np.random.Generator:
    """A generator seeded by a hash of ``parts`` (stable across processes, unlike ``hash``)."""
    import hashlib

    digest = hashlib.sha256("|".join(map(str, parts)).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


@lru_cache(maxsize=4096)
def confusion_table(label: str) -> tuple[str, ...]:
    """The categories ``label``'s instances may be reported as: its vocabulary confusables
    (both directions, ``vocab.confusable``) that are categories themselves, sorted."""
    own = V.canonical(label)
    if own is None:
        return ()
    out = {V.canonical(c) for c in V.confusable(own)}
    return tuple(sorted(c for c in out if c and c != own))


def phrase_miss(seed: int, label: str, phrase: str, spread: float) -> float:
    """Extra miss rate of ``phrase`` on instances of ``label``'s category: uniform in [0, spread],
    fixed per (seed, category, phrase), so a synonym may do better than the first phrase."""
    if spread <= 0:
        return 0.0
    cat = V.canonical(label) or V.normalize(label)
    return float(spread * stable_rng(seed, "phrase-recall", cat, V.normalize(phrase)).random())


def split_mask(mask: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """``mask`` cut into 2 or 3 fragments along its principal axis: two parts cut at a random
    quantile of the pixels' positions on the axis in [0.3, 0.7], three parts cut at quantiles in
    [0.25, 0.4] and [0.6, 0.75]. Each fragment is the slab of the mask between two cuts (connected
    for a convex mask). A mask of fewer than 2 pixels comes back whole."""
    ys, xs = np.nonzero(mask)
    if len(ys) < 2:
        return [mask]
    k = int(rng.integers(2, 4))
    pts = np.stack([xs, ys], axis=1).astype(float)
    pts -= pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts, full_matrices=False)
    t = pts @ vt[0]
    qs = rng.uniform(0.3, 0.7, size=1) if k == 2 else np.array([rng.uniform(0.25, 0.4), rng.uniform(0.6, 0.75)])
    cuts = np.quantile(t, qs)
    part = np.searchsorted(cuts, t)
    out = []
    for p in range(k):
        m = np.zeros_like(mask, dtype=bool)
        sel = part == p
        m[ys[sel], xs[sel]] = True
        if m.any():
            out.append(m)
    return out


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / max(1e-12, float(np.linalg.norm(axis)))
    x, y, z = axis
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


@lru_cache(maxsize=8192)
def _jitter(seed: int, scene: str, fi: int, deg: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    """Frame ``fi``'s pose error (rotation, shift), drawn once per (seed, scene, frame, rates): every
    mask lifted from the frame shares it, so it is computed once, not once per mask."""
    rng = stable_rng(seed, scene, fi, "pose-jitter")
    axis = rng.normal(size=3)
    angle = np.deg2rad(float(rng.normal(0.0, deg))) if deg > 0 else 0.0
    shift = rng.normal(0.0, m, size=3) if m > 0 else np.zeros(3)
    rot = _rotation(axis, angle)
    rot.setflags(write=False)
    shift.setflags(write=False)
    return rot, shift


@dataclass(frozen=True)
class LiftFaults:
    """The faults applied where masks are lifted to 3D: depth holes and pose jitter.

    - ``depth_hole_rate``: of each (frame, instance) mask on the depth grid, that share of its
      pixels reads no depth: one blob, the pixels nearest a random pixel of the mask (holes in
      real depth are blobs: a dark or shiny patch), seeded per (seed, scene, frame, instance);
    - ``pose_jitter_deg`` / ``pose_jitter_m``: the camera pose used to lift a frame's masks is
      rotated about a random axis by an angle ~ N(0, deg) and shifted by N(0, m) per axis,
      seeded per (seed, scene, frame) (every mask of a frame moves together, as a registration
      error does).
    """

    seed: int = 0
    depth_hole_rate: float = 0.0
    pose_jitter_deg: float = 0.0
    pose_jitter_m: float = 0.0

    @property
    def active(self) -> bool:
        return self.depth_hole_rate > 0 or self.pose_jitter_deg > 0 or self.pose_jitter_m > 0

    @classmethod
    def from_options(cls, options: dict[str, Any]) -> LiftFaults:
        options = {**preset_options(str(options.get("noise", "") or "")), **options}
        return cls(
            seed=int(options.get("seed", 0) or 0),
            depth_hole_rate=float(options.get("depth_hole_rate", 0.0) or 0.0),
            pose_jitter_deg=float(options.get("pose_jitter_deg", 0.0) or 0.0),
            pose_jitter_m=float(options.get("pose_jitter_m", 0.0) or 0.0),
        )

    @classmethod
    def of(cls, config: FinderConfig) -> LiftFaults:
        """The lift faults a run's detector options ask for (none unless the annotation detector
        carries them)."""
        return cls.from_options(detector_fault_options(config))

    def key(self) -> tuple:
        return (self.seed, self.depth_hole_rate, self.pose_jitter_deg, self.pose_jitter_m)

    def pose(self, scene: Scene, fi: int, pose: np.ndarray) -> np.ndarray:
        """The frame's camera-to-world ``pose`` with this frame's jitter (the pose itself when off)."""
        if self.pose_jitter_deg <= 0 and self.pose_jitter_m <= 0:
            return pose
        rot, shift = _jitter(self.seed, scene.name, fi, self.pose_jitter_deg, self.pose_jitter_m)
        out = np.array(pose, dtype=float, copy=True)
        out[:3, :3] = rot @ out[:3, :3]
        out[:3, 3] = out[:3, 3] + shift
        return out

    def holes(self, scene: Scene, det: Detection, crop: np.ndarray) -> np.ndarray:
        """``crop`` (a mask window on the depth grid) less this detection's depth hole."""
        if self.depth_hole_rate <= 0 or not crop.any():
            return crop
        ys, xs = np.nonzero(crop)
        drop = self.hole(scene, det, ys, xs)
        if drop is None:
            return crop
        out = crop.copy()
        out[ys[drop], xs[drop]] = False
        return out

    def hole(self, scene: Scene, det: Detection, ys: np.ndarray, xs: np.ndarray) -> np.ndarray | None:
        """Indices into a mask's pixels ``ys``, ``xs`` (row-major, as ``np.nonzero`` gives them) of
        this detection's depth hole (``holes`` removes those pixels); None: no hole."""
        n_hole = int(round(self.depth_hole_rate * len(ys))) if self.depth_hole_rate > 0 else 0
        if n_hole <= 0:
            return None
        iid = det.instance_id if det.instance_id is not None else det.box
        rng = stable_rng(self.seed, scene.name, det.frame_index, iid, "depth-hole")
        c = int(rng.integers(len(ys)))
        d2 = (ys - ys[c]) ** 2 + (xs - xs[c]) ** 2
        return nearest_first(d2, n_hole)


def nearest_first(d2: np.ndarray, n: int) -> np.ndarray:
    """The indices of the ``n`` smallest of the integer distances ``d2``, ties to the lower index:
    the set ``np.argsort(d2, kind="stable")[:n]`` holds, found by a partition (linear time)."""
    if n >= len(d2):
        return np.arange(len(d2))
    kth = np.partition(d2, n - 1)[n - 1]
    less = np.flatnonzero(d2 < kth)
    return np.concatenate([less, np.flatnonzero(d2 == kth)[: n - len(less)]])


@dataclass(frozen=True)
class Faults:
    """The detector-side fault options of one annotation detector (see its module docstring)."""

    seed: int = 0
    confusion_rate: float = 0.0
    phrase_recall_spread: float = 0.0
    split_rate: float = 0.0
    merge_rate: float = 0.0
    merge_distance_px: int = 6
    depth_hole_rate: float = 0.0
    pose_jitter_deg: float = 0.0
    pose_jitter_m: float = 0.0

    @classmethod
    def of(cls, options: Any) -> Faults:
        return cls(**{k: getattr(options, k) for k in ("seed", *FAULT_OPTIONS)})

    @property
    def active(self) -> bool:
        return any(getattr(self, k) for k in FAULT_OPTIONS if k != "merge_distance_px")

    def key(self) -> str:
        """The part of the detector's cache key these faults add: empty when all are off (the
        key of a run without them is unchanged), else every setting."""
        if not self.active:
            return ""
        return (
            f",conf={self.confusion_rate:g},spread={self.phrase_recall_spread:g},split={self.split_rate:g},"
            f"merge={self.merge_rate:g}@{self.merge_distance_px},holes={self.depth_hole_rate:g},"
            f"pose={self.pose_jitter_deg:g}/{self.pose_jitter_m:g}"
        )

    def reported_label(self, scene_name: str, fi: int, iid: int, label: str) -> str:
        """The label the detector gives instance ``iid`` in frame ``fi``: its own, or with
        probability ``confusion_rate`` one of its confusable categories."""
        if self.confusion_rate <= 0:
            return label
        pool = confusion_table(label)
        if not pool:
            return label
        rng = stable_rng(self.seed, scene_name, fi, iid, "confuse")
        if rng.random() >= self.confusion_rate:
            return label
        return pool[int(rng.integers(len(pool)))]

    def phrase_missed(self, scene_name: str, fi: int, phrase: str, iid: int, label: str) -> bool:
        """Whether the phrase-dependent miss drops this (frame, phrase, instance)."""
        extra = phrase_miss(self.seed, label, phrase, self.phrase_recall_spread)
        if extra <= 0:
            return False
        return bool(stable_rng(self.seed, scene_name, fi, phrase, iid, "phrase-miss").random() < extra)

    def drawn(self, rate: float, *parts: object) -> bool:
        """A seeded Bernoulli(rate) draw over ``parts`` (False at rate 0, drawing nothing)."""
        return rate > 0 and bool(stable_rng(self.seed, *parts).random() < rate)
