"""All five support execution modes: the adaptive rule planner chooses each where the policy
says so, and each is detected on its own frames at its own time (finder.plan.support)."""

import pytest
from test_feedback_hints import SCENE, ContinueJudge

from finder.api import Finder
from finder.config import FinderConfig
from finder.plan.router import ScopeRouter
from finder.plan.rule_planner import RulePlanner
from finder.plan.support import SUPPORT_MODES, SupportContext
from finder.stages import CandidateBuilder, Detector, Planner
from finder.state import (
    Candidate,
    Detection,
    FinderRequest,
    LoopState,
    ResolvedObject,
    ScopePlan,
    SearchPlan,
    SupportPolicy,
    TargetSpec,
)
from support.stand_ins import Cards, Shortlist, TakeFirst

CFG = FinderConfig()


def _modes(query, **req):
    r = FinderRequest(query=query, **req)
    p = RulePlanner().plan(r, LoopState(request=r), None, CFG)
    return {s.name: s.support_policy.execution_mode for s in p.supports}


@pytest.mark.parametrize(
    "query, support, mode",
    [
        ("the mug on the desk", "desk", "global"),  # large anchor: found from afar
        ("the pen on the book", "book", "local_after_primary"),  # small anchor: only near candidates
        ("the mug near the sofa", "sofa", "local_after_primary"),  # proximity verifier
        ("the mug not on the table", "table", "local_after_primary"),  # checked around each candidate
        ("the blue mug next to the laptop", "laptop", "conditional"),  # the colour may single it out
        ("the blue mug near the sofa", "sofa", "rescue_only"),  # small marked target, big landmark
    ],
)
def test_adaptive_policy_chooses_each_mode(query, support, mode):
    assert _modes(query)[support] == mode


def test_remembered_support_and_context_mentions_are_not_detected():
    laptop = ResolvedObject(name="laptop", position=(1.0, 1.0, 1.0))
    assert _modes("the mug near the laptop", resolved_objects=[laptop]) == {"laptop": "none"}
    assert _modes("the mug", mentioned_entities=["kettle"]) == {"kettle": "none"}


@pytest.mark.parametrize("forced, mode", [("global", "global"), ("local", "local_after_primary")])
def test_global_and_local_variants_force_every_detected_support(forced, mode):
    cfg = FinderConfig(support_execution=forced)
    r = FinderRequest(query="the blue mug near the sofa")
    p = RulePlanner().plan(r, LoopState(request=r), None, cfg)
    assert [s.support_policy.execution_mode for s in p.supports] == [mode]


# ---------------------------------------------------------------- frames and timing of each mode
def _cand(key, xyz, target="mug", role="primary"):
    return Candidate(
        key=key, target=target, role=role, label=target, centroid=xyz,
        bbox_min=tuple(c - 0.05 for c in xyz), bbox_max=tuple(c + 0.05 for c in xyz),
        n_points=50, n_views=1, score=0.8,
    )  # fmt: skip


def _ctx(primaries, loop=0, cap=20):
    cfg = FinderConfig(frame_cap=cap, frame_stride=2)
    router = ScopeRouter()
    plan = SearchPlan(
        primary=TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]),
        scope_plan=ScopePlan(global_reserve=cap - 4, frame_budgets={"support:local": 4}),
    )
    state = LoopState(request=FinderRequest(query="the mug"), loop_index=loop)
    routed = router.route(plan, SCENE, state, cfg)
    return SupportContext(router, plan, SCENE, state, cfg, routed, primaries)


def test_each_mode_frames_and_when_it_runs():
    one, two = [_cand("a", (8.0, 4.0, 1.5))], [_cand("a", (8.0, 4.0, 1.5)), _cand("b", (2.0, 4.0, 1.5))]
    c1, c2, c0 = _ctx(one), _ctx(two), _ctx([])
    assert SUPPORT_MODES["global"].with_primary and SUPPORT_MODES["global"].frames(c1) == c1.routed
    local = SUPPORT_MODES["local_after_primary"].frames(c1)
    assert local and not SUPPORT_MODES["local_after_primary"].with_primary
    assert len(set(local) - set(c1.routed)) <= 4  # the plan's support:local budget
    assert SUPPORT_MODES["conditional"].frames(c1) == []  # one primary: nothing to disambiguate
    assert SUPPORT_MODES["conditional"].frames(c2) == c2.routed
    assert SUPPORT_MODES["rescue_only"].frames(c1) == []  # the primary search is not failing
    assert SUPPORT_MODES["rescue_only"].frames(c0) == c0.routed  # no primary: rescue
    assert SUPPORT_MODES["rescue_only"].frames(_ctx(one, loop=1))  # a later loop: rescue
    assert SUPPORT_MODES["none"].frames(c2) == []


# ---------------------------------------------------------------- in the loop
class FivePlanner(Planner):
    def plan(self, request, state, scene, config):
        def sup(name, mode):
            return TargetSpec(
                name=name,
                role="support",
                phrases=[name, f"{name} object"],
                support_policy=SupportPolicy(semantic_type="verifier", execution_mode=mode, expected_value=0.5),
            )

        return SearchPlan(
            primary=TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]),
            supports=[
                sup("g", "global"),
                sup("l", "local_after_primary"),
                sup("c", "conditional"),
                sup("r", "rescue_only"),
                sup("n", "none"),
            ],
            scope_plan=ScopePlan(global_reserve=8, frame_budgets={"support:local": 4}),
        )


class Everywhere(Detector):
    def detect(self, scene, frame_indices, queries):
        return [
            Detection(frame_index=f, target=q.target, role=q.role, phrase=q.phrase, label=q.target, score=0.9,
                      box=(0, 0, 2, 2))
            for f in frame_indices
            for q in queries
        ]  # fmt: skip


class NPrimaries(CandidateBuilder):
    def __init__(self, n):
        self.n = n

    def build(self, scene, detections, config, loop_index):
        if not detections:
            return []
        d = detections[0]
        k = self.n if d.role == "primary" else 1
        return [_cand(f"{d.target}-{i}", (2.0 + 6.0 * i, 4.0, 1.5), d.target, d.role) for i in range(k)]


@pytest.mark.parametrize("n_primaries", [1, 2])
def test_modes_in_the_loop(n_primaries):
    f = Finder(
        FinderConfig(frame_cap=12, frame_stride=2, max_loops=2),
        planner=FivePlanner(),
        detector=Everywhere(),
        candidates=NPrimaries(n_primaries),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        judge=ContinueJudge(),
    )
    res = f.find(SCENE, "the mug")
    s0, s1 = res.trace
    assert s0.support_frames["g"] == s0.routed_frames
    assert s0.support_frames["l"] and len(set(s0.support_frames["l"]) - set(s0.routed_frames)) <= 4
    assert ("c" in s0.support_frames) == (n_primaries > 1)
    assert "r" not in s0.support_frames and s1.support_frames["r"] == s1.routed_frames  # rescue in loop 2
    assert "n" not in s0.support_frames and "n" not in s1.support_frames
    for s in res.trace:  # primary and support frames together stay within the cap
        assert len(set(s.routed_frames).union(*s.support_frames.values())) <= 12
