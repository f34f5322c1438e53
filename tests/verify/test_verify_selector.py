"""EvidenceSelector and HeuristicSelector: factual Verification fields and the choice they make."""

import numpy as np
import pytest

from finder.language import vocab
from finder.registry import lookup
from finder.scene.model import Intrinsics
from finder.state import (
    Candidate,
    EvidenceCard,
    FinderRequest,
    LoopContext,
    RelationSpec,
    SearchPlan,
    SelectionPlan,
    SelectionResult,
    SupportPolicy,
    SupportRelationEvidence,
    TargetAttributes,
    TargetSpec,
)
from finder.verify import facts
from finder.verify.rule_selector import EvidenceSelector, HeuristicSelector
from support.scenes import fake_scene

REQ = FinderRequest(query="the blue mug on the desk")


def _plan(color="blue", wall=False):
    primary = TargetSpec(
        name="mug",
        role="primary",
        phrases=["mug", "coffee mug"],
        attributes=TargetAttributes(color=color),
        relation=RelationSpec(type="against_wall", reference="wall") if wall else None,
    )
    desk = TargetSpec(
        name="desk",
        role="support",
        phrases=["desk", "table"],
        relation=RelationSpec(type="on"),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )
    return SearchPlan(primary=primary, supports=[desk])


def _card(key, color="blue", det=0.8, sim=0.9, sat=True, centroid=(0.0, 2.0, 0.8), size=(0.1, 0.1, 0.12), **kw):
    rel = SupportRelationEvidence(support_target="desk", relation="on", satisfied=sat, distance=0.01)
    return EvidenceCard(
        candidate_key=key,
        label="mug",
        centroid=centroid,
        size=size,
        height=0.74,
        color_name=color,
        detection_score=det,
        label_similarity=sim,
        support_relations=[rel],
        **kw,
    )


def _scene(eyes):
    """Frames at ``eyes`` looking along world +y (OpenCV axes: x right, y down = -z, z forward = +y)."""
    K = Intrinsics(fx=300, fy=300, cx=159.5, cy=119.5, width=320, height=240)
    R = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)  # columns: cam x, y, z in world
    poses = []
    for eye in eyes:
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = R, eye
        poses.append(pose)
    return fake_scene(poses, K, name="t")


def _select(sel, cards, scene=None, plan=None, views=None, candidates=None):
    ctx = LoopContext(loop_index=0, query=REQ.query, primary="mug", cards=cards, support_detection_summary={"desk": 1})
    sp = SelectionPlan(
        shortlist=[c.candidate_key for c in cards], view_allocation=views or {c.candidate_key: [] for c in cards}
    )
    res = sel.select(scene, REQ, plan or _plan(), ctx, sp, candidates or {})
    assert SelectionResult.from_json(res.to_json()) == res
    return res


def test_registered_names():
    assert lookup("selector", "evidence") is EvidenceSelector
    assert lookup("selector", "heuristic") is HeuristicSelector


def test_prefers_colour_matching_mug_over_mismatching_one():
    cards = [_card("red_mug", color="red", det=0.95), _card("blue_mug", color="blue", det=0.7)]
    res = _select(EvidenceSelector(), cards)
    assert res.selected == "blue_mug" and res.selector == "evidence"
    v = {x.candidate_key: x for x in res.verifications}
    assert v["blue_mug"].color_match == "strong" and v["red_mug"].color_match == "mismatch"
    assert v["blue_mug"].object_type_match == "strong"


@pytest.mark.parametrize(
    "have,want,level",
    [
        ("navy blue", "blue", "strong"),
        ("grey", "gray", "strong"),
        ("teal", "blue", "partial"),
        ("red", "blue", "mismatch"),
        (None, "blue", "unclear"),
        ("black and white", "white", "strong"),
    ],
)
def test_colour_levels(have, want, level):
    assert vocab.colour_level(have, want) == level


@pytest.mark.parametrize("sim,level", [(0.95, "strong"), (0.6, "partial"), (0.35, "weak"), (0.1, "mismatch")])
def test_object_type_from_label_similarity(sim, level):
    card = _card("a", sim=sim).model_copy(update={"label": "container"})
    assert facts.object_type_level(card, _plan()) == level


def test_label_naming_the_target_word_for_word_is_never_a_mismatch():
    card = _card("a", sim=0.0).model_copy(update={"label": "blue coffee mug"})
    assert facts.object_type_level(card, _plan()) == "partial"


def test_wall_facts_from_wall_distance():
    res = _select(
        EvidenceSelector(),
        [_card("a", wall_distance=0.05), _card("b", wall_distance=0.2), _card("c", wall_distance=1.0), _card("d")],
        plan=_plan(wall=True),
    )
    v = {x.candidate_key: (x.appears_against_wall, x.wall_contact_visibility) for x in res.verifications}
    assert v == {
        "a": ("yes", "direct"),
        "b": ("yes", "partial"),
        "c": ("no", "not_visible"),
        "d": ("unclear", "not_visible"),
    }
    assert res.selected == "a"


def test_no_colour_requested_is_unclear_not_mismatch():
    res = _select(EvidenceSelector(), [_card("a", color="red")], plan=_plan(color=None))
    assert res.verifications[0].color_match == "unclear"


def test_projection_facts_completeness_context_and_citations():
    # frame 0: 2 m away, whole mug in view; frame 1: camera beside it, mug off to the edge;
    # frame 2: camera past the mug (behind the camera).
    scene = _scene([(0.0, 0.0, 0.8), (0.2, 1.7, 0.8), (0.0, 3.0, 0.8)])
    card = _card("m", centroid=(0.0, 2.0, 0.8))
    res = _select(EvidenceSelector(), [card], scene=scene, views={"m": [1, 2, 0]})
    v = res.verifications[0]
    assert v.cited_images == [0, 2]  # positions in the allocated views, not frame indices
    assert v.object_completeness == "complete"  # best view (frame 0) shows the whole box
    assert v.image_context == "full_room"  # the mug covers well under 3% of that image
    close = _card("m", centroid=(0.0, 0.35, 0.8), size=(0.2, 0.1, 0.2))
    v2 = _select(EvidenceSelector(), [close], scene=scene, views={"m": [0]}).verifications[0]
    assert v2.image_context == "object_focused" and v2.object_completeness == "complete"
    cut = _select(EvidenceSelector(), [card], scene=scene, views={"m": [1]}).verifications[0]
    assert cut.object_completeness == "partial" and cut.cited_images == [0]


def test_candidate_box_preferred_over_card_size_and_unknown_frames_unclear():
    scene = _scene([(0.0, 0.0, 0.8)])
    card = _card("m", centroid=(0.0, 2.0, 0.8))
    big = Candidate(
        key="m",
        target="mug",
        role="primary",
        label="mug",
        centroid=(0, 2, 0.8),
        bbox_min=(-3, 1.5, -1),
        bbox_max=(3, 2.5, 3),
        n_points=100,
        n_views=1,
        score=0.8,
    )
    v = _select(EvidenceSelector(), [card], scene=scene, views={"m": [0]}, candidates={"m": big}).verifications[0]
    assert v.object_completeness == "partial"
    v = _select(EvidenceSelector(), [card], scene=scene, views={"m": [7, 8]}).verifications[0]
    assert (v.image_context, v.object_completeness, v.cited_images) == ("unclear", "unclear", [0, 1])


def test_violated_relation_loses_to_satisfied():
    res = _select(EvidenceSelector(), [_card("off", sat=False, det=0.9), _card("on", sat=True, det=0.7)])
    assert res.selected == "on"
    assert "on desk: violated" in {x.candidate_key: x for x in res.verifications}["off"].notes


def test_heuristic_selector_takes_highest_detection_score_and_leaves_facts_unclear():
    res = _select(
        HeuristicSelector(),
        [_card("red_mug", color="red", det=0.95), _card("blue_mug", det=0.7)],
        views={"red_mug": [3, 4], "blue_mug": [5]},
    )
    assert res.selected == "red_mug" and res.selector == "heuristic"
    for v in res.verifications:
        assert v.object_type_match == "strong"
        assert (v.color_match, v.appears_against_wall, v.image_context, v.object_completeness) == ("unclear",) * 4
    assert {v.candidate_key: v.cited_images for v in res.verifications} == {"red_mug": [0, 1], "blue_mug": [0]}


def test_empty_shortlist_selects_nothing():
    for sel in (EvidenceSelector(), HeuristicSelector()):
        res = _select(sel, [])
        assert res.selected is None and res.verifications == []
