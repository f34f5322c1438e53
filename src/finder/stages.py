"""Stage interfaces of the Finder loop. Each has a registry kind and several implementations.

    plan -> detect -> selection plan -> select -> judge      (paper Sec. 3.1)

| kind               | interface         | built-ins (registry names)                       |
|--------------------|-------------------|--------------------------------------------------|
| planner            | Planner           | rule, llm                                        |
| router             | FrameRouter       | scope                                            |
| detector           | Detector          | annotation, sam3, owlv2, grounding_dino          |
| candidates         | CandidateBuilder  | geometric                                        |
| evidence           | EvidenceBuilder   | geometric                                        |
| selection_planner  | SelectionPlanner  | typed, llm                                       |
| selector           | Selector          | evidence, heuristic, vlm                         |
| judge              | Judge             | evidence, heuristic, llm                         |
| model              | ChatModel         | openai, llama_cpp                                |

A stage reads and writes the typed state of ``finder.state`` only. An implementation
declares its options once, in an ``Options`` model (``finder.config.StageConfig``), and
registers its name once (``@register(kind, name)`` sets ``name``); its constructor takes a
config of that model or the options as keyword arguments (``finder.config.configure``). A
``FinderConfig`` holds one typed config per kind and builds each stage with ``setup()``.

Every interface derives from ``Stage``, whose lifecycle hooks the loop calls directly:
``reseed(config.seed)`` once a stage is built (unless its options name a ``seed``),
``reset()`` before each episode, ``drain_events()`` after each loop. All have defaults
(``reseed`` only sets the ``seed`` of a stage that has one; the others are no-ops), so a
stage implements only its abstract method. ``STAGE_INTERFACES`` is the one list of the
loop's stage kinds (``STAGE_KINDS``: FinderConfig's stage fields and the loop follow it);
``model`` is no loop stage.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from finder.state import (
    Candidate,
    Detection,
    FinderRequest,
    HintEffect,
    JudgeDecision,
    LoopContext,
    LoopState,
    SearchPlan,
    SelectionPlan,
    SelectionResult,
    TargetRole,
)

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene


@dataclass(frozen=True)
class PhraseQuery:
    """One phrase to detect, tagged with the target it serves."""

    target: str
    role: TargetRole
    phrase: str


def local_frames(
    scene: Scene,
    points: np.ndarray,
    radius: float,
    budget: int,
    exclude: Iterable[int] | None = None,
    max_range: float = 6.0,
) -> list[int]:
    """Frames that see the neighbourhood (``radius`` metres) of any of ``points`` (N, 3), nearest first.

    Used for local_after_primary supports: the support is looked for only in views of the
    primary candidates (the default of ``FrameRouter.support_frames``; it lives here, with the
    interfaces, so that they import no stage; ``finder.plan.router`` re-exports it). A frame
    qualifies when a point projects into the image widened by the radius's pixel footprint and
    lies in front of the camera within ``max_range``. Frames are taken round-robin over the
    points (closest camera first), so every candidate gets views. Depth occlusion is not tested
    (no image is read). Returns at most ``budget`` indices, sorted. Vectorised over the frame
    table (``finder.scene.views.frames_viewing``).
    """
    from finder.scene.views import frames_viewing

    return frames_viewing(scene, points, radius, budget, exclude, max_range)


class Stage(ABC):
    """What every stage shares: a registry ``name`` and the loop's lifecycle hooks."""

    name = "stage"
    seed: int | None = None
    """The seed of a stage that draws random numbers (its constructor sets it); None: it draws none."""

    def reseed(self, seed: int) -> None:
        """Take ``FinderConfig.seed`` (one seed drives every stochastic stage): ``Stages.from_config``
        calls it right after building a stage whose options name no ``seed``. Default: a stage
        with a ``seed`` takes this one instead; nothing for the others. A stage that derives state
        from its seed when built overrides this."""
        if self.seed is not None:
            self.seed = seed

    def reset(self) -> None:
        """Forget per-episode memory; the loop calls it before each episode. Default: nothing kept."""

    def drain_events(self) -> list[str]:
        """Events since the last call, then cleared (e.g. model fallbacks); the loop calls it after
        each loop and records them in ``LoopSnapshot.fallbacks``. Default: none."""
        return []


class Planner(Stage):
    """Request understanding: primary/support targets, phrases, evidence goals, ScopePlan."""

    name = "planner"
    hint_effects: Sequence[HintEffect] = ()
    """What the judge's hints changed in the last ``plan`` (``finder.plan.hints``), set by ``plan``;
    the loop records them on the snapshot of every loop after the first. Default: none."""

    @abstractmethod
    def plan(self, request: FinderRequest, state: LoopState, scene: Scene, config: FinderConfig) -> SearchPlan:
        """Return the SearchPlan for loop ``state.loop_index`` (reads ``state.hints``)."""


class FrameRouter(Stage):
    """Executes a ScopePlan: which frames the detector sees this loop."""

    name = "router"
    hint_effects: Sequence[HintEffect] = ()
    """What the judge's hints changed in the last ``route``, as ``Planner.hint_effects``."""

    @abstractmethod
    def route(self, plan: SearchPlan, scene: Scene, state: LoopState, config: FinderConfig) -> list[int]:
        """Frame indices (at most ``config.frame_cap``), in a deterministic order."""

    def routable(self, plan: SearchPlan, scene: Scene) -> list[int]:
        """Every frame ``route`` may ever pick for ``plan`` (its inventory): once all of them are
        explored, another loop cannot see anything new and the loop stops. Default: all frames."""
        return list(scene.frame_indices)

    def support_frames(
        self, plan: SearchPlan, scene: Scene, state: LoopState, config: FinderConfig, primaries: list[Candidate]
    ) -> list[int]:
        """Frames for a local_after_primary support: those that view the primary candidates.
        Default: ``local_frames`` around their centroids."""
        if not primaries:
            return []
        pts = np.array([c.centroid for c in primaries], dtype=float)
        return local_frames(scene, pts, config.local_support_radius, config.frame_cap, exclude=())


class Detector(Stage):
    """Phrase-conditioned instance segmentation on a set of frames."""

    name = "detector"

    @abstractmethod
    def detect(self, scene: Scene, frame_indices: list[int], queries: list[PhraseQuery]) -> list[Detection]:
        """Detections (with masks in colour resolution) for every frame x phrase."""

    def cache_key(self) -> str:
        """A string identifying this detector and its thresholds (for the detection cache)."""
        return self.name


class CandidateBuilder(Stage):
    """Lifts masks to 3D, denoises, merges per-frame proposals into canonical candidates."""

    name = "candidates"
    points: Mapping[str, np.ndarray] | None = None
    """Candidate key -> (N, 3) world points of this episode's candidates, handed to the evidence
    builder (``EvidenceBuilder.build``'s ``points``); None: this builder keeps no points."""

    @abstractmethod
    def build(
        self, scene: Scene, detections: list[Detection], config: FinderConfig, loop_index: int
    ) -> list[Candidate]:
        """Candidates of every target in ``detections`` (keys unique within the episode)."""

    def rekey(self, old_key: str, new_key: str) -> None:
        """The loop renamed a candidate (keys stay stable across loops): follow it in ``points``."""


class EvidenceBuilder(Stage):
    """One evidence card per primary candidate: geometry, colour, support relations, room binding."""

    name = "evidence"

    @abstractmethod
    def build(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        primaries: list[Candidate],
        supports: dict[str, list[Candidate]],
        loop_index: int,
        config: FinderConfig,
        points: Mapping[str, np.ndarray] | None = None,
    ) -> LoopContext:
        """``supports`` maps support-target name to its candidates (empty list: not detected).

        ``points``: the candidates' world points, ``CandidateBuilder.points`` (None when the
        candidate builder keeps none). The loop passes them only to a ``build`` that declares a
        ``points`` parameter (or ``**kwargs``); one without it is called without them. (Before
        issue 25 the loop set an ``EvidenceBuilder.points`` attribute instead; it sets nothing now.)"""


class SelectionPlanner(Stage):
    """Ranks evidence cards, shortlists candidates, allocates views for verification."""

    name = "selection_planner"

    @abstractmethod
    def plan(self, context: LoopContext, state: LoopState, config: FinderConfig) -> SelectionPlan: ...


class Selector(Stage):
    """Factual verification of shortlisted candidates; never decides loop control."""

    name = "selector"

    @abstractmethod
    def select(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection_plan: SelectionPlan,
        candidates: dict[str, Candidate],
    ) -> SelectionResult: ...


class Judge(Stage):
    """Loop control: accept / continue / abort, with next-loop hints. Only the judge ends an episode."""

    name = "judge"

    @abstractmethod
    def judge(
        self,
        request: FinderRequest,
        plan: SearchPlan,
        context: LoopContext,
        selection: SelectionResult,
        state: LoopState,
        config: FinderConfig,
    ) -> JudgeDecision:
        """``state.loop_index`` is 0-based; the budget is exhausted when it equals ``config.max_loops - 1``."""


STAGE_INTERFACES: dict[str, type[Stage]] = {
    "planner": Planner,
    "router": FrameRouter,
    "detector": Detector,
    "candidates": CandidateBuilder,
    "evidence": EvidenceBuilder,
    "selection_planner": SelectionPlanner,
    "selector": Selector,
    "judge": Judge,
}
STAGE_KINDS: tuple[str, ...] = tuple(STAGE_INTERFACES)  # loop order; FinderConfig has one config per kind
