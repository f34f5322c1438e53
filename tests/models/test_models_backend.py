"""Backends, images, schemas, cache and accounting of finder.models, over real local HTTP.

Every HTTP test talks to a server this file starts on 127.0.0.1 (tests/support/fake_openai.py);
nothing leaves the machine.
"""

import json
import multiprocessing as mp

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.models.accounting import Accounting, StageUsage, record_usage, track
from finder.models.base import ImageInput, ModelError, Usage, parse_json_object
from finder.models.cache import ResponseCache, cache_key
from finder.models.images import decode_data_url, draw_box, encode_data_url, project_aabb
from finder.models.schemas import strict_schema
from finder.registry import create
from finder.verify.vlm_selector import build_views
from support.fake_openai import FakeOpenAI, closed_port, opts
from support.scenes import BOX_MAX, BOX_MIN
from support.stage_inputs import card

openai = pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")

SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
MSG = [{"role": "system", "content": "be brief"}, {"role": "user", "content": "hi"}]


def backend(url, **kw):
    return create("model", "openai", **opts(url, **kw))


# ---------------------------------------------------------------- images
def test_encode_downscales_to_max_side_and_round_trips():
    rgb = np.zeros((300, 600, 3), np.uint8)
    rgb[:, :300] = (255, 0, 0)
    url = encode_data_url(rgb, max_side=120, fmt="png")
    assert url.startswith("data:image/png;base64,")
    back = decode_data_url(url)
    assert back.shape == (60, 120, 3)
    assert tuple(back[30, 10]) == (255, 0, 0) and tuple(back[30, 110]) == (0, 0, 0)
    small = encode_data_url(np.zeros((20, 30, 3), np.uint8), max_side=120)
    assert decode_data_url(small).shape == (20, 30, 3)  # never upscaled
    with pytest.raises(ValueError, match="image_format"):
        encode_data_url(rgb, fmt="gif")


def test_project_aabb_box_is_centered_and_drawn(tiny_scene):
    scene = tiny_scene
    f = scene.frame(0)
    box = project_aabb(BOX_MIN, BOX_MAX, scene.color_intrinsics, f.pose)
    assert box is not None
    x0, y0, x1, y1 = box
    # the camera looks at the box: it projects around the image centre, inside the image
    assert 0 <= x0 < 32 < x1 <= 64 and 0 <= y0 < y1 <= 48
    # a box behind the camera does not project
    behind = np.asarray(f.position) * 3
    assert project_aabb(behind - 0.1, behind + 0.1, scene.color_intrinsics, f.pose) is None
    drawn = draw_box(scene.color(0), box, "mug-0")
    assert drawn.shape == (48, 64, 3)
    assert tuple(drawn[(y0 + y1) // 2, x0]) == (255, 0, 255)  # the outline, in the overlay colour
    assert tuple(drawn[(y0 + y1) // 2, (x0 + x1) // 2]) == tuple(scene.color(0)[0, 0])  # not a filled crop


def test_build_views_manifest_maps_images_to_candidates(tiny_scene):
    scene = tiny_scene
    cards = [card("mug-0"), card("mug-1")]
    alloc = {"mug-0": [0, 1], "mug-1": [2, 99]}  # frame 99 does not exist: skipped, not fatal
    images, manifest = build_views(scene, cards, alloc, {}, max_images=12)
    assert [m["image"] for m in manifest] == [0, 1, 2] == list(range(len(images)))
    assert [(m["candidate"], m["frame"], m["view_position"]) for m in manifest] == [
        ("mug-0", 0, 0),
        ("mug-0", 1, 1),
        ("mug-1", 2, 0),
    ]
    assert all(m["view"] == "bbox" and 0 <= m["box"][0] < m["box"][2] <= 1 for m in manifest)
    assert images[0].rgb.shape == (48, 64, 3) and "candidate mug-0" in images[0].label
    capped, man = build_views(scene, cards, {"mug-0": [0, 1, 2], "mug-1": [0, 1, 2]}, {}, max_images=2)
    assert [m["candidate"] for m in man] == ["mug-0", "mug-1"]  # the cap is shared fairly


def test_wire_messages_encode_images_or_labels():
    img = ImageInput(np.zeros((400, 800, 3), np.uint8), label="image 0: frame 3")
    msgs = [{"role": "user", "content": ["facts", img]}]
    vis = create("model", "openai", model="m", base_url="http://127.0.0.1:1/v1", max_image_side=200)
    parts = vis.wire_messages(msgs)[0]["content"]
    assert parts[0] == {"type": "text", "text": "facts"}
    assert decode_data_url(parts[1]["image_url"]["url"]).shape == (100, 200, 3)
    text = create("model", "openai", model="m", base_url="http://127.0.0.1:1/v1", vision=False)
    assert text.wire_messages(msgs)[0]["content"] == "facts\n[image 0: frame 3: not shown, text-only model]"
    tiny = create("model", "openai", model="m", base_url="http://127.0.0.1:1/v1", max_image_bytes=100)
    noisy = ImageInput(np.random.default_rng(0).integers(0, 255, (400, 400, 3), dtype=np.uint8))
    with pytest.raises(ModelError, match="too_large"):
        tiny.wire_messages([{"role": "user", "content": ["x", noisy]}])


# ---------------------------------------------------------------- schemas / parsing
def test_strict_schema_requires_everything_and_keeps_field_names():
    s = {
        "type": "object",
        "title": "T",
        "properties": {
            "title": {"type": "string", "maxLength": 5, "default": "x"},
            "default": {"type": "object", "properties": {"k": {"type": "integer"}}},
        },
    }
    out = strict_schema(s)
    assert out["required"] == ["title", "default"] and out["additionalProperties"] is False
    assert "title" not in out and out["properties"]["title"] == {"type": "string"}
    assert out["properties"]["default"]["required"] == ["k"]
    assert s["properties"]["title"]["maxLength"] == 5  # the input is not modified


def test_parse_json_object_accepts_fences_and_prose_rejects_garbage():
    assert parse_json_object('```json\n{"a": 1}\n```') == {"a": 1}
    assert parse_json_object('Sure! {"a": 2} hope it helps') == {"a": 2}
    for bad in ("<html>", "[1, 2]", '{"a": '):
        with pytest.raises(ModelError, match="invalid_output"):
            parse_json_object(bad)


# ---------------------------------------------------------------- OpenAI backend over HTTP
def test_json_schema_request_is_strict_and_answer_parsed():
    with FakeOpenAI([{"json": {"a": 3}}]) as f:
        data, usage = backend(f.url, price_prompt_per_mtok=1e6).complete_json(MSG, SCHEMA, "Answer")
    assert data == {"a": 3}
    assert (usage.prompt_tokens, usage.completion_tokens, usage.attempts, usage.cached) == (11, 7, 1, False)
    assert usage.cost_usd == pytest.approx(11.0)
    rf = f.requests[0]["response_format"]
    assert rf["type"] == "json_schema" and rf["json_schema"]["strict"] is True
    assert rf["json_schema"]["schema"]["additionalProperties"] is False
    assert f.requests[0]["temperature"] == 0 and f.requests[0]["seed"] == 0


def test_response_format_falls_back_and_remembers_the_mode():
    reject = {"status": 400, "body": {"error": {"message": "unknown response_format"}}}
    # json_schema rejected, json_object+schema rejected (llama.cpp answers 500 for it), plain JSON mode works
    script = [
        reject,
        {"status": 500, "body": {"error": {"message": "response_format.schema invalid"}}},
        {"json": {"a": 1}},
        {"json": {"a": 2}},
    ]
    with FakeOpenAI(script) as f:
        b = backend(f.url)
        assert b.complete_json(MSG, SCHEMA, "A")[0] == {"a": 1}
        assert b.complete_json(MSG, SCHEMA, "A")[0] == {"a": 2}
    kinds = [r.get("response_format", {}).get("type") for r in f.requests]
    assert kinds == ["json_schema", "json_object", "json_object", "json_object"]
    assert "schema" in f.requests[1]["response_format"] and "schema" not in f.requests[2]["response_format"]
    assert '"required":["a"]' in f.requests[2]["messages"][0]["content"]  # plain mode: schema in the prompt
    assert b.modes[0] == "json_object"


def test_retries_server_errors_and_rate_limits_with_backoff():
    script = [{"status": 503}, {"status": 429, "headers": {"retry-after": "0.25"}}, {"json": {"a": 1}}]
    with FakeOpenAI(script) as f:
        b = backend(f.url, max_retries=3, backoff=0.5, jitter=0.0)
        waits = []
        b._sleep = waits.append
        data, usage = b.complete_json(MSG, SCHEMA, "A")
    assert data == {"a": 1} and usage.attempts == 3 and len(f.requests) == 3
    assert waits == [0.5, 0.25]  # exponential backoff, then the server's Retry-After


def test_errors_are_model_errors_with_a_reason():
    with FakeOpenAI([{"status": 500}]) as f:
        with pytest.raises(ModelError, match="server_error") as e:
            backend(f.url, max_retries=1).complete_json(MSG, SCHEMA, "A")
        assert len(f.requests) == 2 and e.value.reason == "server_error"
    with FakeOpenAI([{"hang": 3}]) as f:
        with pytest.raises(ModelError) as e:
            backend(f.url, timeout=0.3).complete_json(MSG, SCHEMA, "A")
        assert e.value.reason == "timeout"
    with pytest.raises(ModelError) as e:
        backend(f"http://127.0.0.1:{closed_port()}/v1", down_cooldown=0).complete_json(MSG, SCHEMA, "A")
    assert e.value.reason == "unavailable" and "Connection refused" in str(e.value)
    for beh, reason in (
        ({"raw": b"<html>bad gateway</html>"}, "bad_response"),
        ({"status": 413}, "too_large"),
        ({"status": 404}, "config"),
        ({"text": "I cannot help with that."}, "invalid_output"),
    ):
        with FakeOpenAI([beh]) as f:
            with pytest.raises(ModelError) as e:
                backend(f.url).complete_json(MSG, SCHEMA, "A")
            assert e.value.reason == reason, beh


def test_missing_key_for_the_official_api_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("FINDER_TEST_KEY", raising=False)
    b = create("model", "openai", model="gpt-4o-mini", api_key_env="FINDER_TEST_KEY", provider="openai")
    with pytest.raises(ModelError, match="FINDER_TEST_KEY is not set"):
        b.complete_json(MSG, SCHEMA, "A")
    with pytest.raises(ConfigError, match="response_format"):
        create("model", "openai", response_format="yaml")


# ---------------------------------------------------------------- cache
def test_cache_hit_costs_no_http_request(tmp_path):
    img = ImageInput(np.full((32, 32, 3), 7, np.uint8))
    msgs = [{"role": "user", "content": ["look", img]}]
    with FakeOpenAI([{"json": {"a": 1}}, {"json": {"a": 999}}]) as f:
        b = backend(f.url, cache_dir=str(tmp_path))
        first, u1 = b.complete_json(msgs, SCHEMA, "A")
        again, u2 = backend(f.url, cache_dir=str(tmp_path)).complete_json(
            [{"role": "user", "content": ["look", ImageInput(np.full((32, 32, 3), 7, np.uint8))]}], SCHEMA, "A"
        )
        assert len(f.requests) == 1  # the identical second call never reached the server
        other, _ = b.complete_json(
            [{"role": "user", "content": ["look", ImageInput(np.zeros((32, 32, 3), np.uint8))]}], SCHEMA, "A"
        )
        assert len(f.requests) == 2  # another image is another key
        hotter = backend(f.url, cache_dir=str(tmp_path), temperature=0.7)
        hotter.complete_json(msgs, SCHEMA, "A")
        assert len(f.requests) == 3  # sampling parameters are part of the key
    assert first == again == {"a": 1} and other == {"a": 999}
    assert (u1.cached, u2.cached, u2.prompt_tokens, u2.attempts) == (False, True, 0, 0)
    assert len(ResponseCache(tmp_path)) == 3


def _writer(root, key, n):
    c = ResponseCache(root)
    for i in range(n):
        c.put(key, {"text": json.dumps({"i": i}), "pad": "x" * 20000})
        got = c.get(key)
        assert got is not None and json.loads(got["text"])["i"] >= 0


def test_cache_is_safe_with_concurrent_processes(tmp_path):
    key = cache_key({"k": 1})
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), key, 25)) for _ in range(3)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0, 0]  # no reader ever saw a torn file
    assert ResponseCache(tmp_path).get(key)["pad"] == "x" * 20000
    assert not list(tmp_path.glob("*/*.tmp"))  # no temporary file left behind
    (tmp_path / key[:2] / f"{key}.json").write_text("{broken")
    assert ResponseCache(tmp_path).get(key) is None  # a corrupt entry is a miss, not a crash


def test_cache_key_is_canonical():
    assert cache_key({"a": 1, "b": [1, 2]}) == cache_key({"b": [1, 2], "a": 1})
    assert cache_key({"a": 1}) != cache_key({"a": 2})


# ---------------------------------------------------------------- accounting
def test_accounting_per_stage_per_query_and_sums():
    own = StageUsage()
    with track() as q1:
        record_usage("planner", Usage(prompt_tokens=100, completion_tokens=20, latency_s=0.5), own)
        record_usage("planner", Usage(cached=True, attempts=0), own)
        with track() as inner:
            record_usage("judge", Usage(prompt_tokens=50, completion_tokens=5, latency_s=0.1, cost_usd=0.01))
    with track() as q2:
        record_usage("planner", Usage(prompt_tokens=10, completion_tokens=2, latency_s=0.2))
    record_usage("planner", Usage(prompt_tokens=1))  # outside any query: only the stage's own counter
    assert q1.stage("planner").calls == 2 and q1.stage("planner").cache_hits == 1
    assert q1.stage("planner").prompt_tokens == 100 and q1.stage("judge").completion_tokens == 5
    assert set(inner.stages) == {"judge"}
    total = q1 + q2
    assert isinstance(total, Accounting)
    assert total.stage("planner").prompt_tokens == 110 and total.total.calls == 4
    assert total.to_dict()["total"]["cost_usd"] == 0.01
    assert own.calls == 2 and own.hit_rate == 0.5
    assert q1.stage("planner").prompt_tokens == 100  # summing does not modify the parts


def test_importing_the_model_stages_loads_no_model_library():
    import subprocess
    import sys

    code = (
        "import sys, finder.models, finder.models.openai_backend, finder.models.llama_cpp_backend, "
        "finder.plan.llm_planner, finder.verify.vlm_selector, finder.verify.llm_judge, "
        "finder.verify.llm_selection_planner\n"
        "heavy = [m for m in ('openai', 'llama_cpp', 'httpx') if m in sys.modules]\n"
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_base_url_and_model_from_the_environment(monkeypatch):
    monkeypatch.setenv("FINDER_TEST_URL", "http://127.0.0.1:9/v1")
    monkeypatch.setenv("FINDER_TEST_MODEL", "qwen-vl")
    b = create(
        "model",
        "openai",
        model="m",
        base_url="http://elsewhere/v1",
        base_url_env="FINDER_TEST_URL",
        model_env="FINDER_TEST_MODEL",
    )
    assert (b.base_url, b.model) == ("http://127.0.0.1:9/v1", "qwen-vl")
    monkeypatch.delenv("FINDER_TEST_URL")
    assert create("model", "openai", base_url="http://x/v1", base_url_env="FINDER_TEST_URL").base_url == "http://x/v1"


def test_unreachable_server_fails_fast_for_every_stage_after_the_first_failure():
    import time as _time

    url = f"http://127.0.0.1:{closed_port()}/v1"
    first = backend(url, max_retries=2, backoff=0.2)
    t0 = _time.perf_counter()
    with pytest.raises(ModelError, match="Connection refused"):
        first.complete_json(MSG, SCHEMA, "A")
    slow = _time.perf_counter() - t0
    other = backend(url, max_retries=2, backoff=0.2)  # e.g. the judge, after the planner failed
    t0 = _time.perf_counter()
    with pytest.raises(ModelError, match="skipping .* failed 0 s ago: unavailable") as e:
        other.complete_json(MSG, SCHEMA, "A")
    assert e.value.reason == "unavailable" and _time.perf_counter() - t0 < slow / 2
    with pytest.raises(ModelError, match="Connection refused"):  # cooldown 0: tries again
        backend(url, max_retries=0, down_cooldown=0).complete_json(MSG, SCHEMA, "A")


def test_a_grammar_the_server_cannot_build_moves_to_plain_json_mode():
    """llama.cpp servers that fail to parse the grammar of a schema answer with an error that
    names the grammar: the next response_format is tried, not the same one again."""
    script = [
        {"status": 400, "body": {"error": {"message": "unsupported"}}},
        {"status": 500, "body": {"error": {"message": "failed to parse grammar"}}},
        {"json": {"a": 3}},
    ]
    with FakeOpenAI(script) as f:
        assert backend(f.url, max_retries=2).complete_json(MSG, SCHEMA, "A")[0] == {"a": 3}
    assert len(f.requests) == 3 and f.requests[2]["response_format"] == {"type": "json_object"}


def test_schemas_sent_to_a_model_keep_repetition_bounds_a_grammar_can_nest():
    from finder.models.responses import JudgeResponse, PlannerResponse, SelectionPlanResponse, VerifierResponse
    from finder.models.schemas import GRAMMAR_MAX_REPEAT, grammar_safe, response_schema

    def bounds(node, out):
        if isinstance(node, dict):
            out += [
                v
                for k, v in node.items()
                if k in ("maxLength", "maxItems", "minLength", "minItems") and isinstance(v, int)
            ]
            for _k, v in node.items():
                bounds(v, out)
        elif isinstance(node, list):
            for v in node:
                bounds(v, out)
        return out

    for m in (PlannerResponse, VerifierResponse, JudgeResponse, SelectionPlanResponse):
        full = response_schema(m)
        safe = grammar_safe(full)
        assert max(bounds(full, [])) > GRAMMAR_MAX_REPEAT  # the real models have longer fields ...
        assert max(bounds(safe, [])) <= GRAMMAR_MAX_REPEAT  # ... which the sent schema caps
        assert full == response_schema(m)  # the caller's schema is not modified
    weird = {"type": "string", "minLength": 500, "maxLength": 900}
    assert grammar_safe(weird) == {"type": "string", "minLength": GRAMMAR_MAX_REPEAT, "maxLength": GRAMMAR_MAX_REPEAT}
    # what reaches the server: the capped schema
    with FakeOpenAI([{"json": {"a": 1}}]) as f:
        backend(f.url, response_format="json_object_schema").complete_json(
            MSG, {"type": "object", "properties": {"s": {"type": "string", "maxLength": 300}}}, "S"
        )
    assert f.requests[0]["response_format"]["schema"]["properties"]["s"]["maxLength"] == GRAMMAR_MAX_REPEAT
