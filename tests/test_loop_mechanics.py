"""The loop's own mechanics with scripted stages: only the judge ends an episode,
hints carry across loops (not with No Feedback), the budget is enforced, a stage
failure keeps the trace, and user stages plug in by registry name."""

import numpy as np
import pytest

from finder import state as S
from finder.api import Finder
from finder.config import FinderConfig, preset
from finder.errors import StageError
from finder.registry import register
from finder.scene.model import Intrinsics
from finder.stages import (
    CandidateBuilder,
    Detector,
    FrameRouter,
    Judge,
    Planner,
)
from support.scenes import fake_scene
from support.stand_ins import Cards, Shortlist, TakeFirst


def _scene(n=30):
    return fake_scene([np.eye(4) for _ in range(n)], Intrinsics.from_fov(32, 24, 80))


class ScriptPlanner(Planner):
    def __init__(self):
        self.seen_hints = []

    def plan(self, request, state, scene, config):
        self.seen_hints.append(state.hints)
        return S.SearchPlan(primary=S.TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]))


class FirstFrames(FrameRouter):
    def route(self, plan, scene, state, config):
        return [f for f in scene.frame_indices if f not in state.explored_frames][:5]


class MugOnFrame(Detector):
    """Sees the mug only on frames >= ``from_frame`` (so loop 1 finds nothing)."""

    def __init__(self, from_frame=5):
        self.from_frame = from_frame
        self.calls = []

    def detect(self, scene, frame_indices, queries):
        self.calls.append(list(frame_indices))
        return [
            S.Detection(
                frame_index=f, target=q.target, role=q.role, phrase=q.phrase, label="mug", score=0.9, box=(0, 0, 2, 2)
            )
            for f in frame_indices
            if f >= self.from_frame
            for q in queries[:1]
        ]


class OnePerTarget(CandidateBuilder):
    def build(self, scene, detections, config, loop_index):
        if not detections:
            return []
        d = detections[0]
        return [
            S.Candidate(
                key=f"L{loop_index}-{d.target}-0",
                target=d.target,
                role=d.role,
                label=d.label,
                centroid=(1.0, 2.0, 0.5),
                bbox_min=(0.9, 1.9, 0.4),
                bbox_max=(1.1, 2.1, 0.6),
                n_points=50,
                n_views=len(detections),
                score=d.score,
                frame_indices=sorted({x.frame_index for x in detections}),
                representative_views=[d.frame_index],
            )
        ]


class AcceptOrContinue(Judge):
    def judge(self, request, plan, context, selection, state, config):
        if selection.selected:
            return S.JudgeDecision(action="accept", reason="one candidate", selected=selection.selected, confidence=0.8)
        return S.JudgeDecision(
            action="continue", reason="no mug yet", hints=S.NextLoopHints(preference="both", notes=["look elsewhere"])
        )


def _finder(config=None, **over):
    stages = dict(
        planner=ScriptPlanner(),
        router=FirstFrames(),
        detector=MugOnFrame(),
        candidates=OnePerTarget(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
        judge=AcceptOrContinue(),
    )
    stages.update(over)
    return Finder(config or FinderConfig(), **stages)


def test_zero_detections_in_loop1_recovered_in_loop2_via_hints():
    f = _finder()
    res = f.find(_scene(), "the mug")
    assert res.status == "found" and res.loops_used == 2
    assert res.trace[0].decision.action == "continue" and res.trace[1].decision.action == "accept"
    assert res.centroid == (1.0, 2.0, 0.5) and res.views == [5]
    # loop 2's planner saw loop 1's hints; the router skipped explored frames
    assert f.stages.planner.seen_hints[1].notes == ["look elsewhere"]
    assert res.trace[1].routed_frames == [5, 6, 7, 8, 9]
    assert S.FinderResult.from_json(res.to_json()) == res


def test_no_feedback_clears_hints_between_loops():
    f = _finder(preset("no-feedback"))
    f.find(_scene(), "the mug")
    assert f.stages.planner.seen_hints[1] is None


def test_budget_is_enforced_even_if_judge_says_continue():
    f = _finder(FinderConfig(max_loops=2), detector=MugOnFrame(from_frame=999))
    res = f.find(_scene(), "the mug")
    assert res.loops_used == 2 and res.status == "not_found"
    assert res.trace[-1].decision.action == "abort" and "budget" in res.reason


def test_single_shot_runs_one_loop():
    res = _finder(preset("single-shot"), detector=MugOnFrame(from_frame=999)).find(_scene(), "the mug")
    assert res.loops_used == 1 and res.status == "not_found"


class Exploding(Detector):
    def detect(self, scene, frame_indices, queries):
        if 5 in frame_indices:
            raise StageError("detector server is down", "start it or pick another detector")
        return []


def test_stage_failure_keeps_trace_of_earlier_loops():
    res = _finder(detector=Exploding()).find(_scene(), "the mug")
    assert res.status == "error" and "server is down" in res.reason
    assert len(res.trace) == 1 and res.trace[0].decision.action == "continue"


def test_detection_not_repeated_for_processed_frames():
    det = MugOnFrame(from_frame=999)
    _finder(
        FinderConfig(max_loops=3),
        detector=det,
        router=type(
            "All", (FrameRouter,), {"route": lambda self, plan, scene, state, config: scene.frame_indices[:5]}
        )(),
    ).find(_scene(), "mug")
    assert det.calls == [[0, 1, 2, 3, 4]]  # later loops route the same frames: nothing new to detect


@register("judge", "always-abort-test")
class AlwaysAbort(Judge):
    def __init__(self, why="user judge"):
        self.why = why

    def judge(self, request, plan, context, selection, state, config):
        return S.JudgeDecision(action="abort", reason=self.why)


def test_user_stage_plugs_in_by_registry_name_and_by_import_path():
    cfg = FinderConfig(judge="always-abort-test", judge_options={"why": "plugged in"})
    stages = dict(
        planner=ScriptPlanner(),
        router=FirstFrames(),
        detector=MugOnFrame(),
        candidates=OnePerTarget(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
    )
    res = Finder(cfg, **stages).find(_scene(), "mug")
    assert res.status == "not_found" and res.reason == "plugged in"
    cfg2 = FinderConfig(judge=f"{__name__}:AlwaysAbort")
    assert Finder(cfg2, **stages).find(_scene(), "mug").reason == "user judge"


def test_unknown_stage_name_lists_known_ones():
    stages = dict(
        planner=ScriptPlanner(),
        router=FirstFrames(),
        detector=MugOnFrame(),
        candidates=OnePerTarget(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
    )
    with pytest.raises(Exception, match="unknown judge 'nope'.*always-abort-test"):
        Finder(FinderConfig(judge="nope"), **stages)


def test_user_stage_plugs_in_through_an_entry_point(tmp_path, monkeypatch):
    from finder import registry

    (tmp_path / "myplug.py").write_text(
        "from finder.stages import Judge\n"
        "from finder.state import JudgeDecision\n"
        "class Stop(Judge):\n"
        "    def judge(self, request, plan, context, selection, state, config):\n"
        "        return JudgeDecision(action='abort', reason='entry point judge')\n"
    )
    dist = tmp_path / "myplug-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: myplug\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[finder.plugins]\njudge.stopper = myplug:Stop\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    registry.refresh()
    stages = dict(
        planner=ScriptPlanner(),
        router=FirstFrames(),
        detector=MugOnFrame(),
        candidates=OnePerTarget(),
        evidence=Cards(),
        selection_planner=Shortlist(),
        selector=TakeFirst(),
    )
    res = Finder(FinderConfig(judge="stopper"), **stages).find(_scene(), "mug")
    assert res.reason == "entry point judge"
    assert "stopper" in registry.available("judge")


def test_every_preset_builds_its_stages(monkeypatch):
    from finder.config import PRESETS

    # model presets send nothing until a server is named (a local, unused address here)
    monkeypatch.setenv("FINDER_LLM_BASE_URL", "http://127.0.0.1:9/v1")
    monkeypatch.setenv("FINDER_VLM_BASE_URL", "http://127.0.0.1:9/v1")
    for name in PRESETS:
        f = Finder(name)
        assert f.config == preset(name)
    assert Finder("llm").stages.names()["selector"] == "vlm"
    assert Finder("llm-selection-planner").stages.names()["selection_planner"] == "llm"


class RetargetPlanner(ScriptPlanner):
    """Loop 2 switches the primary's phrases, as after zero detections."""

    def plan(self, request, state, scene, config):
        self.seen_hints.append(state.hints)
        phrases = ["mug", "cup"] if state.loop_index == 0 else ["beaker", "tumbler"]
        return S.SearchPlan(primary=S.TargetSpec(name="mug", role="primary", phrases=phrases))


def test_retargeted_phrases_are_tried_on_frames_already_covered():
    det = MugOnFrame(from_frame=999)
    same_frames = type("Same", (FrameRouter,), {"route": lambda self, plan, scene, state, config: [0, 1, 2]})()
    _finder(FinderConfig(max_loops=2), planner=RetargetPlanner(), detector=det, router=same_frames).find(
        _scene(), "mug"
    )
    assert det.calls == [[0, 1, 2], [0, 1, 2]]  # new phrases, same frames: detected again


def test_the_loop_stops_when_nothing_new_is_left_to_look_at():
    """An absent object in a small hard scope: the judge keeps asking for more, but once every
    routable frame has been explored with every phrase tried, the loop stops before max_loops."""
    from finder.find_cli import demo_scene_path
    from finder.scene import load_scene

    scene = load_scene(demo_scene_path())
    res = Finder(preset("adaptive", max_loops=20)).find(scene, "the piano in the bathroom")
    assert res.status == "not_found" and res.loops_used < 20
    assert res.reason.startswith("every routable frame is explored")
    bathroom = set(Finder("adaptive").stages.router.routable(res.trace[0].plan, scene))
    assert bathroom <= {f for s in res.trace for f in s.routed_frames}


def test_seen_keys_are_inherited_one_to_one():
    # one mug candidate seen in loop 0; loop 1 tells two mugs 0.12 m apart from each other: the
    # nearer keeps the key, the other keeps its own (two objects under one key read as one)
    loop = Finder("adaptive").loop

    def mug(key, x, loop_index):
        return S.Candidate(
            key=key, target="mug", role="primary", label="mug", centroid=(x, 0.0, 1.0), bbox_min=(x - 0.04, -0.04, 0.95),
            bbox_max=(x + 0.04, 0.04, 1.05), n_points=50, n_views=1, score=0.9, loop_index=loop_index,
        )  # fmt: skip

    state = S.LoopState(
        request=S.FinderRequest(query="the mug"), seen_candidates={"L0-mug-0": mug("L0-mug-0", 0.05, 0)}
    )
    got = loop._inherit_keys([mug("L1-mug-0", 0.0, 1), mug("L1-mug-1", 0.12, 1)], state)
    assert [c.key for c in got] == ["L0-mug-0", "L1-mug-1"]
    assert got[0].loop_index == 0 and got[1].loop_index == 1
    far = loop._inherit_keys([mug("L1-mug-0", 2.0, 1)], state)
    assert [c.key for c in far] == ["L1-mug-0"]  # beyond merge_distance: a new object
