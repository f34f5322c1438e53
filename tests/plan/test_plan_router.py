"""ScopeRouter: hard scope, soft budgets with reserve, stride with per-loop offset, exclusion, cap."""

import numpy as np
import pytest

from finder.config import FinderConfig
from finder.errors import StageError
from finder.geometry import camera_pose_look_at
from finder.plan.rooms import frame_places
from finder.plan.router import ScopeRouter, coverage_sample, local_frames, van_der_corput
from finder.registry import create
from finder.scene.model import Intrinsics, Room
from finder.state import ExploredConstraint, FinderRequest, LoopState, Scope, ScopePlan, SearchPlan, TargetSpec
from support.scenes import fake_scene

ROOMS = [
    Room(name="kitchen", box=(0, 0, 5, 5)),
    Room(name="office", box=(5, 0, 10, 5)),
    Room(name="attic", floor=1, box=(0, 5, 10, 10)),
]


def _scene(n=200):
    """``n`` frames walking along y=2.5 through kitchen (x<5) then office, looking +y; the last 20 in the attic.

    Even frames carry a room label, odd ones must be placed by the camera's footprint.
    """
    poses, places = [], []
    for i in range(n):
        if i >= n - 20:
            eye, room, floor = (0.5 * (i - n + 20) + 0.2, 7.5, 1.5), "attic", 1
        else:
            eye, room, floor = (0.05 + 9.9 * i / (n - 21), 2.5, 1.5), None, None
        poses.append(camera_pose_look_at(eye, (eye[0], eye[1] + 1.0, 1.5)))
        if i % 2 == 0 and room is None:
            room = "kitchen" if eye[0] < 5 else "office"
        places.append({"room": room, "floor": floor})
    return fake_scene(poses, Intrinsics.from_fov(32, 24, 90), name="walk", frame_fields=places, rooms=ROOMS)


SCENE = _scene()
ROOM_OF = dict(zip(SCENE.frame_indices, frame_places(SCENE)[0]))


def _plan(**scope):
    primary = TargetSpec(name="mug", role="primary", phrases=["mug", "coffee mug"])
    return SearchPlan(primary=primary, scope_plan=ScopePlan(**scope))


def route(plan, config=FinderConfig(), loop=0, explored=(), scene=SCENE):
    state = LoopState(request=FinderRequest(query="the mug"), loop_index=loop, explored_frames=list(explored))
    return ScopeRouter().route(plan, scene, state, config)


def test_registered_and_frame_places_use_labels_then_footprints():
    assert isinstance(create("router", "scope"), ScopeRouter)
    names, types, floors = frame_places(SCENE)
    assert names[0] == "kitchen" and names[1] == "kitchen" and names[179] == "office"
    assert names[-1] == "attic" and floors[-1] == 1 and floors[1] == 0


def test_hard_scope_only_frames_of_that_room():
    cfg = FinderConfig(frame_stride=1)
    frames = route(_plan(hard_scopes=[Scope(kind="room", name="kitchen")], frame_budgets={"room:kitchen": 200}), cfg)
    assert frames and all(ROOM_OF[i] == "kitchen" for i in frames)
    assert len(frames) == sum(1 for r in ROOM_OF.values() if r == "kitchen")
    floor = route(_plan(hard_scopes=[Scope(kind="floor", name="1")], frame_budgets={"floor:1": 200}), cfg)
    assert floor == list(range(180, 200))
    with pytest.raises(StageError, match="hard scope"):
        route(_plan(hard_scopes=[Scope(kind="room", name="garage")]), cfg)


def test_stride_and_per_loop_offset():
    cfg = FinderConfig(frame_stride=10)
    f0 = route(_plan(global_reserve=200), cfg, loop=0)
    f1 = route(_plan(global_reserve=200), cfg, loop=1)
    assert f0 == list(range(0, 200, 10))
    assert f1 == list(range(5, 200, 10))  # van der Corput offset 0.5 * stride
    assert [van_der_corput(i) for i in range(4)] == [0.0, 0.5, 0.25, 0.75]


def test_a_survey_hint_halves_the_stride_of_the_next_loop():
    # "the lone stool" with two seen, each the other's nearest: a census, twice the fresh frames
    from finder.state import NextLoopHints

    cfg = FinderConfig(frame_stride=10)
    router = ScopeRouter()
    for survey, step in ((False, 10), (True, 5)):
        hints = NextLoopHints(preference="routing", survey=survey)
        state = LoopState(request=FinderRequest(query="the lone mug"), loop_index=1, hints=hints)
        frames = router.route(_plan(global_reserve=200), SCENE, state, cfg)
        assert len(frames) == 200 // step and np.all(np.diff(frames) == step)
        assert any(e.kind == "survey" for e in router.hint_effects) is survey


def test_budget_soft_scopes_and_reserve():
    cfg = FinderConfig(frame_stride=1, frame_cap=200)
    plan = _plan(soft_scopes=[Scope(kind="room", name="office")], frame_budgets={"room:office": 30}, global_reserve=10)
    router = ScopeRouter()
    state = LoopState(request=FinderRequest(query="the mug"))
    frames = router.route(plan, SCENE, state, cfg)
    assert len(frames) == 40
    assert sum(ROOM_OF[i] == "office" for i in frames) >= 30
    assert router.last_allocation == {"room:office": 30, "global": 10}
    # unused soft budget rolls over into the reserve
    plan2 = _plan(soft_scopes=[Scope(kind="room", name="attic")], frame_budgets={"room:attic": 50}, global_reserve=10)
    frames2 = router.route(plan2, SCENE, state, cfg)
    assert len(frames2) == 60 and router.last_allocation["room:attic"] == 20


def test_frame_cap_and_coverage_sampling_spread():
    cfg = FinderConfig(frame_stride=1, frame_cap=8)
    frames = route(_plan(global_reserve=500), cfg)
    assert len(frames) == 8
    xs = sorted(SCENE.frame(i).position[0] for i in frames)
    assert max(np.diff(xs)) < 4.0  # spread over the walk, not bunched together
    assert frames == route(_plan(global_reserve=500), cfg)  # deterministic for a seed
    assert len(route(_plan(), FinderConfig(frame_stride=1, frame_cap=5))) == 5  # empty plan: cap as reserve


def test_explored_frames_are_excluded_then_reused_when_nothing_else():
    cfg = FinderConfig(frame_stride=1)
    plan = _plan(hard_scopes=[Scope(kind="floor", name="1")], frame_budgets={"floor:1": 200})
    frames = route(plan, cfg, explored=range(180, 190))
    assert frames == list(range(190, 200))
    assert route(plan, cfg, explored=range(180, 200)) == list(range(180, 200))  # fall back, not empty


def test_explored_points_and_frame_constraints_are_deprioritised():
    cfg = FinderConfig(frame_stride=1)
    target = (2.0, 4.0, 1.5)  # in front of the kitchen cameras near x=2
    c = ExploredConstraint(kind="point", center=target, radius=0.2)
    plan = _plan(hard_scopes=[Scope(kind="room", name="kitchen")], explored_constraints=[c])
    everything = route(_plan(hard_scopes=[Scope(kind="room", name="kitchen")]), cfg)
    away, seeing, _ = ScopeRouter()._tiers(SCENE, everything, [c], set(), None)
    assert away and seeing and all(abs(SCENE.frame(i).position[0] - 2.0) > 1.0 for i in away)
    # a budget the frames away from the point can fill: only those are routed
    small = plan.model_copy(
        update={"scope_plan": plan.scope_plan.model_copy(update={"frame_budgets": {"room:kitchen": len(away)}})}
    )
    assert sorted(route(small, cfg)) == sorted(away)
    # a larger budget: they come first, then frames seeing the point fill what is left
    # (the target may stand right beside a rejected candidate)
    assert sorted(route(plan, cfg)) == sorted(everything)
    listed = ExploredConstraint(kind="frames", frame_indices=list(range(180, 195)))
    p2 = _plan(hard_scopes=[Scope(kind="floor", name="1")], explored_constraints=[listed])
    assert route(p2, cfg) == list(range(195, 200))


def test_coverage_sample_is_farthest_point():
    feats = np.array([[0.0], [0.1], [5.0], [10.0]])
    sel = coverage_sample(feats, 2, seeds=np.array([[0.0]]))
    assert sel == [3, 2]


def test_local_frames_see_the_points():
    target = np.array([[2.0, 4.0, 1.5]])
    frames = local_frames(SCENE, target, radius=0.3, budget=5)
    assert 0 < len(frames) <= 5
    assert all(abs(SCENE.frame(i).position[0] - 2.0) < 2.0 for i in frames)
    excl = local_frames(SCENE, target, radius=0.3, budget=5, exclude=frames)
    assert not set(excl) & set(frames)
    assert local_frames(SCENE, np.array([[50.0, 50.0, 0.0]]), radius=0.3, budget=5) == []
    # two points: both get views (round robin)
    two = local_frames(SCENE, np.array([[2.0, 4.0, 1.5], [8.0, 4.0, 1.5]]), radius=0.3, budget=4)
    xs = [SCENE.frame(i).position[0] for i in two]
    assert any(x < 5 for x in xs) and any(x > 5 for x in xs)


# ---------------------------------------------------------------- no per-frame Python work per loop
def _tiers_one_by_one(scene, pool, constraints, explored, names):
    """The tiers as the router computed them frame by frame before it was batched."""
    from test_scene_views import _looks_at_one_by_one

    from finder.language import vocab as V

    hard_out = set(explored) | {i for c in constraints if c.kind == "frames" for i in c.frame_indices}
    rooms_out = {V.normalize(c.room) for c in constraints if c.kind == "room" and c.room}
    pts = [c for c in constraints if c.kind in ("point", "region") and c.center is not None]
    centers = np.array([c.center for c in pts], dtype=float).reshape(-1, 3)
    radii = np.array([c.radius for c in pts], dtype=float)
    rest = [i for i in pool if i not in hard_out]
    looked = _looks_at_one_by_one(scene, rest, centers, radii, 6.0)
    soft = {i for i in rest if i in looked or ((n := names.get(i)) and V.normalize(n) in rooms_out)}
    return [i for i in rest if i not in soft], [i for i in rest if i in soft], [i for i in pool if i in hard_out]


def test_batched_tiers_and_inventory_match_the_per_frame_rules():
    from finder.plan.places import frame_places_of
    from finder.plan.router import _matches

    places = frame_places_of(SCENE)
    assert (places.names, places.types, places.floors) == frame_places(SCENE)
    constraints = [
        ExploredConstraint(kind="point", center=(2.0, 4.0, 1.5), radius=0.2),
        ExploredConstraint(kind="region", center=(7.0, 4.5, 1.0), radius=1.0),
        ExploredConstraint(kind="room", room="Office"),
        ExploredConstraint(kind="frames", frame_indices=list(range(40, 60))),
    ]
    pool = list(range(0, 200, 3))
    for cs in ([], constraints[:1], constraints[1:3], constraints):
        want = _tiers_one_by_one(SCENE, pool, cs, {3, 6, 99}, ROOM_OF)
        assert ScopeRouter()._tiers(SCENE, pool, cs, {3, 6, 99}, places) == want
    place = dict(zip(SCENE.frame_indices, zip(*frame_places(SCENE))))
    for hard in (
        [Scope(kind="room", name="kitchen")],
        [Scope(kind="room", name="kitchen"), Scope(kind="room", name="attic")],
        [Scope(kind="room", name="office"), Scope(kind="floor", name="0")],
        [Scope(kind="floor", name="1")],
    ):
        kinds = {s.kind for s in hard}
        want = [
            i
            for i in SCENE.frame_indices
            if all(any(_matches(s, *place[i]) for s in hard if s.kind == k) for k in kinds)
        ]
        assert ScopeRouter._inventory(_plan(hard_scopes=hard), SCENE, places) == want


def test_later_loops_route_without_touching_frames_one_by_one(monkeypatch):
    """After the first route of a scene (which places every frame once), a loop's routing and
    support frames read only the frame table's arrays: no frame object is made."""
    from finder.scene.frames import FrameTable
    from finder.scene.model import Scene
    from finder.state import Candidate, NextLoopHints

    scene = _scene(400)
    cfg = FinderConfig(frame_stride=3, frame_cap=60)
    plan = _plan(soft_scopes=[Scope(kind="room", name="office")], frame_budgets={"room:office": 20}, global_reserve=30)
    router = ScopeRouter()
    first = router.route(plan, scene, LoopState(request=FinderRequest(query="the mug")), cfg)

    def no(*_a, **_k):
        raise AssertionError("a frame was made one by one")

    monkeypatch.setattr(FrameTable, "__iter__", no)
    monkeypatch.setattr(FrameTable, "__getitem__", no)
    monkeypatch.setattr(Scene, "frame", no)
    seen = {
        k: Candidate(
            key=k,
            target="mug",
            role="primary",
            label="mug",
            centroid=c,
            bbox_min=c,
            bbox_max=c,
            n_points=9,
            n_views=2,
            score=0.5,
        )
        for k, c in (("a", (2.0, 4.0, 1.5)), ("b", (8.0, 4.0, 1.5)))
    }
    hints = NextLoopHints(
        follow_up_candidates=["a"],
        deprioritized_candidates=["b"],
        explored_constraints=[ExploredConstraint(kind="room", room="kitchen")],
    )
    for loop in (1, 2):
        state = LoopState(
            request=FinderRequest(query="the mug"),
            loop_index=loop,
            explored_frames=first,
            hints=hints,
            seen_candidates=seen,
        )
        routed = router.route(plan, scene, state, cfg)
        assert routed and len(routed) <= 60 and any(e.kind == "follow_up" for e in router.hint_effects)
        assert router.support_frames(plan, scene, state, cfg, [seen["a"]])
