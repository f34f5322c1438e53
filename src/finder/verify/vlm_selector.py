"""The VLM selector (registry "selector"/"vlm"): the paper's candidate visual-verification prompt.

For every shortlisted candidate and each of its allocated views, the full colour frame
is sent with the candidate's 3D box projected into it and drawn (never a crop: the
prompt says so). A ``manifest`` in the payload maps every attached image index to its
candidate key and frame. The model returns factual categorical fields only - a list of
``Verification`` plus the key that best matches the query; it decides nothing about
loop control. Code then checks the answer: keys must be shortlisted, cited image
indices must exist in the manifest (citations of another candidate's image are
dropped), and a citation becomes the position of the view in that candidate's allocated
views, the convention of the rule selectors.

A text-only backend (``vision=False``) gets each image's manifest line instead of the
pixels, which keeps the whole request path testable on a small text model.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.config import configure
from finder.errors import SceneError
from finder.models.base import ImageInput
from finder.models.images import draw_box, project_aabb
from finder.models.prompts import CANDIDATE_VERIFICATION_PROMPT, VERIFICATION_OUTPUT, dumps, verification_payload
from finder.models.responses import VerifierResponse
from finder.models.stage import CheckError, ModelStage, ModelStageOptions, system_user
from finder.registry import register
from finder.stages import Selector
from finder.state import (
    Candidate,
    EvidenceCard,
    FinderRequest,
    LoopContext,
    SearchPlan,
    SelectionPlan,
    SelectionResult,
    Verification,
)

if TYPE_CHECKING:
    from finder.scene import Scene

_LEVEL = {"strong": 4, "partial": 3, "weak": 2, "unclear": 1, "mismatch": 0}


def candidate_box(card: EvidenceCard, cand: Candidate | None) -> tuple[np.ndarray, np.ndarray]:
    if cand is not None:
        return np.asarray(cand.bbox_min, float), np.asarray(cand.bbox_max, float)
    c, h = np.asarray(card.centroid, float), np.asarray(card.size, float) / 2
    return c - h, c + h


def build_views(
    scene: Scene,
    cards: list[EvidenceCard],
    allocation: dict[str, list[int]],
    candidates: dict[str, Candidate],
    max_images: int,
) -> tuple[list[ImageInput], list[dict]]:
    """Full frames with each candidate's projected box drawn, and the manifest describing them.

    Manifest entry: ``image`` (index among attached images), ``candidate``, ``frame``,
    ``view_position`` (index in the candidate's allocated views), ``view`` ("bbox", or
    "full_frame" when the box does not project into the frame), ``box`` (x0, y0, x1, y1 as
    fractions of the image size).
    """
    per = max(1, math.ceil(max_images / max(1, len(cards))))
    images: list[ImageInput] = []
    manifest: list[dict] = []
    K = scene.color_intrinsics
    for card in cards:
        bmin, bmax = candidate_box(card, candidates.get(card.candidate_key))
        for pos, f in enumerate(allocation.get(card.candidate_key, [])[:per]):
            if len(images) >= max_images:
                break
            try:
                rgb = scene.color(f)
                box = project_aabb(bmin, bmax, K, scene.frame(f).pose)
            except (SceneError, OSError, ValueError):
                continue  # an unreadable frame costs one view, not the verification
            h, w = rgb.shape[:2]
            sx, sy = w / K.width, h / K.height  # colour image may differ from the intrinsics' size
            if box is not None:
                box = (int(box[0] * sx), int(box[1] * sy), int(math.ceil(box[2] * sx)), int(math.ceil(box[3] * sy)))
            entry = {
                "image": len(images),
                "candidate": card.candidate_key,
                "frame": int(f),
                "view_position": pos,
                "view": "bbox" if box else "full_frame",
                "box": [round(box[0] / w, 3), round(box[1] / h, 3), round(box[2] / w, 3), round(box[3] / h, 3)]
                if box
                else None,
            }
            manifest.append(entry)
            label = f"image {entry['image']}: full frame {f} with {entry['view']} of candidate {card.candidate_key}"
            images.append(ImageInput(draw_box(rgb, box, card.candidate_key), label=label))
    return images, manifest


@register("selector", "vlm")
class VLMSelector(ModelStage, Selector):
    """Options: the shared ``ModelStageOptions`` (``fallback`` default "evidence"; see ``ModelStage``)
    and ``max_images`` (per request)."""

    kind = "selector"

    class Options(ModelStageOptions):
        fallback: str | None = "evidence"
        max_images: int = 12

    def __init__(self, config: VLMSelector.Options | None = None, /, **options: Any) -> None:
        c = configure(VLMSelector.Options, config, options)
        super().__init__(c)  # the shared options: ModelStage
        self.max_images = int(c.max_images)

    def select(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection_plan: SelectionPlan,
        candidates: dict[str, Candidate],
    ) -> SelectionResult:
        cards = {c.candidate_key: c for c in context.cards}
        short = [cards[k] for k in selection_plan.shortlist if k in cards]
        if not short:  # nothing to verify: no call, no cost
            return SelectionResult(selected=None, verifications=[], selector=self.name)
        return self.run(
            context.loop_index,
            lambda: self._select(scene, request, plan, short, selection_plan, candidates),
            lambda rule: rule.select(scene, request, plan, context, selection_plan, candidates),
        )

    def messages(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        cards: list[EvidenceCard],
        selection_plan: SelectionPlan,
        candidates: dict[str, Candidate],
    ) -> tuple[list[dict], list[dict]]:
        images, manifest = build_views(scene, cards, selection_plan.view_allocation, candidates, self.max_images)
        payload = verification_payload(request, plan, cards, manifest)
        return system_user(CANDIDATE_VERIFICATION_PROMPT + VERIFICATION_OUTPUT, dumps(payload), images), manifest

    def _select(self, scene, request, plan, cards, selection_plan, candidates) -> SelectionResult:
        msgs, manifest = self.messages(scene, request, plan, cards, selection_plan, candidates)
        keys = [c.candidate_key for c in cards]
        return self.ask(msgs, VerifierResponse, lambda out: self.to_result(out, keys, manifest))

    def to_result(self, out: VerifierResponse, keys: list[str], manifest: list[dict]) -> SelectionResult:
        """Check the answer against the shortlist and the manifest; fill candidates it skipped."""
        images = {m["image"]: m for m in manifest}
        got: dict[str, Verification] = {}
        for v in out.verifications:
            if v.candidate_key not in keys:
                raise CheckError(f"candidate_key {v.candidate_key!r} is not shortlisted; use one of {keys}")
            bad = [i for i in v.cited_images if i not in images]
            if bad:
                raise CheckError(
                    f"{v.candidate_key}: cited_images {bad} are not in the manifest (valid: {sorted(images)})"
                )
            if v.candidate_key in got:
                continue
            cited = sorted(
                {images[i]["view_position"] for i in v.cited_images if images[i]["candidate"] == v.candidate_key}
            )
            got[v.candidate_key] = Verification(**v.model_dump(exclude={"cited_images"}), cited_images=cited)
        if out.selected is not None and out.selected not in keys:
            raise CheckError(f"selected {out.selected!r} is not shortlisted; use one of {keys} or null")
        vers = [
            got.get(k) or Verification(candidate_key=k, notes="verifier gave no facts for this candidate") for k in keys
        ]
        selected = out.selected
        if selected is None:  # the model named none: the best factual match, shortlist order breaking ties
            selected = max(
                keys,
                key=lambda k: (
                    (_LEVEL[got[k].object_type_match], _LEVEL[got[k].color_match], -keys.index(k))
                    if k in got
                    else (-1, -1, -keys.index(k))
                ),
            )
            if selected not in got or got[selected].object_type_match == "mismatch":
                selected = None
        return SelectionResult(selected=selected, verifications=vers, selector=self.name)
