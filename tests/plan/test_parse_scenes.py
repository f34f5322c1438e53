"""Descriptions that set a scene before naming the object: a place first and "there's" ("between
the bed and the wardrobe there's a small rug"), a subject that names nothing and a later sentence
that names it ("the thing I need is on the desk. it's a black laptop"), a landmark the listener is
pointed at ("you know the sofa? the remote is on the arm of it")."""

from __future__ import annotations

import pytest

from finder.plan.parse import parse_query


def _read(query: str) -> tuple[str, list[tuple[str, str]]]:
    q = parse_query(query)
    assert q.primary is not None
    return q.primary.name, [(s.name, s.relation) for s in q.supports]


@pytest.mark.parametrize(
    ("query", "target", "places"),
    [
        ("between the bed and the wardrobe there's a small rug", "rug", [("bed", "between"), ("wardrobe", "between")]),
        ("under the window there's a lamp", "lamp", [("window", "under")]),
        ("the thing I need is on the desk. it's a black laptop.", "laptop", [("desk", "on")]),
        ("you know the sofa in the living room? the remote is usually on the arm of it.", "remote", [("sofa", "on")]),
        (
            "next to the bed there's a nightstand; find the lamp on it",
            "lamp",
            [("nightstand", "on"), ("bed", "next_to")],
        ),
    ],
)
def test_the_object_named_after_the_scene_is_the_target(query: str, target: str, places: list[tuple[str, str]]) -> None:
    assert _read(query) == (target, places)


def test_a_description_of_its_own_object_keeps_it() -> None:
    # ScanRefer's way: the first sentence's object is the target, later ones place others by "it"
    assert _read("this is a sofa. the remote is on the arm of it.") == ("sofa", [("remote", "holds")])
    assert _read("this is a brown chair. a table is in front of it.")[0] == "chair"


@pytest.mark.parametrize(
    ("query", "target", "landmark"),
    [
        ("there is a bed with a lamp next to it. find the lamp.", "lamp", "bed"),  # before: the bed
        ("the cabinet is white. on top of it is a microwave. find the microwave.", "microwave", "cabinet"),
    ],
)
def test_a_later_request_naming_an_object_said_before_makes_it_the_target(
    query: str, target: str, landmark: str
) -> None:
    q = parse_query(query)
    assert q.primary is not None and q.primary.name == target
    assert [s.name for s in q.supports] == [landmark]
    assert q.primary.attributes.color is None  # "white" was the cabinet's


def test_i_need_asks_for_the_object_placed_by_it():
    q = parse_query("the desk is by the window. i need the lamp on it.")  # before: the desk, holding a lamp
    assert (
        q.primary is not None
        and q.primary.name == "lamp"
        and [(s.name, s.relation) for s in q.supports] == [("desk", "on")]
    )
    assert parse_query("the mug is blue. i need it.").primary.name == "mug"
