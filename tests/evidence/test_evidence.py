"""Evidence cards: 3D support relations, walls, colour, room binding, ranking."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from finder import geometry as g
from finder.config import FinderConfig
from finder.evidence import relations as rel
from finder.evidence.cards import GeometricEvidenceBuilder, default_label_similarity
from finder.evidence.color import color_name, describe
from finder.evidence.rooms import parse_floor
from finder.perceive.candidates import GeometricCandidateBuilder
from finder.registry import create
from finder.scene import load_scene
from finder.scene.model import Intrinsics, Room
from finder.state import (
    Candidate,
    Detection,
    FinderRequest,
    MaskRLE,
    MemoryHint,
    RelationSpec,
    Scope,
    ScopePlan,
    SearchPlan,
    SupportPolicy,
    TargetAttributes,
    TargetSpec,
)
from support.scenes import View, fake_scene, write_native_scene

K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
CFG = FinderConfig()
ROOMS = [
    Room(name="kitchen_1", category="kitchen", box=(0, 0, 5, 4), z_range=(0.0, 2.6)),
    Room(name="bedroom_1", category="bedroom", box=(5, 0, 10, 4), z_range=(0.0, 2.6)),
]


def cand(key, lo, hi, target="mug", label=None, score=0.9, role="primary", views=()):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return Candidate(
        key=key,
        target=target,
        role=role,
        label=label or target,
        centroid=tuple((lo + hi) / 2),
        bbox_min=tuple(lo),
        bbox_max=tuple(hi),
        n_points=100,
        n_views=2,
        score=score,
        representative_views=list(views),
    )


def support(name, relation, reference=None):
    return TargetSpec(
        name=name,
        role="support",
        phrases=[name, name],
        relation=RelationSpec(type=relation, reference=reference),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )


def plan(*supports, primary_relation=None, color=None, scope_plan=None):
    primary = TargetSpec(
        name="mug",
        role="primary",
        phrases=["mug", "cup"],
        relation=primary_relation,
        attributes=TargetAttributes(color=color),
    )
    return SearchPlan(primary=primary, supports=list(supports), scope_plan=scope_plan or ScopePlan())


def empty_scene(rooms=ROOMS, metadata=None):
    from finder.scene.parts import split_metadata

    return fake_scene([], K, name="t", rooms=list(rooms), **split_metadata(metadata or {}))


DESK = cand("L0-desk-0", (1.0, 1.0, 0.0), (2.2, 1.8, 0.75), target="desk", role="support")
MUG_ON_DESK = cand("L0-mug-0", (1.5, 1.3, 0.76), (1.6, 1.4, 0.86))
MUG_ON_FLOOR = cand("L0-mug-1", (3.0, 2.0, 0.0), (3.1, 2.1, 0.1))
REQ = FinderRequest(query="the mug on the desk")


def build(p, primaries, supports, scene=None, request=REQ, **kw):
    b = GeometricEvidenceBuilder(**kw)
    return b.build(scene if scene is not None else empty_scene(), request, p, primaries, supports, 0, CFG)


def test_on_relation_separates_same_category_instances():
    ctx = build(plan(support("desk", "on")), [MUG_ON_FLOOR, MUG_ON_DESK], {"desk": [DESK]})
    by = {c.candidate_key: c for c in ctx.cards}
    on_desk, on_floor = by["L0-mug-0"].support_relations[0], by["L0-mug-1"].support_relations[0]
    assert on_desk.satisfied is True and on_desk.source == "detected" and on_desk.support_candidate_key == DESK.key
    assert on_desk.distance == pytest.approx(0.01, abs=1e-6) and on_desk.metrics["xy_overlap"] == 1.0
    assert on_floor.satisfied is False and on_floor.source == "detected"
    assert ctx.cards[0].candidate_key == "L0-mug-0"  # the relation decides the ranking
    assert by["L0-mug-0"].height == pytest.approx(0.76) and by["L0-mug-1"].height == pytest.approx(0.0)
    assert ctx.support_detection_summary == {"desk": 1}
    assert any("L0-mug-0: on desk satisfied" in s for s in ctx.relation_summaries)
    assert ctx.room_info[0] == "kitchen_1 (kitchen, floor 0, z 0.00-2.60 m)"


def test_undetected_support_is_unavailable_not_negative():
    ctx = build(plan(support("desk", "on")), [MUG_ON_FLOOR, MUG_ON_DESK], {"desk": []})
    for c in ctx.cards:
        r = c.support_relations[0]
        assert r.satisfied is None and r.source == "unavailable" and r.support_candidate_key is None
    assert ctx.support_detection_summary == {"desk": 0}
    assert any("not detected" in s for s in ctx.relation_summaries)
    assert len({c.rank_score for c in ctx.cards}) == 1  # identical apart from the missing evidence


def test_memory_fallback_for_undetected_support():
    req = FinderRequest(query="mug near the lamp", memory_hints=[MemoryHint(label="lamp", position=(3.5, 2.0, 0.0))])
    ctx = build(plan(support("lamp", "near")), [MUG_ON_FLOOR, MUG_ON_DESK], {"lamp": []}, request=req)
    by = {c.candidate_key: c.support_relations[0] for c in ctx.cards}
    assert by["L0-mug-1"].source == "memory" and by["L0-mug-1"].satisfied is True
    assert by["L0-mug-0"].satisfied is False


def test_wall_distance_and_against_wall():
    p = plan(primary_relation=RelationSpec(type="against_wall", reference="wall"))
    at_wall = cand("L0-mug-0", (0.05, 1.0, 0.0), (0.5, 1.4, 0.9))
    middle = cand("L0-mug-1", (2.0, 1.5, 0.0), (2.5, 2.0, 0.9))
    ctx = build(p, [at_wall, middle], {})
    by = {c.candidate_key: c for c in ctx.cards}
    assert by["L0-mug-0"].wall_distance == pytest.approx(0.05)
    assert by["L0-mug-1"].wall_distance == pytest.approx(1.5)  # to the kitchen's y = 0 edge
    r0, r1 = by["L0-mug-0"].support_relations[0], by["L0-mug-1"].support_relations[0]
    assert (r0.relation, r0.satisfied, r0.source) == ("against_wall", True, "geometry")
    assert r1.satisfied is False
    # explicit wall segments take precedence over room outlines
    scene = empty_scene(metadata={"walls": [{"a": [2.0, 0.0], "b": [2.0, 1.2], "floor": 0}]})
    ctx = build(p, [middle], {}, scene=scene)
    assert ctx.cards[0].wall_distance == pytest.approx(0.3)  # corner (2.0, 1.5) to the segment end (2.0, 1.2)
    assert build(p, [middle], {}, scene=empty_scene(rooms=[])).cards[0].support_relations[0].satisfied is None


def test_room_binding_and_scopes():
    hard = ScopePlan(hard_scopes=[Scope(kind="room", name="bedroom")])
    inside = cand("L0-mug-0", (7, 2, 0.4), (7.1, 2.1, 0.5))
    outside = cand("L0-mug-1", (2, 2, 0.4), (2.1, 2.1, 0.5))
    lost = cand("L0-mug-2", (20, 20, 0.4), (20.1, 20.1, 0.5))
    ctx = build(plan(scope_plan=hard), [inside, outside, lost], {})
    by = {c.candidate_key: c.room_binding for c in ctx.cards}
    assert (by["L0-mug-0"].room, by["L0-mug-0"].floor, by["L0-mug-0"].in_hard_scope) == ("bedroom_1", 0, True)
    assert by["L0-mug-1"].room == "kitchen_1" and by["L0-mug-1"].in_hard_scope is False
    assert by["L0-mug-2"].room is None and by["L0-mug-2"].in_hard_scope is None
    assert [c.candidate_key for c in ctx.cards][0] == "L0-mug-0"
    soft = ScopePlan(soft_scopes=[Scope(kind="room", name="kitchen"), Scope(kind="floor", name="floor_0")])
    by = {c.candidate_key: c.room_binding for c in build(plan(scope_plan=soft), [inside, outside], {}).cards}
    assert by["L0-mug-0"].in_soft_scope is True and by["L0-mug-0"].in_hard_scope is None  # floor 0 matches
    floor1 = ScopePlan(hard_scopes=[Scope(kind="room", name="kitchen"), Scope(kind="floor", name="1")])
    assert build(plan(scope_plan=floor1), [outside], {}).cards[0].room_binding.in_hard_scope is False
    assert [parse_floor(s) for s in ("2", "floor_1", "ground floor", "attic")] == [2, 1, 0, None]


def test_pairwise_relations():
    t = rel.RelationThresholds()
    table = cand("T", (0, 0, 0), (1, 1, 0.7), target="table", role="support")
    under = cand("U", (0.3, 0.3, 0), (0.5, 0.5, 0.3))
    beside = cand("B", (1.2, 0.2, 0), (1.5, 0.5, 0.6))
    far = cand("F", (4, 4, 0), (4.2, 4.2, 0.3))
    assert rel.under(under, table, t)[0] is True and rel.under(beside, table, t)[0] is False
    assert rel.on(under, table, t)[0] is False
    assert rel.PAIRWISE["beside"](None)(beside, table, t)[0] is True
    assert rel.PAIRWISE["near"](None)(far, table, t)[0] is False
    shelf = cand("S", (0, 0, 0), (0.4, 1, 1.8), target="shelf", role="support")
    book = cand("K", (0.1, 0.3, 0.9), (0.3, 0.5, 1.1))
    assert rel.on(book, shelf, t)[0] is True and rel.inside(book, shelf, t)[0] is True
    # left/right in the camera's image: camera at the origin looking +x, so +y is image left
    pose = g.camera_pose_look_at([0, 0, 1], [5, 0, 1])
    a, b = cand("A", (3, 0.9, 0), (3.2, 1.1, 0.2)), cand("C", (3, -0.1, 0), (3.2, 0.1, 0.2))
    assert rel.PAIRWISE["left_of"](pose)(a, b, t)[0] is True
    assert rel.PAIRWISE["right_of"](pose)(a, b, t)[0] is False
    mid = cand("M", (1.9, -0.1, 0), (2.1, 0.1, 0.5))
    ends = [cand("E1", (0, -0.1, 0), (0.2, 0.1, 0.5)), cand("E2", (3.8, -0.1, 0), (4.0, 0.1, 0.5))]
    (pair, (ok, off, m)) = rel.best_between(mid, ends, ends, t)
    assert ok is True and off == pytest.approx(0.0) and m["position"] == pytest.approx(0.5)


def test_between_card_uses_two_supports():
    p = plan(support("chair", "between"))
    mid = cand("L0-mug-0", (1.9, 1.9, 0), (2.1, 2.1, 0.5))
    chairs = [
        cand(f"L0-chair-{i}", (x, 1.9, 0), (x + 0.2, 2.1, 0.8), target="chair", role="support")
        for i, x in enumerate((0.5, 3.3))
    ]
    r = build(p, [mid], {"chair": chairs}).cards[0].support_relations[0]
    assert r.relation == "between" and r.satisfied is True and r.support_candidate_key == "L0-chair-0|L0-chair-1"


def test_color_names():
    assert color_name((0, 0, 255)) == "blue"
    assert [color_name(c) for c in [(255, 0, 0), (250, 250, 250), (10, 10, 10), (40, 160, 60)]] == [
        "red",
        "white",
        "black",
        "green",
    ]
    assert color_name((30, 60, 120)) == "blue"  # a shaded blue stays blue
    name, rgb = describe(np.array([[0, 0, 250]] * 20 + [[255, 255, 255]] * 3))
    assert name == "blue" and rgb == (0, 0, 250)
    assert describe(np.zeros((2, 3))) == (None, None)


def _patch_scene(root: Path) -> tuple:
    """One frame facing a white wall 2 m away with a pure blue object (0.5 m in front) in the middle."""
    rgb = np.full((240, 320, 3), 255, np.uint8)
    mask = np.zeros((240, 320), bool)
    mask[90:150, 130:190] = True
    rgb[mask] = (0, 0, 255)
    depth = np.where(mask, 1.5, 2.0) + 0.02 * np.random.default_rng(0).random((240, 320))
    pose = g.camera_pose_look_at([0.0, 2.0, 1.0], [3.0, 2.0, 1.0])
    write_native_scene(root, [View(pose, color=rgb, depth=depth)], color_intrinsics=K, name="patch", rooms=ROOMS)
    det = Detection(
        frame_index=0,
        target="mug",
        role="primary",
        phrase="mug",
        label="mug",
        score=0.8,
        box=(130, 90, 190, 150),
        mask=MaskRLE.encode(mask),
    )
    return load_scene(root), det


def test_color_of_blue_patch_with_and_without_points(tmp_path):
    scene, det = _patch_scene(tmp_path)
    cb = GeometricCandidateBuilder()
    cands = cb.build(scene, [det], CFG, 0)
    assert len(cands) == 1
    eb = create("evidence", "geometric")
    for pts in (cb.points, None):  # the builder's points, or depth pixels inside the box
        ctx = eb.build(scene, REQ, plan(color="blue"), cands, {}, 0, CFG, points=pts)
        card = ctx.cards[0]
        assert card.color_name == "blue" and card.color_rgb == (0, 0, 255)
        assert card.views == [0] and card.label_similarity == 1.0
        assert card.room_binding.room == "kitchen_1"
    # the requested colour enters the rank score
    red = eb.build(scene, REQ, plan(color="red"), cands, {}, 0, CFG, points=cb.points).cards[0]
    assert red.rank_score < card.rank_score


def test_floor_estimated_from_depth_without_room_heights(tmp_path):
    scene, det = _patch_scene(tmp_path)
    scene.rooms = []  # no z_range anywhere: the floor comes from the depth of sampled frames
    c = cand("L0-mug-0", (2.4, 1.9, 0.7), (2.5, 2.0, 0.8))
    card = GeometricEvidenceBuilder().build(scene, REQ, plan(), [c], {}, 0, CFG).cards[0]
    lowest_wall_point = float(np.percentile(g.backproject(scene.depth(0), K, scene.frame(0).pose)[:, 2], 2))
    assert card.height == pytest.approx(0.7 - lowest_wall_point, abs=0.05)


def test_label_similarity_and_options():
    assert default_label_similarity("coffee mug", "mug") == pytest.approx(0.8)
    assert default_label_similarity("mugs", "mug") == 1.0
    assert default_label_similarity("chair", "mug") == 0.0
    ctx = build(
        plan(), [cand("L0-mug-0", (1, 1, 0), (1.1, 1.1, 0.1), label="beaker")], {}, label_similarity=lambda a, b: 0.42
    )
    assert ctx.cards[0].label_similarity == pytest.approx(0.42)
    with pytest.raises(ValueError, match="rank_weights"):
        GeometricEvidenceBuilder(rank_weights={"bogus": 1.0})
    with pytest.raises(TypeError):
        create("evidence", "geometric", unknown_option=1)


def test_distance_relation_near_threshold_is_inconclusive_not_violated():
    from finder.evidence.relations import PAIRWISE, RelationThresholds
    from finder.state import Candidate

    def box(x0, x1, z1=0.8):
        return Candidate(
            key=f"c{x0}",
            target="t",
            role="primary",
            label="t",
            centroid=((x0 + x1) / 2, 0.5, z1 / 2),
            bbox_min=(x0, 0, 0),
            bbox_max=(x1, 1, z1),
            n_points=10,
            n_views=1,
            score=0.9,
        )

    beside = PAIRWISE["beside"](None)
    t = RelationThresholds()
    desk = box(0.0, 1.0)
    assert beside(box(1.2, 1.5), desk, t)[0] is True  # 0.2 m gap < 0.4
    assert beside(box(1.5, 1.8), desk, t)[0] is None  # 0.5 m: too close to call
    assert beside(box(2.0, 2.3), desk, t)[0] is False  # 1.0 m: violated
    rug = Candidate(
        key="rug",
        target="rug",
        role="primary",
        label="rug",
        centroid=(1.5, 0.5, 0.005),
        bbox_min=(1.1, 0, 0.0),
        bbox_max=(1.9, 1, 0.01),
        n_points=10,
        n_views=1,
        score=0.9,
    )
    lifted_desk = Candidate(
        key="d",
        target="desk",
        role="support",
        label="desk",
        centroid=(0.5, 0.5, 0.4),
        bbox_min=(0, 0, 0.05),
        bbox_max=(1, 1, 0.8),
        n_points=10,
        n_views=1,
        score=0.9,
    )
    assert beside(rug, lifted_desk, t)[0] is True  # a flat rug beside a desk whose legs were not seen


def test_a_landmark_named_with_a_colour_is_measured_against_landmarks_of_that_colour(tmp_path):
    """ "the mug next to the red box": a blue box does not count; one of unknown colour does, and
    when every box contradicts the colour, all of them count (a pixel estimate is weak)."""
    scene, det = _patch_scene(tmp_path)
    blue = GeometricCandidateBuilder().build(scene, [det], CFG, 0)[0]
    blue = blue.model_copy(update={"key": "L0-box-0", "target": "box", "label": "box", "role": "support"})
    lo, hi = np.asarray(blue.bbox_min), np.asarray(blue.bbox_max)
    by_blue = cand("L0-mug-0", lo + [0.0, hi[1] - lo[1] + 0.05, 0.0], hi + [0.0, 0.15, 0.0])
    unknown = cand("L0-box-1", (6.0, 0.0, 0.0), (6.3, 0.3, 0.3), target="box", role="support")
    by_unknown = cand("L0-mug-1", (6.0, 0.35, 0.0), (6.1, 0.45, 0.1))

    def next_to(colour, boxes):
        box = support("box", "next_to").model_copy(update={"attributes": TargetAttributes(color=colour)})
        ctx = GeometricEvidenceBuilder().build(scene, REQ, plan(box), [by_blue, by_unknown], {"box": boxes}, 0, CFG)
        return {c.candidate_key: c.support_relations[0].satisfied for c in ctx.cards}

    assert next_to("blue", [blue, unknown]) == {"L0-mug-0": True, "L0-mug-1": True}
    assert next_to("red", [blue, unknown]) == {"L0-mug-0": False, "L0-mug-1": True}
    assert next_to("red", [blue]) == {"L0-mug-0": True, "L0-mug-1": False}  # all contradict: all count


def test_a_landmark_is_measured_against_candidates_of_its_own_label():
    """A detector prompted with "vase" also returns the jar beside the mug: "next to the vase"
    is measured against the vase; a detector whose labels are its prompts keeps them all."""
    vase = cand("L0-vase-0", (2.5, 1.0, 0.0), (2.7, 1.2, 0.3), target="vase", role="support")
    jar = cand("L0-vase-1", (1.1, 1.0, 0.0), (1.3, 1.2, 0.3), target="vase", label="jar", role="support")
    by_jar = cand("L0-mug-0", (1.4, 1.0, 0.0), (1.5, 1.1, 0.1))
    by_vase = cand("L0-mug-1", (2.8, 1.0, 0.0), (2.9, 1.1, 0.1))
    ctx = build(plan(support("vase", "next_to")), [by_jar, by_vase], {"vase": [vase, jar]})
    got = {c.candidate_key: c.support_relations[0] for c in ctx.cards}
    assert got["L0-mug-1"].satisfied is True and got["L0-mug-1"].support_candidate_key == "L0-vase-0"
    assert got["L0-mug-0"].satisfied is False and got["L0-mug-0"].support_candidate_key == "L0-vase-0"
    only_jar = build(plan(support("vase", "next_to")), [by_jar], {"vase": [jar]})  # no vase label: all count
    assert only_jar.cards[0].support_relations[0].satisfied is True


def test_nearness_across_a_wall_is_not_taken_for_nearness():
    """ "The mug near the lamp": a lamp 0.3 m away in the next room (ROOMS: kitchen_1 up to
    x = 5, bedroom_1 beyond) is behind a wall; a lamp in the mug's own room counts first."""
    mug = cand("L0-mug-0", (4.7, 1.0, 0.0), (4.8, 1.1, 0.1))
    lamp_next_door = cand("L0-lamp-0", (5.1, 1.0, 0.0), (5.3, 1.2, 0.5), target="lamp", role="support")
    lamp_here = cand("L0-lamp-1", (4.0, 1.0, 0.0), (4.2, 1.2, 0.5), target="lamp", role="support")
    across = build(plan(support("lamp", "near")), [mug], {"lamp": [lamp_next_door]}).cards[0].support_relations[0]
    assert across.satisfied is None and across.metrics["other_room"] == 1.0
    both = build(plan(support("lamp", "near")), [mug], {"lamp": [lamp_next_door, lamp_here]})
    ev = both.cards[0].support_relations[0]
    assert ev.support_candidate_key == "L0-lamp-1" and ev.satisfied is True
    far = build(plan(support("lamp", "near", reference=None)), [mug], {"lamp": [lamp_next_door]}, scene=empty_scene([]))
    assert far.cards[0].support_relations[0].satisfied is True  # no room footprints: distance alone
