"""Box-prompted segmenters (SAM, SAM2 via transformers) that turn detector boxes into masks.

A segmenter embeds each frame once and decodes every box of that frame (all phrases
together) against that embedding, one mask per box (``multimask_output=False``), mask
logits binarised at 0 as in SAM itself. The detector's phrase score is kept as the
detection score: SAM's IoU estimate says how clean a mask is, not whether the
phrase matches.

``BoxDetector`` (the base of OWLv2 and Grounding DINO) falls back to the depth-band mask
of ``box_to_mask`` for a box whose segmenter mask comes out empty, so a segmenter
failure on one box never loses the detection.

Timing: a segmenter runs inside the detector's ``detect.post`` (mask making) and marks its
own ``detect.pre`` (image processing), ``detect.forward`` (image encoder, mask decoder) and
``detect.post`` (mask resampling), which pause the enclosing part (``finder.timing``).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.errors import ConfigError
from finder.perceive.hf.base import HFDetector, Hit, timed_part
from finder.perceive.hf.box_to_mask import DepthBoxMasker
from finder.perceive.hf.imageprep import SquareImagePrep
from finder.perceive.hf.loading import check_model_type, load_auto, load_pretrained, resolve_weights
from finder.timing import section

if TYPE_CHECKING:
    from finder.scene import Scene

SEGMENTERS = {  # option value -> (what, default HF id, config model types)
    "sam": ("SAM", "facebook/sam-vit-base", ("sam",)),
    "sam2": ("SAM2", "facebook/sam2.1-hiera-tiny", ("sam2",)),
}
BOX_CHUNK = 64  # boxes decoded per forward: bounds memory on frames with many detections


class BoxSegmenter:
    """Common part of the SAM / SAM2 segmenters: weights, lazy load, per-frame decoding."""

    def __init__(self, kind: str, path: str | Path | None, model_id: str | None):
        self.kind = kind
        what, default_id, types = SEGMENTERS[kind]
        self.weights, self.ref = resolve_weights(f"{what} segmenter", path, model_id, default_id)
        check_model_type(self.weights, f"{what} segmenter", types)
        self.model: Any = None

    def key(self) -> str:
        return f"{self.kind}({self.ref})"

    def masks(
        self,
        scene: Scene,
        frame_index: int,
        image: np.ndarray,
        boxes: list[tuple[int, int, int, int]],
        device: str,
        dtype: Any,
    ) -> list[np.ndarray]:
        import torch

        if not boxes:
            return []
        if self.model is None:
            with section("detect.load"):
                self._load(device, dtype)
        out: list[np.ndarray] = []
        with torch.inference_mode():
            emb = self._embed(image)
            for s in range(0, len(boxes), BOX_CHUNK):
                out += self._decode(emb, image.shape[:2], boxes[s : s + BOX_CHUNK])
        return out

    def _load(self, device: str, dtype: Any) -> None:
        raise NotImplementedError

    def _embed(self, image: np.ndarray) -> Any:
        raise NotImplementedError

    def _decode(self, emb: Any, hw: tuple[int, int], boxes: list[tuple[int, int, int, int]]) -> list[np.ndarray]:
        raise NotImplementedError


class SamSegmenter(BoxSegmenter):
    """SAM (``SamModel`` + ``SamProcessor``; the processor's PIL backend needs no torchvision)."""

    def _load(self, device: str, dtype: Any) -> None:
        self.model = load_pretrained("SamModel", self.weights, device, dtype)
        self.processor = load_auto("AutoProcessor", self.weights)
        self.device, self.dtype = device, dtype

    def _embed(self, image: np.ndarray) -> Any:
        with timed_part("pre", self.device):
            inp = self.processor(images=[image], return_tensors="pt")
            px = inp["pixel_values"].to(self.device, self.dtype)
        with timed_part("forward", self.device):
            emb = self.model.get_image_embeddings(px)
        return emb, inp["original_sizes"], inp["reshaped_input_sizes"]

    def _decode(self, emb: Any, hw: tuple[int, int], boxes: list[tuple[int, int, int, int]]) -> list[np.ndarray]:
        import torch

        image_emb, orig, reshaped = emb
        # as SamProcessor does: boxes go from original to resized-input (longest side) coordinates
        sy, sx = float(reshaped[0][0]) / hw[0], float(reshaped[0][1]) / hw[1]
        with timed_part("forward", self.device):
            b = torch.tensor(boxes, dtype=torch.float32, device=self.device)[None] * torch.tensor(
                [sx, sy, sx, sy], device=self.device
            )
            res = self.model(image_embeddings=image_emb, input_boxes=b.to(self.dtype), multimask_output=False)
        with timed_part("post", self.device):
            masks = self.processor.post_process_masks(res.pred_masks.float().cpu(), orig, reshaped, binarize=True)[0]
            return [m[0].numpy().astype(bool) for m in masks]


class Sam2Segmenter(BoxSegmenter):
    """SAM2 (``Sam2Model``); its image processor needs torchvision, so ``imageprep`` replaces it."""

    def _load(self, device: str, dtype: Any) -> None:
        self.model = load_pretrained("Sam2Model", self.weights, device, dtype)
        self.prep = SquareImagePrep(self.weights, default_size=1024)
        self.device, self.dtype = device, dtype

    def _embed(self, image: np.ndarray) -> Any:
        with timed_part("pre", self.device):
            px = self.prep([image], self.device, self.dtype)
        with timed_part("forward", self.device):
            return self.model.get_image_embeddings(px)

    def _decode(self, emb: Any, hw: tuple[int, int], boxes: list[tuple[int, int, int, int]]) -> list[np.ndarray]:
        import torch
        import torch.nn.functional as F

        h, w = hw
        sx, sy = self.prep.width / w, self.prep.height / h
        with timed_part("forward", self.device):
            b = torch.tensor(boxes, dtype=torch.float32, device=self.device)[None] * torch.tensor(
                [sx, sy, sx, sy], device=self.device
            )
            res = self.model(image_embeddings=emb, input_boxes=b.to(self.dtype), multimask_output=False)
        with timed_part("post", self.device):
            low = res.pred_masks[0, :, 0].float()  # (N, h', w') logits over the square input
            up = F.interpolate(low[None], size=(h, w), mode="bilinear", align_corners=False)[0]
            return [m.cpu().numpy() for m in (up > 0)]


def box_corners(boxes: Any) -> np.ndarray:
    """(..., 4) normalised cxcywh boxes (a torch tensor) as x0, y0, x1, y1 corners (numpy)."""
    import torch

    cx, cy, bw, bh = boxes.float().cpu().unbind(-1)
    return torch.stack([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2], dim=-1).numpy()


def phrase_hits(
    scores: np.ndarray, corners: np.ndarray, scale: Any, threshold: float, limit: int | None = None
) -> list[Hit]:
    """Hits of one phrase in one image: the boxes scoring at least ``threshold`` (the best
    ``limit`` of them, best first, when a limit is given), corners scaled to pixels."""
    idx = np.flatnonzero(scores >= threshold)
    if limit is not None:
        idx = idx[np.argsort(-scores[idx], kind="stable")][:limit]
    return [Hit(score=float(scores[k]), box=corners[k] * scale) for k in idx]


class BoxDetector(HFDetector):
    """A phrase-conditioned *box* detector; masks come from a segmenter or from depth.

    Extra options: ``segmenter`` ("sam", "sam2" or None for the depth-band mask),
    ``segmenter_path`` / ``segmenter_id`` (its weights, found like ``model_path`` /
    ``model_id``), ``depth_band`` and ``depth_band_rel`` (see ``box_to_mask``).

    Subclasses name their transformers class in ``model_class``; ``_load`` builds it with
    its ``AutoProcessor``.
    """

    model_class = ""  # transformers class of the detector, e.g. "Owlv2ForObjectDetection"

    class Options(HFDetector.Options):
        segmenter: str | None = None
        segmenter_path: str | Path | None = None
        segmenter_id: str | None = None
        depth_band: float = 0.1
        depth_band_rel: float = 0.5

    def __init__(self, config: BoxDetector.Options | None = None, /, **options: Any):
        c = self.configured(BoxDetector.Options, config, options)
        super().__init__(c)
        self.depth_masker = DepthBoxMasker(depth_band=c.depth_band, depth_band_rel=c.depth_band_rel)
        seg = None if c.segmenter in (None, "", "none", "depth") else str(c.segmenter)
        if seg is not None and seg not in SEGMENTERS:
            raise ConfigError(f"unknown segmenter {c.segmenter!r}", "use 'sam', 'sam2' or None (depth-band masks)")
        if seg is None and (c.segmenter_path or c.segmenter_id):
            raise ConfigError("segmenter_path/segmenter_id given without segmenter", "add segmenter='sam' or 'sam2'")
        self.segmenter: BoxSegmenter | None = None
        if seg is not None:
            cls = SamSegmenter if seg == "sam" else Sam2Segmenter
            self.segmenter = cls(seg, c.segmenter_path, c.segmenter_id)

    def _load(self) -> None:
        self.model = load_pretrained(self.model_class, self.weights, self.device, self.dtype)
        self.processor = load_auto("AutoProcessor", self.weights)

    def _extra_key(self) -> str:
        seg = self.segmenter.key() if self.segmenter else "none"
        return f"|seg={seg}|{self.depth_masker.key()}"

    def _masks_for_boxes(
        self, scene: Scene, frame_index: int, image: np.ndarray, boxes: list[tuple[int, int, int, int]]
    ) -> list[np.ndarray]:
        if self.segmenter is None:
            return self.depth_masker.masks(scene, frame_index, image, boxes)
        masks = self.segmenter.masks(scene, frame_index, image, boxes, self.device, self.dtype)
        empty = [i for i, m in enumerate(masks) if not m.any()]
        if empty:
            fallback = self.depth_masker.masks(scene, frame_index, image, [boxes[i] for i in empty])
            for i, m in zip(empty, fallback, strict=True):
                masks[i] = m
        return masks
