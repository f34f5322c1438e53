"""AnnotationDetector: phrase-conditioned detection read from a scene's instance masks.

For scenes that carry instance masks (the synthetic household world, annotated datasets) it
plays the role of SAM3: for every frame x phrase it returns the visible instances whose
label matches the phrase (text similarity >= threshold), with the instance mask, its box,
``label`` = the instance label and ``instance_id`` as provenance.

A perception-noise model makes it behave like a real detector when asked to:

- ``miss_rate``: probability that a matching instance is not reported;
- ``false_positive_rate``: probability per frame x phrase of also reporting a visible
  instance of a *confusable* category (mug <-> cup <-> bowl, sofa <-> armchair, ...);
- ``score_noise``: standard deviation of Gaussian noise added to scores;
- ``mask_dilation`` (pixels, negative erodes) and ``mask_jitter`` (random extra +-pixels);
- ``min_pixels``: masks smaller than this are dropped (ConceptGraphs drops < 25 px).

Every random draw comes from a generator seeded by (seed, frame, phrase, instance), so a run
repeats exactly whatever order frames and phrases are asked in.

Score = similarity * (0.5 + 0.5 * visibility) * (0.9 if the mask touches the image border),
where visibility = min(1, pixels / (visibility_ref * image area)): small or cut-off views of
an object score lower, as with a real detector.
"""

from __future__ import annotations

import hashlib
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import ValidationInfo, field_validator
from scipy import ndimage

from finder import vocab as V
from finder.config import StageOptions
from finder.errors import StageError
from finder.registry import register
from finder.scene.model import FrameReadError
from finder.stages import Detector, PhraseQuery
from finder.state import Detection, MaskRLE
from finder.textsim import TextSimilarity, get_text_similarity

if TYPE_CHECKING:
    from finder.scene import Scene

MODEL_DETECTORS = "sam3, owlv2, grounding_dino (need the detectors extra and weights)"


def stable_rng(*parts: object) -> np.random.Generator:
    """A generator seeded by a hash of ``parts`` (stable across processes, unlike ``hash``)."""
    digest = hashlib.sha256("|".join(map(str, parts)).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def mask_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of a non-empty bool mask, exclusive max."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


@register("detector", "annotation")
class AnnotationDetector(Detector):
    """Detections from instance masks with optional, seeded perception noise (see module docstring)."""

    name = "annotation"

    class Options(StageOptions):
        threshold: float | None = None
        similarity: str | TextSimilarity = "auto"
        miss_rate: float = 0.0
        false_positive_rate: float = 0.0
        score_noise: float = 0.0
        mask_dilation: int = 0
        mask_jitter: int = 0
        min_pixels: int = 25
        visibility_ref: float = 0.01
        label_source: Literal["instance", "phrase"] = "instance"
        seed: int = 0

        @field_validator("miss_rate", "false_positive_rate")
        @classmethod
        def _rate(cls, v: float, info: ValidationInfo) -> float:
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{info.field_name} must be in [0, 1], got {v:g}")
            return v

    def __init__(
        self,
        threshold: float | None = None,
        similarity: str | TextSimilarity = "auto",
        miss_rate: float = 0.0,
        false_positive_rate: float = 0.0,
        score_noise: float = 0.0,
        mask_dilation: int = 0,
        mask_jitter: int = 0,
        min_pixels: int = 25,
        visibility_ref: float = 0.01,
        label_source: str = "instance",
        seed: int = 0,
    ):
        for nm, v in (("miss_rate", miss_rate), ("false_positive_rate", false_positive_rate)):
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{nm} must be in [0, 1], got {v}")
        if label_source not in ("instance", "phrase"):
            raise ValueError("label_source must be 'instance' or 'phrase'")
        self.sim = similarity if isinstance(similarity, TextSimilarity) else get_text_similarity(similarity)
        self.threshold = self.sim.default_threshold if threshold is None else float(threshold)
        self.miss_rate = miss_rate
        self.false_positive_rate = false_positive_rate
        self.score_noise = score_noise
        self.mask_dilation = int(mask_dilation)
        self.mask_jitter = int(mask_jitter)
        self.min_pixels = int(min_pixels)
        self.visibility_ref = visibility_ref
        self.label_source = label_source
        self.seed = seed
        self._sim_cache: dict[tuple[str, str], float] = {}

    def cache_key(self) -> str:
        return (
            f"annotation(sim={self.sim.name},thr={self.threshold:g},miss={self.miss_rate:g},"
            f"fp={self.false_positive_rate:g},noise={self.score_noise:g},dil={self.mask_dilation},"
            f"jit={self.mask_jitter},min={self.min_pixels},vis={self.visibility_ref:g},"
            f"label={self.label_source},seed={self.seed})"
        )

    def label_similarity(self, phrase: str, label: str) -> float:
        key = (phrase, label)
        if key not in self._sim_cache:
            self._sim_cache[key] = float(self.sim.similarity(phrase, label))
        return self._sim_cache[key]

    def detect(self, scene: Scene, frame_indices: list[int], queries: list[PhraseQuery]) -> list[Detection]:
        if not scene.has_instances:
            raise StageError(
                f"scene {scene.name!r} has no instance masks, which the annotation detector reads",
                f"use a model detector instead: {MODEL_DETECTORS}",
            )
        out: list[Detection] = []
        for fi in frame_indices:
            try:
                ids = scene.instance(fi)
            except FrameReadError:
                continue  # the scene records the skipped frame; the loop reports it
            if ids is None:  # has_instances guarantees masks; a frame added later may still lack one
                raise StageError(
                    f"frame {fi} of scene {scene.name!r} has no instance mask",
                    f"use a model detector instead: {MODEL_DETECTORS}",
                )
            present, counts = np.unique(ids[ids > 0], return_counts=True)
            visible = {int(i): int(c) for i, c in zip(present, counts) if int(i) in scene.instance_labels}
            for q in queries:
                out += self._detect_one(scene, fi, ids, visible, q)
        return out

    def _detect_one(
        self, scene: Scene, fi: int, ids: np.ndarray, visible: dict[int, int], q: PhraseQuery
    ) -> list[Detection]:
        labels = scene.instance_labels
        found: list[Detection] = []
        matched: set[int] = set()
        for iid in sorted(visible):
            sim = self.label_similarity(q.phrase, labels[iid])
            if sim < self.threshold:
                continue
            matched.add(iid)
            rng = stable_rng(self.seed, scene.name, fi, q.phrase, iid)
            if rng.random() < self.miss_rate:
                continue
            det = self._make(fi, ids == iid, iid, labels[iid], sim, q, rng)
            if det is not None:
                found.append(det)
        if self.false_positive_rate > 0:
            rng = stable_rng(self.seed, scene.name, fi, q.phrase, "fp")
            if rng.random() < self.false_positive_rate:
                conf = set(V.confusable(q.phrase))
                pool = [i for i in sorted(visible) if i not in matched and V.canonical(labels[i]) in conf]
                if pool:
                    iid = pool[int(rng.integers(len(pool)))]
                    # a confusion is reported with middling confidence, as real detectors do
                    det = self._make(fi, ids == iid, iid, labels[iid], float(rng.uniform(0.5, 0.85)), q, rng)
                    if det is not None:
                        found.append(det)
        return found

    def _make(
        self, fi: int, mask: np.ndarray, iid: int, label: str, sim: float, q: PhraseQuery, rng: np.random.Generator
    ) -> Detection | None:
        grow = self.mask_dilation + (
            int(rng.integers(-self.mask_jitter, self.mask_jitter + 1)) if self.mask_jitter else 0
        )
        if grow > 0:
            mask = ndimage.binary_dilation(mask, iterations=grow)
        elif grow < 0:
            mask = ndimage.binary_erosion(mask, iterations=-grow)
        px = int(mask.sum())
        if px < self.min_pixels or px == 0:
            return None
        h, w = mask.shape
        vis = min(1.0, px / max(1.0, self.visibility_ref * h * w))
        border = mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any()
        score = sim * (0.5 + 0.5 * vis) * (0.9 if border else 1.0)
        if self.score_noise > 0:
            score += float(rng.normal(0.0, self.score_noise))
        score = float(np.clip(score, 0.0, 1.0))
        return Detection(
            frame_index=fi,
            target=q.target,
            role=q.role,
            phrase=q.phrase,
            label=label if self.label_source == "instance" else q.phrase,
            score=score,
            box=mask_box(mask),
            mask=MaskRLE.encode(mask),
            detector=self.name,
            instance_id=iid,
        )
