"""Superlatives / comparatives / ordinals ranked across candidates, tolerant relations, negation,
counts, viewer-frame depth order and corners; the judge's ranking rules."""

from __future__ import annotations

import numpy as np
import pytest
from test_evidence import ROOMS, K, cand

from finder.config import FinderConfig
from finder.evidence import relations as rel
from finder.evidence.cards import GeometricEvidenceBuilder
from finder.state import (
    FinderRequest,
    LoopState,
    RankingSpec,
    RelationSpec,
    SearchPlan,
    SelectionResult,
    SupportPolicy,
    TargetSpec,
    Verification,
)
from finder.verify.facts import contradictions, too_close_to_call
from finder.verify.rule_judge import EvidenceJudge
from support.scenes import fake_scene, upright_pose

CFG = FinderConfig()
T = rel.RelationThresholds()


def lamp(key, height, x, label="lamp"):
    return cand(key, (x, 1.0, 0.0), (x + 0.3, 1.3, height), target="lamp", label=label, views=(0,))


def ref_support(name, relation=None):
    return TargetSpec(
        name=name,
        role="support",
        usage="disambiguate" if relation is None else "detect",
        phrases=[name, name],
        relation=relation,
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )


def lamp_plan(ranking, *supports):
    primary = TargetSpec(name="lamp", role="primary", phrases=["lamp", "floor lamp"])
    return SearchPlan(primary=primary, supports=list(supports), ranking=ranking)


def build(p, primaries, supports=None, scene=None):
    scene = scene if scene is not None else fake_scene([], K, name="t", rooms=list(ROOMS))
    return GeometricEvidenceBuilder().build(scene, FinderRequest(query="q"), p, primaries, supports or {}, 0, CFG)


TALLEST = RankingSpec(form="superlative", quantity="height", order="max", word="tallest")
LAMPS = [lamp("lamp-a", 0.6, 1.0), lamp("lamp-b", 1.6, 2.0), lamp("lamp-c", 1.1, 3.0)]


def test_superlative_ranks_every_candidate_and_shortlists_the_extreme():
    ctx = build(lamp_plan(TALLEST), LAMPS)
    by = {c.candidate_key: c for c in ctx.cards}
    assert [by[k].ranking.position for k in ("lamp-b", "lamp-c", "lamp-a")] == [1, 2, 3]
    assert by["lamp-b"].quantities["height"] == pytest.approx(1.6)
    assert by["lamp-b"].ranking.decisive is True and by["lamp-b"].ranking.n_ranked == 3
    assert ctx.cards[0].candidate_key == "lamp-b"  # the ranking term decides the order
    p = lamp_plan(TALLEST)
    assert "tallest" in contradictions(by["lamp-a"], Verification(candidate_key="lamp-a"), p, ctx)[0]
    assert not contradictions(by["lamp-b"], Verification(candidate_key="lamp-b"), p, ctx)


def test_smallest_by_volume_and_ordinal_second():
    small = RankingSpec(form="superlative", quantity="volume", order="min", word="smallest")
    ctx = build(lamp_plan(small), LAMPS)
    assert ctx.cards[0].candidate_key == "lamp-a"
    second = RankingSpec(form="ordinal", quantity="height", order="max", index=2, word="second tallest")
    ctx = build(lamp_plan(second), LAMPS)
    assert ctx.cards[0].candidate_key == "lamp-c"


def test_too_close_to_call_is_not_decisive():
    close = [lamp("lamp-a", 1.50, 1.0), lamp("lamp-b", 1.52, 2.0), lamp("lamp-c", 0.5, 3.0)]
    ctx = build(lamp_plan(TALLEST), close)
    top = ctx.cards[0]
    assert top.candidate_key == "lamp-b" and top.ranking.decisive is False
    assert too_close_to_call(top, lamp_plan(TALLEST))
    runner_up = next(c for c in ctx.cards if c.candidate_key == "lamp-a")
    assert not contradictions(runner_up, Verification(candidate_key="lamp-a"), lamp_plan(TALLEST), ctx)


def test_pool_leaves_out_other_categories_and_violated_relations():
    desk = cand("desk-0", (0.8, 0.8, 0.0), (2.5, 1.5, 0.75), target="desk", role="support")
    on_desk = cand("lamp-d", (1.0, 1.0, 0.76), (1.2, 1.2, 1.2), target="lamp")
    tall_floor = lamp("lamp-f", 1.8, 4.0)
    sofa = lamp("sofa-0", 2.5, 6.0, label="sofa")
    p = lamp_plan(TALLEST, ref_support("desk", RelationSpec(type="on", reference="desk")))
    ctx = build(p, [on_desk, tall_floor, sofa], {"desk": [desk]})
    by = {c.candidate_key: c for c in ctx.cards}
    assert by["lamp-d"].ranking.position == 1 and by["lamp-d"].ranking.n_ranked == 1
    assert by["lamp-f"].ranking.position is None and "fails 'on desk'" in by["lamp-f"].ranking.reason
    assert by["sofa-0"].ranking.position is None and "category" in by["sofa-0"].ranking.reason


def test_nearest_and_farthest_measure_the_gap_to_the_reference():
    door = cand("door-0", (0.0, 0.0, 0.0), (0.1, 1.0, 2.0), target="door", role="support")
    chairs = [
        cand("chair-0", (0.5, 0.2, 0.0), (0.9, 0.6, 0.9), target="chair"),
        cand("chair-1", (2.5, 0.2, 0.0), (2.9, 0.6, 0.9), target="chair"),
        cand("chair-2", (4.0, 0.2, 0.0), (4.4, 0.6, 0.9), target="chair"),
    ]
    for order, want in (("min", "chair-0"), ("max", "chair-2")):
        spec = RankingSpec(form="superlative", quantity="distance", order=order, reference="door")
        p = SearchPlan(
            primary=TargetSpec(name="chair", role="primary", phrases=["chair", "seat"]),
            supports=[ref_support("door")],
            ranking=spec,
        )
        ctx = build(p, chairs, {"door": [door]})
        assert ctx.cards[0].candidate_key == want
        assert ctx.cards[0].support_relations == []  # the reference carries no relation of its own
    ctx = build(p, chairs, {"door": []})
    assert all(c.ranking.position is None and "not detected" in c.ranking.reason for c in ctx.cards)
    assert any("support 'door' not detected: distance" in n for n in ctx.relation_summaries)


def test_under_tolerates_overlapping_boxes_but_not_objects_on_top():
    desk = cand("desk", (0.0, 0.0, 0.0), (1.4, 0.7, 0.76), target="desk", role="support")
    drawers = cand("drawers", (0.9, 0.05, 0.0), (1.35, 0.65, 0.80), target="cabinet")  # reaches 4 cm above the top
    mug = cand("mug", (0.5, 0.3, 0.76), (0.6, 0.4, 0.86))
    assert rel.under(drawers, desk, T)[0] is True
    assert rel.under(drawers, desk, T)[2]["below_fraction"] == pytest.approx(0.95)
    assert rel.under(mug, desk, T)[0] is False


def test_under_a_wall_object_whose_thin_footprint_lies_over_the_target():
    """ "the sink under the mirror" / "There is a mirror above it.": the mirror's footprint is a
    strip along the wall, a small part of the sink's, but lies over it."""
    sink = cand("sink", (0.0, 0.0, 0.0), (0.5, 0.45, 0.9), target="sink")
    mirror = cand("mirror", (0.05, 0.0, 1.2), (0.45, 0.03, 1.8), target="mirror", role="support")
    beside = cand("mirror-2", (0.8, 0.0, 1.2), (1.2, 0.03, 1.8), target="mirror", role="support")
    assert rel.under(sink, mirror, T)[0] is True
    assert rel.under(sink, beside, T)[0] is False


def test_negated_and_counted_relations():
    table = cand("table", (0.0, 0.0, 0.0), (1.2, 0.8, 0.75), target="table", role="support")
    far = cand("table-2", (5.0, 0.0, 0.0), (6.2, 0.8, 0.75), target="table", role="support")
    at_table = cand("chair-0", (1.3, 0.2, 0.0), (1.7, 0.6, 0.9), target="chair")
    alone = cand("chair-1", (3.0, 3.0, 0.0), (3.4, 3.4, 0.9), target="chair")
    neg = TargetSpec(
        name="table",
        role="support",
        phrases=["table", "table"],
        relation=RelationSpec(type="near", reference="table", negated=True),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )
    p = SearchPlan(primary=TargetSpec(name="chair", role="primary", phrases=["chair", "seat"]), supports=[neg])
    ctx = build(p, [at_table, alone], {"table": [table, far]})
    by = {c.candidate_key: c.support_relations[0] for c in ctx.cards}
    assert by["chair-1"].satisfied is True and by["chair-1"].negated
    assert by["chair-0"].satisfied is False
    assert ctx.cards[0].candidate_key == "chair-1"
    # counts: "the table with two chairs"
    chairs = [at_table, cand("chair-2", (-0.5, 0.2, 0.0), (-0.1, 0.6, 0.9), target="chair", role="support")]
    counted = TargetSpec(
        name="chair",
        role="support",
        phrases=["chair", "seat"],
        relation=RelationSpec(type="near", reference="chair", count=2),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )
    p = SearchPlan(primary=TargetSpec(name="table", role="primary", phrases=["table", "desk"]), supports=[counted])
    ctx = build(p, [table, far], {"chair": chairs})
    by = {c.candidate_key: c.support_relations[0] for c in ctx.cards}
    assert by["table"].satisfied is True and by["table"].metrics["count_satisfying"] == 2
    assert by["table-2"].satisfied is False


def test_holds_counts_what_rests_on_or_in_the_target():
    shelf = cand("shelf", (0.0, 0.0, 0.0), (1.0, 0.4, 1.8), target="bookshelf")
    other = cand("shelf-2", (2.0, 0.0, 0.0), (3.0, 0.4, 1.8), target="bookshelf")

    def book(key, x, z):
        return cand(key, (x, 0.05, z), (x + 0.2, 0.3, z + 0.25), target="book", role="support")

    books = [book(f"book-{k}", 0.1 + 0.3 * k, 0.4 * k + 0.4) for k in range(3)]
    books += [book("book-9", 1.1, 0.0), book("book-5", 2.2, 0.4)]  # on the floor beside it; on the other
    ok, _, m = rel.holds(shelf, books[0], rel.RelationThresholds())
    assert ok is True and m["contained_fraction"] == 1.0
    assert rel.holds(shelf, books[3], rel.RelationThresholds())[0] is False
    assert rel.count_satisfying("holds", shelf, books, rel.RelationThresholds()) == (3, 0)

    def counted(n):
        spec = TargetSpec(
            name="book",
            role="support",
            phrases=["book", "novel"],
            relation=RelationSpec(type="holds", reference="book", count=n),
            support_policy=SupportPolicy(
                semantic_type="verifier", execution_mode="local_after_primary", expected_value=0.7
            ),
        )
        p = SearchPlan(
            primary=TargetSpec(name="bookshelf", role="primary", phrases=["bookshelf", "bookcase"]), supports=[spec]
        )
        return {
            c.candidate_key: c.support_relations[0].satisfied for c in build(p, [shelf, other], {"book": books}).cards
        }

    assert counted(3) == {"shelf": True, "shelf-2": None}  # one book seen on the other: maybe more unseen
    assert counted(2) == {"shelf": False, "shelf-2": None}  # three is not two


def test_in_front_of_and_behind_in_the_viewer_frame():
    pose = upright_pose(np.pi / 2, t=(0.3, -3.0, 1.2))  # looking along +y
    near = cand("near", (0.0, -0.8, 0.0), (0.4, -0.4, 0.9), target="chair")
    desk = cand("desk", (-0.2, 0.0, 0.0), (0.8, 0.6, 0.75), target="desk", role="support")
    dz = rel.pair_metrics(near, desk, pose)["camera_dz"]
    assert dz < 0  # the chair is nearer to the viewer
    assert rel.depth_order("in_front_of", pose)(near, desk, T)[0] is True
    assert rel.depth_order("behind", pose)(near, desk, T)[0] is False
    assert rel.depth_order("behind", pose)(desk, near, T)[0] is True
    assert rel.depth_order("behind", None)(desk, near, T)[0] is None


def test_corner_needs_two_perpendicular_walls():
    a = np.array([[0.0, 0.0], [0.0, 0.0]])
    b = np.array([[5.0, 0.0], [0.0, 4.0]])
    in_corner = cand("plant", (0.1, 0.1, 0.0), (0.5, 0.5, 1.0), target="plant")
    on_wall = cand("plant-2", (2.0, 0.1, 0.0), (2.4, 0.5, 1.0), target="plant")
    assert rel.corner(in_corner, (a, b), T)[0] is True
    assert rel.corner(on_wall, (a, b), T)[0] is False
    assert rel.corner(in_corner, (np.zeros((0, 2)), np.zeros((0, 2))), T)[0] is None


def _judge(p, ctx, loop_index=0, history=()):
    sel = SelectionResult(
        selected=ctx.cards[0].candidate_key,
        verifications=[Verification(candidate_key=c.candidate_key) for c in ctx.cards],
    )
    state = LoopState(request=FinderRequest(query="q"), loop_index=loop_index, best_history=list(history))
    return EvidenceJudge().judge(FinderRequest(query="q"), p, ctx, sel, state, CFG)


def test_judge_confirms_a_superlative_then_accepts_and_reports_ambiguity():
    p = lamp_plan(TALLEST)
    ctx = build(p, LAMPS)
    first = _judge(p, ctx)
    assert first.action == "continue" and first.hints.follow_up_candidates == ["lamp-b"]
    assert first.hints.preference == "routing"
    again = _judge(p, ctx, loop_index=1, history=["lamp-b"])
    assert again.action == "accept" and again.selected == "lamp-b" and "tallest" in again.reason
    two = SearchPlan(
        primary=p.primary, ranking=RankingSpec(form="comparative", quantity="height", order="max", group=2)
    )
    ctx2 = build(two, LAMPS[:2])
    assert _judge(two, ctx2).action == "accept"  # the group of two is complete
    close = [lamp("lamp-a", 1.50, 1.0), lamp("lamp-b", 1.52, 2.0)]
    ctx3 = build(p, close)
    assert _judge(p, ctx3).action == "continue"
    last = _judge(p, ctx3, loop_index=CFG.max_loops - 1)
    assert last.action == "abort" and "too close to call" in last.reason


def test_a_landmark_candidate_that_is_the_primary_itself_is_ignored():
    backpack = cand("backpack-0", (1.0, 1.0, 0.0), (1.4, 1.3, 0.5), target="backpack")
    as_bag = cand("bag-0", (1.01, 1.0, 0.0), (1.4, 1.31, 0.49), target="bag", role="support")  # the same object
    far_bag = cand("bag-1", (4.0, 1.0, 0.0), (4.4, 1.3, 0.4), target="bag", role="support")
    shelf = cand("shelf", (0.0, 0.0, 0.0), (1.0, 0.4, 1.8), target="bookshelf", role="support")
    book = cand("book", (0.2, 0.1, 0.9), (0.5, 0.3, 1.1), target="book")
    assert rel.same_object(backpack, as_bag) and not rel.same_object(backpack, far_bag)
    assert not rel.same_object(book, shelf)  # inside a box is not the box
    neg = rel.best_pairwise("next_to", backpack, [as_bag, far_bag], T, negated=True)
    assert neg is not None and neg[0].key == "bag-1" and neg[1][0] is True  # not next to the other bag
    assert rel.best_pairwise("next_to", backpack, [as_bag], T) is None


def test_wrong_category_allows_a_more_specific_kind_only():
    from finder.verify.facts import wrong_category

    def plan_for(name):
        return SearchPlan(primary=TargetSpec(name=name, role="primary", phrases=[name, name]))

    assert wrong_category("coffee table", plan_for("table")) is None  # a coffee table is a table
    assert wrong_category("plant", plan_for("potted plant")) is not None  # not every plant is potted
    assert wrong_category("sofa", plan_for("chair")) is not None


def test_a_ranking_prefers_the_exact_category_over_more_specific_kinds():
    floor_lamp = lamp("floor-0", 1.9, 5.0, label="floor lamp")
    ctx = build(lamp_plan(TALLEST), [*LAMPS, floor_lamp])
    by = {c.candidate_key: c for c in ctx.cards}
    assert ctx.cards[0].candidate_key == "lamp-b" and by["lamp-b"].ranking.n_ranked == 3
    assert by["floor-0"].ranking.position is None and "kind of 'lamp'" in by["floor-0"].ranking.reason
    only_floor = build(lamp_plan(TALLEST), [floor_lamp, lamp("floor-1", 1.2, 6.0, label="floor lamp")])
    assert only_floor.cards[0].candidate_key == "floor-0"  # no plain lamp seen: the kinds are ranked


# ---------------------------------------------------------------- viewer-frame order and ordinal references
LEFTMOST = RankingSpec(form="superlative", quantity="lateral", order="min", word="leftmost")


def _seen(c, frames):
    return c.model_copy(update={"frame_indices": list(frames)})


def _row(views_a, views_b):
    """Two lamps along the y axis seen from the west: left (camera x < 0) is +y."""
    return [
        _seen(cand("lamp-a", (3.0, 1.0, 0.0), (3.3, 1.3, 1.0), target="lamp"), views_a),
        _seen(cand("lamp-b", (3.0, -1.3, 0.0), (3.3, -1.0, 1.0), target="lamp"), views_b),
    ]


def test_lateral_ranks_in_a_view_showing_the_candidates_together():
    west = upright_pose(0.0, (0.0, 0.0, 1.2))  # looking +x: lamp-a (+y) on the left
    scene = fake_scene([west], K, name="t", rooms=list(ROOMS))
    by = {c.candidate_key: c.ranking for c in build(lamp_plan(LEFTMOST), _row((0,), (0,)), scene=scene).cards}
    assert by["lamp-a"].position == 1 and by["lamp-a"].decisive is True
    # detected apart: frame 0, looking west close to lamp-b, detected lamp-b only and faces only
    # it (in that camera lamp-b is the left one); frame 1 detected lamp-a only but faces both
    east = upright_pose(np.pi, (4.5, -1.15, 1.2))
    scene = fake_scene([east, west], K, name="t", rooms=list(ROOMS))
    by = {c.candidate_key: c.ranking for c in build(lamp_plan(LEFTMOST), _row((1,), (0,)), scene=scene).cards}
    assert by["lamp-a"].position == 1 and by["lamp-a"].decisive is True
    # a lamp behind the camera of the pair's view, detected only by a camera looking the other
    # way: its place in the pair's view is extrapolated, so no comparison with it is decisive
    poses = [upright_pose(0.0, (0.0, 0.0, 1.2)), upright_pose(np.pi, (0.0, 0.0, 1.2))]
    scene = fake_scene(poses, K, name="t", rooms=list(ROOMS))
    behind = _seen(cand("lamp-c", (-3.3, 2.0, 0.0), (-3.0, 2.3, 1.0), target="lamp"), (1,))
    by = {
        c.candidate_key: c.ranking for c in build(lamp_plan(LEFTMOST), [*_row((0,), (0,)), behind], scene=scene).cards
    }
    assert by["lamp-c"].position == 1 and by["lamp-c"].decisive is False  # 2.15 m left of lamp-a, unseen together
    assert by["lamp-a"].decisive is False


def test_an_ordinal_counts_from_one_landmark():
    """ "the second lamp from the sofa": the sofa nearest the lamps, not another sofa that is
    nearer to one of them."""
    second = RankingSpec(
        form="ordinal", quantity="distance", order="min", index=2, word="second from", reference="sofa"
    )
    lamps = [lamp("lamp-a", 1.0, 1.0), lamp("lamp-b", 1.0, 2.5), lamp("lamp-c", 1.0, 4.5)]
    sofas = [
        cand("sofa-0", (0.0, 1.0, 0.0), (0.8, 1.3, 0.8), target="sofa", role="support"),  # the lamps' sofa
        cand("sofa-1", (5.6, 1.0, 0.0), (6.4, 1.3, 0.8), target="sofa", role="support"),  # one room on
    ]
    ctx = build(lamp_plan(second, ref_support("sofa")), lamps, {"sofa": sofas})
    by = {c.candidate_key: c.ranking for c in ctx.cards}
    assert by["lamp-b"].position == 2 and by["lamp-b"].decisive is True
    assert by["lamp-c"].position == 3  # 3.7 m from sofa-0, though 0.8 m from sofa-1
    nearest = RankingSpec(form="superlative", quantity="distance", order="min", word="nearest", reference="sofa")
    by = {
        c.candidate_key: c.ranking for c in build(lamp_plan(nearest, ref_support("sofa")), lamps, {"sofa": sofas}).cards
    }
    assert by["lamp-c"].value == pytest.approx(0.8)  # a superlative keeps the nearest-reference reading


def test_a_colour_named_ranks_only_the_candidates_not_measured_as_another_colour():
    from finder.evidence.ranking import rank_cards

    cards = build(lamp_plan(TALLEST), LAMPS).cards
    colours = {"lamp-a": "red", "lamp-b": "blue", "lamp-c": "red"}  # the tallest lamp is blue
    cards = [c.model_copy(update={"color_name": colours[c.candidate_key]}) for c in cards]
    by_key = {c.key: c for c in LAMPS}
    red = {c.candidate_key: c.ranking for c in rank_cards(TALLEST, cards, by_key, [], {}, colour="red")}
    assert red["lamp-c"].position == 1 and red["lamp-c"].decisive and red["lamp-c"].n_ranked == 2
    assert red["lamp-b"].position is None and "blue is not red" in red["lamp-b"].reason
    plain = {c.candidate_key: c.ranking for c in rank_cards(TALLEST, cards, by_key, [], {})}
    assert plain["lamp-b"].position == 1 and plain["lamp-c"].position == 2  # no colour named: all ranked
    navy = {c.candidate_key: c.ranking for c in rank_cards(TALLEST, cards, by_key, [], {}, colour="navy")}
    assert navy["lamp-b"].position == 1  # navy is near blue: not a mismatch, still ranked
