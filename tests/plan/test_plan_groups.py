"""Group words (issue 26, item 5): isolation and centrality rankings over the target's own
category, and membership of a pair / group, read from the tables of ``finder.plan.grammar`` and
carried into ``SearchPlan.ranking`` / ``SearchPlan.group``."""

from __future__ import annotations

import pytest

from finder.cli import describe_plan
from finder.config import FinderConfig
from finder.models.responses import PlannerResponse
from finder.plan import grammar as G
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.state import FinderRequest, GroupSpec, LoopState, SearchPlan


def plan(query: str) -> SearchPlan:
    request = FinderRequest(query=query)
    return RulePlanner().plan(request, LoopState(request=request), None, FinderConfig())


@pytest.mark.parametrize(
    "query, target",
    [
        ("the lone stool", "stool"),
        ("the solitary armchair", "armchair"),
        ("the lonely plant in the corner", "plant"),
        ("the isolated chair near the window", "chair"),
        ("the stool on its own", "stool"),
        ("the chair by itself", "chair"),
        ("the lamp that stands alone", "lamp"),
        ("the stool apart from the others", "stool"),
        ("the chair away from the other chairs", "chair"),
        ("find the mug sitting all alone", "mug"),
    ],
)
def test_isolation_words_rank_by_isolation_max(query, target):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert p.ranking is not None and (p.ranking.quantity, p.ranking.order) == ("isolation", "max")
    assert not p.primary.attributes.other  # read, not left as an unverifiable detail
    assert not any(s.name in ("own", "others", "itself") for s in p.supports)


@pytest.mark.parametrize(
    "query, target, group",
    [
        ("the middle chair of the row", "chair", None),
        ("the middle chair in the row", "chair", None),
        ("the chair in the middle of the row", "chair", None),
        ("the stool in the centre of the line", "stool", None),
        ("the middle one of the three chairs", "chair", 3),
        ("the middle of the three stools", "stool", 3),
        ("the chair between the other two", "chair", None),
        ("the lamp in the middle", "lamp", None),
        ("the central armchair", "armchair", None),
    ],
)
def test_centrality_words_rank_by_centrality_min(query, target, group):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert p.ranking is not None and (p.ranking.quantity, p.ranking.order) == ("centrality", "min")
    assert p.ranking.group == group
    assert not p.supports and not p.primary.attributes.other


@pytest.mark.parametrize(
    "query, target, kind, size, strict",
    [
        ("one of the twin lamps", "lamp", "pair", 2, True),
        ("one of the two lamps", "lamp", "pair", 2, True),
        ("one of the pair of chairs", "chair", "pair", 2, True),
        ("either of the two mugs", "mug", "pair", 2, True),
        ("either of the nightstands", "nightstand", "pair", 2, True),
        ("the twin lamps", "lamp", "pair", 2, True),
        ("any of the three stools", "stool", "group", 3, True),
        ("one of the matching chairs", "chair", "group", None, True),
        ("whichever of the four mugs", "mug", "group", 4, False),
        ("the only lamp on the desk", "lamp", "only", None, False),
    ],
)
def test_membership_words_read_a_group(query, target, kind, size, strict):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert p.group is not None and (p.group.kind, p.group.size, p.group.strict) == (kind, size, strict)
    assert not p.primary.attributes.other
    assert not any(n.startswith("not read") for n in p.notes)


def test_whichever_keeps_its_superlative_and_reads_the_size_as_a_hint():
    p = plan("whichever of the four mugs is furthest from the kettle")
    assert p.primary.name == "mug"
    assert p.ranking is not None and (p.ranking.quantity, p.ranking.order, p.ranking.reference) == (
        "distance",
        "max",
        "kettle",
    )
    assert p.group == GroupSpec(kind="group", size=4, strict=False, word="whichever of the four")
    assert "not read" not in p.notes


@pytest.mark.parametrize(
    "query, target",
    [
        ("the middle of the table", "table"),  # a part of the table (PART_NOUNS)
        ("the cup in the middle of the table", "cup"),  # a place on the table
        ("the chair in the middle of the room", "chair"),  # the room as a landmark
        ("the single bed", "bed"),  # a category of its own
        ("the smaller of the two vases", "vase"),  # a comparative's group, not a pair
        ("the rug in the center of the living room", "rug"),
        ("the one of the two vases in the living room that is nearer to the clock", "vase"),  # a comparative
    ],
)
def test_other_readings_of_the_same_words_are_not_taken(query, target):
    p = parse_query(query)
    assert p.primary is not None and p.primary.name == target
    assert p.ranking is None or p.ranking.quantity not in ("isolation", "centrality")
    assert p.group is None or p.group.kind is None
    if query.startswith("the smaller"):
        assert p.ranking is not None and p.ranking.group == 2


def test_plan_carries_ranking_and_group_and_parse_prints_them():
    p = plan("one of the twin lamps")
    assert p.group is not None and p.group.kind == "pair" and p.group.size == 2 and p.ranking is None
    lines = describe_plan(p)
    assert any(line.startswith("group: pair, size 2, chained within 2.5 m") for line in lines)
    lone = plan("the lone stool")
    assert lone.ranking is not None and lone.ranking.quantity == "isolation" and lone.group is None
    assert "ranking: superlative isolation max ('lone')" in describe_plan(lone)
    middle = plan("the middle one of the three chairs")
    assert middle.ranking is not None and middle.ranking.quantity == "centrality" and middle.ranking.group == 3


def test_an_explicit_ranking_wins_over_a_group_word_and_says_so():
    p = plan("the lone chair closest to the door")
    assert p.ranking is not None and p.ranking.quantity == "distance"
    assert "group word 'lone' not applied" in p.notes


def test_group_words_are_grammar_words_and_the_llm_schema_takes_a_group():
    assert {"lone", "solitary", "middle", "twin", "whichever", "only"} <= G.GRAMMAR_WORDS
    schema = PlannerResponse.model_json_schema()
    assert "group" in schema["properties"]
    assert "isolation" in str(schema) and "centrality" in str(schema)


def test_a_later_sentence_can_say_the_group():
    p = parse_query("I'm looking for a lamp. It is one of the twin lamps by the bed.")
    assert p.primary is not None and p.primary.name == "lamp"
    assert p.group is not None and p.group.kind == "pair"


def test_the_llm_planner_carries_a_group_and_a_group_ranking(tiny_scene):
    from finder.plan.llm_planner import LLMPlanner
    from support.fake_openai import FakeOpenAI, opts

    answer = {
        "primary": {"name": "lamp", "phrases": ["lamp", "bedside lamp"]},
        "ranking": {"form": "superlative", "quantity": "isolation", "order": "max", "word": "lone"},
        "group": {"kind": "pair", "size": 2, "word": "one of the twin"},
    }
    req = FinderRequest(query="one of the twin lamps")
    with FakeOpenAI([{"json": answer}]) as f:
        p = LLMPlanner(model="openai", model_options=opts(f.url)).plan(
            req, LoopState(request=req), tiny_scene, FinderConfig()
        )
    assert p.planner == "llm"
    assert p.group == GroupSpec(kind="pair", size=2, word="one of the twin")
    assert p.ranking is not None and p.ranking.quantity == "isolation"


def test_beside_a_superlative_a_stated_size_is_only_a_hint():
    p = parse_query("one of the three chairs closest to the door")
    assert p.ranking is not None and p.ranking.quantity == "distance"
    assert p.group is not None and (p.group.kind, p.group.size, p.group.strict) == ("group", 3, False)


def test_how_a_group_stands_is_the_group_itself():
    p = parse_query("of the three counters in a row in the kitchen, the middle one")
    assert p.primary is not None and p.primary.name == "counter" and not p.supports
    assert p.ranking is not None and p.ranking.quantity == "centrality"
    q = parse_query("either of the two toys next to each other in the living room")
    assert q.primary is not None and q.primary.name == "toy" and not q.supports
    assert q.group is not None and q.group.kind == "pair"
