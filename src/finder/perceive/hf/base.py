"""Shared machinery of the Hugging Face detector backends.

A backend implements ``_load`` (build model and processor from ``self.weights``) and
``_infer`` (raw per-phrase hits for a batch of frames). This base class does the
rest, identically for every backend:

- options: weights (``model_path`` / ``model_id``), ``device``, ``dtype``,
  ``batch_size`` (frames per forward), ``score_threshold``, ``mask_threshold``,
  ``nms_iou``, ``max_detections_per_phrase``; unknown options are a ConfigError;
- lazy loading: weights are *located* in ``__init__`` (so a missing download fails
  at configuration time), but loaded only on the first ``detect``;
- post-processing: score threshold, per-phrase NMS, top-k, boxes clipped to
  integer pixels, masks (from the model, or from boxes via ``_masks_for_boxes``),
  empty masks dropped, ``Detection`` objects with target/role/phrase attached;
- a detection cache keyed by (scene, frame, phrase): the model settings are fixed
  per instance (and named by ``cache_key()``), so a second loop over the same
  frames and phrases runs no model at all. It is an LRU bounded by ``cache_size``
  (frame, phrase) entries; masks are stored run-length encoded;
- timing (``finder.timing``): the detect stage's parts ``detect.load`` (weights, once),
  ``detect.pre`` (frame reading, resizing, processors, tokenisation), ``detect.forward``
  (the networks, the device synchronised before the clock stops) and ``detect.post``
  (thresholds, NMS, mask decoding and resampling to the frame, RLE). Backends mark their
  own pre/forward/post with ``timed_part``; the base marks frame reading and ``_finalise``.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field

from finder.config import StageConfigT, StageOptions, configure
from finder.errors import ConfigError, StageError
from finder.perceive.hf.box_to_mask import clip_box, nms
from finder.perceive.hf.loading import check_model_type, require_hf, resolve_weights
from finder.scene.model import FrameReadError
from finder.stages import Detector, PhraseQuery
from finder.state import Detection, MaskRLE
from finder.timing import collecting, section

if TYPE_CHECKING:
    from finder.scene import Scene


@dataclass
class Hit:
    """One raw model proposal for one phrase in one frame (colour-image pixels)."""

    score: float
    box: Any  # (4,) float x0, y0, x1, y1
    mask: np.ndarray | None = None  # (H, W) bool, or None for box-only detectors


@dataclass(frozen=True)
class CachedHit:
    score: float
    box: tuple[int, int, int, int]
    mask: MaskRLE


@contextmanager
def timed_part(part: str, device: str) -> Iterator[None]:
    """``section("detect.<part>")`` that waits for the device's queued work before its clock stops.

    CUDA (and MPS) kernels run asynchronously: without the sync a forward pass's time would land
    in whatever next waits on the GPU (usually the ``.cpu()`` of post-processing). The sync is paid
    only while a collector is active."""
    with section(f"detect.{part}"):
        yield
        if collecting():
            if device.startswith("cuda"):
                import torch

                torch.cuda.synchronize(device)
            elif device.startswith("mps"):
                import torch

                torch.mps.synchronize()


def unit(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number in [0, 1], got {value!r}", f"pass {name}=0.3, say") from None
    if not 0.0 <= v <= 1.0:
        raise ConfigError(f"{name} must be in [0, 1], got {value!r}", f"pass {name}=0.3, say")
    return v


def positive_int(name: str, value: Any) -> int:
    try:
        v = int(value)
        ok = not isinstance(value, bool) and float(value) == v and v >= 1
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ConfigError(f"{name} must be a positive integer, got {value!r}", f"pass {name}=1 or more")
    return v


class HFDetector(Detector):
    """Base of the transformers-backed detectors (see module docstring)."""

    name = "hf"
    what = "model"  # human name used in messages
    default_model_id = ""
    gated = False
    model_types: tuple[str, ...] = ()
    default_score_threshold = 0.3

    class Options(StageOptions):
        model_path: str | Path | None = None
        model_id: str | None = None
        device: str = "auto"
        dtype: str = "auto"
        batch_size: int = Field(1, ge=1)
        score_threshold: float | None = Field(None, ge=0.0, le=1.0)  # None: the detector's default
        mask_threshold: float = Field(0.5, ge=0.0, le=1.0)
        nms_iou: float = Field(0.5, ge=0.0, le=1.0)
        max_detections_per_phrase: int = Field(10, ge=1)
        cache_size: int = Field(100_000, ge=1)

    def __init__(self, config: HFDetector.Options | None = None, /, **options: Any):
        c = self.configured(HFDetector.Options, config, options)
        require_hf()
        self.weights, self.model_ref = resolve_weights(
            self.what, c.model_path, c.model_id, self.default_model_id, self.gated
        )
        self.model_type = check_model_type(self.weights, self.what, self.model_types)
        self.device_choice, self.dtype_choice = str(c.device), str(c.dtype)
        self.batch_size = positive_int("batch_size", c.batch_size)
        self.score_threshold = unit(
            "score_threshold", self.default_score_threshold if c.score_threshold is None else c.score_threshold
        )
        self.mask_threshold = unit("mask_threshold", c.mask_threshold)
        self.nms_iou = unit("nms_iou", c.nms_iou)
        self.max_detections = positive_int("max_detections_per_phrase", c.max_detections_per_phrase)
        self.cache_size = positive_int("cache_size", c.cache_size)
        self._cache: OrderedDict[tuple[str, int, str], list[CachedHit]] = OrderedDict()
        self._loaded = False
        self.device = "cpu"
        self.dtype: Any = None
        self.stats = {"frames_inferred": 0, "forward_batches": 0, "cache_hits": 0, "cache_misses": 0}

    @classmethod
    def option_names(cls) -> list[str]:
        return sorted(cls.Options.model_fields)

    def configured(
        self, model: type[StageConfigT], config: StageOptions | None, options: dict[str, Any]
    ) -> StageConfigT:
        """``configure`` with an option ``model`` lacks reported as a ConfigError naming the known ones."""
        unknown = [k for k in options if k not in model.model_fields]
        if unknown:
            raise ConfigError(
                f"unknown option(s) for detector {self.name!r}: {', '.join(sorted(unknown))}",
                f"known options: {', '.join(self.option_names())}",
            )
        return configure(model, config, options)

    # ------------------------------------------------------------ backend hooks
    def _load(self) -> None:
        """Build model(s) and processor(s) from ``self.weights`` on ``self.device``/``self.dtype``."""
        raise NotImplementedError

    def _infer(self, images: list[np.ndarray], phrases: list[str]) -> list[dict[str, list[Hit]]]:
        """Per image, per phrase: raw hits (any score; the base class thresholds them)."""
        raise NotImplementedError

    def _masks_for_boxes(
        self, scene: Scene, frame_index: int, image: np.ndarray, boxes: list[tuple[int, int, int, int]]
    ) -> list[np.ndarray]:
        raise StageError(
            f"{self.name}: the model returned boxes without masks and no box->mask method is set",
            "a backend that returns only boxes must implement _masks_for_boxes (as owlv2 and grounding_dino do)",
        )

    def _extra_key(self) -> str:
        return ""

    # ------------------------------------------------------------ public
    def cache_key(self) -> str:
        return (
            f"{self.name}|{self.model_ref}|dtype={self.dtype_choice}|score>={self.score_threshold}"
            f"|mask>{self.mask_threshold}|nms={self.nms_iou}|top={self.max_detections}{self._extra_key()}"
        )

    def load(self) -> None:
        """Load the weights now (``detect`` does it on first use)."""
        if self._loaded:
            return
        from finder.perceive.hf.device import resolve_device, resolve_dtype

        with section("detect.load"):
            self.device = resolve_device(self.device_choice)
            self.dtype = resolve_dtype(self.dtype_choice, self.device)
            self._load()
        self._loaded = True

    def clear_cache(self) -> None:
        self._cache.clear()

    def detect(self, scene: Scene, frame_indices: list[int], queries: list[PhraseQuery]) -> list[Detection]:
        frames = list(dict.fromkeys(int(f) for f in frame_indices))
        phrases = list(dict.fromkeys(q.phrase for q in queries))
        if not frames or not phrases:
            return []
        skey = f"{scene.name}@{scene.root}"
        results: dict[tuple[str, int, str], list[CachedHit]] = {}
        need: dict[int, list[str]] = {}
        for f in frames:
            for p in phrases:
                hit = self._cache.get((skey, f, p))
                if hit is None:
                    need.setdefault(f, []).append(p)
                else:
                    self._cache.move_to_end((skey, f, p))
                    results[(skey, f, p)] = hit
        self.stats["cache_hits"] += len(results)
        self.stats["cache_misses"] += sum(len(v) for v in need.values())
        if need:
            self.load()
            todo = list(need)
            for start in range(0, len(todo), self.batch_size):
                chunk, images = [], []
                with section("detect.pre"):
                    for f in todo[start : start + self.batch_size]:
                        try:
                            images.append(np.asarray(scene.color(f)))
                            chunk.append(f)
                        except FrameReadError:  # the scene records the skipped frame; the loop reports it
                            continue
                if not chunk:
                    continue
                batch_phrases = list(dict.fromkeys(p for f in chunk for p in need[f]))
                try:
                    raw = self._infer(images, batch_phrases)
                except RuntimeError as e:  # CUDA out of memory, a dtype the device lacks, ...
                    raise StageError(
                        f"{self.name} failed on frames {chunk}: {e}",
                        "lower batch_size, or use dtype='float16'/'bfloat16' on a GPU",
                    ) from e
                self.stats["frames_inferred"] += len(chunk)
                self.stats["forward_batches"] += 1
                for f, img, per_phrase in zip(chunk, images, raw, strict=True):
                    with section("detect.post"):  # a segmenter's own pre/forward inside pause it
                        final = self._finalise(scene, f, img, per_phrase)
                    for p in batch_phrases:
                        results[(skey, f, p)] = final.get(p, [])
                        self._put((skey, f, p), results[(skey, f, p)])
        out: list[Detection] = []
        for f in frames:
            for q in queries:
                for h in results.get((skey, f, q.phrase), []):
                    out.append(
                        Detection(
                            frame_index=f,
                            target=q.target,
                            role=q.role,
                            phrase=q.phrase,
                            label=q.target or q.phrase,
                            score=h.score,
                            box=h.box,
                            mask=h.mask,
                            detector=self.name,
                        )
                    )
        return out

    # ------------------------------------------------------------ internals
    def _put(self, key: tuple[str, int, str], value: list[CachedHit]) -> None:
        self._cache[key] = value
        self._cache.move_to_end(key)
        while len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)

    def _finalise(
        self, scene: Scene, frame_index: int, image: np.ndarray, per_phrase: dict[str, list[Hit]]
    ) -> dict[str, list[CachedHit]]:
        """Threshold, NMS and top-k per phrase; masks for the survivors; RLE."""
        h, w = image.shape[:2]
        kept: list[tuple[str, float, tuple[int, int, int, int], np.ndarray | None]] = []
        for phrase, hits in per_phrase.items():
            cands = []
            for hit in hits:
                s = float(hit.score)
                box = clip_box(hit.box, w, h) if np.isfinite(s) and s >= self.score_threshold else None
                if box is not None:
                    cands.append((min(max(s, 0.0), 1.0), box, hit.mask))
            if not cands:
                continue
            order = nms(
                np.array([c[1] for c in cands], dtype=np.float64), np.array([c[0] for c in cands]), self.nms_iou
            )[: self.max_detections]
            kept += [(phrase, *cands[i]) for i in order]
        missing = [i for i, k in enumerate(kept) if k[3] is None]
        if missing:
            made = self._masks_for_boxes(scene, frame_index, image, [kept[i][2] for i in missing])
            for i, m in zip(missing, made, strict=True):
                kept[i] = (*kept[i][:3], m)
        out: dict[str, list[CachedHit]] = {}
        for phrase, score, box, mask in kept:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != (h, w):
                raise StageError(
                    f"{self.name}: mask of shape {mask.shape} for a {h}x{w} frame {frame_index}",
                    "the model's post-processing must return masks at the frame's size; check the model folder",
                )
            if mask.any():
                out.setdefault(phrase, []).append(CachedHit(score=score, box=box, mask=MaskRLE.encode(mask)))
        return out
