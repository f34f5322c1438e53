"""OWLv2 as a Finder detector: phrase-conditioned boxes, masks via SAM/SAM2 or depth.

``Owlv2ForObjectDetection.forward`` re-encodes every text query for every image. Finder
runs its parts instead (the decomposition the transformers docs show for image-guided
detection): each phrase is encoded once per detector lifetime (``get_text_features``,
L2-normalised as ``Owlv2Model`` does), each frame once per batch (``image_embedder``),
and ``class_predictor`` / ``box_predictor`` score every patch box against every
phrase. ``tests/perceive/test_detectors_hf.py`` checks this equals the full forward.

A box's score for a phrase is ``sigmoid(logit)`` (one score per (box, phrase), not the
arg-max class of ``post_process_grounded_object_detection``, because Finder's phrases
are alternatives for a target rather than competing classes). OWLv2 pads each image
to a square before resizing, so its normalised boxes scale by ``max(H, W)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from finder.perceive.hf.base import Hit, timed_part
from finder.perceive.hf.segmenters import BoxDetector, box_corners, phrase_hits
from finder.registry import register


@register("detector", "owlv2")
class Owlv2Detector(BoxDetector):
    """OWLv2 open-vocabulary boxes (weights: google/owlv2-base-patch16-ensemble)."""

    what = "OWLv2"
    default_model_id = "google/owlv2-base-patch16-ensemble"
    model_types = ("owlv2",)
    default_score_threshold = 0.1  # OWLv2's own post-processing default
    model_class = "Owlv2ForObjectDetection"

    def _load(self) -> None:
        super()._load()
        self._text: dict[str, Any] = {}

    def text_embeds(self, phrases: list[str]):
        """(P, D) normalised query embeddings, encoding only phrases not seen before."""
        import torch

        new = [p for p in phrases if p not in self._text]
        if new:
            with timed_part("pre", self.device):
                tok = self.processor.tokenizer(new, padding="max_length", truncation=True, return_tensors="pt")
            with timed_part("forward", self.device):
                out = self.model.owlv2.get_text_features(
                    input_ids=tok["input_ids"].to(self.device), attention_mask=tok["attention_mask"].to(self.device)
                )
                emb = out.pooler_output if hasattr(out, "pooler_output") else out
                emb = emb / torch.linalg.norm(emb, ord=2, dim=-1, keepdim=True)
            for i, p in enumerate(new):
                self._text[p] = emb[i]
        return torch.stack([self._text[p] for p in phrases])

    def raw_outputs(self, images: list[np.ndarray], phrases: list[str]):
        """(B, N, P) logits and (B, N, 4) normalised cxcywh boxes of all patch boxes."""
        import torch

        text = self.text_embeds(phrases)  # its own pre (tokens) and forward (text encoder)
        with timed_part("pre", self.device):
            px = self.processor.image_processor(images=images, return_tensors="pt")["pixel_values"]
            px = px.to(self.device, self.dtype)
        with timed_part("forward", self.device):
            feature_map = self.model.image_embedder(pixel_values=px)[0]
            b, h, w, d = feature_map.shape
            image_feats = feature_map.reshape(b, h * w, d)
            queries = text.to(image_feats.dtype)[None].expand(b, -1, -1)
            query_mask = torch.ones(b, len(phrases), dtype=torch.bool, device=image_feats.device)
            logits = self.model.class_predictor(image_feats, queries, query_mask)[0]
            boxes = self.model.box_predictor(image_feats, feature_map)
        return logits, boxes

    def _infer(self, images: list[np.ndarray], phrases: list[str]) -> list[dict[str, list[Hit]]]:
        import torch

        with torch.inference_mode():
            logits, boxes = self.raw_outputs(images, phrases)
        with timed_part("post", self.device):
            scores = logits.float().sigmoid().cpu().numpy()
            corners = box_corners(boxes)
            pre_nms = max(50, 5 * self.max_detections)
            out = []
            for i, img in enumerate(images):
                side = float(max(img.shape[:2]))  # boxes are relative to the padded square
                out.append(
                    {
                        p: phrase_hits(scores[i, :, j], corners[i], side, self.score_threshold, pre_nms)
                        for j, p in enumerate(phrases)
                    }
                )
        return out
