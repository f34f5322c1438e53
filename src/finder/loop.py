"""The closed loop: plan -> detect -> selection plan -> select -> judge (paper Sec. 3.1).

Nothing but the loop lives here. Stages are built from the registry by name
(``FinderConfig``), read and write the typed state, and only the judge ends an
episode. A stage failure ends the episode with status "error" and keeps the
trace of every loop already run.
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from finder.config import FinderConfig
from finder.errors import FinderError, NoObjectNamed, RequestError
from finder.perceive.sightings import sightings_of
from finder.plan.hints import detection_phrases
from finder.plan.support import SupportContext, support_mode, support_rule
from finder.scene import Scene
from finder.stages import (
    STAGE_KINDS,
    CandidateBuilder,
    Detector,
    EvidenceBuilder,
    FrameRouter,
    Judge,
    PhraseQuery,
    Planner,
    SelectionPlanner,
    Selector,
    Stage,
)
from finder.state import (
    Candidate,
    Detection,
    FinderRequest,
    FinderResult,
    HintEffect,
    JudgeDecision,
    LoopContext,
    LoopSnapshot,
    LoopState,
    SearchPlan,
    TargetSpec,
)
from finder.timing import collect, section
from finder.verify.corroboration import landmarks_of

__all__ = ["STAGE_KINDS", "FinderLoop", "Stages", "checkpoint", "checkpoints", "support_mode"]

# A caller's cooperative stop inside an episode (the service's job deadline and cancel): while
# ``checkpoints(check)`` is open, the loop calls ``check(where)`` before each stage and between
# chunks of frames in detection; an exception ``check`` raises ends the episode there and
# propagates out of ``FinderLoop.run``. A context variable, so it belongs to one thread (the
# loop's) and costs one read when no one checks.
_CHECK: ContextVar[Callable[[str], None] | None] = ContextVar("finder_checkpoint", default=None)
CHECK_FRAMES = 8  # with a check open, the detector gets at most this many frames per call


@contextmanager
def checkpoints(check: Callable[[str], None]) -> Iterator[None]:
    """Episodes run inside the block call ``check(where)`` at every checkpoint (``where``: the
    stage about to run, e.g. "plan", "detect"); to stop, ``check`` raises."""
    token = _CHECK.set(check)
    try:
        yield
    finally:
        _CHECK.reset(token)


def checkpoint(where: str) -> None:
    """Give an open ``checkpoints`` block the chance to stop the episode before ``where``."""
    check = _CHECK.get()
    if check is not None:
        check(where)


@contextmanager
def _stage(name: str) -> Iterator[None]:
    """A stage of the loop: a checkpoint, then its timed section."""
    checkpoint(name)
    with section(name):
        yield


def _takes_points(builder: EvidenceBuilder) -> bool:
    """Whether ``builder.build`` declares a ``points`` parameter (or takes ``**kwargs``)."""
    try:
        params = inspect.signature(builder.build).parameters.values()
    except (TypeError, ValueError):  # no signature to read: call it the plain way
        return False
    return any(p.name == "points" or p.kind is p.VAR_KEYWORD for p in params)


@dataclass
class Stages:
    """The eight stage implementations one episode runs with."""

    planner: Planner
    router: FrameRouter
    detector: Detector
    candidates: CandidateBuilder
    evidence: EvidenceBuilder
    selection_planner: SelectionPlanner
    selector: Selector
    judge: Judge

    @classmethod
    def from_config(cls, config: FinderConfig, **overrides: Any) -> Stages:
        """Build each stage from its typed config (``StageConfig.setup``); ``overrides`` pass ready objects."""
        built = {}
        for kind in STAGE_KINDS:
            if kind in overrides:
                built[kind] = overrides[kind]
                continue
            stage_config = getattr(config, kind)
            stage = stage_config.setup()
            if "seed" not in stage_config.options() and isinstance(stage, Stage):
                stage.reseed(config.seed)  # one seed in the config drives every stochastic stage
            built[kind] = stage
        if config.detection_cache and "detector" not in overrides:
            from finder.perceive.cache import CachedDetector

            built["detector"] = CachedDetector(built["detector"], cache_dir=config.detection_cache_dir)
        return cls(**built)

    def all(self) -> list[Any]:
        """The stages in ``STAGE_KINDS`` order."""
        return [getattr(self, k) for k in STAGE_KINDS]

    def names(self) -> dict[str, str]:
        return {k: getattr(getattr(self, k), "name", type(getattr(self, k)).__name__) for k in STAGE_KINDS}


@dataclass
class _Episode:
    """Per-episode working memory that is not part of the JSON state (arrays, detections)."""

    detections: dict[str, list[Detection]] = field(default_factory=dict)  # target -> all detections so far
    detected_frames: dict[tuple[str, str], set[int]] = field(default_factory=dict)  # (target, phrase)
    warned: set[str] = field(default_factory=set)  # warnings already in an earlier loop's snapshot
    new_pairs: int = 0  # (phrase, frame) pairs detected for the first time in the current loop
    looked_before_asking: bool = False  # a tie already sent the loop on once (ask "auto")

    def searched(self, target: str) -> list[set[int]]:
        """The frame sets searched for ``target``, one per phrase."""
        return [f for (t, _), f in self.detected_frames.items() if t == target]

    def add(self, dets: list[Detection], queried: dict[tuple[str, str], tuple[int, ...]]) -> None:
        for (target, phrase), frames in queried.items():
            self.detected_frames.setdefault((target, phrase), set()).update(frames)
            self.detections.setdefault(target, [])
        for d in dets:
            self.detections.setdefault(d.target, []).append(d)


class FinderLoop:
    """Runs one grounding episode over a scene with a fixed set of stages."""

    def __init__(self, config: FinderConfig, stages: Stages):
        self.config = config
        self.stages = stages

    # ------------------------------------------------------------ detection helpers
    def _detect(self, ep: _Episode, scene: Scene, frames: list[int], targets: list[TargetSpec]) -> None:
        """Detect each target phrase on the frames not yet processed for that phrase.

        Keyed by (target, phrase): a phrase retargeted in a later loop is also tried on the
        frames earlier phrases already covered. Phrases missing on the same frames share a call.
        The phrases are the target's under the config's phrase budget (``detection_phrases``).
        """
        groups: dict[tuple[int, ...], list[PhraseQuery]] = {}
        for t in targets:
            for p in detection_phrases(t, self.config):
                done = ep.detected_frames.get((t.name, p), set())
                new = tuple(f for f in frames if f not in done)
                ep.new_pairs += len(new)
                if new:
                    groups.setdefault(new, []).append(PhraseQuery(t.name, t.role, p))
        if not groups:
            return
        # with a checkpoint open (a deadline), the frames go to the detector in chunks, checked
        # between them; otherwise in one call (detectors batch frames their own way)
        step = CHECK_FRAMES if _CHECK.get() is not None else max(map(len, groups))
        calls = [(new[i : i + step], qs) for new, qs in groups.items() for i in range(0, len(new), step)]
        with _stage("detect"):
            for n, (chunk, qs) in enumerate(calls):
                if n:
                    checkpoint("detect")
                dets = self.stages.detector.detect(scene, list(chunk), qs)
                ep.add(dets, {(q.target, q.phrase): chunk for q in qs})

    def _build(
        self,
        ep: _Episode,
        scene: Scene,
        target: TargetSpec,
        loop_index: int,
        state: LoopState,
    ) -> list[Candidate]:
        with _stage("candidates"):
            cands = self.stages.candidates.build(scene, ep.detections.get(target.name, []), self.config, loop_index)
            cands = self._inherit_keys(cands, state)
            return self._sighted(ep, scene, target, cands) if target.role == "primary" else cands

    def _sighted(self, ep: _Episode, scene: Scene, target: TargetSpec, cands: list[Candidate]) -> list[Candidate]:
        """The candidates with their sightings, the view agreement's denominator (``finder.perceive.sightings``)."""
        with section("candidates.sightings"):
            searched = set().union(*ep.searched(target.name))
            points: dict[str, np.ndarray] = getattr(self.stages.candidates, "points", None) or {}
            cfg = self.config
            pts = [points.get(c.key) for c in cands]
            seen = sightings_of(
                scene, pts, searched, [c.frame_indices for c in cands], cfg.depth_max, cfg.min_mask_pixels
            )
            return [c.model_copy(update={"n_sightings": n}) for c, n in zip(cands, seen)]

    def _inherit_keys(self, cands: list[Candidate], state: LoopState) -> list[Candidate]:
        """Keep candidates' keys stable across loops so hints and history refer to the same object.

        A candidate inherits the key of the seen candidate of its target nearest to it (centroids
        within ``merge_distance``), one to one: closest pairs first, each seen key given to one
        candidate at most. Two mugs 0.1 m apart, merged into one candidate in one loop and told
        apart in the next, are two candidates (one keeps the key, the other its own), never two
        candidates under one key (which would read as one object everywhere downstream).
        """
        limit = self.config.merge_distance
        pairs = []
        for i, cand in enumerate(cands):
            for old in state.seen_candidates.values():
                if old.target == cand.target:
                    d = float(np.linalg.norm(np.subtract(old.centroid, cand.centroid)))
                    if d < limit:
                        pairs.append((d, i, old))
        out = list(cands)
        # a candidate already under a seen key (a target rebuilt in the same loop) keeps it
        taken_new = {i for i, c in enumerate(cands) if c.key in state.seen_candidates}
        taken_old = {cands[i].key for i in taken_new}
        for _, i, old in sorted(pairs, key=lambda p: (p[0], p[1], p[2].key)):
            if i in taken_new or old.key in taken_old:
                continue
            taken_new.add(i)
            taken_old.add(old.key)
            if old.key != cands[i].key:
                out[i] = cands[i].model_copy(update={"key": old.key, "loop_index": old.loop_index})
                self.stages.candidates.rekey(cands[i].key, old.key)  # builders that keep points follow
        return out

    # ------------------------------------------------------------ one loop
    def _run_loop(self, ep: _Episode, scene: Scene, request: FinderRequest, state: LoopState) -> LoopSnapshot:
        """One loop, its stages' (and their parts') wall times collected (finder.timing)."""
        timings: dict[str, float] = {}
        with collect(timings):
            return self._loop_body(ep, scene, request, state, timings)

    def _loop_body(
        self, ep: _Episode, scene: Scene, request: FinderRequest, state: LoopState, timings: dict[str, float]
    ) -> LoopSnapshot:
        cfg, st = self.config, self.stages
        li = state.loop_index
        known_unreadable = set(scene.unreadable)
        ep.new_pairs = 0

        plan, routed, effects = self._plan_and_route(scene, request, state)
        primaries, support_frames, support_cands = self._detect_targets(ep, scene, plan, state, routed)

        with _stage("evidence"):
            context = self._evidence(scene, request, plan, primaries, support_cands, li)
        searched = {s.name: sorted(set().union(*ep.searched(s.name))) for s in plan.supports}
        context = context.model_copy(update={"searched_views": searched, "landmarks": landmarks_of(support_cands)})

        with _stage("selection_plan"):
            sel_plan = st.selection_planner.plan(context, state, cfg)

        by_key = {c.key: c for c in primaries}
        with _stage("select"):
            selection = st.selector.select(scene, request, plan, context, sel_plan, by_key)

        with _stage("judge"):
            decision = st.judge.judge(request, plan, context, selection, state, cfg)
        if decision.action == "continue" and li >= cfg.max_loops - 1:
            # the judge must never continue past the budget; enforce it here too
            decision = self._budget_decision(decision, selection.selected)
        elif decision.action == "continue" and self._nothing_left(ep, plan, scene, state, routed, decision):
            decision = self._budget_decision(decision, selection.selected, "every routable frame is explored")
        elif decision.action == "clarify" and self._look_before_asking(ep, plan, scene, state, routed):
            decision = JudgeDecision(
                action="continue",
                reason=f"looking at fresh frames for more of the tied candidates before asking ({decision.reason})",
                judge=decision.judge,
            )

        fallbacks = self._drain_events()
        looked_at = {*routed, *(f for frames in support_frames.values() for f in frames)}
        counts: dict[str, int] = {}
        for tgt, dets in ep.detections.items():
            counts[tgt] = len(dets)
        return LoopSnapshot(
            loop_index=li,
            plan=plan,
            routed_frames=routed,
            support_frames=support_frames,
            detection_counts=counts,
            candidates=[*primaries, *(c for cs in support_cands.values() for c in cs)],
            context=context,
            selection_plan=sel_plan,
            selection=selection,
            decision=decision,
            timings=timings,
            fallbacks=fallbacks,
            stages=st.names(),
            warnings=self._skip_warnings(ep, scene, known_unreadable, looked_at),
            hint_effects=[e.text for e in effects],
            hint_kinds=[e.kind for e in effects],
        )

    def _plan_and_route(
        self, scene: Scene, request: FinderRequest, state: LoopState
    ) -> tuple[SearchPlan, list[int], list[HintEffect]]:
        """This loop's plan and routed frames, and what the judge's hints changed in them (from
        the second loop on: ``Planner.hint_effects``, then ``FrameRouter.hint_effects``)."""
        cfg, st = self.config, self.stages
        li = state.loop_index
        with _stage("plan"):
            plan = st.planner.plan(request, state, scene, cfg)
        if cfg.support_execution == "none" and plan.supports:  # "No Support Targets" ablation
            plan = plan.model_copy(update={"supports": []})

        effects = list(st.planner.hint_effects) if li > 0 else []
        with _stage("route"):
            routed = st.router.route(plan, scene, state, cfg)[: cfg.frame_cap]
        effects += list(st.router.hint_effects) if li > 0 else []
        # the judge's hints name every frame searched so far, this loop's included
        state.explored_frames = sorted(set(state.explored_frames) | set(routed))
        return plan, routed, effects

    def _detect_targets(
        self, ep: _Episode, scene: Scene, plan: SearchPlan, state: LoopState, routed: list[int]
    ) -> tuple[list[Candidate], dict[str, list[int]], dict[str, list[Candidate]]]:
        """Detect the primary and the supports, and build their candidates: the primaries, the
        frames each detected support was detected on, and every support's candidates."""
        cfg, st = self.config, self.stages
        li = state.loop_index
        # supports by execution mode (finder.plan.support): some share the primary's detection pass,
        # the others are detected once the primary's candidates are known
        ctx = SupportContext(st.router, plan, scene, state, cfg, routed, primaries=[])
        early = [s for s in plan.supports if support_rule(s).with_primary]
        support_frames: dict[str, list[int]] = {s.name: support_rule(s).frames(ctx) for s in early}
        self._detect(ep, scene, routed, [plan.primary, *early])
        primaries = self._build(ep, scene, plan.primary, li, state)

        ctx = replace(ctx, primaries=primaries)
        # every frame detected this loop (primary and supports) counts against frame_cap
        budget_frames = set(routed)
        for s in plan.supports:
            rule = support_rule(s)
            run_on = [] if rule.with_primary else rule.frames(ctx)
            room = cfg.frame_cap - len(budget_frames)
            inside = [f for f in run_on if f in budget_frames]
            run_on = sorted(inside + [f for f in run_on if f not in budget_frames][: max(0, room)])
            budget_frames.update(run_on)
            if run_on:
                self._detect(ep, scene, run_on, [s])
                support_frames[s.name] = run_on
        support_cands = {
            s.name: (self._build(ep, scene, s, li, state) if s.name in support_frames else []) for s in plan.supports
        }
        return primaries, support_frames, support_cands

    def _evidence(
        self,
        scene: Scene,
        request: FinderRequest,
        plan: SearchPlan,
        primaries: list[Candidate],
        support_cands: dict[str, list[Candidate]],
        loop_index: int,
    ) -> LoopContext:
        """The evidence stage, handed the candidate builder's points when its ``build`` takes them
        (``EvidenceBuilder.build``); the loop writes nothing into the evidence builder."""
        ev, cfg = self.stages.evidence, self.config
        if _takes_points(ev):
            points = self.stages.candidates.points
            return ev.build(scene, request, plan, primaries, support_cands, loop_index, cfg, points=points)
        return ev.build(scene, request, plan, primaries, support_cands, loop_index, cfg)

    @staticmethod
    def _skip_warnings(ep: _Episode, scene: Scene, known_unreadable: set[int], looked_at: set[int]) -> list[str]:
        """Frames skipped as unreadable that this loop met: frames it looked at that the scene knew
        were bad, and frames that failed while it ran; each reported once per episode."""
        new = [
            s.warning
            for f, s in scene.unreadable.items()
            if (f in looked_at or f not in known_unreadable) and s.warning not in ep.warned
        ]
        ep.warned.update(new)
        return new

    def _drain_events(self) -> list[str]:
        """Model-backed stages report fallbacks to their rule stage; the trace records them."""
        return [e for stage in self.stages.all() for e in stage.drain_events()]

    def _nothing_left(
        self, ep: _Episode, plan: SearchPlan, scene: Scene, state: LoopState, routed: list[int], decision: JudgeDecision
    ) -> bool:
        """Another loop could only look again at what was already looked at: every frame the router
        may pick for this plan is explored, and either the judge asks for no new phrases or this
        loop's phrases were not new either (new phrases on the same frames can still find what the
        old ones missed, so one retargeting loop is allowed, not an endless series)."""
        if not set(self.stages.router.routable(plan, scene)) <= {*state.explored_frames, *routed}:
            return False
        hints = decision.hints
        retarget = hints is not None and hints.preference in ("phrase", "both") and not hints.phrase_policy.locked
        return not retarget or ep.new_pairs == 0

    def _look_before_asking(
        self, ep: _Episode, plan: SearchPlan, scene: Scene, state: LoopState, routed: list[int]
    ) -> bool:
        """A tie found while frames the router may pick are still unexplored is looked at once more
        before asking (``FinderConfig.ask`` "auto"): the options then hold the instances a fresh
        stride of frames shows, not only the first loop's."""
        if ep.looked_before_asking or state.loop_index >= self.config.max_loops - 1:
            return False
        ep.looked_before_asking = True
        return not set(self.stages.router.routable(plan, scene)) <= {*state.explored_frames, *routed}

    @staticmethod
    def _budget_decision(
        decision: JudgeDecision, selected: str | None, why: str = "loop budget exhausted"
    ) -> JudgeDecision:
        reason = f"{why} ({decision.reason})"
        if selected:
            return JudgeDecision(
                action="accept",
                reason=reason,
                selected=selected,
                confidence=min(decision.confidence, 0.5),
                judge=decision.judge,
            )
        return JudgeDecision(action="abort", reason=reason, judge=decision.judge)

    # ------------------------------------------------------------ episode
    def run(
        self, scene: Scene, request: FinderRequest, *, on_loop: Callable[[LoopSnapshot], None] | None = None
    ) -> FinderResult:
        """Run one episode. ``on_loop``, when given, is called with each loop's snapshot right after
        the loop; an exception it raises propagates out of ``run`` (a caller's cooperative stop).
        Inside a loop a caller stops the episode through ``checkpoints`` (before every stage and
        between chunks of frames in detection; the service's job deadline and cancel)."""
        cfg = self.config
        state = LoopState(request=request)
        ep = _Episode()
        for stage in self.stages.all():  # stages with per-episode memory start clean
            stage.reset()
        self._drain_events()  # nothing left over from an earlier, aborted episode
        trace: list[LoopSnapshot] = []
        t_start = time.perf_counter()
        for li in range(cfg.max_loops):
            state.loop_index = li
            try:
                snap = self._run_loop(ep, scene, request, state)
            except FinderError as e:
                return self._result(request, trace, state, error=e, t_start=t_start)
            trace.append(snap)
            self._carry(state, snap)
            if on_loop is not None:
                on_loop(snap)
            assert snap.decision is not None  # _run_loop always judges
            if snap.decision.action in ("accept", "abort", "clarify"):
                break
        result = self._result(request, trace, state, t_start=t_start)
        if trace and trace[-1].decision is not None and trace[-1].decision.action == "clarify":
            from finder.clarify import ask  # the question and its options (FinderConfig.ask "auto")

            with collect(result.timings), section("clarify"):
                result = ask(scene, cfg, self.stages, result)
        return result

    def _carry(self, state: LoopState, snap: LoopSnapshot) -> None:
        """Carry seen candidates always; notes and hints only with feedback (No Feedback ablation)."""
        for c in snap.candidates:
            state.seen_candidates.setdefault(c.key, c)
        state.explored_frames = sorted(set(state.explored_frames) | set(snap.routed_frames))
        state.best_history.append(snap.selection.selected if snap.selection else None)
        state.previous_plan = snap.plan
        state.previous_detections = dict(snap.detection_counts)
        if self.config.feedback:
            assert snap.decision is not None  # _run_loop always judges
            state.hints = snap.decision.hints
            state.judge_notes.append(f"loop {snap.loop_index}: {snap.decision.action}: {snap.decision.reason}")
        else:
            state.hints = None
            state.judge_notes = []

    def _result(
        self,
        request: FinderRequest,
        trace: list[LoopSnapshot],
        state: LoopState,
        *,
        t_start: float,
        error: FinderError | None = None,
    ) -> FinderResult:
        timings: dict[str, float] = {}
        for s in trace:
            for k, v in s.timings.items():
                timings[k] = timings.get(k, 0.0) + v
        timings["total"] = time.perf_counter() - t_start
        warnings = [w for s in trace for w in s.warnings]
        done: dict[str, Any] = {"loops_used": len(trace), "trace": trace, "timings": timings, "warnings": warnings}
        if isinstance(error, NoObjectNamed):  # nothing to look for: said before any detection
            return FinderResult(status="not_found", query=request.query, reason=error.message, fix=error.fix, **done)
        if error is not None:
            kind = "input" if isinstance(error, RequestError) else "stage"
            return FinderResult(
                status="error",
                query=request.query,
                reason=error.message,
                fix=error.fix,
                loops_used=len(trace),
                trace=trace,
                timings=timings,
                errors=[str(error)],
                error_kind=kind,
                warnings=warnings,
            )
        last = trace[-1]
        d = last.decision
        assert d is not None  # _run_loop always judges
        if d.action != "accept":
            return FinderResult(status="not_found", query=request.query, reason=d.reason, **done)
        cand = next((c for c in last.candidates if c.key == d.selected), None) or (
            state.seen_candidates.get(d.selected) if d.selected is not None else None
        )
        card = next((c for c in last.context.cards if c.candidate_key == d.selected), None) if last.context else None
        if cand is None:
            return FinderResult(
                status="error",
                query=request.query,
                loops_used=len(trace),
                trace=trace,
                timings=timings,
                reason=f"judge accepted unknown candidate {d.selected!r}",
                error_kind="stage",
                warnings=warnings,
                errors=[f"judge accepted unknown candidate {d.selected!r}"],
            )
        views = (
            last.selection_plan.view_allocation.get(cand.key) if last.selection_plan else None
        ) or cand.representative_views
        return FinderResult(
            status="found",
            query=request.query,
            reason=d.reason,
            centroid=cand.centroid,
            bbox_min=cand.bbox_min,
            bbox_max=cand.bbox_max,
            label=cand.label,
            candidate_key=cand.key,
            confidence=d.confidence,
            loops_used=len(trace),
            views=list(views),
            evidence=card,
            trace=trace,
            timings=timings,
            warnings=warnings,
        )
