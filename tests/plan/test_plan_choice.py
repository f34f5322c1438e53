"""Choice questions: two objects of different kinds offered as the answer, compared on a measure."""

import numpy as np
import pytest

from finder.api import Finder
from finder.config import FinderConfig
from finder.evidence.cards import default_label_similarity, label_similarity
from finder.find_cli import demo_scene_path
from finder.plan.hints import detection_phrases
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.scene import load_scene
from finder.state import FinderRequest, LoopState, SearchPlan, TargetSpec
from finder.verify.facts import wrong_category


@pytest.mark.parametrize(
    "query, target, choices, quantity",
    [
        ("which is closer to the sofa, the lamp or the chair?", "lamp", ["chair"], "distance"),
        ("is the mug or the bowl bigger", "mug", ["bowl"], "volume"),
        ("which is taller: the lamp or the plant?", "lamp", ["plant"], "height"),
        ("which one is nearer the window, the plant or the lamp", "plant", ["lamp"], "distance"),
        ("of the kettle and the toaster, which one is smaller?", "kettle", ["toaster"], "volume"),
        ("Which is further from the door? The bed or the wardrobe?", "bed", ["wardrobe"], "distance"),
    ],
)
def test_choice_is_read_with_both_objects_and_the_measure(query, target, choices, quantity):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert [c.name for c in p.choices] == choices
    assert p.ranking is not None and p.ranking.quantity == quantity
    assert any("a choice between" in n for n in p.notes)


@pytest.mark.parametrize(
    "query",
    ["the mug and the plate on the table", "the red mug or the blue mug", "the salt and pepper", "the lamp"],
)
def test_no_choice_without_or_or_comparison_between_kinds(query):
    assert parse_query(query).choices == []


def test_colon_lead_with_a_comparison_is_not_dropped_as_chat():
    p = parse_query("which is taller: the lamp or the plant?")
    assert p.ranking is not None and p.ranking.word == "taller"
    assert parse_query("quick question: the red mug").dropped == ["quick", "question"]


def _plan(query: str) -> SearchPlan:
    scene = load_scene(demo_scene_path())
    req = FinderRequest(query=query)
    return RulePlanner().plan(req, LoopState(request=req), scene, FinderConfig())


def test_plan_searches_both_categories_and_either_answers():
    plan = _plan("which is closer to the tv, the sofa or the armchair?")
    assert plan.primary.name == "sofa" and plan.primary.any_of == ["armchair"]
    assert plan.ranking is not None and plan.ranking.reference == "tv"
    phrases = detection_phrases(plan.primary, FinderConfig())
    assert "armchair" in phrases and "sofa" in phrases
    assert label_similarity(default_label_similarity, "armchair", plan.primary) == 1.0
    assert wrong_category("armchair", plan) is None
    assert wrong_category("bookshelf", plan) is not None  # a third kind is still not an answer
    plain = TargetSpec(name="sofa", role="primary", phrases=["sofa", "couch"])
    assert label_similarity(default_label_similarity, "armchair", plain) < 0.55


@pytest.mark.parametrize(
    "query, want",
    [
        ("which is closer to the tv, the sofa or the armchair?", 17),  # armchair 1.8 m, sofa 3.0 m
        ("which is closer to the sofa, the armchair or the tv?", 17),
        ("the teapot or the bowl, which one is bigger", 71),
        ("which is taller: the wardrobe or the bed?", 4),
    ],
)
def test_choice_answered_by_the_measure_on_the_demo_scene(query, want):
    scene = load_scene(demo_scene_path())
    res = Finder().find(scene, FinderRequest(query=query))
    assert res.status == "found" and res.centroid is not None
    gt = next(o for o in scene.objects if o.id == want)
    centre = (np.asarray(gt.bbox_min) + np.asarray(gt.bbox_max)) / 2
    assert np.linalg.norm(np.asarray(res.centroid) - centre) < 0.6


def test_a_choice_by_a_measure_we_lack_says_so_and_searches_both():
    p = parse_query("which is softer, the pillow or the towel?")
    assert p.primary is not None and p.primary.name == "pillow" and [c.name for c in p.choices] == ["towel"]
    assert any("softer" in n and "no stage measures" in n for n in p.notes)


@pytest.mark.parametrize("lead", ["one more thing", "quick one", "quick question"])
def test_chat_leads_before_a_colon_are_still_dropped(lead):
    p = parse_query(f"{lead}: the sideboard in the bathroom")
    assert p.primary is not None and p.primary.name == "sideboard" and p.choices == []


@pytest.mark.parametrize(
    "query, word, quantity, order",
    [
        ("which one is less tall: the fridge or the stove?", "shorter", "height", "min"),
        ("the least tall lamp", "shortest", "height", "min"),
        ("the chair less far from the door", "nearer", "distance", "min"),
        ("the least big box", "smallest", "volume", "min"),
    ],
)
def test_less_and_least_grade_the_opposite_way(query, word, quantity, order):
    r = parse_query(query).ranking
    assert r is not None and (r.word, r.quantity, r.order) == (word, quantity, order)


def test_the_two_of_a_between_compared_by_a_ranking_are_a_choice():
    p = parse_query("between the shoe rack and the potted plant, show me the taller one")
    assert p.primary is not None and p.primary.name == "shoe rack"
    assert [c.name for c in p.choices] == ["potted plant"] and p.supports == []
    kept = parse_query("the tallest lamp between the sofa and the chair")  # a third object: landmarks
    assert kept.primary.name == "lamp" and [s.relation for s in kept.supports] == ["between", "between"]


def test_a_ranking_said_inside_a_partitive_still_compares_the_choice():
    p = parse_query("which of the two is nearer the window, the desk or the bookshelf?")
    assert p.primary is not None and p.primary.name == "desk" and [c.name for c in p.choices] == ["bookshelf"]
    assert p.ranking is not None and p.ranking.word == "nearer" and p.ranking.reference.name == "window"
