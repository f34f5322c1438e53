"""EvidenceJudge (Loop-Judgment Prompt rules) and HeuristicJudge (the "Rule Judge" ablation)."""

from hypothesis import given, settings
from hypothesis import strategies as st

from finder.config import FinderConfig
from finder.registry import lookup
from finder.state import (
    EvidenceCard,
    FinderRequest,
    JudgeDecision,
    LoopContext,
    LoopState,
    NextLoopHints,
    RelationSpec,
    RoomBinding,
    Scope,
    ScopePlan,
    SearchPlan,
    SelectionPlan,
    SelectionResult,
    SupportPolicy,
    SupportRelationEvidence,
    TargetAttributes,
    TargetSpec,
    Verification,
)
from finder.verify.rule_judge import EvidenceJudge, HeuristicJudge
from finder.verify.rule_selector import EvidenceSelector

REQ = FinderRequest(query="the blue mug on the desk")
CFG = FinderConfig(max_loops=3)


def _plan(hard_room=None, mode="global"):
    primary = TargetSpec(
        name="mug", role="primary", phrases=["mug", "coffee mug"], attributes=TargetAttributes(color="blue")
    )
    desk = TargetSpec(
        name="desk",
        role="support",
        phrases=["desk", "work table"],
        usage="disambiguate",
        relation=RelationSpec(type="on"),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode=mode, expected_value=0.7),
    )
    scopes = ScopePlan(hard_scopes=[Scope(kind="room", name=hard_room)] if hard_room else [])
    return SearchPlan(primary=primary, supports=[desk], scope_plan=scopes)


def _card(
    key,
    color="blue",
    det=0.8,
    sim=0.9,
    sat=True,
    source="detected",
    room=None,
    in_hard=None,
    centroid=(0.0, 2.0, 0.8),
    views=(3, 9),
    label="mug",
):
    rel = SupportRelationEvidence(
        support_target="desk",
        relation="on",
        satisfied=sat,
        source=source,
        distance=0.01 if sat else (0.9 if sat is False else None),
    )
    return EvidenceCard(
        candidate_key=key,
        label=label,
        centroid=centroid,
        size=(0.1, 0.1, 0.12),
        height=0.74,
        color_name=color,
        detection_score=det,
        label_similarity=sim,
        support_relations=[rel],
        room_binding=RoomBinding(room=room, in_hard_scope=in_hard),
        views=list(views),
    )


def _run(cards, loop=0, desk_found=1, plan=None, judge=None, state=None, verifications=None, selected="auto"):
    plan = plan or _plan()
    ctx = LoopContext(
        loop_index=loop, query=REQ.query, primary="mug", cards=cards, support_detection_summary={"desk": desk_found}
    )
    sp = SelectionPlan(shortlist=[c.candidate_key for c in cards], view_allocation={c.candidate_key: [] for c in cards})
    sel = EvidenceSelector().select(None, REQ, plan, ctx, sp, {})
    if verifications is not None:
        sel = SelectionResult(selected=None if selected == "auto" else selected, verifications=verifications)
    state = state or LoopState(request=REQ)
    state = state.model_copy(update={"loop_index": loop})
    d = (judge or EvidenceJudge()).judge(REQ, plan, ctx, sel, state, CFG)
    assert JudgeDecision.from_json(d.to_json()) == d
    assert 0.0 <= d.confidence <= 1.0 and d.reason
    return d


def test_registered_names():
    assert lookup("judge", "evidence") is EvidenceJudge
    assert lookup("judge", "heuristic") is HeuristicJudge


def test_accepts_clear_winner():
    d = _run([_card("red", color="red", det=0.95), _card("blue", det=0.7)])
    assert (d.action, d.selected) == ("accept", "blue")
    assert d.confidence > 0.6 and "blue is strongest" in d.reason


def test_single_viable_candidate_with_relation_and_room_is_accepted():
    d = _run([_card("only", room="office", in_hard=True)], plan=_plan(hard_room="office"))
    assert (d.action, d.selected) == ("accept", "only") and "only viable" in d.reason


def test_indistinguishable_top_candidates_are_query_ambiguity():
    d = _run([_card("m2"), _card("m1")])
    assert (d.action, d.selected) == ("accept", "m1")  # equal scores: ties by key
    assert "ambiguity" in d.reason


def test_zero_detections_continue_with_both_preference():
    d = _run([], loop=0, state=LoopState(request=REQ, explored_frames=[5, 1]))
    assert d.action == "continue" and d.selected is None
    assert d.hints.preference == "both" and d.hints.phrase_policy.locked is False
    assert d.hints.phrase_policy.primary_phrases == []  # the planner owns the lexicon
    frames = [c for c in d.hints.explored_constraints if c.kind == "frames"]
    assert frames[0].frame_indices == [1, 5]
    assert NextLoopHints.from_json(d.hints.to_json()) == d.hints


def test_zero_detections_abort_when_budget_exhausted():
    d = _run([], loop=CFG.max_loops - 1)
    assert d.action == "abort" and "'mug'" in d.reason and "budget of 3 loop(s) exhausted" in d.reason


def test_all_contradicted_with_budget_continues_routing_with_locked_phrases():
    cards = [_card("red", color="red"), _card("off", sat=False, centroid=(3.0, 1.0, 0.8))]
    d = _run(cards, loop=1)
    assert d.action == "continue"
    h = d.hints
    assert h.preference == "routing" and h.phrase_policy.locked
    assert h.phrase_policy.primary_phrases == ["mug", "coffee mug"]
    assert h.phrase_policy.support_phrases == {"desk": ["desk", "work table"]}
    assert set(h.deprioritized_candidates) == {"red", "off"} and h.follow_up_candidates == []
    points = [c for c in h.explored_constraints if c.kind == "point"]
    assert {p.center for p in points} == {(0.0, 2.0, 0.8), (3.0, 1.0, 0.8)} and all(p.radius >= 0.3 for p in points)
    assert any(c.kind == "frames" and c.frame_indices == [3, 9] for c in h.explored_constraints)


def test_all_contradicted_at_last_loop_aborts_with_reasons():
    d = _run(
        [_card("far", sat=False, source="detected"), _card("red", color="red", sat=False, source="detected")], loop=2
    )
    assert d.action == "abort" and "not blue" in d.reason and "not on desk" in d.reason


def test_colour_only_contradiction_at_last_loop_accepts_with_low_confidence():
    # colour is a pixel estimate; when it is the only thing against every candidate, the
    # budget is spent, the best candidate is returned, flagged by a low confidence
    d = _run([_card("red", color="red"), _card("green", color="green", det=0.5)], loop=2)
    assert (d.action, d.selected) == ("accept", "red") and d.confidence <= 0.2 and "colour" in d.reason
    assert _run([_card("red", color="red")], loop=0).action == "continue"


def test_room_outside_hard_scope_blocks_and_suggests_the_scope():
    d = _run([_card("g", room="garage", in_hard=False)], plan=_plan(hard_room="office"))
    assert d.action == "continue" and d.hints.suggested_rooms == ["office"]
    assert d.hints.deprioritized_candidates == ["g"]


def test_undetected_support_is_unavailable_not_negative():
    # the builder marks relations to an undetected support unavailable; even a stray
    # "violated" flag must not count when the summary says the desk was seen nowhere
    for sat, source in ((None, "unavailable"), (False, "detected")):
        d = _run([_card("m", sat=sat, source=source)], desk_found=0)
        assert (d.action, d.selected) == ("accept", "m"), d.reason
    d = _run([_card("m", sat=None, source="unavailable")], desk_found=0, loop=2)
    assert d.action == "accept"


def test_undetected_support_with_several_viable_retargets_support_once():
    cards = [_card("a", sat=None, source="unavailable"), _card("b", sat=None, source="unavailable", det=0.6)]
    d = _run(cards, desk_found=0)
    assert d.action == "continue" and "not detected anywhere" in d.reason
    h = d.hints
    assert h.deprioritized_candidates == [] and set(h.follow_up_candidates) == {"a", "b"}
    assert h.preference == "phrase"  # the desk was searched globally: its phrases failed
    assert h.phrase_policy.locked and "desk" not in h.phrase_policy.support_phrases
    assert any("retarget support 'desk'" in n for n in h.notes)
    # next loop: the retarget was tried and the desk is still missing -> no second retarget, other
    # frames instead; at the last loop the best is accepted
    d2 = _run(cards, desk_found=0, loop=1, state=LoopState(request=REQ, hints=h))
    assert d2.action == "continue" and d2.hints.preference == "routing"
    assert not any("retarget support 'desk'" in n for n in d2.hints.notes)
    d3 = _run(cards, desk_found=0, loop=2, state=LoopState(request=REQ, hints=h))
    assert d3.action == "accept" and d3.selected == "a"
    local = _run(cards, desk_found=0, plan=_plan(mode="local_after_primary"))
    assert local.action == "continue" and local.hints.preference == "routing"


def test_indistinguishable_candidates_whose_landmark_was_seen_nowhere_are_looked_at_again():
    """Two equal plates "on the counter" while no counter was seen (its retarget already tried):
    the ambiguity is not shown yet, so the judge looks from other frames while budget remains."""
    cards = [_card("a", sat=None, source="unavailable"), _card("b", sat=None, source="unavailable")]
    tried = _run(cards, desk_found=0).hints
    d = _run(cards, desk_found=0, loop=1, state=LoopState(request=REQ, hints=tried))
    assert d.action == "continue" and "'desk' has not been seen" in d.reason
    assert d.hints.preference == "routing" and set(d.hints.follow_up_candidates) == {"a", "b"}
    last = _run(cards, desk_found=0, loop=2, state=LoopState(request=REQ, hints=tried))
    assert last.action == "accept" and "ambiguity" in last.reason


def test_close_candidates_not_all_satisfying_constraints_continue_for_follow_up():
    # b looks better but its relation is unmeasured although the desk was detected; a is on the desk
    # (a's label is no known category: a weaker type match, yet not another category)
    cards = [_card("a", color="teal", sim=0.6, det=0.5, label="beaker"), _card("b", sat=None, det=0.9)]
    d = _run(cards)
    assert d.action == "continue" and d.hints.preference == "routing" and d.hints.phrase_policy.locked
    assert set(d.hints.follow_up_candidates) == {"a", "b"}
    assert _run(cards, loop=2).action == "accept"


def test_history_stability_halves_the_winning_margin():
    v = [
        Verification(candidate_key="a", object_type_match="strong", color_match="strong"),
        Verification(candidate_key="b", object_type_match="strong", color_match="strong"),
    ]
    cards = [_card("a", det=1.0, sat=None), _card("b", det=0.55, sat=None)]  # lead 0.0675, below 0.10
    unstable = _run(cards, verifications=v, loop=1, state=LoopState(request=REQ, best_history=["b", "a"]))
    assert unstable.action == "continue"  # "a" is this loop's entry, "b" was last loop's best
    stable = _run(cards, verifications=v, loop=1, state=LoopState(request=REQ, best_history=["a"]))
    assert (stable.action, stable.selected) == ("accept", "a") and "previous loop" in stable.reason


verif = st.builds(
    Verification,
    candidate_key=st.sampled_from(["a", "b", "c"]),
    object_type_match=st.sampled_from(["strong", "partial", "weak", "mismatch", "unclear"]),
    color_match=st.sampled_from(["strong", "partial", "weak", "mismatch", "unclear"]),
)
card_args = st.tuples(st.sampled_from([True, False, None]), st.floats(0, 1), st.sampled_from([True, False, None]))


@settings(max_examples=60, deadline=None)
@given(st.lists(card_args, max_size=3), st.lists(verif, max_size=3), st.integers(0, 1), st.integers(0, 2))
def test_never_continues_at_last_loop(args, vers, desk, loop):
    cards = [_card(k, sat=s, det=d, in_hard=h) for k, (s, d, h) in zip("abc", args)]
    keys = {c.candidate_key for c in cards}
    d = _run(cards, loop=loop, desk_found=desk, verifications=[v for v in vers if v.candidate_key in keys])
    if loop == CFG.max_loops - 1:
        assert d.action != "continue"
    if d.action == "accept":
        assert d.selected in keys


def test_heuristic_judge():
    j = HeuristicJudge()
    d = _run([_card("red", color="red")], judge=j)  # accepts even a contradicted selection
    assert (d.action, d.selected, d.judge) == ("accept", "red", "heuristic")
    assert _run([], judge=j, loop=1).action == "continue"
    assert _run([], judge=j, loop=2).action == "abort"


def test_a_candidate_of_another_category_is_never_accepted():
    """Neither a landmark ("the mug on the table" must not answer the table) nor another known
    category is the answer, however strong its evidence; a synonym of the target is."""
    table = _card("t", det=1.0, label="table")
    d = _run([table])
    assert d.action != "accept" or d.selected != "t"
    assert any("landmark 'table'" in n or "is a table" in n for n in [d.reason, *(d.hints.notes if d.hints else [])])
    cup = _card("c", det=1.0, label="cup")
    assert _run([cup], loop=2).action == "abort"  # the last loop: nothing of the right category
    assert _run([_card("m", det=1.0, label="coffee mug")], loop=2).selected == "m"


def test_a_count_not_reached_yet_looks_again_and_is_accepted_at_the_end():
    """ "the desk with three mugs": two seen so far on the best candidate is not a contradiction
    (a detector misses small objects) but not an answer either while loops remain."""

    def counted(key, seen):
        card = _card(key, sat=None)
        rel = card.support_relations[0].model_copy(
            update={"distance": 0.0, "metrics": {"count_satisfying": float(seen), "count_wanted": 3.0}}
        )
        return card.model_copy(update={"support_relations": [rel]})

    cards = [counted("two-seen", 2), counted("one-seen", 1)]
    d = _run(cards, loop=0)
    assert d.action == "continue" and d.selected == "two-seen" and "not settled" in d.reason
    assert set(d.hints.follow_up_candidates) == {"two-seen", "one-seen"}
    d = _run(cards, loop=CFG.max_loops - 1)
    assert (d.action, d.selected) == ("accept", "two-seen")  # nearest count first at the end


def test_of_several_candidates_between_the_landmarks_the_most_central_ranks_first():
    from finder.verify.facts import relation_term

    def between(key, offset):
        card = _card(key)
        rel = card.support_relations[0].model_copy(update={"relation": "between", "distance": offset})
        return card.model_copy(update={"support_relations": [rel]})

    ctx = LoopContext(loop_index=0, query="q", primary="mug", cards=[], support_detection_summary={"desk": 1})
    central, aside = between("central", 0.05), between("aside", 0.4)
    assert relation_term(central, ctx) > relation_term(aside, ctx) > 0.9
    d = _run([aside, central], plan=_plan())
    assert d.selected == "central"
