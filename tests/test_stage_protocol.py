"""The stage protocol: interfaces declare the lifecycle hooks (no-op defaults) that the loop calls
directly, support frames come from the router object, support modes dispatch through one table,
and the stage kinds are listed in one place."""

from pathlib import Path
from typing import get_args

import numpy as np
import pytest

from finder import state as S
from finder.api import Finder
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path
from finder.loop import STAGE_KINDS as LOOP_KINDS
from finder.loop import Stages
from finder.plan.support import SUPPORT_MODES, SupportContext, support_mode
from finder.registry import register
from finder.scene import load_scene
from finder.scene.model import Frame, Intrinsics, Scene
from finder.stages import (
    STAGE_INTERFACES,
    STAGE_KINDS,
    CandidateBuilder,
    Detector,
    FrameRouter,
    Judge,
    Planner,
    Stage,
)
from support.stand_ins import Cards, Shortlist, TakeFirst


def _scene(n=20):
    frames = [
        Frame(index=i, color_path=Path(f"c{i}.png"), depth_path=Path(f"d{i}.png"), pose=np.eye(4)) for i in range(n)
    ]
    k = Intrinsics.from_fov(32, 24, 80)
    return Scene(name="fake", root=Path("."), frames=frames, color_intrinsics=k, depth_intrinsics=k, depth_scale=1000.0)


def _cand(target, role, loop_index, frames):
    return S.Candidate(
        key=f"L{loop_index}-{target}-0",
        target=target,
        role=role,
        label=target,
        centroid=(1.0, 2.0, 0.5),
        bbox_min=(0.9, 1.9, 0.4),
        bbox_max=(1.1, 2.1, 0.6),
        n_points=50,
        n_views=len(frames),
        score=0.9,
        frame_indices=frames,
        representative_views=frames[:1],
    )


def _support(mode):
    return S.TargetSpec(
        name="table",
        role="support",
        phrases=["table", "desk"],
        support_policy=S.SupportPolicy(semantic_type="anchor", execution_mode=mode, expected_value=0.5),
    )


# ------------------------------------------------------------ minimal stages (abstract methods only)
class Plan(Planner):
    def __init__(self, supports=()):
        self.supports = list(supports)

    def plan(self, request, state, scene, config):
        return S.SearchPlan(
            primary=S.TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]), supports=self.supports
        )


class First(FrameRouter):
    def route(self, plan, scene, state, config):
        return scene.frame_indices[:4]


class Everywhere(Detector):
    def __init__(self):
        self.calls = []

    def detect(self, scene, frame_indices, queries):
        self.calls.append((list(frame_indices), list(dict.fromkeys(q.target for q in queries))))
        return [
            S.Detection(
                frame_index=f,
                target=q.target,
                role=q.role,
                phrase=q.phrase,
                label=q.target,
                score=0.9,
                box=(0, 0, 2, 2),
            )
            for f in frame_indices
            for q in queries
        ]


class One(CandidateBuilder):
    def build(self, scene, detections, config, loop_index):
        frames = sorted({d.frame_index for d in detections})
        return [_cand(detections[0].target, detections[0].role, loop_index, frames)] if detections else []


class Accept(Judge):
    def judge(self, request, plan, context, selection, state, config):
        if selection.selected:
            return S.JudgeDecision(action="accept", reason="ok", selected=selection.selected, confidence=0.8)
        return S.JudgeDecision(action="abort", reason="nothing")


def _stages(**over):
    stages = dict(
        planner=Plan(),
        router=First(),
        detector=Everywhere(),
        candidates=One(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        judge=Accept(),
    )
    stages.update(over)
    return stages


# ------------------------------------------------------------ tests
def test_stage_kinds_come_from_one_place_and_config_has_each():
    assert LOOP_KINDS is STAGE_KINDS == tuple(STAGE_INTERFACES)
    assert all(issubclass(i, Stage) for i in STAGE_INTERFACES.values())
    fields = FinderConfig.model_fields
    assert tuple(k for k in fields if k in STAGE_INTERFACES) == STAGE_KINDS  # one typed config per kind, loop order
    assert not any(k.endswith("_options") for k in fields)  # no options dicts beside them
    stages = Stages.from_config(FinderConfig())
    for kind, interface in STAGE_INTERFACES.items():
        assert isinstance(getattr(stages, kind), interface)


def test_minimal_stages_use_the_default_hooks():
    for stage in _stages().values():
        stage.reset()
        assert stage.drain_events() == []
        stage.reseed(7)  # a stage without a seed draws no random numbers: nothing to seed
        assert stage.seed is None
    assert One().points is None  # the loop hands a builder's points to the evidence stage's build
    assert Plan().hint_effects == () and First().hint_effects == ()  # no hint changed anything
    One().rekey("a", "b")  # a no-op by default
    assert First().routable(Plan().plan(None, None, _scene(), None), _scene()) == list(range(20))


@register("judge", "test-protocol-seeded")
class SeededJudge(Accept):
    """A stochastic stage: its constructor sets ``seed``."""

    def __init__(self, seed: int = 0):
        self.seed = seed


@register("judge", "test-protocol-reseeds")
class ReseedingJudge(Accept):
    """A stage that derives state from its seed overrides the hook."""

    def __init__(self):
        self.calls = []

    def reseed(self, seed):
        self.calls.append(seed)


def test_the_config_seed_reaches_stages_through_the_reseed_hook():
    stages = Stages.from_config(FinderConfig(judge="test-protocol-seeded", seed=9, detection_cache=False))
    assert stages.judge.seed == 9 and stages.detector.seed == 9  # the annotation detector is seeded too
    assert stages.planner.seed is None  # not stochastic: left alone
    given = FinderConfig(judge="test-protocol-seeded", judge_options={"seed": 2}, seed=9, detection_cache=False)
    assert Stages.from_config(given).judge.seed == 2  # a seed in the options wins
    assert Stages.from_config(FinderConfig(judge="test-protocol-reseeds", seed=4)).judge.calls == [4]
    ready = SeededJudge(seed=1)  # a ready object is used as it is
    assert Stages.from_config(FinderConfig(seed=9), judge=ready).judge.seed == 1


def test_custom_judge_with_only_its_abstract_method_runs_the_default_pipeline():
    scene = load_scene(demo_scene_path())
    seen = []

    class MyJudge(Judge):
        def judge(self, request, plan, context, selection, state, config):
            seen.append(selection.selected)
            return (
                S.JudgeDecision(action="accept", reason="mine", selected=selection.selected, confidence=0.7)
                if selection.selected
                else S.JudgeDecision(action="abort", reason="mine: nothing")
            )

    res = Finder(FinderConfig(), judge=MyJudge()).find(scene, "the sofa")
    assert res.status == "found" and res.reason == "mine" and res.loops_used == 1
    assert seen == [res.candidate_key] and res.trace[0].stages["judge"] == "judge"


class Spy(Accept):
    name = "spy"

    def __init__(self):
        self.log = []

    def reset(self):
        self.log.append("reset")

    def drain_events(self):
        self.log.append("drain")
        return [f"event {len(self.log)}"]


def test_reset_and_drain_events_are_called_by_the_loop():
    spy = Spy()
    f = Finder(FinderConfig(), **_stages(judge=spy))
    res = f.find(_scene(), "the mug")
    # reset, then a drain of leftovers before loop 0, then one drain after the loop
    assert spy.log == ["reset", "drain", "drain"]
    assert res.trace[0].fallbacks == ["event 3"]
    f.find(_scene(), "the mug")
    assert spy.log[3:] == ["reset", "drain", "drain"]


def test_cached_detector_forwards_the_hooks():
    from finder.perceive.cache import CachedDetector

    class Noisy(Everywhere):
        def __init__(self):
            super().__init__()
            self.resets = 0

        def reset(self):
            self.resets += 1

        def drain_events(self):
            return ["det event"]

    inner = Noisy()
    cached = CachedDetector(inner)
    cached.reset()
    assert inner.resets == 1 and cached.drain_events() == ["det event"]


def test_custom_router_support_frames_picks_local_support_frames():
    class Local(First):
        def __init__(self):
            self.asked = []

        def support_frames(self, plan, scene, state, config, primaries):
            self.asked.append([c.key for c in primaries])
            return [11, 12]

    router, det = Local(), Everywhere()
    f = Finder(FinderConfig(), **_stages(planner=Plan([_support("local_after_primary")]), router=router, detector=det))
    res = f.find(_scene(), "the mug")
    assert router.asked == [["L0-mug-0"]]
    assert det.calls == [([0, 1, 2, 3], ["mug"]), ([11, 12], ["table"])]
    snap = res.trace[0]
    assert snap.support_frames == {"table": [11, 12]}
    assert [c.key for c in snap.candidates] == ["L0-mug-0", "L0-table-0"]


def test_default_support_frames_delegate_to_local_frames():
    from finder import plan
    from finder.plan.router import ScopeRouter
    from finder.stages import local_frames

    assert plan.router.local_frames is local_frames  # the router module still offers it

    scene = load_scene(demo_scene_path())
    cfg = FinderConfig()
    prim = [_cand("sofa", "primary", 0, [0])]
    plan = Plan().plan(None, None, scene, cfg)
    want = local_frames(scene, np.array([prim[0].centroid]), cfg.local_support_radius, cfg.frame_cap, exclude=())
    state = S.LoopState(request=S.FinderRequest(query="x"))

    class Plain(FrameRouter):  # the interface's default: local_frames around the primaries
        def route(self, plan, scene, state, config):
            return []

    assert Plain().support_frames(plan, scene, state, cfg, prim) == want
    # the scope router keeps them within the cap and the stride (nothing routed yet: all of the cap)
    got = ScopeRouter().support_frames(plan, scene, state, cfg, prim)
    assert got and set(got) <= set(want) and all(b - a >= cfg.frame_stride for a, b in zip(got, got[1:]))
    assert ScopeRouter().support_frames(plan, scene, None, cfg, []) == []


def test_support_mode_table_covers_every_mode():
    assert set(SUPPORT_MODES) == set(get_args(S.ExecutionMode))
    router = type("R", (First,), {"support_frames": lambda self, *a: [9]})()
    routed = [0, 1, 2]

    def frames(mode, n_primaries, loop_index=0):
        state = S.LoopState(request=S.FinderRequest(query="x"), loop_index=loop_index)
        prim = [_cand("mug", "primary", 0, [0])] * n_primaries
        return SUPPORT_MODES[mode].frames(SupportContext(router, None, None, state, None, routed, prim))

    assert [m for m, r in SUPPORT_MODES.items() if r.with_primary] == ["global"]
    assert frames("global", 0) == routed
    assert frames("local_after_primary", 1) == [9]
    assert frames("conditional", 1) == [] and frames("conditional", 2) == routed
    assert frames("rescue_only", 1) == [] and frames("rescue_only", 0) == routed
    assert frames("rescue_only", 1, loop_index=1) == routed
    assert frames("none", 3) == []
    assert support_mode(_support("conditional")) == "conditional"
    ctx_only = _support("global").model_copy(update={"usage": "context_only"})
    assert support_mode(ctx_only) == "none"


@pytest.mark.parametrize(
    "mode, detected", [("global", True), ("conditional", False), ("rescue_only", False), ("none", False)]
)
def test_support_modes_in_the_loop(mode, detected):
    det = Everywhere()
    res = Finder(FinderConfig(), **_stages(planner=Plan([_support(mode)]), detector=det)).find(_scene(), "mug")
    if mode == "global":  # shares the primary's detection pass
        assert det.calls == [([0, 1, 2, 3], ["mug", "table"])]
    else:
        assert det.calls == [([0, 1, 2, 3], ["mug"])]
    assert res.trace[0].support_frames == ({"table": [0, 1, 2, 3]} if detected else {})


def test_sections_accumulate_into_the_active_collector_only():
    from finder.timing import add, collect, section, stages_of

    with section("outside"):  # no collector: nothing is recorded, nothing fails
        pass
    t: dict[str, float] = {}
    with collect(t):
        with section("a"):
            pass
        with section("a"):
            with section("a.part"):
                pass
        with pytest.raises(ValueError):
            with section("b"):
                raise ValueError
        add("c", 0.5)
        inner: dict[str, float] = {}
        with collect(inner), section("d"):
            pass
    assert set(t) == {"a", "a.part", "b", "c"} and t["a"] >= t["a.part"] >= 0 and t["c"] == 0.5
    assert set(inner) == {"d"}
    assert set(stages_of(t)) == {"a", "b", "c"}
