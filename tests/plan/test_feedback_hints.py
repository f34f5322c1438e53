"""Every next-loop hint changes the next loop, visibly: one test per hint kind (hint in, changed
plan or routing out), the judge's explored-constraint kinds, constraints that do not pile up,
No Feedback as the paper defines it, and hint effects on the loop trace."""

from finder.config import FinderConfig, preset
from finder.geometry import camera_pose_look_at
from finder.plan.hints import merge_explored
from finder.plan.router import ScopeRouter
from finder.plan.rule_planner import RulePlanner
from finder.scene.model import Intrinsics, Room
from finder.stages import Judge
from finder.state import (
    Candidate,
    EvidenceCard,
    ExploredConstraint,
    FinderRequest,
    JudgeDecision,
    LoopContext,
    LoopState,
    NextLoopHints,
    PhrasePolicy,
    RoomBinding,
    Scope,
    ScopePlan,
    SearchPlan,
    TargetSpec,
    Verification,
)
from finder.verify.facts import Contradiction
from finder.verify.rule_judge import Assessed, EvidenceJudge
from support.scenes import fake_scene

ROOMS = [Room(name="kitchen", box=(0, 0, 5, 5)), Room(name="office", box=(5, 0, 10, 5))]


def _walk(n=120):
    """``n`` frames along y=2.5 from x=0 to x=10 (kitchen then office), all looking +y."""
    poses = []
    for i in range(n):
        eye = (0.05 + 9.9 * i / (n - 1), 2.5, 1.5)
        poses.append(camera_pose_look_at(eye, (eye[0], eye[1] + 1.0, 1.5)))
    places = [{"room": "kitchen" if 0.05 + 9.9 * i / (n - 1) < 5 else "office"} for i in range(n)]
    return fake_scene(poses, Intrinsics.from_fov(32, 24, 90), name="walk", frame_fields=places, rooms=ROOMS)


SCENE = _walk()
CFG = FinderConfig(frame_cap=20, frame_stride=2)


def _cand(key, xyz, role="primary", target="mug"):
    lo = tuple(c - 0.05 for c in xyz)
    hi = tuple(c + 0.05 for c in xyz)
    return Candidate(
        key=key, target=target, role=role, label=target, centroid=xyz, bbox_min=lo, bbox_max=hi,
        n_points=50, n_views=2, score=0.8,
    )  # fmt: skip


def _plan(**scope):
    return SearchPlan(
        primary=TargetSpec(name="mug", role="primary", phrases=["mug", "coffee mug"]), scope_plan=ScopePlan(**scope)
    )


def _state(loop=1, hints=None, explored=(), seen=(), previous=None, query="the mug"):
    req = FinderRequest(query=query)
    return LoopState(
        request=req,
        loop_index=loop,
        hints=hints,
        explored_frames=list(explored),
        seen_candidates={c.key: c for c in seen},
        previous_plan=previous,
    )


def _route(plan, state, config=CFG, router=None):
    r = router or ScopeRouter()
    return r.route(plan, SCENE, state, config), r


# ---------------------------------------------------------------- preference
def test_preference_routing_keeps_phrases_and_routes_fresh_frames_only():
    req = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(req, LoopState(request=req), None, CFG)
    seen = [_cand("c0", (2.0, 4.0, 1.0))]
    hints = NextLoopHints(preference="routing")
    planner = RulePlanner()
    p1 = planner.plan(req, _state(hints=hints, seen=seen, previous=p0), None, CFG)
    assert p1.primary.phrases == p0.primary.phrases
    assert any(e.text.startswith("preference: routing") for e in planner.hint_effects)
    first, _ = _route(_plan(global_reserve=20), _state(loop=0))
    again, router = _route(_plan(global_reserve=20), _state(hints=hints, explored=first))
    assert not set(first) & set(again)
    assert any(e.text.startswith("preference: routing -> fresh frames only") for e in router.hint_effects)


def test_preference_phrase_retargets_and_reroutes_the_same_frames():
    req = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(req, LoopState(request=req), None, CFG)
    seen = [_cand("c0", (2.0, 4.0, 1.0))]
    planner = RulePlanner()
    p1 = planner.plan(req, _state(hints=NextLoopHints(preference="phrase"), seen=seen, previous=p0), None, CFG)
    assert set(p1.primary.phrases).isdisjoint(p0.primary.phrases)
    assert any(e.text.startswith("preference: phrase") for e in planner.hint_effects)
    router = ScopeRouter()
    first, _ = _route(_plan(global_reserve=20), _state(loop=0), router=router)
    again, _ = _route(
        _plan(global_reserve=20), _state(hints=NextLoopHints(preference="phrase"), explored=first), router=router
    )
    assert again == first  # only the phrases change
    assert router.last_allocation == {"previous": len(first)}


def test_a_new_reading_of_the_word_reroutes_the_same_frames():
    """The planner looks for another category ("sideboard", then cabinet): the frames the word
    was looked for in are looked at again for it, even when the judge asked for fresh ones."""
    router = ScopeRouter()
    first, _ = _route(_plan(global_reserve=20), _state(loop=0), router=router)
    looked = SearchPlan(primary=TargetSpec(name="sideboard", role="primary", phrases=["sideboard", "sideboards"]))
    state = _state(hints=NextLoopHints(preference="both"), explored=first, previous=looked)
    again, _ = _route(_plan(global_reserve=20), state, router=router)
    assert again == first
    assert any(
        e.kind == "reading" and e.text.startswith("new reading 'mug' -> the previous loop's")
        for e in router.hint_effects
    )
    same = _state(hints=NextLoopHints(preference="both"), explored=first, previous=_plan())
    assert not set(_route(_plan(global_reserve=20), same, router=ScopeRouter())[0]) & set(first)


def test_preference_both_retargets_and_routes_fresh_frames():
    req = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(req, LoopState(request=req), None, CFG)
    p1 = RulePlanner().plan(req, _state(hints=NextLoopHints(preference="both"), previous=p0), None, CFG)
    assert p1.primary.phrases != p0.primary.phrases
    first, _ = _route(_plan(global_reserve=20), _state(loop=0))
    again, _ = _route(_plan(global_reserve=20), _state(hints=NextLoopHints(preference="both"), explored=first))
    assert not set(first) & set(again)


# ---------------------------------------------------------------- candidates
def test_follow_up_candidates_get_their_views_routed_first():
    c = _cand("c7", (8.0, 4.0, 1.5))  # in front of the office frames (x ~ 8)
    hints = NextLoopHints(follow_up_candidates=["c7"], preference="routing")
    got, router = _route(_plan(global_reserve=20), _state(hints=hints, seen=[c]))
    near = [i for i in got if abs(0.05 + 9.9 * i / 119 - 8.0) < 2.1]
    assert router.last_allocation["follow_up"] > 0 and len(near) >= router.last_allocation["follow_up"]
    assert any(e.text.startswith("follow_up: ") and "c7" in e.text for e in router.hint_effects)
    base, _ = _route(_plan(global_reserve=20), _state(hints=NextLoopHints(preference="routing"), seen=[c]))
    assert len(near) > len([i for i in base if abs(0.05 + 9.9 * i / 119 - 8.0) < 2.1])


def test_deprioritized_candidates_demote_the_frames_that_see_them():
    c = _cand("bad", (2.0, 3.5, 1.5))
    plan = _plan(global_reserve=10)
    cfg = FinderConfig(frame_cap=10, frame_stride=1)
    base, _ = _route(plan, _state(hints=NextLoopHints()), cfg)
    got, router = _route(plan, _state(hints=NextLoopHints(deprioritized_candidates=["bad"]), seen=[c]), cfg)
    sees = lambda fs: [i for i in fs if abs(0.05 + 9.9 * i / 119 - 2.0) < 0.6]  # noqa: E731
    assert len(sees(got)) < len(sees(base)) or not sees(base)
    assert any(e.text.startswith("deprioritized: ") and "bad" in e.text for e in router.hint_effects)


# ---------------------------------------------------------------- explored constraints, every kind
def test_explored_point_region_room_and_frames_each_hold_frames_back():
    cfg = FinderConfig(frame_cap=30, frame_stride=1)
    hints = NextLoopHints()
    base, _ = _route(_plan(global_reserve=30), _state(hints=hints), cfg)

    def route_with(c):
        got, r = _route(_plan(global_reserve=30, explored_constraints=[c]), _state(hints=hints), cfg)
        assert all(e.text.startswith(f"{e.kind}: ") for e in r.hint_effects)  # each line names its kind
        return got, [e.text for e in r.hint_effects]

    pt, eff = route_with(ExploredConstraint(kind="point", center=(2.0, 4.0, 1.5), radius=0.3))
    assert any(e.startswith("explored_point: ") for e in eff)
    rg, eff = route_with(ExploredConstraint(kind="region", center=(2.0, 4.0, 1.5), radius=2.0))
    assert any(e.startswith("explored_region: ") for e in eff)
    in_kitchen = lambda fs: sum(1 for i in fs if i < 60)  # noqa: E731
    assert in_kitchen(rg) < in_kitchen(base)
    rm, eff = route_with(ExploredConstraint(kind="room", room="kitchen"))
    assert any(e.startswith("explored_room: ") for e in eff) and in_kitchen(rm) == 0
    fr, eff = route_with(ExploredConstraint(kind="frames", frame_indices=list(range(0, 120, 2))))
    assert any(e.startswith("explored_frames: ") for e in eff) and all(i % 2 for i in fr)


def test_room_constraint_lowers_the_soft_scope_of_a_searched_room():
    req = FinderRequest(query="the mug")
    p0 = RulePlanner().plan(req, LoopState(request=req), None, CFG)
    assert p0.scope_plan.soft_scopes[0].name == "kitchen"
    hints = NextLoopHints(explored_constraints=[ExploredConstraint(kind="room", room="kitchen")])
    planner = RulePlanner()
    p1 = planner.plan(req, _state(hints=hints, previous=p0, seen=[_cand("c", (1, 1, 1))]), None, CFG)
    kitchen = (
        next(s for s in p1.scope_plan.soft_scopes if s.name == "kitchen")
        if any(s.name == "kitchen" for s in p1.scope_plan.soft_scopes)
        else None
    )
    assert kitchen is None or kitchen.weight < p0.scope_plan.soft_scopes[0].weight
    assert p1.scope_plan.soft_scopes[0].name != "kitchen"
    assert any(e.text.startswith("explored_room: ") for e in planner.hint_effects)


def test_constraints_do_not_pile_up_across_loops():
    req = FinderRequest(query="the mug")
    planner = RulePlanner()
    prev = planner.plan(req, LoopState(request=req), None, CFG)
    for loop in (1, 2, 3):
        hints = NextLoopHints(
            explored_constraints=[
                ExploredConstraint(kind="point", center=(1.0, 1.0, 1.0), radius=0.3),
                ExploredConstraint(kind="frames", frame_indices=list(range(loop * 10))),
                ExploredConstraint(kind="room", room="kitchen"),
            ]
        )
        prev = planner.plan(req, _state(loop=loop, hints=hints, previous=prev), None, CFG)
    kinds = [c.kind for c in prev.scope_plan.explored_constraints]
    assert sorted(kinds) == ["frames", "point", "room"]
    frames = next(c for c in prev.scope_plan.explored_constraints if c.kind == "frames")
    assert frames.frame_indices == list(range(30))


def test_merge_explored_keeps_the_larger_radius():
    a = ExploredConstraint(kind="region", center=(0.0, 0.0, 0.0), radius=0.5)
    b = ExploredConstraint(kind="region", center=(0.05, 0.0, 0.0), radius=1.5)
    assert merge_explored([a, b]) == [a.model_copy(update={"radius": 1.5})]


# ---------------------------------------------------------------- phrase policy (support retargeting)
def test_support_freed_by_a_locked_policy_is_retargeted_not_restored():
    q = "the mug on the desk"
    req = FinderRequest(query=q)
    p0 = RulePlanner().plan(req, LoopState(request=req), None, CFG)
    desk0 = p0.supports[0].phrases
    policy = PhrasePolicy(locked=True, primary_phrases=list(p0.primary.phrases), support_phrases={})
    planner = RulePlanner()
    seen = [_cand("c0", (1, 1, 1))]
    p1 = planner.plan(req, _state(hints=NextLoopHints(phrase_policy=policy), previous=p0, seen=seen), None, CFG)
    assert p1.primary.phrases == p0.primary.phrases  # locked
    assert set(p1.supports[0].phrases) != set(desk0)
    assert any(e.text.startswith("support_retarget: 'desk'") for e in planner.hint_effects)
    # a support the policy lists keeps its phrases
    keep = PhrasePolicy(locked=True, primary_phrases=list(p0.primary.phrases), support_phrases={"desk": desk0})
    p2 = RulePlanner().plan(req, _state(hints=NextLoopHints(phrase_policy=keep), previous=p0, seen=seen), None, CFG)
    assert p2.supports[0].phrases == desk0


def test_suggested_rooms_become_soft_scopes():
    req = FinderRequest(query="the mug")
    planner = RulePlanner()
    p = planner.plan(req, _state(hints=NextLoopHints(suggested_rooms=["garage"])), None, CFG)
    assert p.scope_plan.soft_scopes[0].name == "garage" and p.scope_plan.soft_scopes[0].reason == "judge suggestion"
    assert any(e.text.startswith("suggested_rooms: ") for e in planner.hint_effects)


# ---------------------------------------------------------------- the judge emits every constraint kind
def _assessed(key, xyz, contra=(), room="kitchen"):
    card = EvidenceCard(
        candidate_key=key, label="mug", centroid=xyz, size=(0.1, 0.1, 0.1), height=0.8, detection_score=0.8,
        room_binding=RoomBinding(room=room),
    )  # fmt: skip
    return Assessed(key, card, Verification(candidate_key=key), 0.5, [Contradiction(k, t) for k, t in contra])


def test_judge_emits_point_region_room_and_frames_constraints():
    j = EvidenceJudge()
    plan = _plan(soft_scopes=[Scope(kind="room", name="kitchen")], frame_budgets={"room:kitchen": 10})
    ctx = LoopContext(loop_index=0, query="the mug", primary="mug")
    rejected = [
        _assessed("a", (1.0, 1.0, 1.0), [("colour", "colour red vs blue")]),
        _assessed("b", (1.5, 1.0, 1.0), [("colour", "colour red vs blue")]),
        _assessed("c", (8.0, 8.0, 1.0), [("type", "type mismatch")]),
    ]
    out = j._explored(ctx, _state(loop=0, explored=[1, 2, 3]), rejected, plan, nothing_viable=True)
    kinds = sorted(c.kind for c in out)
    assert kinds == ["frames", "point", "region", "room"]
    region = next(c for c in out if c.kind == "region")
    assert region.radius >= 0.25 and "a" in region.reason and "b" in region.reason
    assert next(c for c in out if c.kind == "room").room == "kitchen"


def test_judge_suggests_unsearched_likely_rooms_when_nothing_was_found():
    plan = _plan(soft_scopes=[Scope(kind="room", name="kitchen")])
    rooms = EvidenceJudge._rooms(plan, [], nothing_viable=True)
    assert rooms and "kitchen" not in rooms


# ---------------------------------------------------------------- No Feedback and the trace
def test_no_feedback_routes_as_if_nothing_was_explored():
    nf = preset("no-feedback", frame_cap=20, frame_stride=2)
    first, _ = _route(_plan(global_reserve=20), _state(loop=0), nf)
    again, _ = _route(_plan(global_reserve=20), _state(loop=1, explored=first, hints=None), nf)
    assert again == first  # blind repetition: no explored frames, no exploration schedule
    fb, _ = _route(_plan(global_reserve=20), _state(loop=1, explored=first), CFG)
    assert not set(fb) & set(first)


def test_no_feedback_planner_ignores_hints_and_carried_constraints():
    req = FinderRequest(query="the mug")
    nf = preset("no-feedback")
    p0 = RulePlanner().plan(req, LoopState(request=req), None, nf)
    hints = NextLoopHints(
        preference="both",
        suggested_rooms=["garage"],
        explored_constraints=[ExploredConstraint(kind="room", room="kitchen")],
    )
    p1 = RulePlanner().plan(req, _state(hints=hints, previous=p0), None, nf)
    assert p1 == p0


class ContinueJudge(Judge):
    def judge(self, request, plan, context, selection, state, config):
        return JudgeDecision(
            action="continue",
            reason="more",
            selected=selection.selected,
            hints=NextLoopHints(preference="routing", suggested_rooms=["office"]),
        )


def test_trace_records_hint_effects_per_loop():
    from finder.api import Finder
    from support.stand_ins import Cards, Shortlist, TakeFirst
    from test_loop_mechanics import MugOnFrame, OnePerTarget

    f = Finder(
        FinderConfig(frame_cap=10, frame_stride=1, max_loops=2),
        detector=MugOnFrame(from_frame=0),
        candidates=OnePerTarget(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        judge=ContinueJudge(),
    )
    res = f.find(SCENE, "the mug")
    assert res.trace[0].hint_effects == []
    effects = res.trace[1].hint_effects
    assert res.trace[0].hint_kinds == [] and len(res.trace[1].hint_kinds) == len(effects)
    assert {"preference", "suggested_rooms"} <= set(res.trace[1].hint_kinds)
    assert any(e.startswith("preference: routing") for e in effects)
    assert any(e.startswith("suggested_rooms: ") for e in effects)
    assert not set(res.trace[0].routed_frames) & set(res.trace[1].routed_frames)
