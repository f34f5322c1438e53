"""A colour the target is said not to be ("the mug that isn't white", "the non-white mug", "not
the white one"): ``TargetAttributes.not_color``, never the colour itself."""

from __future__ import annotations

import pytest

from finder.api import Finder
from finder.cli import describe_plan, plan_query
from finder.config import preset
from finder.find_cli import demo_scene_path
from finder.language.vocab import colour_fit
from finder.plan.parse import parse_query
from finder.scene import load_scene
from finder.state import FinderRequest


@pytest.mark.parametrize(
    "query",
    [
        "the mug that isn't white",
        "the mug which is not white",
        "the non-white mug",
        "not the white mug",
        "the mug, not the white one",
        "the mug. it is not white.",
    ],
)
def test_a_colour_said_not_to_be_is_no_colour_of_the_target(query):
    a = parse_query(query).primary.attributes
    assert a.not_color == "white" and a.color is None and "white" not in a.other


def test_a_colour_in_a_relative_clause_is_the_targets():
    a = parse_query("the mug that is white").primary.attributes
    assert a.color == "white" and not a.other


def test_a_size_or_material_said_not_to_be_is_a_detail():
    assert parse_query("the chair that is not wooden").primary.attributes.other == ["not wooden"]
    assert parse_query("the mug that is not big").primary.attributes.size is None


def test_the_measured_colour_fits_the_reverse_way():
    assert colour_fit("white", None, "white") == "mismatch"
    assert colour_fit("blue", None, "white") == "strong"
    assert colour_fit(None, None, "white") == "unclear"
    assert colour_fit("blue", "blue", None) == "strong" and colour_fit("blue", None, None) == "unclear"


def test_the_plan_shows_it():
    assert any("color not white" in line for line in describe_plan(plan_query("the mug that isn't white")))


@pytest.mark.parametrize(
    "query, room", [("the mug that isn't blue", "living_room"), ("the mug, not the pink one", "kitchen")]
)
def test_the_loop_finds_the_other_colour(query, room):
    scene = load_scene(demo_scene_path())
    res = Finder(preset("adaptive")).find(scene, FinderRequest(query=query))
    want = [o for o in scene.objects if o.category == "mug" and o.room == room]
    assert res.status == "found" and len(want) == 1
    assert sum((a - b) ** 2 for a, b in zip(res.centroid, want[0].centroid)) ** 0.5 < 0.5
