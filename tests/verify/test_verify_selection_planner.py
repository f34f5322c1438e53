"""TypedSelectionPlanner: deterministic ranking, hint follow-up, shortlist and view allocation."""

from finder.config import FinderConfig
from finder.registry import lookup
from finder.state import (
    Candidate,
    EvidenceCard,
    ExploredConstraint,
    FinderRequest,
    LoopContext,
    LoopState,
    NextLoopHints,
    SelectionPlan,
    SupportRelationEvidence,
)
from finder.verify.selection_planner import TypedSelectionPlanner


def _card(key, sat=None, det=0.8, sim=0.9, views=(), centroid=(0.0, 0.0, 0.8), **kw):
    rels = (
        []
        if sat == "none"
        else [
            SupportRelationEvidence(
                support_target="desk",
                relation="on",
                satisfied=sat,
                source="detected" if sat is not None else "unavailable",
            )
        ]
    )
    return EvidenceCard(
        candidate_key=key,
        label="mug",
        centroid=centroid,
        size=(0.1, 0.1, 0.1),
        height=0.75,
        detection_score=det,
        label_similarity=sim,
        support_relations=rels,
        views=list(views),
        **kw,
    )


def _ctx(*cards, summary=None):
    return LoopContext(
        loop_index=0,
        query="the mug on the desk",
        primary="mug",
        cards=list(cards),
        support_detection_summary=summary if summary is not None else {"desk": 2},
    )


def _state(hints=None, **kw):
    return LoopState(request=FinderRequest(query="the mug on the desk"), hints=hints, **kw)


def test_registered_and_relation_satisfying_ranked_above_violating():
    assert lookup("selection_planner", "typed") is TypedSelectionPlanner
    # the violating card has the better detector score, the relation must still win
    ctx = _ctx(_card("bad", sat=False, det=0.95), _card("good", sat=True, det=0.7))
    sp = TypedSelectionPlanner().plan(ctx, _state(), FinderConfig())
    assert sp.shortlist == ["good", "bad"]
    assert sp.planner == "typed" and "good" in sp.rationale
    assert SelectionPlan.from_json(sp.to_json()) == sp


def test_follow_up_and_deprioritised_hints_change_the_order():
    ctx = _ctx(_card("a", sat=True, det=0.8), _card("b", sat=True, det=0.75))
    plain = TypedSelectionPlanner().plan(ctx, _state(), FinderConfig())
    assert plain.shortlist == ["a", "b"]
    hinted = TypedSelectionPlanner().plan(
        ctx, _state(NextLoopHints(follow_up_candidates=["b"], deprioritized_candidates=["a"])), FinderConfig()
    )
    assert hinted.shortlist == ["b", "a"]
    assert "follow-up" in hinted.rationale and "deprioritised" in hinted.rationale


def test_explored_region_penalises_candidates_inside_it():
    ctx = _ctx(
        _card("near", sat=True, det=0.8, centroid=(1.0, 1.0, 0.8)),
        _card("far", sat=True, det=0.75, centroid=(5.0, 5.0, 0.8)),
    )
    hints = NextLoopHints(explored_constraints=[ExploredConstraint(kind="point", center=(1.1, 1.0, 0.8), radius=0.5)])
    assert TypedSelectionPlanner().plan(ctx, _state(hints), FinderConfig()).shortlist == ["far", "near"]


def test_ties_break_by_key_and_shortlist_is_capped():
    cards = [_card(k, sat=True) for k in ("d", "b", "c", "a", "e")]
    sp = TypedSelectionPlanner().plan(_ctx(*cards), _state(), FinderConfig(shortlist_size=3))
    assert sp.shortlist == ["a", "b", "c"]
    assert set(sp.view_allocation) == {"a", "b", "c"}


def test_room_binding_outside_hard_scope_ranks_last():
    from finder.state import RoomBinding

    ctx = _ctx(
        _card("out", sat=True, det=0.9, room_binding=RoomBinding(room="garage", in_hard_scope=False)),
        _card("in", sat=True, det=0.8, room_binding=RoomBinding(room="office", in_hard_scope=True)),
    )
    assert TypedSelectionPlanner().plan(ctx, _state(), FinderConfig()).shortlist == ["in", "out"]


def test_views_are_diverse_best_first_and_capped():
    card = _card("a", sat=True, views=[10, 11, 12, 30, 31, 50])
    sp = TypedSelectionPlanner(min_frame_gap=5).plan(_ctx(card), _state(), FinderConfig(views_per_candidate=3))
    assert sp.view_allocation["a"] == [10, 30, 50]


def test_views_relax_diversity_and_use_seen_candidate_frames():
    card = _card("a", sat=True, views=[10, 11])
    cand = Candidate(
        key="a",
        target="mug",
        role="primary",
        label="mug",
        centroid=(0, 0, 0.8),
        bbox_min=(0, 0, 0.7),
        bbox_max=(0.1, 0.1, 0.9),
        n_points=50,
        n_views=3,
        score=0.8,
        frame_indices=[10, 11, 40],
        representative_views=[40],
    )
    sp = TypedSelectionPlanner(min_frame_gap=5).plan(
        _ctx(card), _state(seen_candidates={"a": cand}), FinderConfig(views_per_candidate=3)
    )
    assert sp.view_allocation["a"] == [10, 40, 11]


def test_no_cards_gives_empty_plan():
    sp = TypedSelectionPlanner().plan(_ctx(), _state(), FinderConfig())
    assert sp.shortlist == [] and sp.view_allocation == {} and "no candidates" in sp.rationale
