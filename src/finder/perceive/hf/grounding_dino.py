"""Grounding DINO as a Finder detector: phrase-grounded boxes, masks via SAM/SAM2 or depth.

All phrases of a batch go into one caption, ``"phrase a. phrase b."`` (lower-cased, as
``GroundingDinoProcessor`` merges candidate labels), so each frame costs one forward
whatever the number of phrases; captions longer than the model's ``max_text_len``
tokens are split into several. The model scores every query box against every
caption token; a box's score for a phrase is the maximum token probability over that
phrase's tokens (found from the tokenizer's character offsets), which is the box
score of ``post_process_grounded_object_detection`` restricted to one phrase. Boxes
are normalised cxcywh relative to the (unpadded) image.
"""

from __future__ import annotations

import numpy as np

from finder.perceive.hf.base import Hit, timed_part
from finder.perceive.hf.segmenters import BoxDetector, box_corners, phrase_hits
from finder.registry import register


def caption(phrases: list[str]) -> tuple[str, list[tuple[int, int]]]:
    """The merged caption and each phrase's character span in it."""
    text, spans = "", []
    for p in phrases:
        clean = " ".join(p.strip().lower().replace(".", " ").split()) or "object"
        if text:
            text += " "
        spans.append((len(text), len(text) + len(clean)))
        text += clean + "."
    return text, spans


@register("detector", "grounding_dino")
class GroundingDinoDetector(BoxDetector):
    """Grounding DINO boxes (weights: IDEA-Research/grounding-dino-tiny)."""

    what = "Grounding DINO"
    default_model_id = "IDEA-Research/grounding-dino-tiny"
    model_types = ("grounding-dino",)
    default_score_threshold = 0.25  # the processor's box_threshold default
    model_class = "GroundingDinoForObjectDetection"

    def _load(self) -> None:
        super()._load()
        self.max_text_len = int(getattr(self.model.config, "max_text_len", 256))

    def _groups(self, phrases: list[str]) -> list[list[str]]:
        """Split phrases so that each caption fits ``max_text_len`` tokens."""
        groups: list[list[str]] = [[]]
        for p in phrases:
            trial = groups[-1] + [p]
            if groups[-1] and len(self.processor.tokenizer(caption(trial)[0])["input_ids"]) > self.max_text_len:
                groups.append([p])
            else:
                groups[-1] = trial
        return groups

    def raw_outputs(self, images: list[np.ndarray], phrases: list[str]):
        """(B, Q, P) phrase probabilities and (B, Q, 4) normalised cxcywh boxes for one caption."""
        import torch

        with timed_part("pre", self.device):
            text, spans = caption(phrases)
            tok = self.processor.tokenizer(
                [text] * len(images),
                return_offsets_mapping=True,
                return_tensors="pt",
                truncation=True,
                max_length=self.max_text_len,
            )
            offsets = tok.pop("offset_mapping")[0].tolist()
            img = self.processor.image_processor(images=images, return_tensors="pt")
            inputs = {k: v.to(self.device) for k, v in tok.items()}
            inputs["pixel_values"] = img["pixel_values"].to(self.device, self.dtype)
            if "pixel_mask" in img:
                inputs["pixel_mask"] = img["pixel_mask"].to(self.device)
        with timed_part("forward", self.device):
            out = self.model(**inputs)
        with timed_part("post", self.device):
            probs = out.logits.float().sigmoid()[..., : len(offsets)]  # (B, Q, tokens)
            cols = []
            for s, e in spans:
                toks = [t for t, (a, b) in enumerate(offsets) if b > a and a >= s and b <= e]
                cols.append(probs[..., toks].amax(-1) if toks else torch.zeros_like(probs[..., 0]))
            return torch.stack(cols, dim=-1), out.pred_boxes.float()

    def _infer(self, images: list[np.ndarray], phrases: list[str]) -> list[dict[str, list[Hit]]]:
        import torch

        out: list[dict[str, list[Hit]]] = [{} for _ in images]
        with timed_part("pre", self.device):  # the caption split tokenises
            groups = self._groups(phrases)
        for group in groups:
            with torch.inference_mode():
                scores, boxes = self.raw_outputs(images, group)
            with timed_part("post", self.device):
                scores = scores.cpu().numpy()
                corners = box_corners(boxes)
                for i, img in enumerate(images):
                    h, w = img.shape[:2]
                    scale = np.array([w, h, w, h], dtype=np.float64)
                    for j, p in enumerate(group):
                        out[i][p] = phrase_hits(scores[i, :, j], corners[i], scale, self.score_threshold)
        return out
