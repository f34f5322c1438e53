"""The public API: ``Finder(config).find(scene, request) -> FinderResult``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from finder.config import FinderConfig, preset
from finder.limits import check_query
from finder.loop import FinderLoop, Stages
from finder.scene import Scene, load_scene
from finder.state import FinderRequest, FinderResult, LoopSnapshot, SeenUntil


class Finder:
    """Finds the object a request means in a posed RGB-D scene.

    ``config`` is a FinderConfig, a preset name ("adaptive", "single-shot", ...), or None
    for the defaults. ``stages`` may pass ready stage objects by kind (e.g. ``detector=MyDet()``),
    which take precedence over the config's registry names.
    """

    def __init__(self, config: FinderConfig | str | None = None, **stages: Any):
        if config is None:
            config = FinderConfig()
        elif isinstance(config, str):
            config = preset(config)
        self.config = config
        self.stages = Stages.from_config(config, **stages)
        self.loop = FinderLoop(config, self.stages)

    def find(
        self,
        scene: Scene | str | Path,
        request: FinderRequest | str,
        *,
        on_loop: Callable[[LoopSnapshot], None] | None = None,
        **request_fields: Any,
    ) -> FinderResult:
        """Run one grounding episode. ``request`` may be a query string plus FinderRequest fields.
        ``on_loop`` is called with each loop's LoopSnapshot after the loop (progress; raising stops).
        A query over the limits of ``finder.limits.check_query`` raises ConfigError before any
        work (as a scene that cannot load raises SceneError); a request that does not fit the
        scene (an unknown room) is an error result with ``error_kind`` "input"."""
        if isinstance(request, str):
            request = FinderRequest(query=request, **request_fields)
        elif request_fields:
            request = request.model_copy(update=request_fields)
        check_query(request.query)
        if not isinstance(scene, Scene):
            scene = load_scene(scene)
        scene = scene.snapshot()  # a live scene: the frames arrived so far, fixed for the episode
        if len(scene) == 0 and scene.origin.live:  # nothing arrived yet: nothing to search
            return FinderResult(
                status="not_found",
                query=request.query,
                reason=f"live scene {scene.name!r} has no frames yet",
                fix="append frames (Scene.append_frame, or POST /v1/scenes/{name}/frames), then ask again",
            )
        return with_seen_until(with_seen_times(self.loop.run(scene, request, on_loop=on_loop)), scene)

    def answer(self, scene: Scene | str | Path, result: FinderResult, reply: str | int) -> FinderResult:
        """A "needs_clarification" ``result`` ended at the option ``reply`` picks: its number or
        words read against the options only (``finder.clarify.answer``; AnswerError, bad input,
        when it picks none or several)."""
        from finder.clarify import answer

        if not isinstance(scene, Scene):
            scene = load_scene(scene)
        return answer(scene, result, reply, self.config, self.stages)


def with_seen_until(result: FinderResult, scene: Scene) -> FinderResult:
    """``result`` with ``seen_until`` set when ``scene`` is (a snapshot of) a live scene."""
    seen = scene.seen_until()
    return result if seen is None else result.model_copy(update={"seen_until": SeenUntil(**seen)})


def with_seen_times(result: FinderResult) -> FinderResult:
    """``result`` with ``first_seen`` / ``last_seen`` filled from its accepted evidence card
    (the timestamps of the frames that detected the answer) where the loop left them unset."""
    ev = result.evidence
    if ev is None or (result.first_seen is not None and result.last_seen is not None):
        return result
    return result.model_copy(
        update={
            "first_seen": result.first_seen if result.first_seen is not None else ev.first_seen,
            "last_seen": result.last_seen if result.last_seen is not None else ev.last_seen,
        }
    )
