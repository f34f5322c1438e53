"""A local relation's landmark detected nowhere, not even in the candidate's own searched views, is
not at its side (finder.verify.facts.landmark_unseen): "the box on the side table" where no side
table stands is not answered by a box, and the landmark's phrases are retargeted once first."""

from finder.config import FinderConfig
from finder.state import (
    EvidenceCard,
    FinderRequest,
    LoopContext,
    LoopState,
    RelationSpec,
    SearchPlan,
    SelectionPlan,
    SupportPolicy,
    SupportRelationEvidence,
    TargetSpec,
    Verification,
)
from finder.verify.facts import core_constraints_ok, find_contradictions, landmark_unseen
from finder.verify.rule_judge import EvidenceJudge
from finder.verify.rule_selector import EvidenceSelector

REQ = FinderRequest(query="the box on the side table")
CFG = FinderConfig(max_loops=3)


def _plan(relation="on"):
    table = TargetSpec(
        name="side table",
        role="support",
        phrases=["side table", "end table"],
        relation=RelationSpec(type=relation),
        support_policy=SupportPolicy(semantic_type="anchor", execution_mode="local_after_primary", expected_value=0.8),
    )
    return SearchPlan(primary=TargetSpec(name="box", role="primary", phrases=["box", "carton"]), supports=[table])


def _card(views=(1, 2, 3, 4), relation="on", negated=False):
    rel = SupportRelationEvidence(
        support_target="side table", relation=relation, satisfied=None, negated=negated, source="unavailable"
    )
    return EvidenceCard(
        candidate_key="box-0",
        label="box",
        centroid=(0.0, 0.0, 0.5),
        size=(0.3, 0.3, 0.3),
        height=0.5,
        detection_score=0.8,
        label_similarity=1.0,
        n_views=len(views),
        views=list(views),
        support_relations=[rel],
    )


def _ctx(cards, searched=(1, 2, 3, 4, 5), found=0, loop=0):
    return LoopContext(
        loop_index=loop,
        query=REQ.query,
        primary="box",
        cards=cards,
        support_detection_summary={"side table": found},
        searched_views={"side table": list(searched)},
    )


def test_a_landmark_missing_from_the_candidates_own_views_contradicts_a_local_relation():
    card, ctx, plan = _card(), _ctx([_card()]), _plan()
    assert landmark_unseen(card, card.support_relations[0], ctx) == 4
    texts = [c.text for c in find_contradictions(card, Verification(candidate_key="box-0"), plan, ctx)]
    assert texts == ["no side table in the 4 views of it searched for one"]
    assert not core_constraints_ok(card, ctx)


def test_it_needs_enough_searched_views_a_local_relation_and_a_landmark_seen_nowhere():
    rel = _card().support_relations[0]
    assert landmark_unseen(_card(), rel, _ctx([], searched=(1, 2))) == 0  # two of its views searched
    assert landmark_unseen(_card(), rel, _ctx([], found=2)) == 0  # a side table was seen somewhere
    near = _card(relation="near")
    assert landmark_unseen(near, near.support_relations[0], _ctx([near])) == 0  # "near" may be out of view
    neg = _card(negated=True)
    assert landmark_unseen(neg, neg.support_relations[0], _ctx([neg])) == 0  # "not on a side table"
    assert core_constraints_ok(_card(), _ctx([], searched=(1, 2)))  # unavailable evidence is not negative


def _judge(loop, state=None):
    plan, cards = _plan(), [_card()]
    ctx = _ctx(cards, loop=loop)
    sp = SelectionPlan(shortlist=["box-0"], view_allocation={"box-0": []})
    sel = EvidenceSelector().select(None, REQ, plan, ctx, sp, {})
    state = (state or LoopState(request=REQ)).model_copy(update={"loop_index": loop})
    return EvidenceJudge().judge(REQ, plan, ctx, sel, state, CFG)


def test_the_judge_retargets_the_landmark_once_then_reports_not_found():
    d = _judge(0)
    assert d.action == "continue" and d.hints is not None and d.hints.retarget_supports == ["side table"]
    assert "side table" not in d.hints.phrase_policy.support_phrases  # freed: the planner retargets it
    again = _judge(1, LoopState(request=REQ, hints=d.hints))
    assert again.action == "continue" and again.hints is not None and again.hints.retarget_supports == []
    last = _judge(2)
    assert last.action == "abort" and "no side table in the 4 views" in last.reason
