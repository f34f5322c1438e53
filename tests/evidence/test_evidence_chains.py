"""Two-hop relations: a relative clause on a landmark is read both ways (finder.evidence.chains)."""

from __future__ import annotations

import pytest

from finder.config import FinderConfig
from finder.evidence.cards import GeometricEvidenceBuilder
from finder.evidence.chains import UNMARKED_HOP, attachment_weight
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
from finder.verify.facts import relation_term
from support.scenes import fake_scene
from support.stage_inputs import box_candidate as cand

K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
SCENE = fake_scene([], K, name="t", rooms=[Room(name="living_1", category="living room", box=(0, 0, 9, 5))])


def support(name, relation, of=None, negated=False):
    return TargetSpec(
        name=name,
        role="support",
        phrases=[name, name],
        relation=RelationSpec(type=relation, reference=name, of=of, negated=negated),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.7),
    )


# two tables; a long one touching the sofa with a lamp at its far end (1.6 m from the sofa), a small
# one across the room with its own lamp
SOFA = cand("S", (0.0, 0.0, 0.0), (2.0, 0.9, 0.8), "sofa", "support")
LONG_TABLE = cand("T0", (2.1, 0.0, 0.0), (4.4, 0.8, 0.7), "table", "support")
FAR_TABLE = cand("T1", (7.0, 3.0, 0.0), (7.6, 3.6, 0.7), "table", "support")
LAMP_FAR_END = cand("L0", (4.0, 0.2, 0.7), (4.3, 0.5, 1.2), "lamp")
LAMP_OTHER = cand("L1", (7.2, 3.2, 0.7), (7.4, 3.4, 1.2), "lamp")


def _cards(p: SearchPlan):
    supports = {"table": [LONG_TABLE, FAR_TABLE], "sofa": [SOFA]}
    ctx = GeometricEvidenceBuilder().build(
        SCENE, FinderRequest(query="q"), p, [LAMP_FAR_END, LAMP_OTHER], supports, 0, FinderConfig()
    )
    return {c.candidate_key: c for c in ctx.cards}


def _plan(*supports):
    return SearchPlan(
        primary=TargetSpec(name="lamp", role="primary", phrases=["lamp", "light"]), supports=list(supports)
    )


def test_clause_on_the_landmark_is_measured_through_it():
    by = _cards(_plan(support("table", "on"), support("sofa", "near", of="table")))
    near = next(r for r in by["L0"].support_relations if r.support_target == "sofa")
    # the lamp itself is 2 m from the sofa: the one-hop reading fails, the two-hop one holds
    assert near.satisfied is True and near.metrics["one_hop"] == 0.0 and near.metrics["two_hop"] == 1.0
    assert near.support_candidate_key == "S via T0"
    other = next(r for r in by["L1"].support_relations if r.support_target == "sofa")
    assert other.satisfied is False and other.metrics["two_hop"] == 0.0


def test_without_the_clause_reading_the_far_lamp_fails():
    by = _cards(_plan(support("table", "on"), support("sofa", "near")))
    near = next(r for r in by["L0"].support_relations if r.support_target == "sofa")
    assert near.satisfied is False and "two_hop" not in near.metrics


def test_a_negated_clause_on_the_landmark():
    by = _cards(_plan(support("table", "on"), support("sofa", "near", of="table", negated=True)))
    far = next(r for r in by["L1"].support_relations if r.support_target == "sofa")
    assert far.satisfied is True and far.metrics["one_hop"] == 1.0 and far.metrics["two_hop"] == 1.0
    # the lamp at the far end is not near the sofa, but its table is: only one reading holds
    end = next(r for r in by["L0"].support_relations if r.support_target == "sofa")
    assert end.satisfied is True and end.metrics["one_hop"] == 1.0 and end.metrics["two_hop"] == 0.0
    assert by["L1"].rank_score > by["L0"].rank_score  # right however the clause is read


@pytest.mark.parametrize(
    "query, host, landmark",
    [
        ("the lamp on the table that stands by the sofa", "table", "sofa"),
        ("the cup on the shelf which is next to the window", "shelf", "window"),
        ("a pillow on the bed that is under the window", "bed", "window"),
        ("the book on the desk that's not near the bed", "desk", "bed"),
    ],
)
def test_relative_clause_after_a_landmark_is_read_as_its_clause(query, host, landmark):
    p = parse_query(query)
    clause = next(s for s in p.supports if s.name == landmark)
    assert clause.of == host
    assert any("both readings" in n for n in p.notes)
    req = FinderRequest(query=query)
    plan = RulePlanner().plan(req, LoopState(request=req), None, FinderConfig())
    assert next(s for s in plan.supports if s.name == landmark).relation.of == host


@pytest.mark.parametrize(
    "query",
    [
        "the chair that is next to the table",
        "the mug on the table that is red",
        "the lamp on the table and by the sofa",  # joined by "and": both of the lamp
        "the lamp on the table, by the sofa",
        "the lamp by the sofa on the table",  # a proximity phrase first: no holder to describe
        "the lamp on the table not by the sofa",
    ],
)
def test_no_clause_on_a_landmark_without_a_relative_pronoun_after_it(query):
    assert all(s.of is None for s in parse_query(query).supports)


@pytest.mark.parametrize(
    "query, host, landmark",
    [
        ("the lamp on the table by the sofa", "table", "sofa"),
        ("the book sitting on the coffee table beside the pillow", "coffee table", "pillow"),
        ("the mug inside the cabinet next to the sink", "cabinet", "sink"),
    ],
)
def test_a_proximity_phrase_right_after_a_holder_is_read_both_ways_unmarked(query, host, landmark):
    p = parse_query(query)
    clause = next(s for s in p.supports if s.name == landmark)
    assert (clause.of, clause.unmarked) == (host, True)
    req = FinderRequest(query=query)
    plan = RulePlanner().plan(req, LoopState(request=req), None, FinderConfig())
    rel = next(s for s in plan.supports if s.name == landmark).relation
    assert (rel.of, rel.unmarked) == (host, True)


def test_an_unmarked_phrase_prefers_the_targets_own_reading():
    # "the lamp on the table by the sofa": L0 stands on the table that touches the sofa but is itself
    # 2 m from it; a lamp by the sofa on that table (L2) bears it out itself and must win
    lamp_by_sofa = cand("L2", (2.2, 0.2, 0.7), (2.5, 0.5, 1.2), "lamp")
    p = _plan(support("table", "on"), support("sofa", "near", of="table"))
    p.supports[1].relation.unmarked = True
    supports = {"table": [LONG_TABLE, FAR_TABLE], "sofa": [SOFA]}
    ctx = GeometricEvidenceBuilder().build(
        SCENE, FinderRequest(query="q"), p, [LAMP_FAR_END, lamp_by_sofa, LAMP_OTHER], supports, 0, FinderConfig()
    )
    by = {c.candidate_key: c for c in ctx.cards}
    far = next(r for r in by["L0"].support_relations if r.support_target == "sofa")
    own = next(r for r in by["L2"].support_relations if r.support_target == "sofa")
    assert far.satisfied is True and far.metrics["unmarked"] == 1.0 and far.metrics["one_hop"] == 0.0
    assert attachment_weight(far) == UNMARKED_HOP and attachment_weight(own) == 1.0
    assert by["L2"].rank_score > by["L0"].rank_score
    assert relation_term(by["L2"], ctx) > relation_term(by["L0"], ctx) > 0  # the judge's strength agrees
    # with the relative pronoun, either reading counts alike in the judge's strength
    p.supports[1].relation.unmarked = False
    ctx = GeometricEvidenceBuilder().build(
        SCENE, FinderRequest(query="q"), p, [LAMP_FAR_END, lamp_by_sofa], supports, 0, FinderConfig()
    )
    by = {c.candidate_key: c for c in ctx.cards}
    assert relation_term(by["L2"], ctx) == relation_term(by["L0"], ctx)


@pytest.mark.parametrize(
    "query", ["the book on the table that has the lamp on it", "the book on the table with a lamp on it"]
)
def test_what_a_holder_has_may_be_the_holders_and_is_read_both_ways(query):
    # "with a lamp on it" after "on the table": the table holds the lamp (the book does not), so a
    # book on the table holding the lamp is borne out by the table's reading and never contradicted
    p = parse_query(query)
    clause = next(s for s in p.supports if s.name == "lamp")
    assert (clause.relation, clause.of, clause.unmarked) == ("holds", "table", True)
    book = cand("B", (2.4, 0.1, 0.7), (2.7, 0.4, 0.75), "book")
    plan = SearchPlan(
        primary=TargetSpec(name="book", role="primary", phrases=["book", "book"]),
        supports=[support("table", "on"), support("lamp", "holds", of="table")],
    )
    plan.supports[1].relation.unmarked = True
    supports = {"table": [LONG_TABLE, FAR_TABLE], "lamp": [LAMP_FAR_END]}
    ctx = GeometricEvidenceBuilder().build(SCENE, FinderRequest(query="q"), plan, [book], supports, 0, FinderConfig())
    held = next(r for r in ctx.cards[0].support_relations if r.support_target == "lamp")
    assert held.satisfied is True and held.metrics["one_hop"] == 0.0
