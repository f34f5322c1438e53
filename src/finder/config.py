"""FinderConfig: every budget and stage choice in one validated, read-only object, and the presets.

The defaults are the paper's Table (Appendix A.1): 3 loops, 200-frame cap, stride 10,
2 primary phrases, 2 support phrases, adaptive support execution.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from finder.errors import ConfigError

SupportExecution = Literal["adaptive", "global", "local", "none"]


class FinderConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    # budgets (paper defaults). Every budget has an upper bound, so no setting runs without end:
    # at most 20 loops, 10,000 frames per loop, 8 phrases per target, 32 shortlisted candidates.
    max_loops: int = Field(3, ge=1, le=20)
    frame_cap: int = Field(200, ge=1, le=10_000)
    frame_stride: int = Field(10, ge=1, le=100_000)
    primary_phrases: int = Field(2, ge=1, le=8)
    support_phrases: int = Field(2, ge=1, le=8)
    support_execution: SupportExecution = "adaptive"
    feedback: bool = True  # False: "No Feedback" - clear notes and hints between loops
    global_reserve_fraction: float = Field(0.3, ge=0.0, le=1.0)
    local_support_radius: float = Field(2.0, gt=0, le=50.0)  # metres around primary candidates
    # selection
    shortlist_size: int = Field(4, ge=1, le=32)
    views_per_candidate: int = Field(3, ge=1, le=24)
    # candidate formation (defaults in the range of ConceptGraphs / HOV-SG / DualMap)
    voxel_size: float = Field(0.025, gt=0, le=1.0)
    cluster_eps: float = Field(0.08, gt=0, le=2.0)
    cluster_min_points: int = Field(10, ge=1, le=100_000)
    min_mask_pixels: int = Field(25, ge=1, le=1_000_000)
    merge_distance: float = Field(0.3, gt=0, le=10.0)
    merge_overlap: float = Field(0.2, ge=0, le=1)
    depth_max: float = Field(8.0, gt=0, le=100.0)
    # stage choices (registry names) and their options
    planner: str = "rule"
    router: str = "scope"
    detector: str = "annotation"
    candidates: str = "geometric"
    evidence: str = "geometric"
    selection_planner: str = "typed"
    selector: str = "evidence"
    judge: str = "evidence"
    planner_options: dict[str, Any] = Field(default_factory=dict)
    router_options: dict[str, Any] = Field(default_factory=dict)
    detector_options: dict[str, Any] = Field(default_factory=dict)
    candidates_options: dict[str, Any] = Field(default_factory=dict)
    evidence_options: dict[str, Any] = Field(default_factory=dict)
    selection_planner_options: dict[str, Any] = Field(default_factory=dict)
    selector_options: dict[str, Any] = Field(default_factory=dict)
    judge_options: dict[str, Any] = Field(default_factory=dict)
    # detections cached per (scene, frame, phrase, detector config): a later loop or query over the
    # same frames costs nothing; a folder makes the cache persist across runs
    detection_cache: bool = True
    detection_cache_dir: str | None = None
    seed: int = 0

    def with_(self, **changes: Any) -> "FinderConfig":
        """A copy with ``changes`` applied and validated."""
        return FinderConfig.model_validate({**self.model_dump(), **changes})


# Model stages read their server from the environment, so presets name no machine and no key:
# FINDER_LLM_BASE_URL / FINDER_LLM_MODEL for the planner, selection planner and judge,
# FINDER_VLM_BASE_URL / FINDER_VLM_MODEL for the visual verifier, OPENAI_API_KEY (or a dummy
# key for local servers). With a BASE_URL variable unset the stage refuses to start (a
# ConfigError) instead of sending anything to api.openai.com: add "provider": "openai" to
# model_options for that. A stage whose model fails falls back to its rule stage and the
# trace says so.
LLM = {"model": "openai", "model_options": {"base_url_env": "FINDER_LLM_BASE_URL", "model_env": "FINDER_LLM_MODEL",
                                            "cache_dir": "auto"}}
VLM = {"model": "openai", "model_options": {"base_url_env": "FINDER_VLM_BASE_URL", "model_env": "FINDER_VLM_MODEL",
                                            "cache_dir": "auto"}}

# The paper's ablation variants (Appendix Table 10) as named presets, and the model-backed
# configuration of the paper (LLM planner and judge, VLM verifier).
PRESETS: dict[str, dict[str, Any]] = {
    "adaptive": {},
    "single-shot": {"max_loops": 1},
    "no-feedback": {"feedback": False},
    "no-support": {"support_execution": "none"},
    "rule-selector": {"selector": "heuristic"},
    "rule-judge": {"judge": "heuristic"},
    "global": {"support_execution": "global"},
    "local": {"support_execution": "local"},
    "llm-selection-planner": {"selection_planner": "llm", "selection_planner_options": LLM},
    "llm": {"planner": "llm", "planner_options": LLM, "selector": "vlm", "selector_options": VLM,
            "judge": "llm", "judge_options": LLM},
    "llm-local": {"planner": "llm", "planner_options": {"model": "llama_cpp", "model_options": {}},
                  "judge": "llm", "judge_options": {"model": "llama_cpp", "model_options": {}}},
}


def preset(name: str, **overrides: Any) -> FinderConfig:
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r}", f"presets: {', '.join(sorted(PRESETS))}")
    return FinderConfig.model_validate({**PRESETS[name], **overrides})
