"""Typed stage configs and frozen presets.

Every registered stage declares an ``Options`` model, the one place of its options and defaults;
FinderConfig holds one typed config per stage (older ``<kind>_options`` are folded in), checked
against the stage's model when it is built, so a typo fails there with the allowed names.
``PRESETS`` is read-only all the way down and ``preset`` hands out copies.
"""

from __future__ import annotations

import importlib.util
import inspect
import json
from types import MappingProxyType

import pytest
from pydantic import ValidationError

from finder.config import (
    LLM,
    PRESETS,
    FinderConfig,
    StageOptions,
    declared_options,
    preset,
    stage_options,
)
from finder.errors import ConfigError
from finder.loop import STAGE_KINDS, Stages
from finder.models.stage import ModelStage, ModelStageOptions
from finder.registry import available, lookup, register
from finder.stages import Judge
from finder.verify.rule_judge import EvidenceJudge

CLOSED_URL = "http://127.0.0.1:9/v1"  # never contacted: backends open no connection when built


# ---------------------------------------------------------------- typos fail at config time
@pytest.mark.parametrize(
    "fields, says",
    [
        (
            {"detector_options": {"miss_rat": 0.2}},
            "detector 'annotation' has no option 'miss_rat' (options: threshold, similarity, miss_rate, false_positive_rate",
        ),
        (
            {"planner_options": {"max_support": 2}},
            "planner 'rule' has no option 'max_support' (options: unknown_room, max_supports, max_soft_scopes",
        ),
        ({"router_options": {"direction": 1}}, "router 'scope' has no option 'direction' (options: direction_weight"),
        (
            {"candidates_options": {"max_view": 2}},
            "candidates 'geometric' has no option 'max_view' (options: max_views",
        ),
        ({"evidence_options": {"contact": 0.1}}, "evidence 'geometric' has no option 'contact' (options: contact_gap"),
        (
            {"selection_planner_options": {"gap": 2}},
            "selection_planner 'typed' has no option 'gap' (options: min_frame_gap)",
        ),
        ({"selector_options": {"margin": 1}}, "selector 'evidence' has no option 'margin' (options: none)"),
        ({"judge_options": {"margn": 0.2}}, "judge 'evidence' has no option 'margn' (options: margin, selector_bonus"),
        (
            {"judge": "llm", "judge_options": {"fallbak": "evidence"}},
            (
                "judge 'llm' has no option 'fallbak' (options: model, model_options, backend, fallback, fallback_options, "
                "repair, min_radius, budget_confidence)"
            ),
        ),
        ({"selector": "vlm", "selector_options": {"max_image": 3}}, "selector 'vlm' has no option 'max_image'"),
        (
            {"detector": "owlv2", "detector_options": {"colour": "red"}},
            "detector 'owlv2' has no option 'colour' (options: model_path, model_id, device",
        ),
        ({"detector": "sam3", "detector_options": {"segmenter": "sam"}}, "detector 'sam3' has no option 'segmenter'"),
    ],
)
def test_typos_fail_at_config_time_naming_the_allowed_options(fields, says):
    with pytest.raises(ConfigError) as e:
        FinderConfig(**fields)
    assert says in str(e.value)


@pytest.mark.parametrize(
    "fields, says",
    [
        ({"detector_options": {"miss_rate": 2}}, "detector 'annotation': miss_rate must be in [0, 1], got 2"),
        ({"detector_options": {"label_source": "mask"}}, "detector 'annotation' option 'label_source'"),
        ({"planner_options": {"unknown_room": "maybe"}}, "planner 'rule' option 'unknown_room'"),
        ({"evidence_options": {"rank_weights": {"bogus": 1.0}}}, "unknown terms ['bogus']"),
        ({"planner": "llm", "planner_options": {"model_options": 3}}, "planner 'llm' option 'model_options'"),
        (
            {"detector": "grounding_dino", "detector_options": {"score_threshold": 1.5}},
            "detector 'grounding_dino' option 'score_threshold': Input should be less than or equal to 1",
        ),
    ],
)
def test_bad_values_fail_at_config_time(fields, says):
    with pytest.raises(ConfigError) as e:
        FinderConfig(**fields)
    assert says in str(e.value)


def test_every_error_is_reported_at_once_and_with_changes_too():
    with pytest.raises(ConfigError) as e:
        FinderConfig(detector_options={"miss_rat": 0.2}, judge_options={"margn": 0.1})
    assert "'miss_rat'" in str(e.value) and "'margn'" in str(e.value)
    with pytest.raises(ConfigError, match="has no option 'miss_rat'"):
        FinderConfig().with_(detector_options={"miss_rat": 0.2})
    with pytest.raises(ConfigError, match="has no option 'miss_rat'"):
        preset("adaptive", detector_options={"miss_rat": 0.2})


def test_options_are_kept_as_given():
    opts = {"miss_rate": 0.1, "similarity": "words"}
    cfg = FinderConfig(detector_options=opts)
    assert cfg.detector.options() == opts  # no defaults filled in: the constructor gets what was given
    assert cfg.detector.miss_rate == 0.1 and cfg.detector.score_noise == 0.0  # typed, defaults from the model
    assert FinderConfig().detector.options() == {}
    assert cfg.model_dump()["detector"] == {"name": "annotation", **opts}  # the one form it dumps


def test_cli_reports_a_typo_as_a_config_error(tmp_path, capsys):
    from finder.cli import main
    from finder.find_cli import demo_scene_path

    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps({"detector_options": {"miss_rat": 0.2}}))
    assert main(["find", "--scene", str(demo_scene_path()), "--query", "the towel", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "has no option 'miss_rat'" in err and "miss_rate" in err and "Traceback" not in err


def test_unknown_stage_names_still_fail_where_the_stages_are_built():
    cfg = FinderConfig(judge="no-such-judge", judge_options={"anything": 1})
    with pytest.raises(ConfigError, match="unknown judge 'no-such-judge'"):
        Stages.from_config(cfg)


# ---------------------------------------------------------------- user stages
@register("judge", "test-stage-options-plain")
class _PlainJudge(Judge):
    def __init__(self, why: str = "user", limit: int = 1):
        self.why, self.limit = why, limit

    def judge(self, request, plan, context, selection, state, config):  # pragma: no cover - never run
        raise NotImplementedError


@register("judge", "test-stage-options-kwargs")
class _KwargsJudge(_PlainJudge):
    def __init__(self, **kw):
        super().__init__(**kw)


@register("judge", "test-stage-options-subclass")
class _SubJudge(EvidenceJudge):
    """Adds an option the inherited ``EvidenceJudge.Options`` does not list."""

    def __init__(self, extra: int = 0, margin: float = 0.1):
        super().__init__(margin=margin)
        self.extra = extra


def test_user_stage_without_options_gets_one_from_its_signature():
    opts = stage_options(_PlainJudge)
    assert opts is not None and list(opts.model_fields) == ["why", "limit"]
    assert FinderConfig(judge="test-stage-options-plain", judge_options={"why": "x"}).judge.options() == {"why": "x"}
    with pytest.raises(
        ConfigError, match=r"judge 'test-stage-options-plain' has no option 'wy' \(options: why, limit\)"
    ):
        FinderConfig(judge="test-stage-options-plain", judge_options={"wy": "x"})
    with pytest.raises(ConfigError, match="option 'limit'"):
        FinderConfig(judge="test-stage-options-plain", judge_options={"limit": "many"})
    # a subclass with its own constructor is described by its signature, not the parent's Options
    assert declared_options(_SubJudge) is None and list(stage_options(_SubJudge).model_fields) == ["extra", "margin"]
    FinderConfig(judge="test-stage-options-subclass", judge_options={"extra": 2})
    with pytest.raises(ConfigError, match="has no option 'selector_bonus'"):
        FinderConfig(judge="test-stage-options-subclass", judge_options={"selector_bonus": 0.1})


def test_stages_taking_any_option_and_import_paths_are_not_checked():
    assert stage_options(_KwargsJudge) is None
    FinderConfig(judge="test-stage-options-kwargs", judge_options={"whatever": 1})
    # a "module:Attr" class is checked only against an Options model it declares
    FinderConfig(judge=f"{__name__}:_PlainJudge", judge_options={"not_an_option": 1})
    with pytest.raises(ConfigError, match="has no option 'margn'"):
        FinderConfig(judge="finder.verify.rule_judge:EvidenceJudge", judge_options={"margn": 0.1})


# ---------------------------------------------------------------- every registered stage
def _registered() -> list[tuple[str, str]]:
    """The built-in stages: those defined in finder's own modules (other test modules register
    stand-ins of their own in the same registry)."""
    return [
        (k, n)
        for k in STAGE_KINDS
        for n in available(k)
        if getattr(lookup(k, n), "__module__", "").startswith("finder.")
    ]


def _constructor_defaults(cls) -> dict:
    """Defaults the constructors of ``cls`` (up the MRO) write themselves, besides ``config=None``."""
    out: dict = {}
    for klass in cls.__mro__:
        init = vars(klass).get("__init__")
        if klass is object or init is None or not klass.__module__.startswith("finder."):
            continue
        for n, p in list(inspect.signature(init).parameters.items())[1:]:
            if p.default is not p.empty and not (n == "config" and p.default is None):
                out[n] = p.default
    return out


def test_all_built_in_stages_are_registered():
    names = set(_registered())
    assert {
        ("planner", "rule"),
        ("planner", "llm"),
        ("router", "scope"),
        ("detector", "annotation"),
        ("detector", "sam3"),
        ("detector", "owlv2"),
        ("detector", "grounding_dino"),
        ("candidates", "geometric"),
        ("evidence", "geometric"),
        ("selection_planner", "typed"),
        ("selection_planner", "llm"),
        ("selector", "evidence"),
        ("selector", "heuristic"),
        ("selector", "vlm"),
        ("judge", "evidence"),
        ("judge", "heuristic"),
        ("judge", "llm"),
    } <= names


@pytest.mark.parametrize("kind, name", _registered())
def test_every_stage_declares_options_matching_its_constructor(kind, name):
    cls = lookup(kind, name)
    opts = declared_options(cls)
    assert opts is not None and issubclass(opts, StageOptions), f"{kind} {name!r} declares no Options model"
    assert stage_options(cls) is opts
    assert opts.model_config.get("extra") == "forbid"
    assert _constructor_defaults(cls) == {}  # the model holds the defaults, once: constructors take a config
    if "Options" in vars(cls):  # a model the class declares itself names its stage: Options(...).setup()
        assert (opts.stage_kind, opts.stage_name) == (kind, name)
    if issubclass(cls, ModelStage):
        assert issubclass(opts, ModelStageOptions)  # one shared base for the model-backed stages


def _fake_weights(tmp_path, cls) -> str:
    folder = tmp_path / cls.name
    folder.mkdir()
    (folder / "config.json").write_text(json.dumps({"model_type": cls.model_types[0]}))
    return str(folder)


@pytest.mark.parametrize("kind, name", _registered())
def test_every_stage_builds_from_its_option_defaults(kind, name, tmp_path, monkeypatch):
    cls = lookup(kind, name)
    opts = declared_options(cls)
    given: dict = {}
    if issubclass(cls, ModelStage):
        given = {"model_options": {"base_url": CLOSED_URL}}  # the one thing no default can name: a server
    elif hasattr(cls, "model_types"):  # the Hugging Face detectors: weights are located when built, loaded later
        if any(importlib.util.find_spec(m) is None for m in ("torch", "transformers", "huggingface_hub")):
            pytest.skip("the Hugging Face detectors need torch and transformers")
        given = {"model_path": _fake_weights(tmp_path, cls)}
    options = opts(**given).model_dump()
    stage = cls(**options)
    assert isinstance(stage, cls) and stage.name == name  # the registry name, written once
    if "config" in inspect.signature(cls).parameters:  # (a stage without options has no constructor)
        assert isinstance(cls(opts(**given)), cls)  # or a config of its model
    # and the same through the config and the loop's stage factory
    cfg = FinderConfig(**{kind: name, f"{kind}_options": given, "detection_cache": False})
    assert isinstance(getattr(Stages.from_config(cfg), kind), cls)


# ---------------------------------------------------------------- presets
@pytest.fixture
def model_servers(tmp_path, monkeypatch):
    monkeypatch.setenv("FINDER_LLM_BASE_URL", CLOSED_URL)
    monkeypatch.setenv("FINDER_VLM_BASE_URL", CLOSED_URL)
    monkeypatch.setenv("FINDER_CACHE", str(tmp_path / "cache"))


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_builds(name, model_servers):
    cfg = preset(name)
    stages = Stages.from_config(cfg)
    for kind in STAGE_KINDS:
        assert getattr(stages, kind) is not None
    FinderConfig.model_validate_json(cfg.model_dump_json())  # plain data all the way down


def test_presets_are_read_only_all_the_way_down():
    assert isinstance(PRESETS, MappingProxyType)
    with pytest.raises(TypeError):
        PRESETS["mine"] = {}  # type: ignore[index]
    with pytest.raises(TypeError):
        PRESETS["llm"]["planner"] = "rule"  # type: ignore[index]
    with pytest.raises(TypeError):
        PRESETS["llm"]["planner"]["model_options"]["cache_dir"] = None  # type: ignore[index]
    with pytest.raises(TypeError):
        LLM["model_options"]["cache_dir"] = None  # type: ignore[index]


def test_preset_returns_an_independent_copy():
    before = json.dumps(PRESETS, default=dict, sort_keys=True)
    cfg = preset("llm")
    assert type(cfg.planner.model_options) is dict
    cfg.planner.model_options["cache_dir"] = "/mutated"
    cfg.selector.model_options.clear()
    assert json.dumps(PRESETS, default=dict, sort_keys=True) == before
    assert cfg.judge.model_options["cache_dir"] == "auto"  # planner and judge share no dict
    again = preset("llm")
    assert again.planner.options() == {"model": "openai", "model_options": dict(LLM["model_options"])}
    assert again.selector.model_options
    assert preset("llm-selection-planner").selection_planner.model_options["cache_dir"] == "auto"
    local = preset("llm-local")
    local.planner.model_options["n_ctx"] = 512
    assert preset("llm-local").planner.model_options == {} and local.judge.model_options == {}


def test_frozen_parts_given_as_options_become_plain_dicts():
    cfg = FinderConfig(planner="llm", planner_options=LLM)
    assert type(cfg.planner.model_options) is dict
    assert FinderConfig.model_validate_json(cfg.model_dump_json()) == cfg
    assert FinderConfig(**{k: v for k, v in PRESETS["llm"].items()}).judge == "llm"


# ---------------------------------------------------------------- one typed config per stage
def test_the_older_form_and_the_typed_form_are_one_config():
    old = FinderConfig(planner="rule", planner_options={"max_supports": 2}, judge="heuristic")
    new = FinderConfig(planner={"name": "rule", "max_supports": 2}, judge="heuristic")
    assert old == new and old.model_dump() == new.model_dump()
    assert old.model_dump()["planner"] == {"name": "rule", "max_supports": 2}  # dumped in the typed form only
    assert "planner_options" not in old.model_dump() and FinderConfig.model_validate(old.model_dump()) == old
    assert old.planner == "rule" and str(old.judge) == "heuristic" and old.judge != "evidence"
    assert old.planner.max_supports == 2 and old.planner.max_soft_scopes == 3  # typed; defaults from the model
    # older files that dumped every <kind>_options (empty) still load
    legacy = {k: v["name"] for k, v in FinderConfig().model_dump().items() if k in STAGE_KINDS}
    assert FinderConfig(**legacy, **{f"{k}_options": {} for k in STAGE_KINDS}) == FinderConfig(**legacy)


def test_a_stage_config_builds_its_stage_and_changes_by_copy():
    cfg = FinderConfig(judge_options={"margin": 0.2})
    judge = cfg.judge.setup()
    assert isinstance(judge, EvidenceJudge) and judge.margin == 0.2 and judge.name == "evidence"
    more = cfg.judge.with_(min_radius=0.5)
    assert more.options() == {"margin": 0.2, "min_radius": 0.5} and cfg.judge.options() == {"margin": 0.2}
    with pytest.raises(ConfigError, match="judge 'evidence' has no option 'margn'"):
        cfg.judge.with_(margn=0.1)
    with pytest.raises(ValidationError, match="frozen"):
        cfg.judge.margin = 0.3  # type: ignore[misc]
    # a config of a stage's own model is a config of that stage, in FinderConfig too
    mine = EvidenceJudge.Options(margin=0.3)
    assert mine.setup().margin == 0.3 and FinderConfig(judge=mine).judge.options() == {"margin": 0.3}
    assert EvidenceJudge(mine).margin == 0.3 and EvidenceJudge(margin=0.3).margin == 0.3


def test_register_writes_the_name_once():
    assert lookup("judge", "test-stage-options-plain").name == "test-stage-options-plain"
    assert all(lookup(k, n).name == n for k, n in _registered())


def test_stage_configs_pickle_and_compare_by_what_is_given():
    import pickle

    for name in ("adaptive", "llm"):
        cfg = preset(name)
        assert pickle.loads(pickle.dumps(cfg)) == cfg
    plain = FinderConfig(judge="test-stage-options-plain", judge_options={"limit": 3})
    assert pickle.loads(pickle.dumps(plain)) == plain  # a model derived from a signature, too
    assert FinderConfig(judge_options={"margin": 0.1}) != FinderConfig()  # given at its default: passed on
