"""Harness session memory, reference resolution and the planner/router hooks (no scene rendering)."""

from __future__ import annotations

import pytest

from finder.harness.context import apply_request_context, resolve_step, step_phrase, time_filter
from finder.harness.session import HistoryEntry, Session
from finder.state import FinderRequest, FinderResult, TimeWindow


def _found(label: str, pos, room: str = "kitchen", key: str = "L0-x-0") -> FinderResult:
    return FinderResult(
        status="found",
        query=label,
        reason="ok",
        centroid=pos,
        label=label,
        candidate_key=key,
        first_seen=3.0,
        last_seen=9.5,
    )


def test_session_persists_round_trip(tmp_path):
    s = Session(scene="demo", task="tidy up")
    s.record(_found("mug", (1.0, 2.0, 0.9)), "pick up the red mug", step=1, role="held")
    s.record(_found("table", (3.0, 1.0, 0.4), room="dining_room", key="L0-t-0"), "put it on the table", step=2)
    s.mention("laptop")
    path = s.save(tmp_path / "sub" / "session.json")
    back = Session.load(path)
    assert back == s
    assert back.held is not None and back.held.name == "mug"
    assert back.history[0].first_seen == 3.0 and back.history[0].last_seen == 9.5
    assert back.mentioned_entities == ["mug", "table", "laptop"]
    assert _session().selected_regions == ["office", "kitchen"]
    # not-found results add nothing
    assert back.record(FinderResult(status="not_found", query="x", reason="none"), "x") is None


def test_session_load_errors(tmp_path):
    from finder.errors import ConfigError

    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ConfigError):
        Session.load(bad)
    with pytest.raises(ConfigError):
        Session.load(tmp_path / "missing.json")


@pytest.mark.parametrize(
    "text,phrase",
    [
        ("pick up the red mug in the kitchen", "the red mug in the kitchen"),
        ("put it on the brown coffee table", "the brown coffee table"),
        ("pick it up again", "it"),
        ("go back to the same desk", "the same desk"),
        ("pick up the book on it", "the book on it"),
        ("take it to the white counter", "the white counter"),
    ],
)
def test_step_phrase(text, phrase):
    assert step_phrase(text) == phrase


def _session() -> Session:
    s = Session()
    s.add(HistoryEntry(name="desk", query="go to the desk", step=1, position=(1.0, 1.0, 0.4), room="office"))
    s.add(HistoryEntry(name="mug", query="the mug on it", step=2, position=(1.1, 1.0, 0.8), room="office", role="held"))
    s.add(HistoryEntry(name="table", query="the table", step=3, position=(5.0, 2.0, 0.4), room="kitchen"))
    return s


def test_it_resolves_to_the_held_object_with_its_position():
    ctx = resolve_step("pick it up again", _session(), step=4, future_steps=["put it back where it was"])
    r = ctx.request
    assert ctx.reference == "pronoun" and ctx.referent is not None and ctx.referent.name == "mug"
    assert r is not None and r.query == "it" and r.step_label.startswith("step 4")
    assert r.future_steps == ["put it back where it was"]
    assert r.resolved_objects[-1].name == "mug"  # the planner resolves "it" to the last one
    assert r.memory_hints[0].position == (1.1, 1.0, 0.8) and r.memory_hints[0].source == "referent"


def test_support_it_and_same_and_where_it_was():
    s = _session()
    ctx = resolve_step("pick up the book on it", s)
    assert ctx.reference == "support_ref" and ctx.query == "the book on the table"
    ctx = resolve_step("go back to the same desk", s)
    assert ctx.reference == "same" and ctx.referent is not None and ctx.referent.step == 1
    ctx = resolve_step("put it back where it was", s)
    assert ctx.memory_only and ctx.referent is not None and ctx.referent.position == (1.1, 1.0, 0.8)
    # isolated: the phrase alone, no context
    iso = resolve_step("pick it up again", s, inject=False)
    assert iso.request is not None and iso.request.resolved_objects == [] and iso.request.memory_hints == []


def test_going_back_to_the_same_desk_is_not_the_desk_one_is_at():
    """ "go back to the same desk" right after putting the mug on another desk is the first desk;
    without a return ("the same desk"), or when the step before is not a desk, the latest desk."""
    s = _session()
    s.add(HistoryEntry(name="desk", query="the white desk", step=4, position=(6.0, 4.0, 0.4), room="office"))
    back = resolve_step("go back to the same desk", s)
    assert back.referent is not None and back.referent.step == 1
    assert resolve_step("return to the same desk", s).referent.step == 1  # type: ignore[union-attr]
    plain = resolve_step("look at the same desk", s)
    assert plain.referent is not None and plain.referent.step == 4
    s.add(HistoryEntry(name="table", query="the table", step=5, position=(5.0, 2.0, 0.4), room="kitchen"))
    assert resolve_step("go back to the same desk", s).referent.step == 4  # type: ignore[union-attr]
    # one desk seen twice (the same place) is that desk
    t = _session()
    t.add(HistoryEntry(name="desk", query="the desk", step=4, position=(1.1, 1.0, 0.4), room="office"))
    assert resolve_step("go back to the same desk", t).referent.step == 4  # type: ignore[union-attr]


def test_rule_planner_reads_injected_context():
    from finder.config import FinderConfig
    from finder.plan.rule_planner import RulePlanner
    from finder.state import LoopState

    ctx = resolve_step("pick it up again", _session())
    req = ctx.request.model_copy(update={"time_window": TimeWindow(start=10.0, end=20.0)})
    plan = RulePlanner().plan(req, LoopState(request=req), None, FinderConfig())
    assert plan.primary.name == "mug"
    assert plan.scope_plan.time_window == TimeWindow(start=10.0, end=20.0)
    assert plan.ranking is not None and plan.ranking.reference == "remembered mug"
    assert any(s.name == "remembered mug" and s.support_policy.execution_mode == "none" for s in plan.supports)
    # without injected context the plan has none of it
    bare = FinderRequest(query="the mug")
    p2 = RulePlanner().plan(bare, LoopState(request=bare), None, FinderConfig())
    assert p2.scope_plan.time_window is None and p2.ranking is None
    assert apply_request_context(bare, p2) is p2


def test_time_filter_restrict_and_prefer(tiny_scene):
    frames = tiny_scene.frame_indices
    ts = {i: tiny_scene.frame(i).timestamp for i in frames}
    if any(t is None for t in ts.values()):
        for k, i in enumerate(frames):
            tiny_scene.frame(i).timestamp = float(k)
    first = tiny_scene.frame(frames[0]).timestamp
    w = TimeWindow(start=first, end=first)
    assert time_filter(frames, tiny_scene, w, 0) == [frames[0]]
    pref = TimeWindow(start=first, end=first, mode="prefer")
    assert time_filter(frames, tiny_scene, pref, 0) == [frames[0]]
    assert time_filter(frames, tiny_scene, pref, 1) == frames  # later loops see every frame
    assert time_filter(frames, tiny_scene, TimeWindow(start=1e9), 0) == []


@pytest.mark.slow
def test_session_cli_survives_restart(tmp_path, capsys):
    from finder.cli import main
    from finder.find_cli import demo_scene_path

    path = tmp_path / "s.json"
    assert main(["session", "new", str(path), "--scene", str(demo_scene_path())]) == 0
    assert main(["session", "step", str(path), "pick up the black pillow in the living room"]) == 0
    # a new process reads the file: "it" resolves through the saved history
    assert main(["session", "step", str(path), "pick it up again"]) == 0
    s = Session.load(path)
    assert [e.step for e in s.history] == [1, 2] and s.history[1].name == "pillow"
    assert main(["session", "ask", str(path), "which room is the black pillow in?", "--json"]) == 0
    out = capsys.readouterr().out
    assert '"type": "attribute"' in out and "living_room" in out
