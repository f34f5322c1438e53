"""Issue 26: the LLM planner keeps the rule planner's contract on the target: a primary that
names no object of the query (a room, a leftover verb phrase) is sent back for repair, then the
rule planner plans the loop."""

import json

import pytest

from finder import state as S
from finder.config import FinderConfig
from finder.plan.llm_planner import LLMPlanner
from support.fake_openai import FakeOpenAI, opts

pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")

QUERY = "could you check the kitchen for a mug"


def answer(name: str, phrases: list[str]) -> dict:
    return {"primary": {"name": name, "phrases": phrases}, "supports": [], "evidence_goals": [f"primary: {name}"]}


def state() -> S.LoopState:
    return S.LoopState(request=S.FinderRequest(query=QUERY))


def test_a_room_as_the_target_is_repaired(tiny_scene):
    with FakeOpenAI(
        [{"json": answer("kitchen", ["kitchen", "kitchen area"])}, {"json": answer("mug", ["mug", "cup"])}]
    ) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        plan = planner.plan(state().request, state(), tiny_scene, FinderConfig())
    assert plan.planner == "llm" and plan.primary.name == "mug" and planner.usage.repairs == 1
    assert "names no object" in f.requests[1]["messages"][3]["content"]


def test_a_leftover_as_the_target_falls_back_to_the_rule_planner(tiny_scene):
    bad = {"json": answer("check kitchen", ["check kitchen", "kitchen check"])}
    with FakeOpenAI([bad, bad]) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        plan = planner.plan(state().request, state(), tiny_scene, FinderConfig())
    assert plan.planner == "rule" and plan.primary.name == "mug"
    assert json.dumps(planner.drain_events()).count("llm -> rule") == 1
