"""AnnotationDetector: phrase-conditioned detection read from a scene's instance masks.

For scenes that carry instance masks (the synthetic household world, annotated datasets) it
plays the role of SAM3: for every frame x phrase it returns the visible instances whose
label matches the phrase (text similarity >= threshold; between two categories of the lexicon
the lexicon decides, at its own level, whatever a text model's cosine says: a mug is no coffee
table), with the instance mask, its box,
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

Each frame's instance image is read once into runs of equal id (``finder.perceive.instance_runs``,
kept per scene across episodes, bounded in bytes); masks, boxes and RLE counts come from the
runs. The reading is timed as ``detect.decode``.

Score = similarity * (0.5 + 0.5 * visibility) * (0.9 if the mask touches the image border),
where visibility = min(1, pixels / (visibility_ref * image area)): small or cut-off views of
an object score lower, as with a real detector.
"""

from __future__ import annotations

import hashlib
import time
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import ValidationInfo, field_validator
from scipy import ndimage

from finder import timing
from finder.config import StageOptions, configure
from finder.errors import RequestError, StageError
from finder.language import vocab as V
from finder.language.kinds import KIND_SIMILARITY, kind_of
from finder.language.textsim import LexicalSimilarity, TextSimilarity, get_text_similarity, lexical_similarity
from finder.perceive.instance_runs import InstanceRunCache, InstanceRuns
from finder.registry import register
from finder.scene.model import FrameReadError
from finder.stages import Detector, PhraseQuery
from finder.state import Detection, MaskRLE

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

    def __init__(self, config: AnnotationDetector.Options | None = None, /, **options: Any):
        c = configure(AnnotationDetector.Options, config, options)
        for nm, v in (("miss_rate", c.miss_rate), ("false_positive_rate", c.false_positive_rate)):
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{nm} must be in [0, 1], got {v}")
        if c.label_source not in ("instance", "phrase"):
            raise ValueError("label_source must be 'instance' or 'phrase'")
        sim = c.similarity
        self.sim = sim if isinstance(sim, TextSimilarity) else get_text_similarity(sim)
        self.threshold = self.sim.default_threshold if c.threshold is None else float(c.threshold)
        self.miss_rate = c.miss_rate
        self.false_positive_rate = c.false_positive_rate
        self.score_noise = c.score_noise
        self.mask_dilation = int(c.mask_dilation)
        self.mask_jitter = int(c.mask_jitter)
        self.min_pixels = int(c.min_pixels)
        self.visibility_ref = c.visibility_ref
        self.label_source = c.label_source
        self.seed = c.seed
        self._sim_cache: dict[tuple[str, str], float] = {}
        self._runs = InstanceRunCache()  # scene data, not episode memory: kept across episodes

    def cache_key(self) -> str:
        return (
            f"annotation(sim={self.sim.name},thr={self.threshold:g},miss={self.miss_rate:g},"
            f"fp={self.false_positive_rate:g},noise={self.score_noise:g},dil={self.mask_dilation},"
            f"jit={self.mask_jitter},min={self.min_pixels},vis={self.visibility_ref:g},"
            f"label={self.label_source},seed={self.seed},kinds=2)"
        )

    def label_similarity(self, phrase: str, label: str) -> float:
        key = (phrase, label)
        if key not in self._sim_cache:
            if self.sim.name != "lexical" and V.canonical(phrase) and V.canonical(label):
                # both the lexicon's categories: it knows a mug from a coffee table and a side
                # table from a coffee table, whatever a text model's cosine says; a free word
                # ("platter") keeps the model's reading
                lex = lexical_similarity(phrase, label)
                sim = lex if lex >= LexicalSimilarity.default_threshold else 0.0
            else:
                sim = float(self.sim.similarity(phrase, label))
            if sim < KIND_SIMILARITY and kind_of(label, phrase):  # prompted "chair", an armchair fires too
                sim = KIND_SIMILARITY
            self._sim_cache[key] = sim
        return self._sim_cache[key]

    def _rng(self, scene: Scene, fi: int, phrase: str, iid: int) -> np.random.Generator | None:
        """The seeded generator of one frame x phrase x instance; None when no noise draws from it."""
        if self.miss_rate > 0 or self.mask_jitter or self.score_noise > 0:
            return stable_rng(self.seed, scene.name, fi, phrase, iid)
        return None

    def _frame_runs(self, scene: Scene, fi: int) -> InstanceRuns:
        """The frame's instance image as runs (cached per scene); FrameReadError for a bad frame."""
        runs = self._runs.get(scene, fi)
        if runs is not None:
            return runs
        ids = scene.instance(fi)
        if ids is None:  # has_instances guarantees masks; a frame added later may still lack one
            raise StageError(
                f"frame {fi} of scene {scene.name!r} has no instance mask",
                f"use a model detector instead: {MODEL_DETECTORS}",
            )
        runs = InstanceRuns.of(ids)
        self._runs.put(scene, fi, runs)
        return runs

    def detect(self, scene: Scene, frame_indices: list[int], queries: list[PhraseQuery]) -> list[Detection]:
        if not scene.has_instances:  # a detector that does not fit the scene: bad input (exit 2)
            raise RequestError(
                f"scene {scene.name!r} has no instance masks, which the annotation detector reads",
                f"use a model detector instead: {MODEL_DETECTORS}",
            )
        out: list[Detection] = []
        decode = 0.0
        labels = scene.instance_labels
        for fi in frame_indices:
            t0 = time.perf_counter()
            try:
                runs = self._frame_runs(scene, fi)
            except FrameReadError:
                continue  # the scene records the skipped frame; the loop reports it
            finally:
                decode += time.perf_counter() - t0
            visible = [iid for iid in runs.ids.tolist() if iid in labels]
            for q in queries:
                out += self._detect_one(scene, fi, runs, visible, q)
        timing.add("detect.decode", decode)  # reading instance images into runs (cache misses)
        return out

    def _detect_one(
        self, scene: Scene, fi: int, runs: InstanceRuns, visible: list[int], q: PhraseQuery
    ) -> list[Detection]:
        labels = scene.instance_labels
        found: list[Detection] = []
        matched: set[int] = set()
        for iid in visible:
            sim = self.label_similarity(q.phrase, labels[iid])
            if sim < self.threshold:
                continue
            matched.add(iid)
            rng = self._rng(scene, fi, q.phrase, iid)
            if rng is not None and rng.random() < self.miss_rate:
                continue
            det = self._make(scene, fi, runs, iid, labels[iid], sim, q, rng)
            if det is not None:
                found.append(det)
        if self.false_positive_rate > 0:
            rng = stable_rng(self.seed, scene.name, fi, q.phrase, "fp")
            if rng.random() < self.false_positive_rate:
                conf = set(V.confusable(q.phrase))
                pool = [i for i in visible if i not in matched and V.canonical(labels[i]) in conf]
                if pool:
                    iid = pool[int(rng.integers(len(pool)))]
                    # a confusion is reported with middling confidence, as real detectors do
                    score = float(rng.uniform(0.5, 0.85))
                    det = self._make(scene, fi, runs, iid, labels[iid], score, q, rng)
                    if det is not None:
                        found.append(det)
        return found

    def _make(
        self,
        scene: Scene,
        fi: int,
        runs: InstanceRuns,
        iid: int,
        label: str,
        sim: float,
        q: PhraseQuery,
        rng: np.random.Generator | None,
    ) -> Detection | None:
        jitter = int(rng.integers(-self.mask_jitter, self.mask_jitter + 1)) if self.mask_jitter and rng else 0
        grow = self.mask_dilation + jitter
        h, w = runs.shape
        if grow == 0:  # the instance's own mask: read from the frame's runs
            m = runs.mask(iid)
            px, border, box = m.pixels, m.touches_border, m.box
            rle = MaskRLE(size=(h, w), counts=m.counts) if px >= self.min_pixels else None
        else:
            ids = scene.instance(fi)
            assert ids is not None  # the runs came from it
            mask = ids == iid
            if grow > 0:
                mask = ndimage.binary_dilation(mask, iterations=grow)
            else:
                mask = ndimage.binary_erosion(mask, iterations=-grow)
            px = int(mask.sum())
            border = bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
            box = mask_box(mask) if px else (0, 0, 0, 0)
            rle = MaskRLE.encode(mask) if px >= self.min_pixels else None
        if px < self.min_pixels or px == 0 or rle is None:
            return None
        vis = min(1.0, px / max(1.0, self.visibility_ref * h * w))
        score = sim * (0.5 + 0.5 * vis) * (0.9 if border else 1.0)
        if self.score_noise > 0 and rng is not None:
            score += float(rng.normal(0.0, self.score_noise))
        score = float(np.clip(score, 0.0, 1.0))
        return Detection(
            frame_index=fi,
            target=q.target,
            role=q.role,
            phrase=q.phrase,
            label=label if self.label_source == "instance" else q.phrase,
            score=score,
            box=box,
            mask=rle,
            detector=self.name,
            instance_id=iid,
        )
