"""The judge's fourth decision (issue 31): clarify when the top candidates stay tied, only with
config ``ask`` "auto"; "never" (the default) keeps every decision as it was."""

import pytest

from finder.config import FinderConfig
from finder.state import (
    EvidenceCard,
    FinderRequest,
    GroupEvidence,
    GroupSpec,
    JudgeDecision,
    LoopContext,
    LoopState,
    RankEvidence,
    RankingSpec,
    SearchPlan,
    SelectionPlan,
    TargetAttributes,
    TargetSpec,
)
from finder.verify.rule_judge import EvidenceJudge
from finder.verify.rule_selector import EvidenceSelector

REQ = FinderRequest(query="the chair")
ASK = FinderConfig(max_loops=3, ask="auto")
NEVER = FinderConfig(max_loops=3)


def _plan(**kw) -> SearchPlan:
    return SearchPlan(primary=TargetSpec(name="chair", role="primary", phrases=["chair", "seat"]), **kw)


def _card(key, det=0.8, x=0.0, **kw) -> EvidenceCard:
    return EvidenceCard(
        candidate_key=key,
        label="chair",
        centroid=(x, 1.0, 0.45),
        size=(0.5, 0.5, 0.9),
        height=0.0,
        detection_score=det,
        label_similarity=1.0,
        views=[1, 2],
        **kw,
    )


def _judge(cards, config, plan=None, loop=0) -> JudgeDecision:
    plan = plan or _plan()
    ctx = LoopContext(loop_index=loop, query=REQ.query, primary="chair", cards=cards)
    sp = SelectionPlan(shortlist=[c.candidate_key for c in cards], view_allocation={c.candidate_key: [] for c in cards})
    sel = EvidenceSelector().select(None, REQ, plan, ctx, sp, {})
    state = LoopState(request=REQ, loop_index=loop)
    d = EvidenceJudge().judge(REQ, plan, ctx, sel, state, config)
    assert JudgeDecision.from_json(d.to_json()) == d
    return d


def test_tied_candidates_ask_back_with_auto_and_accept_with_never():
    cards = [_card("c1"), _card("c2", det=0.79, x=3.0), _card("c3", det=0.78, x=6.0)]
    never = _judge(cards, NEVER)
    assert never.action == "accept" and "query ambiguity" in never.reason
    d = _judge(cards, ASK)
    assert d.action == "clarify" and d.options == ["c1", "c2", "c3"]
    assert d.selected == "c1" and "asking which one is meant" in d.reason


def test_a_clear_winner_is_accepted_even_with_auto():
    d = _judge([_card("c1", det=0.95), _card("c2", det=0.1, x=3.0)], ASK)
    assert (d.action, d.selected) == ("accept", "c1")


def test_a_single_candidate_is_never_a_question():
    assert _judge([_card("c1")], ASK, loop=1).action == "accept"
    assert _judge([_card("c1")], NEVER).action == "accept"


def test_a_first_loop_with_one_candidate_looks_once_more_before_accepting_with_auto():
    d = _judge([_card("c1")], ASK)
    assert d.action == "continue" and "before accepting" in d.reason
    assert _judge([_card("c1")], FinderConfig(max_loops=1, ask="auto")).action == "accept"  # no loop left
    assert _judge([_card("c1", det=0.95), _card("c2", det=0.1, x=3.0)], ASK).action == "accept"  # two seen


def test_a_group_any_member_of_which_answers_is_no_question():
    group = GroupSpec(kind="pair", size=2, word="twin")
    ev = GroupEvidence(members=["c1", "c2"], size=2, satisfied=True)
    cards = [_card("c1", group=ev), _card("c2", x=1.0, group=ev)]
    d = _judge(cards, ASK, plan=_plan(group=group))
    assert d.action == "accept" and "any member answers" in d.reason


def test_a_ranking_too_close_to_call_at_the_last_loop_asks_instead_of_aborting():
    spec = RankingSpec(form="superlative", quantity="volume", order="max", word="biggest")

    def ranked(key, pos, x):
        ev = RankEvidence(quantity="volume", value=0.2, position=pos, n_ranked=2, margin=0.01, decisive=False)
        return _card(key, x=x, ranking=ev)

    cards = [ranked("c1", 1, 0.0), ranked("c2", 2, 3.0)]
    never = _judge(cards, NEVER, plan=_plan(ranking=spec), loop=2)
    assert never.action == "abort" and "too close to call" in never.reason
    d = _judge(cards, ASK, plan=_plan(ranking=spec), loop=2)
    assert d.action == "clarify" and set(d.options) == {"c1", "c2"}


def test_a_clarify_decision_needs_two_options():
    with pytest.raises(ValueError, match="at least two"):
        JudgeDecision(action="clarify", reason="tie", options=["c1"])
    assert FinderConfig().ask == "never"  # every benchmark keeps today's decisions


def test_a_stated_colour_matched_better_separates_the_candidates():
    blue = SearchPlan(
        primary=TargetSpec(
            name="chair", role="primary", phrases=["chair", "seat"], attributes=TargetAttributes(color="blue")
        )
    )
    strong, partial = _card("c1", color_name="blue", det=0.3), _card("c2", color_name="purple", det=0.9, x=3.0)
    d = _judge([strong, partial], ASK, plan=blue)
    assert d.action != "clarify"  # the query's colour tells them apart (strong against partial)
    d = _judge([strong, _card("c2", color_name="navy", det=0.3, x=3.0)], ASK, plan=blue)
    assert d.action == "clarify" and set(d.options) == {"c1", "c2"}


def test_the_question_also_offers_what_the_query_does_not_separate_but_was_seen_less_well():
    from finder.verify.clarify import Scored, tied

    plan = _plan()
    strong = [_card("c1", rank_score=0.80), _card("c2", x=3.0, rank_score=0.80)]
    weaker = _card("c3", x=6.0, rank_score=0.70)  # beyond the tie's margin, within twice it
    weak = _card("c4", x=9.0, rank_score=0.50)  # more than twice the margin behind: weak
    other = _card("c5", x=12.0, rank_score=0.78).model_copy(update={"label": "sofa"})  # another category
    unjudged = _card("c6", x=15.0, rank_score=0.72)  # not shortlisted: no verification, no score
    ctx = LoopContext(loop_index=0, query=REQ.query, primary="chair", cards=[*strong, weaker, weak, other, unjudged])
    viable = [Scored("c1", 0.6, strong[0]), Scored("c2", 0.58, strong[1]), Scored("c3", 0.45, weaker)]
    viable += [Scored("c4", 0.3, weak), Scored("c5", 0.57, other)]
    assert [v.key for v in tied(plan, ctx, viable, 0.1)] == ["c1", "c2", "c5", "c3", "c6"]
    # no tie, no question: a clear winner stays a winner however many are seen less well
    assert tied(plan, ctx, [Scored("c1", 0.6, strong[0]), Scored("c3", 0.45, weaker)], 0.1) == []
    # a candidate measured false of the query (another room than the one said) is not offered
    away = unjudged.model_copy(
        update={"room_binding": unjudged.room_binding.model_copy(update={"in_hard_scope": False})}
    )
    ctx = ctx.model_copy(update={"cards": [*strong, weaker, away]})
    assert [v.key for v in tied(plan, ctx, viable[:3], 0.1)] == ["c1", "c2", "c3"]
