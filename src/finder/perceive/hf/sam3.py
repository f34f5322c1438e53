"""SAM3 (Segment Anything with Concepts) as a Finder detector: text prompt -> instance masks.

Per batch of frames the work splits the way ``Sam3Model`` allows:

- text: every phrase is encoded once (``get_text_features``) and kept for the life of
  the detector, so later loops pay nothing for phrases they repeat;
- vision: ``get_vision_features`` runs once per frame (batched over ``batch_size``
  frames); the heavy ViT never sees a frame twice, whatever the number of phrases;
- prompts: for each frame the DETR encoder/decoder and mask head run on all its
  phrases at once (chunks of ``phrase_batch_size``), passing the frame's precomputed
  ``vision_embeds`` expanded (a view, not a copy) along the phrase axis.

Scores are ``sigmoid(pred_logits) * sigmoid(presence_logits)`` and masks
``sigmoid(pred_masks) > mask_threshold`` upsampled to the colour frame, exactly as
``Sam3Processor.post_process_instance_segmentation``. Image preprocessing is done by
``imageprep`` (the transformers image processor needs torchvision).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from finder.perceive.hf.base import HFDetector, Hit, positive_int, timed_part
from finder.perceive.hf.imageprep import SquareImagePrep
from finder.perceive.hf.loading import load_auto, load_pretrained
from finder.registry import register

SAM3_MEAN = SAM3_STD = (0.5, 0.5, 0.5)  # Sam3ImageProcessor's defaults (IMAGENET_STANDARD_*)


@register("detector", "sam3")
class Sam3Detector(HFDetector):
    """SAM3 text-prompted instance segmentation (weights: facebook/sam3, gated)."""

    what = "SAM3"
    default_model_id = "facebook/sam3"
    gated = True
    model_types = ("sam3", "sam3_video")
    default_score_threshold = 0.3

    class Options(HFDetector.Options):
        phrase_batch_size: int = Field(16, ge=1)

    def __init__(self, config: Sam3Detector.Options | None = None, /, **options: Any):
        c = self.configured(Sam3Detector.Options, config, options)
        super().__init__(c)
        self.phrase_batch_size = positive_int("phrase_batch_size", c.phrase_batch_size)
        self._text: dict[str, tuple[Any, Any]] = {}  # phrase -> (pooled text features (L, C), mask (L,))

    def _load(self) -> None:
        self.model = load_pretrained("Sam3Model", self.weights, self.device, self.dtype)
        self.tokenizer = load_auto("AutoTokenizer", self.weights)
        self.prep = SquareImagePrep(self.weights, default_size=1008, default_mean=SAM3_MEAN, default_std=SAM3_STD)
        self.text_len = int(getattr(self.model.config.text_config, "max_position_embeddings", 32))

    def _text_features(self, phrases: list[str]):
        """(P, L, C) text features and (P, L) attention mask, encoding only unseen phrases."""
        import torch

        new = [p for p in phrases if p not in self._text]
        if new:
            with timed_part("pre", self.device):
                tok = self.tokenizer(
                    new, padding="max_length", max_length=self.text_len, truncation=True, return_tensors="pt"
                )
                ids, am = tok["input_ids"].to(self.device), tok["attention_mask"].to(self.device)
            with timed_part("forward", self.device):
                feats = self.model.get_text_features(input_ids=ids, attention_mask=am).pooler_output
            for i, p in enumerate(new):
                self._text[p] = (feats[i], am[i])
        return (torch.stack([self._text[p][0] for p in phrases]), torch.stack([self._text[p][1] for p in phrases]))

    def _infer(self, images: list[np.ndarray], phrases: list[str]) -> list[dict[str, list[Hit]]]:
        import torch

        with torch.inference_mode():
            with timed_part("pre", self.device):
                px = self.prep(images, self.device, self.dtype)
            with timed_part("forward", self.device):
                vision = self.model.get_vision_features(pixel_values=px)
            text, text_mask = self._text_features(phrases)
            out = []
            for b, img in enumerate(images):
                per: dict[str, list[Hit]] = {}
                for s in range(0, len(phrases), self.phrase_batch_size):
                    chunk = phrases[s : s + self.phrase_batch_size]
                    with timed_part("forward", self.device):
                        res = self._forward(vision, b, text[s : s + len(chunk)], text_mask[s : s + len(chunk)])
                    with timed_part("post", self.device):  # scores, mask upsampling to the frame
                        for j, p in enumerate(chunk):
                            per[p] = self._hits(res, j, img.shape[:2])
                out.append(per)
        return out

    def _forward(self, vision: Any, b: int, text: Any, text_mask: Any) -> Any:
        from transformers.modeling_outputs import BaseModelOutputWithPooling

        n = text.shape[0]
        cls = type(vision)

        def rep(x):
            return x[b : b + 1].expand(n, *x.shape[1:])

        frame = cls(
            last_hidden_state=rep(vision.last_hidden_state),
            fpn_hidden_states=tuple(rep(x) for x in vision.fpn_hidden_states),
            fpn_position_encoding=tuple(rep(x) for x in vision.fpn_position_encoding),
        )
        return self.model(
            vision_embeds=frame, text_embeds=BaseModelOutputWithPooling(pooler_output=text), attention_mask=text_mask
        )

    def _hits(self, res: Any, j: int, hw: tuple[int, int]) -> list[Hit]:
        """Hits of phrase ``j``: only the best few above threshold get their masks upsampled."""
        import torch
        import torch.nn.functional as F

        h, w = hw
        scores = res.pred_logits[j].float().sigmoid()
        if getattr(res, "presence_logits", None) is not None:
            scores = scores * res.presence_logits[j].float().sigmoid()
        keep = torch.nonzero(scores >= self.score_threshold).flatten()
        keep = keep[torch.argsort(scores[keep], descending=True)][: 3 * self.max_detections]
        if keep.numel() == 0:
            return []
        boxes = res.pred_boxes[j, keep].float() * torch.tensor([w, h, w, h], device=scores.device)
        prob = res.pred_masks[j, keep].float().sigmoid()[None]  # sigmoid, resize, threshold: as the processor
        masks = F.interpolate(prob, size=(h, w), mode="bilinear", align_corners=False)[0] > self.mask_threshold
        return [
            Hit(score=float(s), box=bx.cpu().numpy(), mask=m.cpu().numpy())
            for s, bx, m in zip(scores[keep].tolist(), boxes, masks, strict=True)
        ]
