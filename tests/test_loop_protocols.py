"""Declared protocols between the loop and its stages (issue 25): hint effects typed on the
planner and router interfaces, the evidence builder handed the candidates' points as an
argument, and the judge's retarget marks, contradiction kinds and confidences typed."""

from __future__ import annotations

import dataclasses
from typing import get_args

import numpy as np
from test_feedback_hints import SCENE, ContinueJudge
from test_verify_judge import REQ, _card, _plan, _run

from finder.api import Finder
from finder.config import FinderConfig
from finder.plan.hints import HINT_KINDS
from finder.state import ContradictionKind, EvidenceCard, HintKind, LoopContext, LoopState, Verification
from finder.verify.facts import contradictions, find_contradictions
from finder.verify.rule_judge import EvidenceJudge, JudgeThresholds
from support.stand_ins import Cards, Shortlist, TakeFirst
from test_loop_mechanics import MugOnFrame, OnePerTarget


class KeepsPoints(OnePerTarget):
    """A candidate builder that keeps points (one per candidate)."""

    def build(self, scene, detections, config, loop_index):
        cands = super().build(scene, detections, config, loop_index)
        self.points = {c.key: np.zeros((3, 3)) for c in cands}
        return cands


class TakesPoints(Cards):
    """An evidence builder whose ``build`` declares ``points``: the loop hands them over."""

    def __init__(self):
        self.got = []

    def build(self, scene, request, plan, primaries, supports, loop_index, config, points=None):
        self.got.append(points)
        return super().build(scene, request, plan, primaries, supports, loop_index, config)


def _finder(candidates, evidence, judge=None, max_loops=1):
    return Finder(
        FinderConfig(frame_cap=10, frame_stride=1, max_loops=max_loops),
        detector=MugOnFrame(from_frame=0),
        candidates=candidates,
        evidence=evidence,
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        **({"judge": judge} if judge is not None else {}),
    )


def test_the_loop_hands_the_points_to_a_builder_that_takes_them_and_sets_nothing():
    cands, ev = KeepsPoints(), TakesPoints()
    res = _finder(cands, ev).find(SCENE, "the mug")
    assert res.status == "found"
    assert ev.got and ev.got[0] is cands.points and set(ev.got[0]) == {res.candidate_key}
    assert "points" not in vars(ev)  # nothing written into the evidence stage


def test_a_builder_without_a_points_parameter_still_works():
    res = _finder(KeepsPoints(), Cards()).find(SCENE, "the mug")
    assert res.status == "found"


def test_hint_effects_are_typed_and_the_trace_keeps_their_lines_and_kinds():
    res = _finder(OnePerTarget(), Cards(), judge=ContinueJudge(), max_loops=2).find(SCENE, "the mug")
    s0, s1 = res.trace
    assert s0.hint_effects == [] and s0.hint_kinds == []
    assert len(s1.hint_kinds) == len(s1.hint_effects) > 0
    assert all(line.startswith(f"{kind}: ") for line, kind in zip(s1.hint_effects, s1.hint_kinds))
    assert set(s1.hint_kinds) <= set(get_args(HintKind))


def test_hint_kinds_table_keeps_its_order():
    assert HINT_KINDS == (
        "preference",
        "follow_up",
        "deprioritized",
        "explored_point",
        "explored_region",
        "explored_frames",
        "explored_room",
        "support_retarget",
        "suggested_rooms",
        "reading",
        "confusable_check",
        "landmark_check",
        "survey",
    )


def test_a_retarget_is_a_typed_mark_on_the_hints_and_is_asked_for_once():
    cards = [_card("a", sat=None, source="unavailable"), _card("b", sat=None, source="unavailable", det=0.6)]
    d = _run(cards, desk_found=0)
    assert d.hints is not None and d.hints.retarget_supports == ["desk"]
    assert any(n.startswith("retarget support 'desk': ") for n in d.hints.notes)  # the note's wording is kept
    d2 = _run(cards, desk_found=0, loop=1, state=LoopState(request=REQ, hints=d.hints))
    assert d2.hints is not None and d2.hints.retarget_supports == []
    # the mark, not the notes' words, says a retarget was tried
    worded = d.hints.model_copy(update={"retarget_supports": []})
    again = _run(cards, desk_found=0, loop=1, state=LoopState(request=REQ, hints=worded))
    assert again.hints is not None and again.hints.retarget_supports == ["desk"]


def _ctx(card):
    return LoopContext(loop_index=0, query=REQ.query, primary="mug", cards=[card], support_detection_summary={})


def test_contradictions_carry_their_kind():
    card = EvidenceCard(
        candidate_key="a",
        label="mug",
        centroid=(0.0, 0.0, 0.8),
        size=(0.1, 0.1, 0.1),
        height=0.7,
        color_name="red",
        detection_score=0.8,
    )
    ver = Verification(candidate_key="a", color_match="mismatch")
    plan = _plan()  # "the blue mug on the desk"
    found = find_contradictions(card, ver, plan, _ctx(card))
    assert [c.kind for c in found] == ["colour"] and set(get_args(ContradictionKind)) >= {c.kind for c in found}
    assert contradictions(card, ver, plan, _ctx(card)) == [c.text for c in found] == ["colour red is not blue"]


def test_judge_thresholds_are_one_option_with_the_former_numbers():
    assert dataclasses.asdict(JudgeThresholds()) == {
        "base": 0.25,
        "per_strength": 0.5,
        "clear_lead": 0.15,
        "stable": 0.1,
        "per_tie": 0.05,
        "unmet_constraints": 0.1,
        "continuing": 0.5,
        "ranking_continuing": 0.6,
        "colour_only": 0.2,
    }
    assert EvidenceJudge.Options.model_fields["thresholds"].default == JudgeThresholds()
    assert EvidenceJudge().thresholds == JudgeThresholds()
    assert EvidenceJudge(thresholds={"colour_only": 0.3}).thresholds.colour_only == 0.3
