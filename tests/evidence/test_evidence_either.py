"""Landmarks said as alternatives, "or" between them ("the lamp on the table or near the sofa"):
the target need meet one of them (``RelationSpec.either``, ``finder.evidence.cards.either_place``)."""

from __future__ import annotations

import pytest

from finder.cli import describe_plan
from finder.config import FinderConfig
from finder.evidence.cards import GeometricEvidenceBuilder
from finder.evidence.readback import measured_false
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.scene.model import Intrinsics, Room
from finder.state import (
    FinderRequest,
    LoopState,
    RelationSpec,
    SearchPlan,
    SupportPolicy,
    TargetSpec,
)
from support.scenes import fake_scene
from support.stage_inputs import box_candidate as cand

K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
SCENE = fake_scene([], K, name="t", rooms=[Room(name="living_1", category="living room", box=(0, 0, 9, 5))])


def support(name, relation, either=None):
    return TargetSpec(
        name=name,
        role="support",
        phrases=[name, name],
        relation=RelationSpec(type=relation, reference=name, either=either),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )


TABLE = cand("T", (0.0, 0.0, 0.0), (1.0, 1.0, 0.7), "table", "support")
SOFA = cand("S", (6.0, 3.0, 0.0), (8.0, 4.0, 0.8), "sofa", "support")
ON_TABLE = cand("L0", (0.3, 0.3, 0.7), (0.6, 0.6, 1.2), "lamp")
BY_SOFA = cand("L1", (5.4, 3.2, 0.0), (5.8, 3.6, 1.5), "lamp")
NEITHER = cand("L2", (3.0, 4.0, 0.0), (3.3, 4.3, 1.5), "lamp")


def _cards(*supports):
    plan = SearchPlan(
        primary=TargetSpec(name="lamp", role="primary", phrases=["lamp", "light"]), supports=list(supports)
    )
    ctx = GeometricEvidenceBuilder().build(
        SCENE,
        FinderRequest(query="q"),
        plan,
        [ON_TABLE, BY_SOFA, NEITHER],
        {"table": [TABLE], "sofa": [SOFA]},
        0,
        FinderConfig(),
    )
    return plan, {c.candidate_key: c for c in ctx.cards}


def held(card):
    return {r.support_target: r.satisfied for r in card.support_relations}


def test_either_place_answers_and_neither_is_contradicted():
    plan, by = _cards(support("table", "on"), support("sofa", "near", either="table"))
    assert held(by["L0"]) == {"table": True, "sofa": None}  # on the table: not being by the sofa is no failure
    assert held(by["L1"]) == {"table": None, "sofa": True}
    assert held(by["L2"]) == {"table": False, "sofa": False}  # neither place: both fail
    assert not measured_false(by["L0"], plan) and not measured_false(by["L1"], plan)
    assert measured_false(by["L2"], plan)


def test_without_either_both_places_are_required():
    plan, by = _cards(support("table", "on"), support("sofa", "near"))
    assert held(by["L0"]) == {"table": True, "sofa": False}
    assert measured_false(by["L0"], plan)


@pytest.mark.parametrize(
    "query, expected",
    [
        ("the book on the desk or the nightstand", [("desk", None), ("nightstand", "desk")]),
        ("the mug on the table or maybe on the counter", [("table", None), ("counter", "table")]),
        ("the keys, either on the table or in the bowl", [("table", None), ("bowl", "table")]),
        # not alternatives: joined by "and", denied, or the two ends of a "between"
        ("the mug on the desk and the shelf", [("desk", None), ("shelf", None)]),
        ("the mug not on the desk or the shelf", [("desk", None), ("shelf", None)]),
        ("the chair between the table and the window", [("table", None), ("window", None)]),
    ],
)
def test_the_reader_marks_alternatives(query, expected):
    q = parse_query(query)
    assert [(s.name, s.either) for s in q.supports] == expected


def test_the_plan_carries_the_alternative_and_shows_it():
    req = FinderRequest(query="the book on the desk or the nightstand")
    plan = RulePlanner().plan(req, LoopState(request=req), None, FinderConfig())
    night = next(s for s in plan.supports if s.name == "nightstand")
    assert night.relation is not None and night.relation.either == "desk"
    assert any("or else desk" in line for line in describe_plan(plan))
