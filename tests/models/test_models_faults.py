"""Model calls under faults: one deadline per answer, fast failure while a server is down, only
validated answers cached (per server), nothing sent to a server nobody named, and garbage
answers reported as what the server sent. All servers run on 127.0.0.1."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from finder.api import Finder
from finder.errors import ConfigError
from finder.find_cli import demo_scene_path
from finder.models.base import ModelError
from finder.models.cache import ResponseCache
from finder.models.openai_backend import OPENAI_URL
from finder.registry import create
from finder.state import FinderRequest, LoopState
from finder.verify.llm_selection_planner import LLMSelectionPlanner
from support.fake_openai import FakeOpenAI, SilentServer, opts
from support.stage_inputs import context

pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")

SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
MSG = [{"role": "user", "content": "hi"}]
DEADLINE, SLACK = 1.0, 0.8
GOOD = {"shortlist": ["mug-0"], "rationale": "best card", "views": [{"candidate": "mug-0", "frames": [0, 1]}]}
BAD = {"shortlist": ["nope"], "rationale": "a key that is not a card"}


def plan_selection(url: str, **kw):
    """One LLM selection-planner call; returns (plan, fallback lines, seconds)."""
    stage = LLMSelectionPlanner(model_options=opts(url, **kw))
    t0 = time.monotonic()
    plan = stage.plan(context(), LoopState(request=FinderRequest(query="the red mug")), _cfg())
    return plan, stage.drain_events(), time.monotonic() - t0


def _cfg():
    from finder.config import FinderConfig

    return FinderConfig(shortlist_size=2, views_per_candidate=2)


# ---------------------------------------------------------------- 1. one deadline, then the cooldown
@pytest.mark.parametrize("server", ["silent", "503"])
def test_a_stuck_server_costs_one_deadline_then_fails_fast(server):
    with SilentServer() if server == "silent" else FakeOpenAI([{"status": 503}]) as s:
        slow = dict(deadline=DEADLINE, timeout=10.0, max_retries=50, backoff=0.1, backoff_max=0.2)
        plan, events, took = plan_selection(s.url, **slow)
        assert plan.planner == "typed" and took < DEADLINE + SLACK, took  # fell back within the deadline
        assert len(events) == 1 and events[0].startswith("selection_planner llm -> typed (loop 0): timeout")
        assert f"within the {DEADLINE:g} s deadline" in events[0]
        sent = len(getattr(s, "requests", []))
        plan, events, took = plan_selection(s.url, **slow)  # another stage, same server: no waiting
        assert plan.planner == "typed" and took < 0.3 and "unavailable: skipping" in events[0]
        assert len(getattr(s, "requests", [])) == sent


def test_deadline_covers_response_format_negotiation_and_5xx_after_retries_marks_the_server_down():
    reject = {"status": 400, "body": {"error": {"message": "unknown response_format"}}}
    with FakeOpenAI([reject, {"hang": 5}]) as f:
        t0 = time.monotonic()
        with pytest.raises(ModelError, match="deadline") as e:
            create("model", "openai", **opts(f.url, deadline=DEADLINE)).complete_json(MSG, SCHEMA, "A")
        assert e.value.reason == "timeout" and time.monotonic() - t0 < DEADLINE + SLACK
        assert len(f.requests) == 2  # json_schema refused, the next mode hung until the deadline
    with FakeOpenAI([{"status": 502}]) as f:
        with pytest.raises(ModelError, match="answered 502"):
            create("model", "openai", **opts(f.url, max_retries=1)).complete_json(MSG, SCHEMA, "A")
        with pytest.raises(ModelError, match="skipping"):
            create("model", "openai", **opts(f.url)).complete_json(MSG, SCHEMA, "A")
        assert len(f.requests) == 2


def test_default_deadline_is_30_s_or_a_longer_timeout():
    assert create("model", "openai", base_url="http://127.0.0.1:9/v1").deadline == 30.0
    assert create("model", "openai", base_url="http://127.0.0.1:9/v1", timeout=120).deadline == 120.0
    assert create("model", "openai", base_url="http://127.0.0.1:9/v1", timeout=120, deadline=5).deadline == 5.0


# ---------------------------------------------------------------- 2. cache: validated answers, per server
def test_invalid_answers_are_not_cached_and_a_fixed_server_is_asked_again(tmp_path):
    cache = str(tmp_path)
    with FakeOpenAI([{"text": "<html>oops"}, {"json": BAD}, {"json": GOOD}]) as f:
        plan, events, _ = plan_selection(f.url, cache_dir=cache)  # garbage, then repaired but still invalid
        assert plan.planner == "typed" and len(f.requests) == 2 and len(ResponseCache(cache)) == 0
        plan, events, _ = plan_selection(f.url, cache_dir=cache)  # the server is fixed: asked again
        assert plan.planner == "llm" and plan.shortlist == ["mug-0"] and events == []
        assert len(f.requests) == 3 and len(ResponseCache(cache)) == 1
        plan, _, _ = plan_selection(f.url, cache_dir=cache)  # the valid answer replays
        assert plan.planner == "llm" and len(f.requests) == 3


def test_servers_at_different_addresses_do_not_share_cache_entries(tmp_path):
    with FakeOpenAI([{"json": {"a": 1}}]) as one, FakeOpenAI([{"json": {"a": 2}}]) as two:
        first = create("model", "openai", **opts(one.url, cache_dir=str(tmp_path)))
        second = create("model", "openai", **opts(two.url, cache_dir=str(tmp_path)))
        assert first.complete_json(MSG, SCHEMA, "A")[0] == {"a": 1}
        assert second.complete_json(MSG, SCHEMA, "A")[0] == {"a": 2}
        assert first.complete_json(MSG, SCHEMA, "A")[1].cached
        assert (len(one.requests), len(two.requests)) == (1, 1)


# ---------------------------------------------------------------- 3. nothing leaves for an unnamed server
def test_llm_preset_refuses_to_send_anything_until_a_server_is_named(monkeypatch):
    for var in ("FINDER_LLM_BASE_URL", "FINDER_VLM_BASE_URL"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("OPENAI_API_KEY", "sk-would-be-sent")
    with FakeOpenAI([{"json": {}}]) as f:
        with pytest.raises(ConfigError, match="planner 'llm'.*FINDER_LLM_BASE_URL is not set") as e:
            Finder("llm")
        assert "provider='openai'" in str(e.value)
        monkeypatch.setenv("FINDER_LLM_BASE_URL", f.url)
        with pytest.raises(ConfigError, match="selector 'vlm'.*FINDER_VLM_BASE_URL is not set"):
            Finder("llm")  # the scene images would go to the verifier's server: it must be named too
        monkeypatch.setenv("FINDER_VLM_BASE_URL", f.url)
        assert Finder("llm").stages.selector.backend.base_url == f.url
        assert f.requests == []
    explicit = create("model", "openai", provider="openai")
    assert explicit.base_url == OPENAI_URL
    with pytest.raises(ConfigError, match="provider 'azure' is unknown"):
        create("model", "openai", provider="azure")


def test_find_with_the_llm_preset_and_no_server_exits_2_before_any_loop():
    finder = Path(sys.executable).with_name("finder")
    if not finder.exists():
        pytest.skip("no installed `finder` script: pip install -e .")
    env = {
        k: v for k, v in os.environ.items() if k not in ("FINDER_LLM_BASE_URL", "FINDER_VLM_BASE_URL", "FINDER_DEBUG")
    }
    env["OPENAI_API_KEY"] = "sk-would-be-sent"
    cp = subprocess.run(
        [str(finder), "find", "--scene", str(demo_scene_path()), "--query", "the towel", "--preset", "llm"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        stdin=subprocess.DEVNULL,
    )
    assert cp.returncode == 2, cp.stderr
    err = " ".join(cp.stderr.split())
    assert "FINDER_LLM_BASE_URL" in err and "provider='openai'" in err and "Traceback" not in err
    assert "loop 1" not in cp.stdout


# ---------------------------------------------------------------- 5. garbage bodies say what was sent
@pytest.mark.parametrize(
    "body,ctype,shown",
    [
        (b"<html>oops</html>", "text/html", "<html>oops"),
        (b"<html>oops</html>", "application/json", "<html>oops"),
        (b'{"hello": "world"}', "application/json", '{"hello": "world"}'),
        (b"x" * 500, "text/plain", "x" * 100 + "' ..."),
    ],
)
def test_a_200_that_is_not_a_chat_completion_names_what_was_sent_and_the_stage(body, ctype, shown):
    with FakeOpenAI([{"raw": body, "ctype": ctype}]) as f:
        with pytest.raises(ModelError, match="not with a chat completion") as e:
            create("model", "openai", **opts(f.url)).complete_json(MSG, SCHEMA, "A")
        assert e.value.reason == "bad_response" and shown in str(e.value)
        plan, events, _ = plan_selection(f.url)
    assert plan.planner == "typed" and events[0].startswith("selection_planner llm -> typed (loop 0): bad_response")
    assert shown in events[0] and "JSONDecodeError" not in events[0]
