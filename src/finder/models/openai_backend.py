"""OpenAI-compatible chat backend (registry "model"/"openai") on the official ``openai`` client.

One backend serves every OpenAI-compatible server: OpenAI itself, vLLM, SGLang, Ollama's
``/v1``, llama.cpp's servers, LM Studio, and cloud gateways. Nothing leaves the machine
unless the user named the server: a ``base_url`` (directly or through ``base_url_env``)
or ``provider="openai"`` for api.openai.com; otherwise building the backend is a
``ConfigError``. Servers differ in how they take a JSON Schema, so ``response_format``
is negotiated:

- ``json_schema``: ``{"type": "json_schema", "json_schema": {name, schema, strict}}``
  (OpenAI, vLLM, SGLang, Ollama >= 0.5); with ``strict`` the schema is made strict-valid;
- ``json_object_schema``: ``{"type": "json_object", "schema": ...}`` (llama-cpp-python's
  server turns it into a grammar);
- ``json_object``: plain JSON mode, the schema goes into the system message;
- ``none``: no ``response_format`` at all, schema in the prompt.

``"auto"`` (default) tries them in that order; a 400/422 answer moves to the next and the
first that works is remembered for the life of the backend. Rate limits (429), server
errors (5xx), timeouts and connection errors are retried with exponential backoff
(``Retry-After`` honoured); other errors fail at once. The client's own retries are off
so that every attempt is counted here. One answer - retries and negotiation included -
has one ``deadline``; a server that timed out, stayed unreachable or kept answering 5xx
is then skipped by every backend of the process for ``down_cooldown`` seconds.
"""

from __future__ import annotations

import json
import os
import random
import time
from typing import Any

from finder.errors import ConfigError
from finder.models.base import ChatModel, Completion, ModelError
from finder.models.schemas import strict_schema
from finder.registry import register

MODES = ("json_schema", "json_object_schema", "json_object", "none")
SCHEMA_IN_PROMPT = ("json_object", "none")
OPENAI_URL = "https://api.openai.com/v1"
DEFAULT_DEADLINE = 30.0
UNUSABLE = ("timeout", "unavailable", "server_error")  # failures that mean the server cannot answer now


def schema_instruction(schema: dict, name: str) -> str:
    return (
        f"\n\nAnswer with ONE JSON object named {name} that validates against this JSON Schema, and nothing "
        f"else:\n{json.dumps(schema, separators=(',', ':'))}"
    )


# Endpoints found unusable (base URL -> (time.monotonic() of the failure, what failed)), shared by
# every backend object in the process: the planner, selector and judge of one server fail fast together.
_DOWN: dict[str, tuple[float, str]] = {}


@register("model", "openai")
class OpenAIChatModel(ChatModel):
    """Options (beside ``ChatModel``'s): ``base_url``, ``base_url_env``/``model_env`` (environment
    variables that, when set, override ``base_url``/``model``), ``provider`` ("openai": use
    api.openai.com when no base_url is named), ``api_key_env`` (name of the environment variable
    holding the key; local servers get a dummy key when it is unset), ``deadline`` (s for one
    answer, retries and response-format negotiation included; default 30, or ``timeout`` when
    that is longer), ``timeout`` (s per attempt, cut to what is left of the deadline),
    ``max_retries``, ``backoff``/``backoff_max`` (s), ``down_cooldown`` (s: after an endpoint
    timed out, was unreachable or answered 5xx to the last retry, calls to it fail at once for
    this long; 0 disables),
    ``response_format`` (a mode above or "auto"), ``strict``, ``max_tokens_param``
    ("max_completion_tokens" for OpenAI reasoning models), ``extra_body`` (server-specific
    request fields, e.g. ``{"chat_template_kwargs": {"enable_thinking": false}}`` for Qwen3 on vLLM).
    """

    backend_name = "openai"

    def __init__(
        self,
        model: str = "gpt-4o-mini",
        base_url: str | None = None,
        api_key_env: str = "OPENAI_API_KEY",
        base_url_env: str | None = None,
        model_env: str | None = None,
        provider: str | None = None,
        timeout: float = 30.0,
        deadline: float | None = None,
        max_retries: int = 3,
        backoff: float = 1.0,
        backoff_max: float = 30.0,
        jitter: float = 0.1,
        response_format: str = "auto",
        strict: bool = True,
        max_tokens_param: str = "max_tokens",
        extra_body: dict | None = None,
        down_cooldown: float = 30.0,
        **common: Any,
    ):
        # presets can name environment variables instead of machine-specific addresses
        if model_env and os.environ.get(model_env):
            model = os.environ[model_env]
        if base_url_env and os.environ.get(base_url_env):
            base_url = os.environ[base_url_env]
        super().__init__(model=model, **common)
        if response_format != "auto" and response_format not in MODES:
            raise ConfigError(
                f"response_format {response_format!r} is not one of auto, {', '.join(MODES)}",
                "pass response_format='auto' to let Finder probe what the server supports",
            )
        if provider not in (None, "openai"):
            raise ConfigError(f"provider {provider!r} is unknown", "pass provider='openai' or a base_url")
        if base_url is None and provider is None:
            unset = f"{base_url_env} is not set and " if base_url_env else ""
            raise ConfigError(
                f"no model server named ({unset}no base_url given); nothing is sent anywhere "
                "unless you name the server",
                f"set {base_url_env or 'base_url'} to your server, e.g. http://127.0.0.1:8000/v1, "
                "or pass provider='openai' in model_options to use api.openai.com",
            )
        self.base_url = base_url or OPENAI_URL
        self.api_key_env = api_key_env
        self.timeout = float(timeout)
        self.deadline = float(deadline) if deadline is not None else max(DEFAULT_DEADLINE, self.timeout)
        self.max_retries = int(max_retries)
        self.backoff, self.backoff_max, self.jitter = float(backoff), float(backoff_max), float(jitter)
        self.modes = list(MODES) if response_format == "auto" else [response_format]
        self.strict = bool(strict)
        self.max_tokens_param = max_tokens_param
        self.extra_body = dict(extra_body or {})
        self._client = None
        self._sleep = time.sleep  # tests replace it to keep backoff instant
        self.down_cooldown = float(down_cooldown)

    def endpoint(self) -> str:
        return self.base_url

    # ------------------------------------------------------------ client
    def _api_key(self) -> str:
        key = os.environ.get(self.api_key_env, "") if self.api_key_env else ""
        if key:
            return key
        if "api.openai.com" in self.base_url:
            raise ModelError(
                "config",
                f"environment variable {self.api_key_env} is not set",
                f"export {self.api_key_env}=... or point base_url at a local server",
            )
        return "not-needed"  # vLLM / llama.cpp / Ollama accept any key unless started with one

    def client(self):
        if self._client is None:
            try:
                import openai
            except ImportError as e:
                raise ModelError(
                    "config", f"the openai package is not installed ({e})", 'pip install "finder-grounding[llm]"'
                ) from e
            self._client = openai.OpenAI(
                base_url=self.base_url, api_key=self._api_key(), timeout=self.timeout, max_retries=0
            )
        return self._client

    def prepare(self) -> None:
        self.client()

    # ------------------------------------------------------------ request
    def _request(self, messages: list[dict], schema: dict, name: str, mode: str) -> dict[str, Any]:
        wire = self.wire_messages(messages)
        if mode in SCHEMA_IN_PROMPT:
            instr = schema_instruction(schema, name)
            if wire and wire[0]["role"] == "system" and isinstance(wire[0]["content"], str):
                wire[0] = {"role": "system", "content": wire[0]["content"] + instr}
            else:
                wire.insert(0, {"role": "system", "content": instr.strip()})
        kw: dict[str, Any] = {
            "model": self.model,
            "messages": wire,
            "temperature": self.temperature,
            self.max_tokens_param: self.max_tokens,
        }
        if self.seed is not None:
            kw["seed"] = self.seed
        if mode == "json_schema":
            kw["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": name,
                    "schema": strict_schema(schema) if self.strict else schema,
                    "strict": self.strict,
                },
            }
        elif mode == "json_object_schema":
            kw["response_format"] = {"type": "json_object", "schema": schema}
        elif mode == "json_object":
            kw["response_format"] = {"type": "json_object"}
        if self.extra_body:
            kw["extra_body"] = self.extra_body
        return kw

    def _delay(self, attempt: int, retry_after: str | None) -> float:
        if retry_after:
            try:
                return min(self.backoff_max, max(0.0, float(retry_after)))
            except ValueError:
                pass
        d = min(self.backoff_max, self.backoff * 2**attempt)
        return d * (1 + random.uniform(-self.jitter, self.jitter))

    def _send(self, kw: dict[str, Any], end: float) -> tuple[bytes, int]:
        """One logical request with retries until ``end`` (``time.monotonic()``); returns (body, attempts)."""
        import openai

        client = self.client()
        where = self.base_url
        failed = _DOWN.get(where)
        if failed is not None and time.monotonic() - failed[0] < self.down_cooldown:
            # every stage of every loop would otherwise wait on an unusable server again
            age = time.monotonic() - failed[0]
            raise ModelError(
                "unavailable",
                f"skipping {where} for {self.down_cooldown - age:.0f} s more, it failed {age:.0f} s ago: {failed[1]}",
                "start or fix the server, or set down_cooldown=0",
            )
        for attempt in range(self.max_retries + 1):
            retry_after = None
            timeout = min(self.timeout, max(0.01, end - time.monotonic()))
            try:
                raw = client.chat.completions.with_raw_response.create(**kw, timeout=timeout)
                _DOWN.pop(where, None)
                return raw.content, attempt + 1
            except openai.APITimeoutError:
                err = ModelError(
                    "timeout",
                    f"{where} did not answer within {timeout:.1f} s",
                    "raise timeout or check the server load",
                )
            except openai.APIConnectionError as e:
                err = ModelError(
                    "unavailable", f"cannot reach {where}: {e.__cause__ or e}", "start the server or fix base_url"
                )
            except openai.RateLimitError as e:
                retry_after = e.response.headers.get("retry-after")
                err = ModelError("rate_limited", f"{where} rate-limited the request (429)", "lower concurrency")
            except openai.APIStatusError as e:
                code = e.status_code
                detail = _detail(e)
                if code != 429 and any(w in detail.lower() for w in ("response_format", "json_schema", "grammar")):
                    # a server that does not take this response_format or cannot build its grammar
                    # (llama-cpp-python answers 500 for it, others 400/422): not worth retrying, the
                    # caller tries the next mode
                    raise ModelError(
                        "bad_request", f"{where} rejected the response_format ({code}): {detail}"
                    ) from None
                if code >= 500:
                    err = ModelError("server_error", f"{where} answered {code}: {detail}")
                elif code == 413:
                    raise ModelError(
                        "too_large",
                        f"{where} rejected the request as too large (413): {detail}",
                        "lower max_image_side or the number of views",
                    ) from None
                elif code in (401, 403):
                    raise ModelError(
                        "config", f"{where} refused the credentials ({code}): {detail}", f"check {self.api_key_env}"
                    ) from None
                elif code == 404:
                    raise ModelError(
                        "config",
                        f"{where} has no model {self.model!r} or endpoint (404): {detail}",
                        "check base_url (usually ends in /v1) and the model name",
                    ) from None
                else:
                    raise ModelError("bad_request", f"{where} answered {code}: {detail}") from None
            delay = self._delay(attempt, retry_after) if attempt < self.max_retries else 0.0
            if time.monotonic() + delay >= end:  # no time left for (another) attempt
                raise self._failed(
                    ModelError(
                        "timeout",
                        f"{where} gave no answer within the {self.deadline:g} s "
                        f"deadline ({attempt + 1} attempt(s); last: {err.message})",
                        "raise deadline or check the server",
                    )
                )
            if attempt == self.max_retries:
                raise self._failed(err)
            self._sleep(delay)
        raise AssertionError("unreachable")

    def _failed(self, err: ModelError) -> ModelError:
        """``err``, after marking the endpoint down when the failure means it cannot answer now."""
        if err.reason in UNUSABLE:
            _DOWN[self.base_url] = (time.monotonic(), err.message)
        return err

    def _complete(self, messages: list[dict], schema: dict, name: str) -> Completion:
        end = time.monotonic() + self.deadline
        attempts = 0
        last: ModelError | None = None
        for i, mode in enumerate(list(self.modes)):
            kw = self._request(messages, schema, name, mode)
            try:
                body, n = self._send(kw, end)
            except ModelError as e:
                attempts += 1
                if e.reason == "bad_request" and i < len(self.modes) - 1:
                    last = e  # this server does not take this response_format: try the next one
                    continue
                raise
            attempts += n
            if i:  # remember the mode that worked
                self.modes = self.modes[i:]
            return _completion(body, attempts, self.base_url)
        raise last or ModelError("bad_request", "no response_format accepted")


def _detail(e: Any) -> str:
    try:
        body = e.response.json()
        msg = body.get("error", body) if isinstance(body, dict) else body
        if isinstance(msg, dict):
            msg = msg.get("message", msg)
        return str(msg)[:300]
    except Exception:  # the body is not JSON: show its start
        try:
            return e.response.text[:300]
        except Exception:
            return str(e)[:300]


def _completion(body: bytes, attempts: int, where: str) -> Completion:
    """Read the answer; a refusal or a body that is not a chat completion is a ModelError, not a crash."""
    try:
        resp = json.loads(body)
        choice = resp["choices"][0]
        msg = choice["message"]
        text, finish, refusal = msg.get("content"), choice.get("finish_reason"), msg.get("refusal")
        usage = resp.get("usage") or {}
        prompt_tokens = int(usage.get("prompt_tokens") or 0)
        completion_tokens = int(usage.get("completion_tokens") or 0)
    except (ValueError, LookupError, TypeError, AttributeError):
        start = body[:100].decode("utf-8", "replace")
        raise ModelError(
            "bad_response",
            f"{where} answered 200 but not with a chat completion; it sent "
            f"{start!r}{' ...' if len(body) > 100 else ''}",
            "check that base_url is the server's OpenAI-compatible address (usually ending in /v1)",
        ) from None
    if refusal or finish == "content_filter":
        raise ModelError("refused", f"the model refused: {refusal or finish}")
    if not isinstance(text, str):
        raise ModelError("bad_response", f"{where} returned a completion without text content")
    return Completion(
        text=text,
        prompt_tokens=prompt_tokens,
        completion_tokens=completion_tokens,
        attempts=attempts,
        finish_reason=finish,
    )
