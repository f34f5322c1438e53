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

The faults of a real open-vocabulary detector (issue 27; every one off at 0; the table, the
helpers and the ``realistic`` preset with its sources are in ``finder.perceive.faults``):

- ``confusion_rate``: per (frame, instance), the probability that the instance is reported under
  a confusable category (``faults.confusion_table``, from the vocabulary: desk <-> table, cabinet
  <-> bookshelf, sofa <-> chair, trash can <-> basket ...) instead of its own; the reported label
  is what phrases are matched against, so a desk seen as a table answers "table", not "desk";
  seeded per (seed, scene, frame, instance) (the detector's reading of the object in that view);
- ``phrase_recall_spread``: each (category, phrase) pair misses at an extra rate uniform in
  [0, spread] fixed by (seed, category, phrase) (``faults.phrase_miss``): a phrase and its synonym
  miss at different rates; drawn per (seed, scene, frame, phrase, instance);
- ``split_rate``: per (frame, phrase, instance), the probability that the mask is reported as 2-3
  fragments cut along its principal axis (``faults.split_mask``), each a detection of its own;
- ``merge_rate`` within ``merge_distance_px``: per (frame, phrase, pair), the probability that a
  matched instance and a neighbour of the same or a confusable category whose masks lie within
  ``merge_distance_px`` pixels are reported as one mask (their union) with the label and the
  instance id of the larger;
- ``depth_hole_rate``, ``pose_jitter_deg``, ``pose_jitter_m``: faults of the lifting, not of the
  masks: the candidate builder reads them from the detector options (``faults.LiftFaults``) and
  lifts with a share of each mask's pixels without depth and with a jittered pose per frame; the
  scene is not modified;
- mask erosion / dilation at the border: ``mask_dilation`` and ``mask_jitter`` above;
- ``noise``: a named preset of all of these (``realistic``: ``faults.REALISTIC``); an option
  given beside it wins (``+noise=realistic,merge_rate=0``).

Every random draw comes from a generator seeded by (seed, frame, phrase, instance), so a run
repeats exactly whatever order frames and phrases are asked in.

Each frame's instance image is read once into runs of equal id (``finder.perceive.instance_runs``,
kept per scene across episodes, bounded in bytes); masks, boxes and RLE counts come from the
runs. The reading is timed as ``detect.decode``. The faults that reshape masks (split, merge,
erosion / dilation) read the image rebuilt from the runs (``InstanceRuns.image``, the smallest
dtype), not the scene's image cache again, and grow or shrink a mask, or look for a neighbour to
merge with, in the window of its box only (``grow_mask``): the same masks as full-size morphology.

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
from finder.perceive.faults import NOISE_PRESETS, Faults, confusion_table, preset_options, split_mask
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


def grow_mask(mask: np.ndarray, grow: int, box: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """``ndimage.binary_dilation`` (``grow`` > 0) or ``binary_erosion`` (< 0) of a bool mask with
    ``abs(grow)`` iterations, computed on the mask's box (``box``, else found) padded by
    ``abs(grow) + 1`` pixels only: outside that window both are False, so the result equals the
    full-size one (scipy's border is False too) at a fraction of the cost for a small mask."""
    if grow == 0:
        return mask
    if box is None:
        if not mask.any():
            return np.zeros_like(mask, dtype=bool)
        box = mask_box(mask)
    h, w = mask.shape
    pad = abs(grow) + 1
    x0, y0, x1, y1 = max(0, box[0] - pad), max(0, box[1] - pad), min(w, box[2] + pad), min(h, box[3] + pad)
    sub = mask[y0:y1, x0:x1]
    out = np.zeros(mask.shape, dtype=bool)
    if grow > 0:
        out[y0:y1, x0:x1] = ndimage.binary_dilation(sub, iterations=grow)
    else:
        out[y0:y1, x0:x1] = ndimage.binary_erosion(sub, iterations=-grow)
    return out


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
        confusion_rate: float = 0.0
        phrase_recall_spread: float = 0.0
        split_rate: float = 0.0
        merge_rate: float = 0.0
        merge_distance_px: int = 6
        depth_hole_rate: float = 0.0
        pose_jitter_deg: float = 0.0
        pose_jitter_m: float = 0.0
        noise: str = ""

        @field_validator("noise")
        @classmethod
        def _preset(cls, v: str) -> str:
            if v and v not in NOISE_PRESETS:
                raise ValueError(f"noise preset {v!r} is not one of: {', '.join(NOISE_PRESETS)}")
            return v

        @field_validator(
            "miss_rate",
            "false_positive_rate",
            "confusion_rate",
            "phrase_recall_spread",
            "split_rate",
            "merge_rate",
            "depth_hole_rate",
        )
        @classmethod
        def _rate(cls, v: float, info: ValidationInfo) -> float:
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{info.field_name} must be in [0, 1], got {v:g}")
            return v

    def __init__(self, config: AnnotationDetector.Options | None = None, /, **options: Any):
        c = configure(AnnotationDetector.Options, config, options)
        if c.noise:  # a preset fills the options not given beside it
            c = configure(AnnotationDetector.Options, None, {**preset_options(c.noise), **c.options()})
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
        self.faults = Faults.of(c)
        self._sim_cache: dict[tuple[str, str], float] = {}
        self._runs = InstanceRunCache()  # scene data, not episode memory: kept across episodes
        self._image: tuple[tuple[int, int, int], np.ndarray] | None = None  # the last frame's ids (``_ids``)

    def cache_key(self) -> str:
        return (
            f"annotation(sim={self.sim.name},thr={self.threshold:g},miss={self.miss_rate:g},"
            f"fp={self.false_positive_rate:g},noise={self.score_noise:g},dil={self.mask_dilation},"
            f"jit={self.mask_jitter},min={self.min_pixels},vis={self.visibility_ref:g},"
            f"label={self.label_source},seed={self.seed},kinds=3{self.faults.key()})"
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

    def _ids(self, scene: Scene, fi: int, runs: InstanceRuns) -> np.ndarray:
        """Frame ``fi``'s instance image rebuilt from its runs (``InstanceRuns.image``), kept for
        the last frame asked: the faults that reshape masks read it for every phrase of a frame,
        and the scene's image cache is not asked again (no decoding, nothing pushed out)."""
        key = (id(getattr(scene, "origin", scene)), fi, id(runs))
        memo = self._image
        if memo is None or memo[0] != key:
            memo = self._image = (key, runs.image())
        return memo[1]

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
        f = self.faults
        shown = {iid: f.reported_label(scene.name, fi, iid, labels[iid]) for iid in visible}
        merges = self._merges(scene, fi, runs, visible, shown, q) if f.merge_rate > 0 else {}
        consumed: set[int] = set()
        for iid in visible:
            label = shown[iid]
            sim = self.label_similarity(q.phrase, label)
            if sim < self.threshold:
                continue
            matched.add(iid)
            rng = self._rng(scene, fi, q.phrase, iid)
            if rng is not None and rng.random() < self.miss_rate:
                continue
            if iid in consumed or f.phrase_missed(scene.name, fi, q.phrase, iid, label):
                continue
            if iid in merges:  # one mask over both, the label and id of the larger
                nb = merges[iid]
                consumed |= {iid, nb}
                ids = self._ids(scene, fi, runs)
                big = iid if runs.mask_pixels(iid) >= runs.mask_pixels(nb) else nb
                det = self._make(scene, fi, runs, big, shown[big], sim, q, rng, mask=(ids == iid) | (ids == nb))
                found += [det] if det is not None else []
                continue
            found += self._emit(scene, fi, runs, iid, label, sim, q, rng)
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

    def _emit(
        self,
        scene: Scene,
        fi: int,
        runs: InstanceRuns,
        iid: int,
        label: str,
        sim: float,
        q: PhraseQuery,
        rng: np.random.Generator | None,
    ) -> list[Detection]:
        """The detection of one matched instance, or its 2-3 fragments under ``split_rate``."""
        f = self.faults
        if not f.drawn(f.split_rate, scene.name, fi, q.phrase, iid, "split"):
            det = self._make(scene, fi, runs, iid, label, sim, q, rng)
            return [det] if det is not None else []
        ids = self._ids(scene, fi, runs)
        parts = split_mask(ids == iid, stable_rng(self.seed, scene.name, fi, q.phrase, iid, "split-parts"))
        dets = [self._make(scene, fi, runs, iid, label, sim, q, rng, mask=m) for m in parts]
        return [d for d in dets if d is not None]

    def _merges(
        self, scene: Scene, fi: int, runs: InstanceRuns, visible: list[int], shown: dict[int, str], q: PhraseQuery
    ) -> dict[int, int]:
        """Matched instance -> the neighbour its mask is merged with under ``merge_rate``: a visible
        instance of the same or a confusable category whose mask lies within ``merge_distance_px``
        pixels; one draw per (frame, phrase, pair), each instance in one pair at most."""
        f = self.faults
        ids = self._ids(scene, fi, runs)
        labels = scene.instance_labels
        out: dict[int, int] = {}
        for iid in visible:
            if iid in out or self.label_similarity(q.phrase, shown[iid]) < self.threshold:
                continue
            own = V.canonical(labels[iid]) or labels[iid]
            d = max(1, f.merge_distance_px)
            x0, y0, x1, y1 = runs.box(iid)  # the dilation reaches d pixels past the box: that window only
            sub = ids[max(0, y0 - d - 1) : y1 + d + 1, max(0, x0 - d - 1) : x1 + d + 1]
            near = ndimage.binary_dilation(sub == iid, iterations=d)
            for nb in sorted(set(np.unique(sub[near]).tolist()) - {iid}):
                if nb in out or nb not in labels:
                    continue
                other = V.canonical(labels[nb]) or labels[nb]
                if other != own and other not in confusion_table(own):
                    continue
                if f.drawn(f.merge_rate, scene.name, fi, q.phrase, min(iid, nb), max(iid, nb), "merge"):
                    out[iid], out[nb] = nb, iid
                    break
        return out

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
        mask: np.ndarray | None = None,
    ) -> Detection | None:
        """The detection of instance ``iid`` (its own mask, or ``mask``: a fragment, a merge)."""
        jitter = int(rng.integers(-self.mask_jitter, self.mask_jitter + 1)) if self.mask_jitter and rng else 0
        grow = self.mask_dilation + jitter
        h, w = runs.shape
        if grow == 0 and mask is None:  # the instance's own mask: read from the frame's runs
            m = runs.mask(iid)
            px, border, box = m.pixels, m.touches_border, m.box
            rle = MaskRLE(size=(h, w), counts=m.counts) if px >= self.min_pixels else None
        else:
            own = mask is None
            mask = self._ids(scene, fi, runs) == iid if mask is None else mask
            mask = grow_mask(mask, grow, runs.box(iid) if own else None)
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
