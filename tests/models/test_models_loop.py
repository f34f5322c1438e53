"""The four model-backed stages inside the real loop, on the shipped demo scene, over local HTTP.

The endpoint is a scripted OpenAI-compatible server that answers each stage from the
payload it receives (verify what was shortlisted, accept what the verifier picked) and
answers the planner with garbage, so one episode exercises the model path of three
stages with real boxed frames as images, and the recorded rule fallback of the fourth
(one line per loop in ``finder find``'s output).
"""

import json

import pytest
from rich.markup import escape

from finder.api import Finder
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path, describe_loop
from finder.models.accounting import track
from finder.models.images import decode_data_url
from finder.models.prompts import CANDIDATE_VERIFICATION_PROMPT, LOOP_JUDGMENT_PROMPT, SELECTION_PLANNING_PROMPT
from finder.plan.llm_planner import LLMPlanner
from finder.scene import load_scene
from finder.state import FinderResult
from finder.verify.llm_judge import LLMJudge
from finder.verify.llm_selection_planner import LLMSelectionPlanner
from finder.verify.vlm_selector import VLMSelector
from support.fake_openai import FakeOpenAI, opts

pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")


def payload(body: dict) -> tuple[str, dict]:
    system = body["messages"][0]["content"]
    user = body["messages"][1]["content"]
    text = user if isinstance(user, str) else user[0]["text"]
    return system, json.loads(text)


def responder(body: dict) -> dict:
    system, p = payload(body)
    if system.startswith(SELECTION_PLANNING_PROMPT):
        best = sorted(p["cards"], key=lambda c: -c["rank_score"])[: p["shortlist_size"]]
        return {
            "json": {
                "shortlist": [c["key"] for c in best],
                "rationale": "by rank score",
                "views": [{"candidate": c["key"], "frames": c["views"][:2]} for c in best],
            }
        }
    if system.startswith(CANDIDATE_VERIFICATION_PROMPT):
        keys = p["answer_for"]
        return {
            "json": {
                "selected": keys[0],
                "verifications": [
                    {
                        "candidate_key": k,
                        "object_type_match": "strong" if i == 0 else "weak",
                        "cited_images": [m["image"] for m in p["manifest"] if m["candidate"] == k],
                    }
                    for i, k in enumerate(keys)
                ],
            }
        }
    if system.startswith(LOOP_JUDGMENT_PROMPT):
        sel = p["verifier_selected"]
        if sel:
            return {
                "json": {
                    "action": "accept",
                    "reason": "verifier pick, no contradiction",
                    "selected": sel,
                    "confidence": 0.7,
                }
            }
        return {"json": {"action": "continue", "reason": "no candidate", "hints": {"preference": "both"}}}
    return {"text": "I am not sure what you mean."}  # the planner: unusable, twice


def test_model_stages_run_the_demo_loop_with_recorded_fallbacks():
    scene = load_scene(demo_scene_path())
    with FakeOpenAI([responder]) as f:
        o = opts(f.url, max_image_side=160)
        stages = {
            "planner": LLMPlanner(model_options=o),
            "selection_planner": LLMSelectionPlanner(model_options=o),
            "selector": VLMSelector(model_options=o),
            "judge": LLMJudge(model_options=o),
        }
        finder = Finder(FinderConfig(), **stages)
        with track() as acct:
            res = finder.find(scene, "I'm looking for the white toilet in the bathroom", room="bathroom")
    assert FinderResult.from_json(res.to_json()) == res
    assert res.status == "found" and res.label and "toilet" in res.label
    last = res.trace[-1]
    assert (last.plan.planner, last.selection_plan.planner, last.selection.selector, last.decision.judge) == (
        "rule",
        "llm",
        "vlm",
        "llm",
    )
    # the loop copies each stage's fallback events into that loop's snapshot
    events = [e for s in res.trace for e in s.fallbacks]
    assert len(events) == res.loops_used and all(e.startswith("planner llm -> rule") for e in events)
    assert all(len(s.fallbacks) == 1 for s in res.trace)
    assert all(s.drain_events() == [] for s in stages.values())
    # `finder find` shows each fallback on a line of its own
    for snap in res.trace:
        shown = [line for line in describe_loop(snap) if "fallback" in line]
        assert shown == [f"  [yellow]fallback[/yellow]: {escape(snap.fallbacks[0])}"]
    # the selector really sent full frames with boxes, one per manifest entry
    vreq = next(b for b in f.requests if b["messages"][0]["content"].startswith(CANDIDATE_VERIFICATION_PROMPT))
    parts = vreq["messages"][1]["content"]
    manifest = json.loads(parts[0]["text"])["manifest"]
    imgs = [p["image_url"]["url"] for p in parts[1:]]
    assert len(imgs) == len(manifest) >= 1 and max(decode_data_url(imgs[0]).shape[:2]) == 160
    assert acct.stage("planner").fallbacks == res.loops_used and acct.stage("judge").calls == res.loops_used
    assert acct.total.http_attempts == len(f.requests)
