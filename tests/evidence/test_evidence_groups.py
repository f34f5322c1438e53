"""Groups over the candidates of one category (``finder.evidence.groups``): isolation and
centrality rankings with the rankings' margin rule, membership of a pair / group, and the judge
accepting any member that fits."""

from __future__ import annotations

import pytest
from test_evidence import ROOMS, K, cand

from finder.config import FinderConfig
from finder.evidence import groups
from finder.evidence.cards import GeometricEvidenceBuilder
from finder.state import (
    FinderRequest,
    GroupSpec,
    LoopState,
    RankingSpec,
    SearchPlan,
    SelectionResult,
    TargetSpec,
    Verification,
)
from finder.verify.facts import find_contradictions, too_close_to_call
from finder.verify.rule_judge import EvidenceJudge
from support.scenes import fake_scene

CFG = FinderConfig()
LONE = RankingSpec(form="superlative", quantity="isolation", order="max", word="lone")
MIDDLE = RankingSpec(form="superlative", quantity="centrality", order="min", word="middle")
PAIR = GroupSpec(kind="pair", size=2, word="one of the twin")


def thing(key, x, y=1.0, target="stool", size=0.4, score=0.9):
    return cand(key, (x, y, 0.0), (x + size, y + size, 0.7), target=target, score=score, views=(0,))


def the_plan(target="stool", ranking=None, group=None):
    primary = TargetSpec(name=target, role="primary", phrases=[target, target])
    return SearchPlan(primary=primary, ranking=ranking, group=group)


def build(p, primaries):
    scene = fake_scene([], K, name="t", rooms=list(ROOMS))
    return GeometricEvidenceBuilder().build(scene, FinderRequest(query="q"), p, primaries, {}, 0, CFG)


def cards_of(ctx):
    return {c.candidate_key: c for c in ctx.cards}


def kinds(card, p, ctx):
    return [c.kind for c in find_contradictions(card, Verification(candidate_key=card.candidate_key), p, ctx)]


def judge(p, ctx, loop_index=0):
    sel = SelectionResult(
        selected=ctx.cards[0].candidate_key,
        verifications=[Verification(candidate_key=c.candidate_key) for c in ctx.cards],
    )
    state = LoopState(request=FinderRequest(query="q"), loop_index=loop_index)
    return EvidenceJudge().judge(FinderRequest(query="q"), p, ctx, sel, state, CFG)


# ---------------------------------------------------------------- isolation
def test_the_lone_member_wins_with_a_margin_and_the_others_are_contradicted():
    stools = [thing("s-a", 0.0), thing("s-b", 0.7), thing("s-c", 3.5)]  # a, b 0.3 m apart; c 2.4 m off
    p = the_plan(ranking=LONE)
    ctx = build(p, stools)
    by = cards_of(ctx)
    assert by["s-c"].ranking.position == 1 and by["s-c"].ranking.decisive is True
    assert by["s-c"].ranking.value == pytest.approx(2.4)
    assert by["s-a"].ranking.value == pytest.approx(0.3)
    assert ctx.cards[0].candidate_key == "s-c"
    assert "ranking" in kinds(by["s-a"], p, ctx) and not kinds(by["s-c"], p, ctx)


def test_a_pool_of_one_is_trivially_lone_and_two_equally_apart_are_too_close_to_call():
    alone = build(the_plan(ranking=LONE), [thing("s-a", 0.0)]).cards[0]
    assert alone.ranking.position == 1 and alone.ranking.value == groups.ALONE
    p = the_plan(ranking=LONE)
    ctx = build(p, [thing("s-a", 0.0), thing("s-b", 2.4), thing("s-c", 4.8)])  # a and c both 2 m from b
    best = ctx.cards[0]
    assert best.ranking.position == 1 and best.ranking.decisive is False and too_close_to_call(best, p)


def test_isolation_counts_only_the_targets_own_category():
    # the stool beside a chair is still the lone stool: the chair is no other stool
    stools = [thing("s-a", 0.0), thing("s-b", 0.6), thing("s-c", 4.0), thing("chair", 4.5, target="chair")]
    ctx = build(the_plan(ranking=LONE), stools)
    by = cards_of(ctx)
    assert by["s-c"].ranking.position == 1 and by["s-c"].ranking.decisive is True
    assert by["chair"].ranking.position is None


# ---------------------------------------------------------------- centrality
def row(n, x0=0.0, step=0.7, y=1.0, target="chair", prefix="c"):
    return [thing(f"{prefix}-{i}", x0 + i * step, y, target=target) for i in range(n)]


def test_the_middle_of_a_row_of_three_wins_and_the_ends_are_contradicted():
    p = the_plan("chair", ranking=MIDDLE)
    ctx = build(p, row(3))
    by = cards_of(ctx)
    assert by["c-1"].ranking.position == 1 and by["c-1"].ranking.decisive is True
    assert by["c-1"].ranking.value == pytest.approx(0.0, abs=1e-9)
    assert by["c-0"].ranking.value == pytest.approx(0.7)
    assert "ranking" in kinds(by["c-2"], p, ctx) and not kinds(by["c-1"], p, ctx)


def test_a_row_along_a_diagonal_is_measured_along_its_line():
    chairs = [
        cand(f"c-{i}", (i * 0.7, i * 0.7, 0.0), (i * 0.7 + 0.4, i * 0.7 + 0.4, 0.9), target="chair") for i in range(3)
    ]
    by = cards_of(build(the_plan("chair", ranking=MIDDLE), chairs))
    assert by["c-1"].ranking.position == 1 and by["c-1"].ranking.decisive is True


def test_an_even_row_has_no_middle():
    p = the_plan("chair", ranking=MIDDLE)
    ctx = build(p, row(4))
    best = ctx.cards[0]
    assert best.candidate_key in ("c-1", "c-2")
    assert best.ranking.decisive is False and too_close_to_call(best, p)
    assert judge(p, ctx, loop_index=CFG.max_loops - 1).action == "abort"  # reports the ambiguity


def test_a_chair_alone_is_in_no_row_and_a_pair_beside_a_row_is_not_ranked():
    chairs = [*row(3), thing("alone", 6.0, target="chair"), *row(2, x0=0.0, y=4.0, prefix="p")]
    by = cards_of(build(the_plan("chair", ranking=MIDDLE), chairs))
    assert by["c-1"].ranking.position == 1 and by["c-1"].ranking.decisive is True
    assert by["alone"].ranking.position is None and "in no row" in by["alone"].ranking.reason
    assert by["p-0"].ranking.position is None


# ---------------------------------------------------------------- membership
def lamps():
    # two lamps either side of a bed (1.6 m apart) and a third across the room
    return [
        thing("lamp-a", 0.0, target="lamp", size=0.3),
        thing("lamp-b", 1.9, target="lamp", size=0.3),
        thing("lamp-c", 4.5, y=3.5, target="lamp", size=0.3, score=0.99),
    ]


def test_pair_membership_contradicts_a_lamp_without_a_twin():
    p = the_plan("lamp", group=PAIR)
    ctx = build(p, lamps())
    by = cards_of(ctx)
    assert by["lamp-a"].group.satisfied is True and sorted(by["lamp-a"].group.members) == ["lamp-a", "lamp-b"]
    assert by["lamp-c"].group.satisfied is False and by["lamp-c"].group.size == 1
    assert "group" in kinds(by["lamp-c"], p, ctx)
    assert not kinds(by["lamp-a"], p, ctx) and not kinds(by["lamp-b"], p, ctx)


def test_the_judge_accepts_either_member_of_a_pair():
    p = the_plan("lamp", group=PAIR)
    ctx = build(p, lamps())
    d = judge(p, ctx, loop_index=0)  # not the last loop: no searching on for a tie-breaker
    assert d.action == "accept" and d.selected in ("lamp-a", "lamp-b")
    assert "any member answers" in d.reason
    plain = the_plan("lamp")
    tied = build(plain, lamps()[:2])
    ambiguous = judge(plain, tied, loop_index=0)
    assert ambiguous.action == "accept" and "query ambiguity" in ambiguous.reason
    assert d.confidence > ambiguous.confidence  # a member of the pair is the answer, not a guess


def test_no_group_of_the_size_decides_nothing_and_a_hint_never_contradicts():
    p = the_plan("lamp", group=PAIR)
    cluster = [thing(f"lamp-{i}", i * 0.6, target="lamp", size=0.3) for i in range(3)]  # one group of three
    ctx = build(p, cluster)
    assert all(c.group.satisfied is None and "no group of 2 seen yet" in c.group.reason for c in ctx.cards)
    assert not any(kinds(c, p, ctx) for c in ctx.cards)
    hint = the_plan("lamp", group=GroupSpec(kind="pair", size=2, strict=False, word="whichever of the two"))
    ctx = build(hint, lamps())
    assert cards_of(ctx)["lamp-c"].group.satisfied is False and not kinds(cards_of(ctx)["lamp-c"], hint, ctx)


def test_a_group_of_three_and_the_only_one():
    three = GroupSpec(kind="group", size=3, word="one of the three")
    stools = [*row(3, target="stool", prefix="s"), thing("far", 6.0)]
    by = cards_of(build(the_plan(group=three), stools))
    assert [by[f"s-{i}"].group.satisfied for i in range(3)] == [True, True, True]
    assert by["far"].group.satisfied is False
    only = build(the_plan(group=GroupSpec(kind="only", word="only")), stools)
    assert all(c.group is None for c in only.cards)  # "the only stool": nothing to measure


def test_chain_groups_link_within_the_gap():
    a, b, c = thing("a", 0.0), thing("b", 1.0), thing("c", 2.9)  # gaps 0.6 and 1.5
    assert [[m.key for m in g] for g in groups.chain_groups([a, b, c], 1.2)] == [["a", "b"], ["c"]]
    assert len(groups.chain_groups([a, b, c], groups.PAIR_GAP)) == 1
    assert groups.group_gap(PAIR) == groups.PAIR_GAP and groups.group_gap(GroupSpec(kind="group")) == groups.ROW_GAP


def test_a_group_stands_apart_only_with_a_clear_gap_to_the_rest():
    # two mugs 0.3 m apart, a third 0.4 m on: one group of three, no pair
    close = [thing("m-a", 0.0, target="mug"), thing("m-b", 0.7, target="mug"), thing("m-c", 1.5, target="mug")]
    sizes = sorted(len(c.members) for c in groups.clear_groups(close, groups.PAIR_GAP))
    assert sizes == [3]
    # the pair 0.8 m apart, the third 2.1 m away: a pair (and the whole three)
    apart = [thing("m-a", 0.0, target="mug"), thing("m-b", 1.2, target="mug"), thing("m-c", 3.7, target="mug")]
    found = {c.keys: (round(c.inner, 2), c.outer) for c in groups.clear_groups(apart, groups.PAIR_GAP)}
    assert found[frozenset({"m-a", "m-b"})] == (0.8, pytest.approx(2.1))


def test_a_sparse_row_is_still_a_row():
    plates = row(3, step=1.9, target="plate", prefix="p")  # 1.5 m between the boxes
    by = cards_of(build(the_plan("plate", ranking=MIDDLE), plates))
    assert by["p-1"].ranking.position == 1 and by["p-1"].ranking.decisive is True


def test_one_object_seen_twice_counts_once():
    twice = [thing("lamp-a", 0.0, target="lamp", size=0.3), thing("lamp-a2", 0.01, target="lamp", size=0.3)]
    twins = [*twice, thing("lamp-b", 1.9, target="lamp", size=0.3)]
    by = cards_of(build(the_plan("lamp", group=PAIR), twins))
    assert by["lamp-b"].group.satisfied is True and by["lamp-a2"].group.satisfied is True
    assert by["lamp-b"].group.size == 2


def test_two_tied_by_symmetry_send_the_next_loop_elsewhere():
    # two stools alone are each other's nearest: only a stool not seen yet can say which is lone
    p = the_plan(ranking=LONE)
    ctx = build(p, [thing("s-a", 0.0), thing("s-b", 3.0)])
    d = judge(p, ctx, loop_index=0)
    assert d.action == "continue" and "too close to call" in d.reason
    assert d.hints.follow_up_candidates == [] and "not seen yet" in d.hints.notes[0]
    assert any(c.kind == "frames" for c in d.hints.explored_constraints)
    assert d.hints.survey  # a census: the next loop looks at twice the fresh frames


def test_one_of_a_pair_with_no_pair_seen_looks_on_and_accepts_at_the_last_loop():
    # "one of the twin lamps" and one lamp seen: its group is undecided, not a lamp without a twin
    p = the_plan("lamp", group=PAIR)
    ctx = build(p, [thing("lamp-a", 0.0, target="lamp", size=0.3)])
    d = judge(p, ctx, loop_index=0)
    assert d.action == "continue" and "no group for 'one of the twin' is seen yet" in d.reason
    assert d.hints.survey and d.hints.follow_up_candidates == []
    last = judge(p, ctx, loop_index=CFG.max_loops - 1)
    assert last.action == "accept" and last.selected == "lamp-a"
    seen = judge(p, build(p, lamps()), loop_index=0)  # the pair is seen: no looking on
    assert seen.action == "accept" and not (seen.hints and seen.hints.survey)
