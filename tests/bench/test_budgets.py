"""Budgets that hold, as properties over random plans (hypothesis): the router never routes more
than frame_cap (less the support share), every soft and hard scope stays within its budget, the
global reserve covers only what the scopes left, candidate-local support frames respect the cap
and the stride, the planner's budgets add up to the cap, and the phrase budgets (1..3) are real."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_feedback_hints import SCENE, ContinueJudge
from test_plan_router import SCENE as WALK3  # kitchen, office and an attic upstairs
from test_support_modes import Everywhere, FivePlanner, NPrimaries

from finder.api import Finder
from finder.config import FinderConfig
from finder.plan.hints import SUPPORT_BUDGET_KEY, detection_phrases
from finder.plan.router import ScopeRouter
from finder.plan.rule_planner import RulePlanner
from finder.state import (
    Candidate,
    ExploredConstraint,
    FinderRequest,
    LoopState,
    NextLoopHints,
    Scope,
    ScopePlan,
    SearchPlan,
    TargetSpec,
)
from support.stand_ins import Cards, Shortlist, TakeFirst

ROOM_KEYS = ["room:kitchen", "room:office", "room:attic"]
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _cand(key, xyz):
    return Candidate(
        key=key, target="mug", role="primary", label="mug", centroid=xyz,
        bbox_min=tuple(c - 0.05 for c in xyz), bbox_max=tuple(c + 0.05 for c in xyz), n_points=9, n_views=1,
        score=0.5,
    )  # fmt: skip


@st.composite
def plans(draw):
    cap = draw(st.integers(1, 60))
    stride = draw(st.integers(1, 12))
    hard_kind = draw(st.sampled_from(["none", "room", "rooms", "floor"]))
    hard: list[Scope] = []
    soft: list[Scope] = []
    budgets: dict[str, int] = {}
    reserve = 0
    if hard_kind == "room":
        hard = [Scope(kind="room", name="kitchen")]
        budgets = {"room:kitchen": draw(st.integers(0, 80))}
    elif hard_kind == "rooms":
        hard = [Scope(kind="room", name="kitchen"), Scope(kind="room", name="office")]
        budgets = {s.key: draw(st.integers(0, 40)) for s in hard}
    else:
        if hard_kind == "floor":
            hard = [Scope(kind="floor", name="0")]
        names = draw(st.lists(st.sampled_from(["kitchen", "office", "attic"]), unique=True, max_size=3))
        soft = [Scope(kind="room", name=n, weight=draw(st.floats(0.1, 1.0))) for n in names]
        budgets = {s.key: draw(st.integers(0, 50)) for s in soft}
        reserve = draw(st.integers(0, 60))
    if draw(st.booleans()):
        budgets[SUPPORT_BUDGET_KEY] = draw(st.integers(1, 20))
    explored = draw(
        st.lists(
            st.one_of(
                st.builds(
                    lambda c, r: ExploredConstraint(kind="point", center=c, radius=r),
                    st.tuples(st.floats(0, 10), st.floats(0, 10), st.floats(0, 3)),
                    st.floats(0, 2),
                ),
                st.builds(
                    lambda fs: ExploredConstraint(kind="frames", frame_indices=fs),
                    st.lists(st.integers(0, 199), max_size=80),
                ),
                st.builds(lambda r: ExploredConstraint(kind="room", room=r), st.sampled_from(["kitchen", "office"])),
            ),
            max_size=3,
        )
    )
    sp = ScopePlan(
        hard_scopes=hard, soft_scopes=soft, frame_budgets=budgets, global_reserve=reserve, explored_constraints=explored
    )
    plan = SearchPlan(primary=TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]), scope_plan=sp)
    loop = draw(st.integers(0, 2))
    seen = [_cand(f"c{i}", (draw(st.floats(0, 10)), 3.5, 1.0)) for i in range(draw(st.integers(0, 3)))]
    hints = NextLoopHints(
        follow_up_candidates=[c.key for c in seen[:1]],
        deprioritized_candidates=[c.key for c in seen[1:2]],
        preference=draw(st.sampled_from(["routing", "phrase", "both", "none"])),
    )
    explored_frames = draw(st.lists(st.integers(0, 199), max_size=100))
    state = LoopState(
        request=FinderRequest(query="the mug"),
        loop_index=loop,
        hints=hints if loop else None,
        seen_candidates={c.key: c for c in seen},
        explored_frames=explored_frames,
    )
    cfg = FinderConfig(frame_cap=cap, frame_stride=stride, feedback=draw(st.booleans()))
    return plan, state, cfg


@FAST
@given(plans())
def test_router_budgets_hold_for_random_plans(args):
    plan, state, cfg = args
    router = ScopeRouter()
    got = router.route(plan, WALK3, state, cfg)
    sp = plan.scope_plan
    reserved = min(sp.frame_budgets.get(SUPPORT_BUDGET_KEY, 0), cfg.frame_cap - 1)
    assert got == sorted(set(got))
    assert len(got) <= cfg.frame_cap - reserved
    assert set(got) <= set(router.routable(plan, WALK3))
    alloc = router.last_allocation
    assert sum(alloc.values()) == len(got)
    scope_total = sp.total_budget - sp.frame_budgets.get(SUPPORT_BUDGET_KEY, 0)
    if scope_total:
        assert len(got) <= scope_total
    for s in [*sp.soft_scopes, *(sp.hard_scopes if len(sp.hard_scopes) > 1 else [])]:
        assert alloc.get(s.key, 0) <= sp.frame_budgets.get(s.key, 0)
    # the reserve (global/hard) spends only what the scopes and follow-ups left of the total
    spent = sum(v for k, v in alloc.items() if k not in ("global", "hard"))
    total = min(cfg.frame_cap - reserved, scope_total or cfg.frame_cap)
    assert alloc.get("global", 0) + alloc.get("hard", 0) <= total - spent


@FAST
@given(plans(), st.integers(1, 3))
def test_local_support_frames_respect_cap_budget_and_stride(args, n_primaries):
    plan, state, cfg = args
    router = ScopeRouter()
    routed = router.route(plan, WALK3, state, cfg)
    prim = [_cand(f"p{i}", (1.0 + 3.0 * i, 3.5, 1.2)) for i in range(n_primaries)]
    frames = router.support_frames(plan, WALK3, state, cfg, prim)
    new = sorted(set(frames) - set(routed))
    left = cfg.frame_cap - len(routed)
    assert len(set(frames) | set(routed)) <= cfg.frame_cap
    assert len(new) <= min(plan.scope_plan.frame_budgets.get(SUPPORT_BUDGET_KEY, left), left)
    assert all(b - a >= cfg.frame_stride for a, b in zip(new, new[1:]))


@settings(max_examples=25, deadline=None)
@given(
    st.sampled_from(["the mug", "the mug on the desk", "the pen on the book", "the blue mug near the sofa", "a towel"]),
    st.integers(1, 400),
    st.floats(0.0, 1.0),
)
def test_planner_budgets_add_up_to_the_cap(query, cap, reserve_fraction):
    cfg = FinderConfig(frame_cap=cap, global_reserve_fraction=reserve_fraction)
    r = FinderRequest(query=query)
    sp = RulePlanner().plan(r, LoopState(request=r), None, cfg).scope_plan
    assert sp.total_budget == cap
    assert all(v >= 0 for v in sp.frame_budgets.values())


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 3), st.integers(1, 3), st.sampled_from(["mug", "desk", "towel", "sofa", "widget"]))
def test_phrase_budgets_are_real(n_primary, n_support, name):
    cfg = FinderConfig(primary_phrases=n_primary, support_phrases=n_support)
    r = FinderRequest(query=f"the {name} on the table")
    plan = RulePlanner().plan(r, LoopState(request=r), None, cfg)
    got = detection_phrases(plan.primary, cfg)
    assert len(got) == n_primary and got[: min(2, n_primary)] == plan.primary.phrases[: min(2, n_primary)]
    assert len({p.lower() for p in got}) == len(got)
    for s in plan.supports:
        assert len(detection_phrases(s, cfg)) == n_support


def test_phrase_budget_reaches_the_detector():
    class Recorder(Everywhere):
        def __init__(self):
            self.phrases = set()

        def detect(self, scene, frame_indices, queries):
            self.phrases |= {(q.target, q.phrase) for q in queries}
            return super().detect(scene, frame_indices, queries)

    for n in (1, 2, 3):
        det = Recorder()
        Finder(
            FinderConfig(frame_cap=6, max_loops=1, primary_phrases=n, support_phrases=1),
            planner=FivePlanner(),
            detector=det,
            candidates=NPrimaries(2),
            evidence=Cards(),
            selection_planner=Shortlist(),
            selector=TakeFirst(),
            judge=ContinueJudge(),
        ).find(SCENE, "the mug")
        assert len({p for t, p in det.phrases if t == "mug"}) == n
        assert len({p for t, p in det.phrases if t == "g"}) == 1


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 30), st.integers(1, 6), st.integers(1, 3))
def test_frames_detected_per_loop_never_exceed_the_cap(cap, stride, n_primaries):
    f = Finder(
        FinderConfig(frame_cap=cap, frame_stride=stride, max_loops=2),
        planner=FivePlanner(),
        detector=Everywhere(),
        candidates=NPrimaries(n_primaries),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        judge=ContinueJudge(),
    )
    res = f.find(SCENE, "the mug")
    for s in res.trace:
        assert len(set(s.routed_frames).union(*s.support_frames.values())) <= cap
    assert np.all([len(s.routed_frames) <= cap for s in res.trace])
