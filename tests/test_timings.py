"""Where T_q goes (finder.timing): stages and their parts, parts that never overlap, model time per
stage through the real loop, and ``finder find --timings``.

The section rules run on a fake clock (only explicit ticks pass time), so their figures are exact.
The loop tests run on the real clock and assert relations only (parts within their stage, loops
adding up to the result), plus lower bounds a scripted server's delay guarantees."""

from __future__ import annotations

import json
import time
import types

import pytest

from finder import timing
from finder.timing import MODEL_CALLS, OTHER, OUTSIDE, TOTAL, breakdown, collect, lines, part, section


@pytest.fixture
def clock(monkeypatch):
    """A fake ``perf_counter`` for finder.timing: ``clock(s)`` lets ``s`` seconds pass."""
    now = [0.0]
    monkeypatch.setattr(timing, "time", types.SimpleNamespace(perf_counter=lambda: now[0]))

    def tick(s: float) -> None:
        now[0] += s

    return tick


def test_a_nested_part_pauses_the_outer_one(clock):
    t: dict[str, float] = {}
    with collect(t), section("detect"):
        clock(1)  # stage glue: in detect, in no part
        with section("detect.post"):
            clock(2)
            with section("detect.forward"):  # e.g. a segmenter inside mask making
                clock(4)
                with section("detect.pre"):
                    clock(8)
                clock(16)
            clock(32)
        with section("detect.forward"):
            clock(64)
    assert t == {"detect": 127, "detect.post": 34, "detect.forward": 84, "detect.pre": 8}
    (st,) = breakdown(t)
    assert st.name == "detect" and st.unattributed == 1 and list(st.parts) == ["forward", "post", "pre"]


def test_a_part_closes_on_error_and_the_same_part_nested_counts_once(clock):
    t: dict[str, float] = {}
    with collect(t), section("select"):
        with pytest.raises(RuntimeError), section("select.model"):
            clock(3)
            raise RuntimeError
        with section("select.model"), section("select.model"):  # a stage's and its backend's marks
            clock(5)
        clock(1)
    assert t == {"select": 9, "select.model": 8}


def test_part_names_the_current_stage_and_records_nothing_outside_one(clock):
    t: dict[str, float] = {}
    with part("model"):  # no collector
        clock(1)
    with collect(t):
        with part("model"):  # a collector but no stage: no name to give it
            clock(2)
        with section("plan"):
            assert timing.current_stage() == "plan"
            with part("model"):
                clock(4)
        with section("judge"), part("model"):
            clock(8)
        assert timing.current_stage() is None
    assert t == {"plan": 4, "plan.model": 4, "judge": 8, "judge.model": 8}


def test_lines_nest_parts_under_their_stage_in_loop_order():
    t = {
        "judge": 1.0,
        "judge.model": 0.8,
        "detect.forward": 3.0,
        "detect": 6.0,
        "detect.pre": 1.0,
        "plan": 0.5,
        "plan.model": 0.4,
        "custom": 0.1,
        TOTAL: 8.0,
    }
    got = [(ln.stage, ln.part, round(ln.seconds, 6), round(ln.share, 6)) for ln in lines(t)]
    assert got == [
        ("plan", "", 0.5, 0.0625),
        ("plan", "model", 0.4, 0.05),
        ("plan", OTHER, 0.1, 0.0125),
        ("detect", "", 6.0, 0.75),
        ("detect", "forward", 3.0, 0.375),
        ("detect", "pre", 1.0, 0.125),
        ("detect", OTHER, 2.0, 0.25),
        ("judge", "", 1.0, 0.125),
        ("judge", "model", 0.8, 0.1),
        ("judge", OTHER, 0.2, 0.025),
        ("custom", "", 0.1, 0.0125),  # a stage the loop does not know: after the known ones
        (MODEL_CALLS, "", 1.2, 0.15),
        (OUTSIDE, "", 0.4, 0.05),
        (TOTAL, "", 8.0, 1.0),
    ]
    # a loop's snapshot has no total: shares are of the stages' sum; an old log has no parts
    assert [(ln.stage, ln.part, ln.share) for ln in lines({"plan": 1.0, "detect": 3.0})] == [
        ("plan", "", 0.25),
        ("detect", "", 0.75),
    ]
    assert lines({}) == []


# ---------------------------------------------------------------- the real loop
def test_every_stage_and_loop_adds_up_in_the_result():
    from finder.api import Finder
    from finder.config import preset
    from finder.find_cli import demo_scene_path
    from finder.scene import load_scene

    res = Finder(preset("adaptive")).find(
        load_scene(demo_scene_path()), "find the white bedside table close to the rug"
    )
    assert res.loops_used >= 2  # a multi-loop episode
    for snap in res.trace:
        assert {"plan", "route", "detect", "evidence", "selection_plan", "select", "judge"} <= set(snap.timings)
    assert_consistent(res)


def assert_consistent(res) -> None:
    """Per-loop timings sum to the result's; each stage's parts fit in it; stages fit in the total."""
    summed = timing.merged(s.timings for s in res.trace)
    assert set(res.timings) == set(summed) | {TOTAL}
    for k, v in summed.items():
        assert res.timings[k] == pytest.approx(v, rel=1e-9, abs=1e-12)
    for st in breakdown(res.timings):
        assert sum(st.parts.values()) <= st.seconds * (1 + 1e-9), st
    assert sum(v for k, v in timing.stages_of(res.timings).items() if k != TOTAL) <= res.timings[TOTAL]


def test_model_backed_stages_record_their_model_time():
    pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")
    from test_models_loop import responder

    from finder.api import Finder
    from finder.config import FinderConfig
    from finder.find_cli import demo_scene_path
    from finder.models.prompts import LOOP_JUDGMENT_PROMPT
    from finder.plan.llm_planner import LLMPlanner
    from finder.scene import load_scene
    from finder.verify.llm_judge import LLMJudge
    from finder.verify.llm_selection_planner import LLMSelectionPlanner
    from finder.verify.vlm_selector import VLMSelector
    from support.fake_openai import FakeOpenAI, opts

    delay = 0.15

    def slow_judge(body: dict) -> dict:
        if body["messages"][0]["content"].startswith(LOOP_JUDGMENT_PROMPT):
            time.sleep(delay)  # the judge's model takes at least this long per call
        return responder(body)

    with FakeOpenAI([slow_judge]) as f:
        o = opts(f.url, max_image_side=160)
        finder = Finder(
            FinderConfig(),
            planner=LLMPlanner(model_options=o),
            selection_planner=LLMSelectionPlanner(model_options=o),
            selector=VLMSelector(model_options=o),
            judge=LLMJudge(model_options=o),
        )
        res = finder.find(load_scene(demo_scene_path()), "the white toilet in the bathroom", room="bathroom")
    assert res.status == "found"
    t = res.timings
    for stage in ("plan", "selection_plan", "select", "judge"):  # the planner's garbage answers count too
        assert 0 < t[f"{stage}.model"] <= t[stage], stage
    assert t["judge.model"] >= delay * res.loops_used
    assert "route.model" not in t and "detect.model" not in t  # rule stages make no model calls
    models = next(ln for ln in lines(t) if ln.stage == MODEL_CALLS)
    assert models.seconds == pytest.approx(sum(v for k, v in t.items() if k.endswith(".model")))
    assert_consistent(res)


def test_find_cli_prints_the_breakdown(capsys):
    from finder.cli import main
    from finder.find_cli import demo_scene_path

    args = ["find", "--scene", str(demo_scene_path()), "-q", "the white toilet in the bathroom", "--timings"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Where the time goes" in out
    table = out[out.index("Where the time goes") :].splitlines()
    names = [row.split()[0] for row in table if row.strip() and row.split()[0] in timing.STAGES]
    assert names == [s for s in timing.STAGES if s in names] and {"plan", "detect", "judge"} <= set(names)
    assert any(row.split()[0] == "total" and row.rstrip().endswith("100.0%") for row in table if row.strip())
    # with --json stdout stays one JSON document; the table goes to stderr
    assert main([*args, "--json"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["status"] == "found" and "Where the time goes" in cap.err
