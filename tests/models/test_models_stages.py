"""The model-backed stages over real local HTTP with scripted answers: the rules code enforces
after the model answers, the one repair turn, and the rule fallback (recorded) on every kind of
failure - invalid answers, garbage, a hanging server, a closed port."""

import inspect
import json

import pytest

from finder import state as S
from finder.config import FinderConfig
from finder.errors import ConfigError, StageError
from finder.loop import Stages
from finder.models.prompts import CANDIDATE_VERIFICATION_PROMPT, LOOP_JUDGMENT_PROMPT, REQUEST_PLANNING_PROMPT
from finder.models.stage import ModelStage, ModelStageOptions
from finder.plan.llm_planner import LLMPlanner
from finder.verify.llm_judge import LLMJudge
from finder.verify.llm_selection_planner import LLMSelectionPlanner
from finder.verify.vlm_selector import VLMSelector
from support.fake_openai import FakeOpenAI, closed_port, opts
from support.stage_inputs import candidate, context, mug_plan

pytest.importorskip("openai", reason="the openai package is not installed (extra 'llm')")

CFG = FinderConfig()
PLAN = {
    "primary": {"name": "mug", "phrases": ["red mug", "coffee cup"], "attributes": {"color": "red"}},
    "supports": [
        {
            "name": "table",
            "phrases": ["table", "dining table"],
            "usage": "detect",
            "relation": {"type": "on", "reference": "table"},
            "support_policy": {"semantic_type": "anchor", "execution_mode": "global", "expected_value": 0.8},
        }
    ],
    "evidence_goals": ["primary: red mug"],
    "scope_plan": {
        "soft_scopes": [
            {"kind": "room", "name": "kitchen", "weight": 0.9},
            {"kind": "room", "name": "garage", "weight": 0.5},
        ],
        "frame_budgets": [{"scope": "room:kitchen", "frames": 400}],
        "global_reserve": 100,
    },
}


def user_payload(req: dict) -> dict:
    return json.loads(
        req["messages"][1]["content"]
        if isinstance(req["messages"][1]["content"], str)
        else req["messages"][1]["content"][0]["text"]
    )


def state(query="the red mug on the table", **kw) -> S.LoopState:
    return S.LoopState(request=S.FinderRequest(query=query), **kw)


# ---------------------------------------------------------------- planner
def test_llm_planner_builds_a_valid_plan_and_enforces_rules(tiny_scene):
    scene = tiny_scene
    req = S.FinderRequest(query="the red mug on the table", room="kitchen_1")
    with FakeOpenAI([{"json": PLAN}]) as f:
        planner = LLMPlanner(model="openai", model_options=opts(f.url))
        plan = planner.plan(req, S.LoopState(request=req), scene, CFG)
    assert plan.planner == "llm" and plan.primary.role == "primary"
    assert plan.primary.phrases == ["red mug", "coffee cup"]
    assert [(s.name, s.role, s.support_policy.execution_mode) for s in plan.supports] == [
        ("table", "support", "global")
    ]
    sp = plan.scope_plan
    assert [s.key for s in sp.hard_scopes] == ["room:kitchen_1"]  # the upstream room, whatever the model said
    assert sp.total_budget <= CFG.frame_cap
    assert "garage" in plan.notes or not sp.soft_scopes  # a room the scene lacks never reaches the router
    assert planner.drain_events() == [] and planner.usage.calls == 1
    sent = f.requests[0]
    assert sent["messages"][0]["content"].startswith(REQUEST_PLANNING_PROMPT)
    payload = user_payload(sent)
    assert payload["query"] == req.query and payload["upstream_constraints"] == {"room": "kitchen_1"}
    assert {r["name"] for r in payload["known_rooms"]} == {"kitchen_1", "bedroom_1"}


def test_llm_planner_scales_budgets_and_drops_unknown_rooms(tiny_scene):
    scene = tiny_scene
    with FakeOpenAI([{"json": PLAN}]) as f:
        plan = LLMPlanner(model_options=opts(f.url)).plan(state().request, state(), scene, CFG)
    sp = plan.scope_plan
    assert [s.key for s in sp.soft_scopes] == ["room:kitchen_1"]  # "kitchen" resolved, "garage" dropped
    assert "garage" in plan.notes and "scaled" in plan.notes
    assert sp.total_budget == CFG.frame_cap and sp.frame_budgets["room:kitchen_1"] == 160


def test_llm_planner_keeps_locked_phrases(tiny_scene):
    scene = tiny_scene
    prev = S.SearchPlan(primary=S.TargetSpec(name="mug", role="primary", phrases=["mug", "cup"]))
    hints = S.NextLoopHints(
        phrase_policy=S.PhrasePolicy(locked=True, primary_phrases=["mug", "cup"]),
        explored_constraints=[S.ExploredConstraint(kind="point", center=(1, 1, 1), radius=0.5)],
    )
    st = state(loop_index=1, previous_plan=prev, hints=hints)
    with FakeOpenAI([{"json": PLAN}]) as f:
        plan = LLMPlanner(model_options=opts(f.url)).plan(st.request, st, scene, CFG)
    assert plan.primary.phrases == ["mug", "cup"] and "locked" in plan.notes
    assert plan.scope_plan.explored_constraints == hints.explored_constraints
    assert user_payload(f.requests[0])["previous_loop_hints"]["phrase_policy"]["locked"] is True


@pytest.mark.parametrize(
    "phrases,error",
    [
        (["mug", "Mug "], "2 different"),
        (["mug in the kitchen", "cup"], "names a room"),
        (["kitchen_1", "mug"], "is a room"),
        (["the kettle beside the stove", "kettle"], "spatial description"),
        (["a large white ceramic coffee mug handle", "mug"], "spatial description"),
    ],
)
def test_llm_planner_repairs_once_then_succeeds(tiny_scene, phrases, error):
    bad = json.loads(json.dumps(PLAN))
    bad["primary"]["phrases"] = phrases
    with FakeOpenAI([{"json": bad}, {"json": PLAN}]) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        plan = planner.plan(state().request, state(), tiny_scene, CFG)
    assert plan.planner == "llm" and plan.primary.phrases == ["red mug", "coffee cup"]
    assert len(f.requests) == 2 and planner.usage.repairs == 1 and planner.drain_events() == []
    repair = f.requests[1]["messages"]
    assert repair[2]["role"] == "assistant" and error in repair[3]["content"]


@pytest.mark.parametrize(
    "behaviour,why",
    [
        ({"json": {"primary": {"name": "mug", "phrases": ["mug"]}}}, "invalid_output"),  # off-schema, twice
        ({"raw": b"<html>502 bad gateway</html>"}, "bad_response"),
        ({"text": "no json here"}, "invalid_output"),
    ],
)
def test_llm_planner_falls_back_to_rule_and_records_it(tiny_scene, behaviour, why):
    with FakeOpenAI([behaviour]) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        plan = planner.plan(state().request, state(), tiny_scene, CFG)
    assert plan.planner == "rule" and plan.primary.name == "mug"
    events = planner.drain_events()
    assert len(events) == 1 and events[0].startswith("planner llm -> rule (loop 0)") and why in events[0]
    assert planner.drain_events() == [] and planner.usage.fallbacks == 1


def test_llm_planner_survives_hanging_and_dead_servers(tiny_scene):
    scene = tiny_scene
    with FakeOpenAI([{"hang": 3}]) as f:
        hung = LLMPlanner(model_options=opts(f.url, timeout=0.3))
        assert hung.plan(state().request, state(), scene, CFG).planner == "rule"
    assert "timeout" in hung.drain_events()[0]
    dead = LLMPlanner(model_options=opts(f"http://127.0.0.1:{closed_port()}/v1"))
    assert dead.plan(state().request, state(), scene, CFG).planner == "rule"
    assert "unavailable" in dead.drain_events()[0]
    strict = LLMPlanner(model_options=opts(f"http://127.0.0.1:{closed_port()}/v1"), fallback=None)
    with pytest.raises(StageError, match="planner 'llm'.*no fallback|fallback"):
        strict.plan(state().request, state(), scene, CFG)


# ---------------------------------------------------------------- VLM selector
def selection_inputs(scene):
    ctx = context()
    sel_plan = S.SelectionPlan(shortlist=["mug-0", "mug-1"], view_allocation={"mug-0": [0, 1], "mug-1": [2]})
    cands = {"mug-0": candidate("mug-0"), "mug-1": candidate("mug-1")}
    return scene, ctx, sel_plan, cands


VER = {
    "verifications": [
        {"candidate_key": "mug-0", "object_type_match": "strong", "color_match": "strong", "cited_images": [1]},
        {"candidate_key": "mug-1", "object_type_match": "weak", "cited_images": [2, 0]},
    ],
    "selected": "mug-0",
}


def test_vlm_selector_sends_boxed_frames_and_maps_citations(tiny_scene):
    scene, ctx, sel_plan, cands = selection_inputs(tiny_scene)
    with FakeOpenAI([{"json": VER}]) as f:
        sel = VLMSelector(model_options=opts(f.url, max_image_side=32))
        res = sel.select(scene, S.FinderRequest(query=ctx.query), mug_plan(), ctx, sel_plan, cands)
    assert res.selector == "vlm" and res.selected == "mug-0"
    v0, v1 = res.verifications
    assert (v0.object_type_match, v0.cited_images) == ("strong", [1])  # image 1 = mug-0's 2nd view
    assert v1.cited_images == [0]  # image 2 is mug-1's first view; image 0 belongs to mug-0: dropped
    msg = f.requests[0]["messages"]
    assert msg[0]["content"].startswith(CANDIDATE_VERIFICATION_PROMPT)
    parts = msg[1]["content"]
    assert [p["type"] for p in parts] == ["text", "image_url", "image_url", "image_url"]
    assert parts[1]["image_url"]["url"].startswith("data:image/jpeg;base64,")
    manifest = json.loads(parts[0]["text"])["manifest"]
    assert [(m["image"], m["candidate"], m["frame"]) for m in manifest] == [
        (0, "mug-0", 0),
        (1, "mug-0", 1),
        (2, "mug-1", 2),
    ]
    assert "room_binding" not in parts[0]["text"]  # the verifier must not reason about rooms


def test_vlm_selector_repairs_bad_citation_then_falls_back_on_unknown_keys(tiny_scene):
    scene, ctx, sel_plan, cands = selection_inputs(tiny_scene)
    bad = json.loads(json.dumps(VER))
    bad["verifications"][0]["cited_images"] = [7]
    with FakeOpenAI([{"json": bad}, {"json": VER}]) as f:
        sel = VLMSelector(model_options=opts(f.url, vision=False))
        res = sel.select(scene, S.FinderRequest(query=ctx.query), mug_plan(), ctx, sel_plan, cands)
    assert res.selector == "vlm" and sel.usage.repairs == 1
    assert "not in the manifest" in f.requests[1]["messages"][-1]["content"]
    assert "[image 0: full frame 0 with bbox of candidate mug-0" in f.requests[0]["messages"][1]["content"]
    wrong = {"verifications": [{"candidate_key": "cup-9"}], "selected": "cup-9"}
    with FakeOpenAI([{"json": wrong}]) as f:
        sel = VLMSelector(model_options=opts(f.url))
        res = sel.select(scene, S.FinderRequest(query=ctx.query), mug_plan(), ctx, sel_plan, cands)
    assert res.selector == "evidence" and res.selected in ("mug-0", "mug-1")
    assert "selector vlm -> evidence (loop 0)" in sel.drain_events()[0]
    with FakeOpenAI([{"json": VER}]) as f:  # nothing shortlisted: no request at all
        sel = VLMSelector(model_options=opts(f.url))
        empty = sel.select(scene, S.FinderRequest(query="x"), mug_plan(), ctx, S.SelectionPlan(), cands)
    assert empty.selected is None and f.requests == []


# ---------------------------------------------------------------- judge
def verified(selected="mug-0"):
    return S.SelectionResult(
        selected=selected,
        selector="vlm",
        verifications=[
            S.Verification(candidate_key="mug-0", object_type_match="strong"),
            S.Verification(candidate_key="mug-1", object_type_match="weak"),
        ],
    )


def judge_with(answer, loop_index=0, ctx=None, selection=None):
    ctx = ctx or context(loop_index=loop_index)
    st = state(
        loop_index=loop_index,
        best_history=["mug-0"] * loop_index,
        judge_notes=[f"loop {i}: continue: x" for i in range(loop_index)],
    )
    with FakeOpenAI([{"json": answer}]) as f:
        j = LLMJudge(model_options=opts(f.url))
        d = j.judge(st.request, mug_plan(), ctx, selection or verified(), st, CFG)
    return d, j, f


def test_llm_judge_never_continues_when_the_budget_is_exhausted():
    cont = {"action": "continue", "reason": "want more views", "selected": "mug-1", "confidence": 0.9}
    d, j, f = judge_with(cont, loop_index=2)
    assert (d.action, d.selected, d.confidence) == ("accept", "mug-1", 0.5) and "budget exhausted" in d.reason
    payload = user_payload(f.requests[0])
    assert payload["loop"] == {"index": 2, "max_loops": 3, "budget_exhausted": True, "loops_left": 0}
    assert f.requests[0]["messages"][0]["content"].startswith(LOOP_JUDGMENT_PROMPT)
    for k in (
        "verifier_facts",
        "room_binding",
        "support_relation_metrics",
        "support_detection_summary",
        "loop_history",
        "shortlist",
    ):
        assert k in payload
    assert payload["loop_history"]["best_per_loop"] == ["mug-0", "mug-0"]
    none = S.LoopContext(loop_index=2, query="q", primary="mug")
    d, _, _ = judge_with(
        {"action": "continue", "reason": "nothing found"}, loop_index=2, ctx=none, selection=S.SelectionResult()
    )
    assert d.action == "abort" and "budget exhausted" in d.reason
    d, _, _ = judge_with(cont, loop_index=0)
    assert d.action == "continue"  # budget left: the model's continue stands


def test_llm_judge_hints_and_accept_without_a_key():
    ans = {
        "action": "continue",
        "reason": "two similar mugs",
        "confidence": 0.4,
        "hints": {
            "follow_up_candidates": ["mug-0", "ghost"],
            "deprioritized_candidates": ["mug-1"],
            "explored_candidates": ["mug-1"],
            "lock_phrases": True,
            "preference": "routing",
        },
    }
    d, j, _ = judge_with(ans)
    h = d.hints
    assert h.follow_up_candidates == ["mug-0"] and h.deprioritized_candidates == ["mug-1"]
    assert h.explored_constraints[0].kind == "point" and h.explored_constraints[0].center == (1.0, 1.0, 0.8)
    assert h.phrase_policy.locked and h.phrase_policy.primary_phrases == ["mug", "coffee cup"]
    assert h.phrase_policy.support_phrases == {"table": ["table", "dining table"]}
    d, _, _ = judge_with({"action": "accept", "reason": "clear winner", "confidence": 0.8})
    assert (d.action, d.selected, d.judge) == ("accept", "mug-0", "llm")  # the selector's pick


def test_llm_judge_falls_back_to_the_rule_judge():
    d, j, f = judge_with({"action": "accept", "reason": "x", "selected": "cup-42"}, loop_index=2)
    assert len(f.requests) == 2 and d.judge == "evidence" and d.action in ("accept", "abort")
    assert "judge llm -> evidence (loop 2)" in j.drain_events()[0]


# ---------------------------------------------------------------- LLM selection planner
def test_llm_selection_planner_checks_keys_and_views():
    ctx = context(keys=("mug-0", "mug-1", "mug-2"))
    ans = {
        "shortlist": ["mug-1", "mug-0", "mug-1"],
        "rationale": "mug-1 first",
        "views": [{"candidate": "mug-1", "frames": [2, 77, 0]}, {"candidate": "mug-0", "frames": [55]}],
    }
    cfg = CFG.with_(shortlist_size=2, views_per_candidate=2)
    with FakeOpenAI([{"json": ans}]) as f:
        sp = LLMSelectionPlanner(model_options=opts(f.url)).plan(ctx, state(), cfg)
    assert sp.planner == "llm" and sp.shortlist == ["mug-1", "mug-0"]
    assert sp.view_allocation == {"mug-1": [2, 0], "mug-0": [0, 1]}  # 77 was never offered; mug-0 got defaults
    assert user_payload(f.requests[0])["shortlist_size"] == 2
    with FakeOpenAI([{"json": {"shortlist": ["nope"]}}]) as f:
        lsp = LLMSelectionPlanner(model_options=opts(f.url))
        sp = lsp.plan(ctx, state(), cfg)
    assert sp.planner == "typed" and len(f.requests) == 2
    assert "selection_planner llm -> typed (loop 0)" in lsp.drain_events()[0]


def test_llm_planner_unknown_upstream_room_is_an_error_like_the_rule_planner(tiny_scene):
    req = S.FinderRequest(query="the red mug", room="garage")
    with FakeOpenAI([{"json": PLAN}]) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        with pytest.raises(StageError, match="room 'garage' is not in scene"):
            planner.plan(req, S.LoopState(request=req), tiny_scene, CFG)


def test_vlm_selector_falls_back_when_images_are_too_large(tiny_scene):
    scene, ctx, sel_plan, cands = selection_inputs(tiny_scene)
    with FakeOpenAI([{"json": VER}]) as f:
        sel = VLMSelector(model_options=opts(f.url, max_image_bytes=50, image_format="png"))
        res = sel.select(scene, S.FinderRequest(query=ctx.query), mug_plan(), ctx, sel_plan, cands)
    assert res.selector == "evidence" and f.requests == []  # refused before sending anything
    assert "too_large" in sel.drain_events()[0]


def test_out_of_range_unit_values_are_clamped_not_rejected(tiny_scene):
    loud = json.loads(json.dumps(PLAN))
    loud["supports"][0]["support_policy"]["expected_value"] = 2  # grammars cannot bound numbers
    with FakeOpenAI([{"json": loud}]) as f:
        planner = LLMPlanner(model_options=opts(f.url))
        plan = planner.plan(state().request, state(), tiny_scene, CFG)
    assert plan.planner == "llm" and plan.supports[0].support_policy.expected_value == 1.0
    assert len(f.requests) == 1


# ---------------------------------------------------------------- the shared options
# (stage class, registry kind and name, a rule fallback with one of its options (given explicitly),
# the stage's own options): the shared options are declared once (ModelStageOptions, taken by
# ModelStage.__init__); each stage's constructor names only its fallback default and its own options
MODEL_STAGES = [
    (LLMPlanner, "planner", "llm", ("rule", {"max_supports": 1}), {"max_supports": 2}),
    (VLMSelector, "selector", "vlm", ("heuristic", {}), {"max_images": 4}),
    (LLMSelectionPlanner, "selection_planner", "llm", ("typed", {"min_frame_gap": 2}), {"max_offered_views": 5}),
    (LLMJudge, "judge", "llm", ("evidence", {"margin": 0.2}), {"min_radius": 0.5, "budget_confidence": 0.4}),
]
SHARED = ("model", "model_options", "backend", "fallback", "fallback_options", "repair")
IDS = [f"{k}-{n}" for _, k, n, _, _ in MODEL_STAGES]


def shared_options(fallback) -> dict:
    name, fopts = fallback
    url = f"http://127.0.0.1:{closed_port()}/v1"  # never contacted: backends connect on their first call
    return {"model": "openai", "model_options": opts(url), "fallback": name, "fallback_options": fopts, "repair": False}


def assert_shared(stage, given: dict) -> None:
    assert stage.backend.describe() == "openai:fake" and stage.backend.base_url == given["model_options"]["base_url"]
    assert stage.fallback_name == given["fallback"] and stage.fallback_options == given["fallback_options"]
    assert stage.repair is False
    rule = stage.fallback_stage()
    assert rule.name == given["fallback"]
    for k, v in given["fallback_options"].items():
        assert getattr(rule, k) == v


@pytest.mark.parametrize("cls, kind, name, fallback, own", MODEL_STAGES, ids=IDS)
def test_shared_options_are_declared_once(cls, kind, name, fallback, own):
    assert issubclass(cls.Options, ModelStageOptions)
    assert set(cls.Options.model_fields) == {*SHARED, *own}
    # the defaults live in the models only: each constructor takes a config (or the options) and
    # hands it on to ModelStage, which reads the shared ones
    for init in (cls.__init__, ModelStage.__init__):
        params = inspect.signature(init).parameters
        assert [(p, v.kind.name) for p, v in params.items()][1:] == [
            ("config", "POSITIONAL_ONLY"),
            ("options", "VAR_KEYWORD"),
        ]
    assert set(ModelStageOptions.model_fields) == set(SHARED)


@pytest.mark.parametrize("cls, kind, name, fallback, own", MODEL_STAGES, ids=IDS)
def test_shared_options_through_the_constructor(cls, kind, name, fallback, own):
    given = shared_options(fallback)
    stage = cls(**given, **own)
    assert_shared(stage, given)
    for k, v in own.items():
        assert getattr(stage, k) == v
    # defaults: the stage's own fallback, one repair turn; a ready backend is used as it is
    plain = cls(model_options=given["model_options"])
    assert plain.fallback_name == cls.Options.model_fields["fallback"].default and plain.repair is True
    assert cls(backend=stage.backend, fallback=None).backend is stage.backend
    with pytest.raises(TypeError, match="fallbak"):
        cls(model_options=given["model_options"], fallbak="rule")


@pytest.mark.parametrize("cls, kind, name, fallback, own", MODEL_STAGES, ids=IDS)
def test_shared_options_through_the_config(cls, kind, name, fallback, own):
    given = shared_options(fallback)
    cfg = FinderConfig(**{kind: name, f"{kind}_options": {**given, **own}, "detection_cache": False})
    stage = getattr(Stages.from_config(cfg), kind)
    assert isinstance(stage, cls)
    assert_shared(stage, given)
    for k, v in own.items():
        assert getattr(stage, k) == v


@pytest.mark.parametrize("cls, kind, name, fallback, own", MODEL_STAGES, ids=IDS)
@pytest.mark.parametrize("typo", ["modle", "model_option", "backnd", "fallbak", "fallback_option", "repiar"])
def test_a_misspelt_shared_option_fails_at_config_time(cls, kind, name, fallback, own, typo):
    with pytest.raises(ConfigError) as e:
        FinderConfig(**{kind: name, f"{kind}_options": {typo: None}})
    allowed = ", ".join([*SHARED, *own])
    assert f"{kind} {name!r} has no option {typo!r} (options: {allowed})" in str(e.value)


@pytest.mark.parametrize("cls, kind, name, fallback, own", MODEL_STAGES, ids=IDS)
def test_a_bad_shared_value_fails_at_config_time(cls, kind, name, fallback, own):
    with pytest.raises(ConfigError, match=f"{kind} '{name}' option 'repair'"):
        FinderConfig(**{kind: name, f"{kind}_options": {"repair": "sometimes"}})
    with pytest.raises(ConfigError, match=f"{kind} '{name}' option 'fallback_options'"):
        FinderConfig(**{kind: name, f"{kind}_options": {"fallback_options": ["margin"]}})


def test_llm_planner_passes_rankings_negation_and_counts(tiny_scene):
    answer = {
        "primary": {"name": "chair", "phrases": ["chair", "seat"]},
        "supports": [
            {
                "name": "door",
                "phrases": ["door", "doorway"],
                "usage": "disambiguate",
                "support_policy": {"semantic_type": "anchor", "execution_mode": "global", "expected_value": 0.6},
            },
            {
                "name": "table",
                "phrases": ["table", "desk"],
                "relation": {"type": "near", "reference": "table", "negated": True},
                "support_policy": {"semantic_type": "verifier", "execution_mode": "global", "expected_value": 0.5},
            },
        ],
        "ranking": {"form": "ordinal", "quantity": "distance", "order": "min", "reference": "door", "index": 2},
    }
    req = S.FinderRequest(query="the second chair from the door that is not at the table")
    with FakeOpenAI([{"json": answer}]) as f:
        plan = LLMPlanner(model="openai", model_options=opts(f.url)).plan(
            req, S.LoopState(request=req), tiny_scene, CFG
        )
    assert plan.planner == "llm"
    assert plan.ranking == S.RankingSpec(form="ordinal", quantity="distance", order="min", reference="door", index=2)
    by = {s.name: s for s in plan.supports}
    assert by["door"].relation is None  # the ranking's landmark carries no relation of its own
    assert by["table"].relation.negated and by["table"].relation.type == "near"
    # a distance ranking without its landmark is repaired, then falls back to the rule planner
    bad = {**answer, "ranking": {"form": "superlative", "quantity": "distance", "order": "min"}}
    with FakeOpenAI([{"json": bad}, {"json": bad}]) as f:
        planner = LLMPlanner(model="openai", model_options=opts(f.url))
        plan = planner.plan(req, S.LoopState(request=req), tiny_scene, CFG)
    assert plan.planner == "rule" and "ranking" in planner.drain_events()[0]


def test_llm_planner_honours_the_harness_time_window_and_referent(tiny_scene):
    """The harness's context reaches the plan whatever the model wrote: the question's time window
    restricts the router and a referent's remembered position becomes a ranking reference."""
    window = S.TimeWindow(start=0.0, end=1.0, reason="before I went to the bedroom")
    hint = S.MemoryHint(label="remembered mug", position=(1.0, 1.0, 0.8), source="referent", confidence=1.0)
    req = S.FinderRequest(query="the red mug on the table", time_window=window, memory_hints=[hint])
    with FakeOpenAI([{"json": PLAN}]) as f:
        plan = LLMPlanner(model_options=opts(f.url)).plan(req, S.LoopState(request=req), tiny_scene, CFG)
        payload = user_payload(f.requests[0])
    assert payload["time_window"]["end"] == 1.0  # the model is told, and the plan enforces it
    assert plan.scope_plan.time_window == window
    assert any(s.name == "remembered mug" and s.usage == "memory_anchor" for s in plan.supports)
    assert plan.ranking is not None and plan.ranking.reference == "remembered mug"


def test_llm_planner_keeps_landmarks_said_as_alternatives(tiny_scene):
    either = json.loads(json.dumps(PLAN))
    shelf = dict(either["supports"][0], name="shelf", phrases=["shelf", "wall shelf"])
    shelf["relation"] = {"type": "on", "reference": "shelf", "either": "table"}
    either["supports"].append(shelf)
    req = S.FinderRequest(query="the red mug on the table or the shelf")
    with FakeOpenAI([{"json": either}]) as f:
        plan = LLMPlanner(model="openai", model_options=opts(f.url)).plan(
            req, S.LoopState(request=req), tiny_scene, CFG
        )
    assert plan.planner == "llm"
    assert [(s.name, s.relation.either if s.relation else None) for s in plan.supports] == [
        ("table", None),
        ("shelf", "table"),
    ]
