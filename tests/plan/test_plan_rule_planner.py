"""RulePlanner: query forms, phrases, scopes and budgets, cross-loop hints, support execution."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from finder.config import FinderConfig
from finder.errors import StageError
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.plan.parse import parse_query
from finder.plan.rule_planner import RulePlanner
from finder.registry import create
from finder.scene.model import Intrinsics, Room
from finder.state import (
    Candidate,
    ExploredConstraint,
    FinderRequest,
    LoopState,
    MemoryHint,
    NextLoopHints,
    PhrasePolicy,
    ResolvedObject,
)
from support.scenes import fake_scene

ROOMS = [
    Room(name="kitchen_1", category="kitchen", box=(0, 0, 5, 5)),
    Room(name="bathroom", box=(5, 0, 8, 5)),
    Room(name="office", box=(0, 5, 5, 10)),
    Room(name="living_room", box=(5, 5, 10, 10)),
    Room(name="bedroom_2", floor=1, box=(0, 0, 5, 5), z_range=(3, 6)),
]


def _scene(rooms=ROOMS):
    return fake_scene([np.eye(4) for _ in range(4)], Intrinsics.from_fov(32, 24, 90), name="flat", rooms=list(rooms))


SCENE = _scene()
CFG = FinderConfig()


def plan(query, config=CFG, state=None, scene=SCENE, **req):
    request = FinderRequest(query=query, **req)
    return RulePlanner().plan(request, state or LoopState(request=request), scene, config)


def _all_phrase_pairs_ok(p):
    for t in p.targets:
        assert len(t.phrases) == 2 and t.phrases[0] != t.phrases[1], t


def test_registered_and_relational_query():
    assert isinstance(create("planner", "rule"), RulePlanner)
    p = plan("the blue mug on the desk next to the laptop")
    assert p.primary.name == "mug" and p.primary.attributes.color == "blue"
    assert p.primary.phrases == ["mug", "coffee mug"]
    assert [(s.name, s.relation.type) for s in p.supports] == [("desk", "on"), ("laptop", "next_to")]
    desk, laptop = p.supports
    assert desk.support_policy.semantic_type == "anchor" and desk.support_policy.execution_mode == "global"
    assert laptop.support_policy.semantic_type == "verifier"
    assert laptop.support_policy.execution_mode == "conditional"  # the colour may already single it out
    assert {"primary: blue mug", "attribute: color blue", "relation: on desk", "relation: next_to laptop"} <= set(
        p.evidence_goals
    )
    assert p.planner == "rule"
    _all_phrase_pairs_ok(p)


def test_hard_room_scope_gets_whole_budget():
    p = plan("the towel in the bathroom")
    sp = p.scope_plan
    assert [s.key for s in sp.hard_scopes] == ["room:bathroom"]
    assert sp.frame_budgets == {"room:bathroom": 200} and sp.global_reserve == 0 and not sp.soft_scopes
    # the request's room field works the same, resolving a room type to the scene's room name
    p2 = plan("the pan", room="kitchen")
    assert [s.name for s in p2.scope_plan.hard_scopes] == ["kitchen_1"]


def test_against_the_wall_is_a_primary_relation():
    p = plan("the chair against the wall")
    assert p.primary.relation.type == "against_wall" and p.primary.relation.reference == "wall"
    assert p.supports == []
    assert "relation: against_wall" in p.evidence_goals


@pytest.mark.parametrize(
    "query,primary,supports",
    [
        ("the book under the coffee table", "book", [("coffee table", "under")]),
        ("the lamp between the sofa and the armchair", "lamp", [("sofa", "between"), ("armchair", "between")]),
        ("Where is the light blue pillow lying on the couch?", "pillow", [("sofa", "on")]),
        ("find the mug to the left of the laptop", "mug", [("laptop", "left_of")]),
        ("the picture frame on the wall above the dresser", "picture frame", [("dresser", "above")]),
        ("the cup in the sink", "cup", [("sink", "inside")]),
        ("a pair of slippers by the door", "shoe", [("door", "near")]),
        ("the espresso machine on the kitchen counter", "espresso machine", [("counter", "on")]),
    ],
)
def test_query_forms(query, primary, supports):
    p = plan(query)
    assert p.primary.name == primary
    assert [(s.name, s.relation.type) for s in p.supports] == supports
    _all_phrase_pairs_ok(p)


def test_attributes_floor_and_unknown_words():
    p = plan("Find the small wooden box in the bedroom on the second floor")
    a = p.primary.attributes
    assert (a.size, a.material) == ("small", "wood")
    assert {s.key for s in p.scope_plan.hard_scopes} == {"room:bedroom_2", "floor:1"}
    q = plan("the espresso machine")
    assert q.primary.phrases == ["espresso machine", "machine"]
    assert plan("the gizmo").primary.phrases == ["gizmo", "gizmos"]
    assert parse_query("the light blue pillow").primary.attributes.color == "light blue"


def test_unknown_room_or_floor_is_an_error_naming_the_scene_rooms():
    with pytest.raises(StageError) as e:
        plan("the mug in the garage")
    assert "garage" in str(e.value) and "kitchen_1" in str(e.value) and "office" in str(e.value)
    with pytest.raises(StageError, match="floor 3"):
        plan("the lamp on the fourth floor")
    with pytest.raises(StageError, match="attic"):
        plan("the lamp", room="attic")
    # opt-out records it instead of raising; a scene without rooms always records it
    request = FinderRequest(query="the mug in the garage")
    p = RulePlanner(unknown_room="note").plan(request, LoopState(request=request), SCENE, CFG)
    assert "garage" in p.notes and not p.scope_plan.hard_scopes
    assert "no room information" in plan("the towel in the bathroom", scene=_scene(rooms=[])).notes


def test_soft_scopes_from_room_prior_with_global_reserve():
    p = plan("the pan")
    sp = p.scope_plan
    assert [s.name for s in sp.soft_scopes] == ["kitchen_1"]
    assert sp.global_reserve == round(200 * CFG.global_reserve_fraction)
    assert sp.total_budget == 200
    p2 = plan("the mug", config=CFG.with_(global_reserve_fraction=0.5, frame_cap=100))
    assert p2.scope_plan.global_reserve == 50 and p2.scope_plan.total_budget == 100
    assert p2.scope_plan.frame_budgets["room:kitchen_1"] > p2.scope_plan.frame_budgets["room:office"]
    assert plan("the gizmo").scope_plan.global_reserve == 200  # no prior: all global
    # a room word used as a modifier is a soft, not a hard, scope
    p3 = plan("the bathroom towel")
    assert not p3.scope_plan.hard_scopes and p3.scope_plan.soft_scopes[0].name == "bathroom"


def _later(request, prev, hints, seen_primary=True, loop=1):
    seen = {}
    if seen_primary:
        seen["c0"] = Candidate(
            key="c0",
            target=prev.primary.name,
            role="primary",
            label="mug",
            centroid=(0, 0, 0),
            bbox_min=(0, 0, 0),
            bbox_max=(0, 0, 0),
            n_points=10,
            n_views=1,
            score=0.5,
        )
    return LoopState(request=request, loop_index=loop, hints=hints, previous_plan=prev, seen_candidates=seen)


def test_locked_phrases_are_kept_across_loops():
    request = FinderRequest(query="the mug on the desk")
    p0 = RulePlanner().plan(request, LoopState(request=request), SCENE, CFG)
    prev = p0.model_copy(deep=True)
    prev.primary.phrases = ["tea mug", "mug"]
    hints = NextLoopHints(phrase_policy=PhrasePolicy(locked=True), preference="phrase")
    p1 = RulePlanner().plan(request, _later(request, prev, hints, seen_primary=False), SCENE, CFG)
    assert p1.primary.phrases == ["tea mug", "mug"]  # locked beats both "phrase" and zero detections


def test_retargets_after_zero_detections_or_phrase_preference():
    request = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(request, LoopState(request=request), SCENE, CFG)
    p1 = RulePlanner().plan(request, _later(request, p0, None, seen_primary=False), SCENE, CFG)
    assert p1.primary.phrases == ["cup", "drinking cup"] and "retargeted" in p1.notes
    # a phrase preference with judge-given phrases uses them
    hints = NextLoopHints(preference="phrase", phrase_policy=PhrasePolicy(primary_phrases=["beaker", "tumbler"]))
    p2 = RulePlanner().plan(request, _later(request, p0, hints), SCENE, CFG)
    assert p2.primary.phrases == ["beaker", "tumbler"]
    # routing preference with detections: phrases unchanged
    p3 = RulePlanner().plan(request, _later(request, p0, NextLoopHints(preference="routing")), SCENE, CFG)
    assert p3.primary.phrases == p0.primary.phrases
    # no feedback: hints and history are ignored
    nofb = CFG.with_(feedback=False)
    assert RulePlanner().plan(request, _later(request, p0, hints), SCENE, nofb).primary.phrases == ["mug", "coffee mug"]


def test_hints_rooms_and_explored_constraints_are_carried():
    request = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(request, LoopState(request=request), SCENE, CFG)
    c = ExploredConstraint(kind="point", center=(1.0, 1.0, 0.8), radius=0.5, reason="rejected candidate")
    hints = NextLoopHints(suggested_rooms=["living room"], explored_constraints=[c], preference="routing")
    p1 = RulePlanner().plan(request, _later(request, p0, hints), SCENE, CFG)
    assert p1.scope_plan.soft_scopes[0].name == "living_room"
    assert c in p1.scope_plan.explored_constraints
    # the next loop keeps earlier constraints
    p2 = RulePlanner().plan(request, _later(request, p1, NextLoopHints(), loop=2), SCENE, CFG)
    assert c in p2.scope_plan.explored_constraints


@pytest.mark.parametrize("mode,expected", [("global", "global"), ("local", "local_after_primary")])
def test_support_execution_forced_by_config(mode, expected):
    p = plan("the blue mug on the desk next to the laptop", config=CFG.with_(support_execution=mode))
    assert [s.support_policy.execution_mode for s in p.supports] == [expected, expected]


def test_support_execution_none_removes_supports():
    p = plan("the blue mug on the desk next to the laptop", config=CFG.with_(support_execution="none"))
    assert p.supports == [] and not any(g.startswith("relation:") for g in p.evidence_goals)
    assert "removed" in p.notes


def test_adaptive_small_anchor_is_local():
    p = plan("the pen on the book")
    assert p.supports[0].support_policy.execution_mode == "local_after_primary"
    assert 0 <= p.supports[0].support_policy.expected_value <= 1


def test_context_resolved_objects_memory_and_mentions():
    laptop = ResolvedObject(name="laptop", position=(1.0, 6.0, 0.8), room="office")
    p = plan("the mug next to the laptop", resolved_objects=[laptop])
    s = p.supports[0]
    assert s.usage == "memory_anchor" and s.support_policy.semantic_type == "memory"
    assert s.support_policy.execution_mode == "none"
    # "it" and "the same mug" refer to a resolved object; its room becomes a soft scope
    mug = ResolvedObject(name="mug", position=(6.0, 6.0, 0.8))
    p2 = plan("find it again", resolved_objects=[mug])
    assert p2.primary.name == "mug" and p2.scope_plan.soft_scopes[0].name == "living_room"
    assert plan("the same mug", resolved_objects=[laptop, mug]).primary.name == "mug"
    # "another mug" steers away from the resolved one
    p3 = plan("another mug", resolved_objects=[mug])
    assert any(c.kind == "point" and c.center == (6.0, 6.0, 0.8) for c in p3.scope_plan.explored_constraints)
    # a memory hint of the primary adds its room as a soft scope
    hint = MemoryHint(label="towel", room="kitchen_1", confidence=0.9)
    p4 = plan("the towel", memory_hints=[hint])
    assert p4.scope_plan.soft_scopes[0].name == "kitchen_1"
    # QA mentions: context only, never detected
    p5 = plan("the mug", mentioned_entities=["fridge"])
    assert p5.supports[0].usage == "context_only" and p5.supports[0].support_policy.execution_mode == "none"
    with pytest.raises(StageError, match="cannot find the object"):
        plan("it")


def test_lexicon_phrase_sets_are_exact_pairs():
    for cat in V.CATEGORIES.values():
        assert len(cat.phrases) == 2 and len(cat.alternatives) == 2, cat.name
        assert set(cat.phrases).isdisjoint(cat.alternatives), cat.name
        assert V.canonical(cat.phrases[1]) == cat.name, cat.name
    for name in ("mug", "sofa", "office chair", "tv stand", "toothbrush", "unknown thing"):
        assert len(L.phrases_for(name)) == 2 and len(L.alternative_phrases(name)) == 2
    assert L.phrases_for("sofa") == ["sofa", "couch"] and V.canonical("Couches") == "sofa"
    assert V.room_type("Living_Room") == "living room" and V.room_type("kitchen_2") == "kitchen"


_WORDS = [
    "the",
    "a",
    "blue",
    "small",
    "wooden",
    "mug",
    "sofa",
    "coffee",
    "table",
    "on",
    "next",
    "to",
    "in",
    "kitchen",
    "bathroom",
    "between",
    "and",
    "against",
    "wall",
    "under",
    "gizmo",
    "it",
    "second",
    "floor",
    "upstairs",
    "left",
    "of",
    "lamp",
    ",",
    "with",
    "handle",
    "same",
    "another",
]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(_WORDS), min_size=1, max_size=10))
def test_any_word_salad_gives_a_valid_plan_or_a_clear_error(words):
    query = " ".join(words)
    try:
        p = plan(query)
    except StageError as e:
        assert str(e)  # a clear, non-empty message (unknown floor, no object)
        return
    _all_phrase_pairs_ok(p)
    assert p.scope_plan.total_budget == CFG.frame_cap
    assert all(s.support_policy is not None for s in p.supports)


def test_numbered_rooms_resolve_by_name_then_floor_plan_order():
    assert [s.name for s in plan("the lamp in bedroom 2").scope_plan.hard_scopes] == ["bedroom_2"]
    rooms = [
        Room(name="br_west", category="bedroom", box=(0, 0, 1, 1)),
        Room(name="br_east", category="bedroom", box=(1, 0, 2, 1)),
    ]
    p = plan("the lamp in bedroom 2", scene=_scene(rooms))
    assert [s.name for s in p.scope_plan.hard_scopes] == ["br_west"]  # natural order: br_east, br_west
    both = plan("the lamp in the bedroom", scene=_scene(rooms))
    assert sorted(s.name for s in both.scope_plan.hard_scopes) == ["br_east", "br_west"]
    assert sum(both.scope_plan.frame_budgets.values()) == 200


@pytest.mark.parametrize(
    "query, target, landmark, form",
    [
        ("the vase closest to the sofa", "vase", "sofa", "superlative"),
        ("the book nearest to the lamp", "book", "lamp", "superlative"),
        ("the mug closer to the sink", "mug", "sink", "comparative"),
    ],
)
def test_superlative_proximity_names_the_target_first_not_the_landmark(query, target, landmark, form):
    """People say "the X closest to the Y": the target is X; Y is the landmark (it was once read as
    one noun phrase whose head, the landmark, became the answer). Since rankings exist, the
    proximity is a distance ranking (it used to be a "near" relation), and the landmark a
    relation-less support the ranking is measured to."""
    p = parse_query(query)
    assert p.primary.name == target and p.supports == []
    assert (p.ranking.form, p.ranking.quantity, p.ranking.order) == (form, "distance", "min")
    assert p.ranking.reference.name == landmark
    sp = plan(query)
    assert sp.ranking.reference == landmark
    ref = [s for s in sp.supports if s.name == landmark]
    assert len(ref) == 1 and ref[0].relation is None and ref[0].usage == "disambiguate"
    assert ref[0].support_policy is not None
