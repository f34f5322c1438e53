"""What every model-backed stage shares: backend, validated calls with one repair, fallback, events.

The robustness contract (one place, so the four stages behave alike):

1. the model's answer is validated against the stage's pydantic response model and
   then against the stage's own semantic checks (``check``: keys that exist, images
   in the manifest, ...), inside the backend call: only answers that pass are cached;
2. an invalid or off-schema answer gets ONE repair turn: the answer and the
   validation errors go back to the model, which answers again;
3. if that fails too - or the call failed outright (deadline passed, server down, refusal,
   rate limit after retries, image too large, a body that is not a chat completion) - the
   stage runs its rule fallback for this loop and records one line in ``fallbacks``
   (``finder find`` prints each); a ``ConfigError`` (e.g. no server named) is raised instead;
4. without a fallback (``fallback=None``) the failure is a ``StageError`` naming the
   stage, the backend and the fix; the loop then ends the episode with status "error".

Hand-off to the loop: ``drain_events()`` returns (and clears) the fallback lines since
the last call; the loop copies them into ``LoopSnapshot.fallbacks`` after each loop.
``usage`` holds this stage's cumulative ``StageUsage``; ``finder.models.accounting.track``
collects the same figures per query. The wall time of the model calls (repair turns included)
is the loop stage's ``<stage>.model`` part (``plan.model``, ``select.model``, ...; ``finder.timing``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any, TypeVar, overload

from pydantic import BaseModel, ValidationError

from finder.config import StageOptions, configure
from finder.errors import ConfigError, FinderError, RequestError, StageError
from finder.models.accounting import StageUsage, record_event, record_usage
from finder.models.base import ChatModel, ModelError
from finder.models.prompts import REPAIR_MESSAGE
from finder.models.schemas import response_schema, validation_message
from finder.registry import create
from finder.timing import part

R = TypeVar("R", bound=BaseModel)
T = TypeVar("T")


class CheckError(ValueError):
    """A schema-valid answer that breaks a stage rule (unknown key, duplicate phrases ...)."""


class ModelStageOptions(StageOptions):
    """The options every model-backed stage shares, declared once: ``ModelStage.__init__`` reads
    exactly these. A stage's own ``Options`` subclasses this, sets its ``fallback`` default and
    adds its own options; its constructor reads those and hands the config on."""

    model: str = "openai"  # registry name of the backend (kind "model")
    model_options: dict[str, Any] | None = None  # the backend's keyword arguments
    backend: Any = None  # a ready ChatModel (e.g. to share one)
    fallback: str | None = None  # rule stage of the same kind run when the model fails
    fallback_options: dict[str, Any] | None = None
    repair: bool = True  # allow the one repair turn


class ModelStage:
    """Mixin of the model-backed stages. ``kind`` is the registry kind ("planner", ...).

    Its constructor reads the shared options of ``ModelStageOptions`` from the stage's config
    (or keyword arguments): ``model`` (registry name of the backend, kind "model"),
    ``model_options`` (its keyword arguments), ``backend`` (a ready ``ChatModel``, e.g. to share
    one), ``fallback`` (rule stage name of the same kind, or None), ``fallback_options``,
    ``repair`` (allow the one repair turn). A stage's constructor reads its own options from its
    ``Options`` (a subclass of ``ModelStageOptions``) and hands the config on::

        def __init__(self, config: LLMPlanner.Options | None = None, /, **options: Any):
            c = configure(LLMPlanner.Options, config, options)
            super().__init__(c)
            self.max_supports = int(c.max_supports)
    """

    kind = "stage"
    name = "model"

    def __init__(self, config: ModelStageOptions | None = None, /, **options: Any) -> None:
        c = configure(ModelStageOptions, config, options)
        backend: ChatModel | None = c.backend
        if backend is None:
            # built now so that a wrong backend name or option (or no server named) is a ConfigError
            # at start-up; backends open no connection and load no weights until their first call
            try:
                backend = create("model", c.model, **dict(c.model_options or {}))
            except ConfigError as e:
                raise ConfigError(f"{self.kind} {self.name!r}: {e.message}", e.fix) from None
        self.backend: ChatModel = backend
        self.fallback_name = c.fallback
        self.fallback_options = dict(c.fallback_options or {})
        self.repair = bool(c.repair)
        self._fallback: Any = None
        self.fallbacks: list[str] = []
        self.usage = StageUsage()
        self.last_error: str | None = None

    # ------------------------------------------------------------ hand-off
    def drain_events(self) -> list[str]:
        """Fallback lines recorded since the last drain (the loop puts them in LoopSnapshot.fallbacks)."""
        out, self.fallbacks = self.fallbacks, []
        return out

    def fallback_stage(self) -> Any:
        if self._fallback is None:
            if self.fallback_name is None:
                raise ConfigError(
                    f"{self.kind} {self.name!r} has no fallback stage",
                    f"set the {self.kind}'s fallback option to the registry name of a rule {self.kind}",
                )
            self._fallback = create(self.kind, self.fallback_name, **self.fallback_options)
        return self._fallback

    # ------------------------------------------------------------ calls
    @overload
    def ask(self, messages: list[dict], response: type[R], check: Callable[[R], T]) -> T: ...
    @overload
    def ask(self, messages: list[dict], response: type[R], check: None = None) -> R: ...
    def ask(self, messages: list[dict], response: type[R], check: Callable[[R], T] | None = None) -> T | R:
        """Validated answer of the backend (``check`` may convert it); one repair turn on invalid output.

        Validation runs inside the backend call, so only answers that pass it are cached."""
        schema = response_schema(response)
        name = response.__name__

        def accept(data: dict) -> T | R:
            try:
                obj = response.model_validate(data)
                return check(obj) if check is not None else obj
            except ValidationError as e:
                errors = validation_message(e)
            except CheckError as e:
                errors = f"- {e}"
            raise ModelError("invalid_output", errors, raw=json.dumps(data, ensure_ascii=False))

        turn = list(messages)
        for attempt in (0, 1):
            try:
                with part("model"):  # also for backends that replace complete_json (nesting is idempotent)
                    out, usage = self.backend.complete_json(turn, schema, name, accept)
                record_usage(self.kind, usage, self.usage)
                return out
            except ModelError as e:
                if e.usage is not None:
                    record_usage(self.kind, e.usage, self.usage)
                if e.reason != "invalid_output" or e.raw is None:
                    raise
                errors, raw = e.detail, e.raw
            if attempt == 1 or not self.repair:
                raise ModelError(
                    "invalid_output",
                    f"answer failed validation{' after one repair' if attempt else ''}: {errors.strip()[:400]}",
                )
            record_event(self.kind, "repairs", self.usage)
            turn = [
                *messages,
                {"role": "assistant", "content": raw[:4000]},
                {"role": "user", "content": REPAIR_MESSAGE.format(errors=errors[:1500])},
            ]
        raise AssertionError("unreachable")

    def run(self, loop_index: int, with_model: Callable[[], T], with_fallback: Callable[[Any], T]) -> T:
        """``with_model()``; on failure ``with_fallback(rule_stage)`` and one recorded fallback line."""
        try:
            return with_model()
        except (ConfigError, RequestError):
            raise  # a wrong setting or request is the user's to fix, not something to paper over each loop
        except Exception as e:  # noqa: BLE001 - a model stage must never crash the episode
            if isinstance(e, ModelError):
                why = e.message
            elif isinstance(e, FinderError):
                why = f"{type(e).__name__}: {e.message}"
            else:
                why = f"internal error {type(e).__name__}: {e}"
            self.last_error = why
            record_event(self.kind, "errors", self.usage)
            if self.fallback_name is None:
                raise StageError(
                    f"{self.kind} {self.name!r} ({self.backend.describe()}) failed in loop {loop_index}: {why}",
                    "fix the model server or set a rule fallback (fallback=...)",
                ) from e
            record_event(self.kind, "fallbacks", self.usage)
            self.fallbacks.append(f"{self.kind} {self.name} -> {self.fallback_name} (loop {loop_index}): {why}"[:500])
            return with_fallback(self.fallback_stage())


def system_user(system: str, payload_text: str, images: list | None = None) -> list[dict]:
    """The two-message layout every stage sends: the prompt, then the JSON payload (+ images)."""
    user: Any = payload_text if not images else [payload_text, *images]
    return [{"role": "system", "content": system}, {"role": "user", "content": user}]
