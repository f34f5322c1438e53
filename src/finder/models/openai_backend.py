"""OpenAI-compatible chat backend (registry "model"/"openai") on the official ``openai`` client.

One backend serves every OpenAI-compatible server: OpenAI itself, vLLM, SGLang, Ollama's
``/v1``, llama.cpp's servers, LM Studio, and cloud gateways. Servers differ in how they
take a JSON Schema, so ``response_format`` is negotiated:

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
so that every attempt is counted here.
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


def schema_instruction(schema: dict, name: str) -> str:
    return (f"\n\nAnswer with ONE JSON object named {name} that validates against this JSON Schema, and nothing "
            f"else:\n{json.dumps(schema, separators=(',', ':'))}")


# Endpoints found unreachable (base URL -> time.monotonic() of the failure), shared by every
# backend object in the process: the planner, selector and judge of one server fail fast together.
_DOWN: dict[str, float] = {}


@register("model", "openai")
class OpenAIChatModel(ChatModel):
    """Options (beside ``ChatModel``'s): ``base_url`` (None: api.openai.com), ``base_url_env``/``model_env``
    (environment variables that, when set, override ``base_url``/``model``), ``api_key_env``
    (name of the environment variable holding the key; local servers get a dummy key when
    it is unset), ``timeout`` (s per attempt), ``max_retries``, ``backoff``/``backoff_max`` (s),
    ``down_cooldown`` (s: after an endpoint is found unreachable, calls to it fail at once for
    this long instead of retrying; 0 disables),
    ``response_format`` (a mode above or "auto"), ``strict``, ``max_tokens_param``
    ("max_completion_tokens" for OpenAI reasoning models), ``extra_body`` (server-specific
    request fields, e.g. ``{"chat_template_kwargs": {"enable_thinking": false}}`` for Qwen3 on vLLM).
    """

    backend_name = "openai"

    def __init__(self, model: str = "gpt-4o-mini", base_url: str | None = None, api_key_env: str = "OPENAI_API_KEY",
                 base_url_env: str | None = None, model_env: str | None = None,
                 timeout: float = 60.0, max_retries: int = 3, backoff: float = 1.0, backoff_max: float = 30.0,
                 jitter: float = 0.1, response_format: str = "auto", strict: bool = True,
                 max_tokens_param: str = "max_tokens", extra_body: dict | None = None,
                 down_cooldown: float = 30.0, **common: Any):
        # presets can name environment variables instead of machine-specific addresses
        if model_env and os.environ.get(model_env):
            model = os.environ[model_env]
        if base_url_env and os.environ.get(base_url_env):
            base_url = os.environ[base_url_env]
        super().__init__(model=model, **common)
        if response_format != "auto" and response_format not in MODES:
            raise ConfigError(f"response_format {response_format!r} is not one of auto, {', '.join(MODES)}")
        self.base_url = base_url
        self.api_key_env = api_key_env
        self.timeout = float(timeout)
        self.max_retries = int(max_retries)
        self.backoff, self.backoff_max, self.jitter = float(backoff), float(backoff_max), float(jitter)
        self.modes = list(MODES) if response_format == "auto" else [response_format]
        self.strict = bool(strict)
        self.max_tokens_param = max_tokens_param
        self.extra_body = dict(extra_body or {})
        self._client = None
        self._sleep = time.sleep  # tests replace it to keep backoff instant
        self.down_cooldown = float(down_cooldown)

    # ------------------------------------------------------------ client
    def _api_key(self) -> str:
        key = os.environ.get(self.api_key_env, "") if self.api_key_env else ""
        if key:
            return key
        if self.base_url is None or "api.openai.com" in self.base_url:
            raise ModelError("config", f"environment variable {self.api_key_env} is not set",
                             f"export {self.api_key_env}=... or point base_url at a local server")
        return "not-needed"  # vLLM / llama.cpp / Ollama accept any key unless started with one

    def client(self):
        if self._client is None:
            try:
                import openai
            except ImportError as e:
                raise ModelError("config", f"the openai package is not installed ({e})",
                                 'pip install "finder-grounding[llm]"') from e
            self._client = openai.OpenAI(base_url=self.base_url, api_key=self._api_key(), timeout=self.timeout,
                                         max_retries=0)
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
        kw: dict[str, Any] = {"model": self.model, "messages": wire, "temperature": self.temperature,
                              self.max_tokens_param: self.max_tokens}
        if self.seed is not None:
            kw["seed"] = self.seed
        if mode == "json_schema":
            kw["response_format"] = {"type": "json_schema", "json_schema": {
                "name": name, "schema": strict_schema(schema) if self.strict else schema, "strict": self.strict}}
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
        d = min(self.backoff_max, self.backoff * 2 ** attempt)
        return d * (1 + random.uniform(-self.jitter, self.jitter))

    def _send(self, kw: dict[str, Any]) -> tuple[Any, int]:
        """One logical request with retries; returns (response, attempts)."""
        import openai

        client = self.client()
        where = self.base_url or "api.openai.com"
        down_at = _DOWN.get(where)
        if down_at is not None and time.monotonic() - down_at < self.down_cooldown:
            # every stage of every loop would otherwise retry a dead server with backoff
            raise ModelError("unavailable", f"{where} was unreachable {time.monotonic() - down_at:.0f} s ago; "
                             f"not retrying for {self.down_cooldown:g} s", "start the server or fix base_url")
        for attempt in range(self.max_retries + 1):
            retry_after = None
            try:
                out = client.chat.completions.create(**kw), attempt + 1
                _DOWN.pop(where, None)
                return out
            except openai.APITimeoutError:
                err = ModelError("timeout", f"{where} did not answer within {self.timeout:g} s",
                                 "raise timeout or check the server load")
            except openai.APIConnectionError as e:
                err = ModelError("unavailable", f"cannot reach {where}: {e.__cause__ or e}",
                                 "start the server or fix base_url")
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
                    raise ModelError("bad_request",
                                     f"{where} rejected the response_format ({code}): {detail}") from None
                if code >= 500:
                    err = ModelError("server_error", f"{where} answered {code}: {detail}")
                elif code == 413:
                    raise ModelError("too_large", f"{where} rejected the request as too large (413): {detail}",
                                     "lower max_image_side or the number of views") from None
                elif code in (401, 403):
                    raise ModelError("config", f"{where} refused the credentials ({code}): {detail}",
                                     f"check {self.api_key_env}") from None
                elif code == 404:
                    raise ModelError("config", f"{where} has no model {self.model!r} or endpoint (404): {detail}",
                                     "check base_url (usually ends in /v1) and the model name") from None
                else:
                    raise ModelError("bad_request", f"{where} answered {code}: {detail}") from None
            except openai.APIError as e:  # e.g. a 200 whose body is not a chat completion
                raise ModelError("bad_response", f"{where} sent an unreadable answer: {e}") from None
            if attempt == self.max_retries:
                if err.reason == "unavailable":
                    _DOWN[where] = time.monotonic()
                raise err
            self._sleep(self._delay(attempt, retry_after))
        raise AssertionError("unreachable")

    def _complete(self, messages: list[dict], schema: dict, name: str) -> Completion:
        attempts = 0
        last: ModelError | None = None
        for i, mode in enumerate(list(self.modes)):
            kw = self._request(messages, schema, name, mode)
            try:
                resp, n = self._send(kw)
            except ModelError as e:
                attempts += 1
                if e.reason == "bad_request" and i < len(self.modes) - 1:
                    last = e  # this server does not take this response_format: try the next one
                    continue
                raise
            attempts += n
            if i:  # remember the mode that worked
                self.modes = self.modes[i:]
            return _completion(resp, attempts, self.base_url or "api.openai.com")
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


def _completion(resp: Any, attempts: int, where: str) -> Completion:
    """Read the answer; a refusal or a malformed envelope is a ModelError, not a crash."""
    try:
        choice = resp.choices[0]
        msg = choice.message
        text, finish = msg.content, choice.finish_reason
        refusal = getattr(msg, "refusal", None)
        usage = getattr(resp, "usage", None)
    except (AttributeError, IndexError, TypeError, KeyError):
        raise ModelError("bad_response", f"{where} returned no chat completion: {str(resp)[:200]!r}") from None
    if refusal or finish == "content_filter":
        raise ModelError("refused", f"the model refused: {refusal or finish}")
    if not isinstance(text, str):
        raise ModelError("bad_response", f"{where} returned a completion without text content")
    return Completion(text=text, prompt_tokens=int(getattr(usage, "prompt_tokens", 0) or 0),
                      completion_tokens=int(getattr(usage, "completion_tokens", 0) or 0),
                      attempts=attempts, finish_reason=finish)
