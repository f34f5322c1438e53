"""The chat-model backend interface every LLM/VLM stage talks to (registry kind "model").

A backend turns chat messages (text and RGB images) plus a JSON Schema into one
JSON object and a ``Usage`` record::

    data, usage = backend.complete_json(messages, schema, "SearchPlanResponse")

Messages are OpenAI-style dicts, ``{"role": "system"|"user"|"assistant", "content": ...}``,
where ``content`` is a string or a list of parts: strings (text) and ``ImageInput``
(or bare ``(H, W, 3)`` uint8 arrays). The backend encodes images itself - downscaled to
its ``max_image_side``, as JPEG or PNG data URLs - because the size a model accepts is a
property of the model, not of the stage.

Template method: ``complete_json`` handles the response cache (validated answers only) and
timing (its wall time, cache hits included, is the calling stage's ``<stage>.model`` part in
``finder.timing``); a backend implements ``_complete`` (one uncached request, returning the
raw text). Every failure is a ``ModelError`` whose ``reason`` is one word a trace can count
(timeout, unavailable, rate_limited, refused, bad_request, too_large, invalid_output,
server_error, bad_response, config).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
import warnings
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np

from finder.errors import StageError
from finder.models.cache import ResponseCache, cache_key
from finder.models.schemas import grammar_safe
from finder.timing import part

ModelErrorReason = Literal[
    "timeout",
    "unavailable",
    "rate_limited",
    "refused",
    "bad_request",
    "too_large",
    "invalid_output",
    "server_error",
    "bad_response",
    "config",
]


class ModelError(StageError):
    """A model call failed; ``reason`` is a short category, ``message`` the detail."""

    def __init__(self, reason: ModelErrorReason, message: str, fix: str | None = None, raw: str | None = None):
        self.reason = reason
        self.detail = message  # without the reason prefix
        self.raw = raw  # the model's raw answer, when there was one (for a repair turn)
        self.usage: Usage | None = None  # set when tokens were spent before the failure
        super().__init__(f"{reason}: {message}", fix)


@dataclass
class Usage:
    """Cost of one ``complete_json`` call (cache hits cost no tokens and no money)."""

    backend: str = ""
    model: str = ""
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cached: bool = False
    cost_usd: float = 0.0
    attempts: int = 1  # HTTP attempts including retries (0 for a cache hit)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class ImageInput:
    """An RGB image attached to a message; ``label`` is what a text-only model sees instead."""

    rgb: np.ndarray
    label: str = ""
    _encoded: dict = field(default_factory=dict, repr=False, compare=False)


@dataclass
class Completion:
    """What ``_complete`` returns: the raw answer text and its token counts."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    attempts: int = 1
    finish_reason: str | None = None


def parse_json_object(text: str) -> dict:
    """The JSON object in a model answer: plain, fenced in ```json, or embedded in prose."""
    s = text.strip()
    fence = re.search(r"```(?:json)?\s*(.*?)```", s, re.S)
    if fence:
        s = fence.group(1).strip()
    try:
        obj = json.loads(s)
    except json.JSONDecodeError:
        start, end = s.find("{"), s.rfind("}")
        if start < 0 or end <= start:
            raise ModelError("invalid_output", f"answer is not JSON: {text[:200]!r}", raw=text) from None
        try:
            obj = json.loads(s[start : end + 1])
        except json.JSONDecodeError as e:
            raise ModelError("invalid_output", f"answer is not valid JSON ({e}): {text[:200]!r}", raw=text) from None
    if not isinstance(obj, dict):
        raise ModelError("invalid_output", f"answer is JSON but not an object: {text[:200]!r}", raw=text)
    return obj


class ChatModel(ABC):
    """Backend interface. Options common to all backends are keyword arguments here.

    ``cache_dir``: folder of the on-disk response cache (None: no cache; "auto": $FINDER_CACHE/llm,
    else ~/.cache/finder/llm).
    ``temperature``/``max_tokens``/``seed``: sampling; they are part of the cache key.
    ``vision``: False replaces images by their text labels (text-only models).
    ``max_image_side``/``image_format``/``jpeg_quality``/``max_image_bytes``: image encoding.
    ``price_prompt_per_mtok``/``price_completion_per_mtok``: USD per million tokens, for cost.
    """

    backend_name = "model"

    def __init__(
        self,
        *,
        model: str = "",
        cache_dir: str | None = None,
        temperature: float = 0.0,
        max_tokens: int = 1024,
        seed: int | None = 0,
        vision: bool = True,
        max_image_side: int = 1024,
        image_format: str = "jpeg",
        jpeg_quality: int = 85,
        max_image_bytes: int = 4 * 2**20,
        price_prompt_per_mtok: float = 0.0,
        price_completion_per_mtok: float = 0.0,
    ):
        self.model = model
        if cache_dir == "auto":  # beside the suites: $FINDER_CACHE/llm, else ~/.cache/finder/llm
            cache_dir = os.path.join(os.environ.get("FINDER_CACHE", "~/.cache/finder"), "llm")
        self.cache = ResponseCache(cache_dir) if cache_dir else None
        self.temperature = float(temperature)
        self.max_tokens = int(max_tokens)
        self.seed = seed
        self.vision = bool(vision)
        self.max_image_side = int(max_image_side)
        self.image_format = image_format
        self.jpeg_quality = int(jpeg_quality)
        self.max_image_bytes = int(max_image_bytes)
        self.price_in = float(price_prompt_per_mtok)
        self.price_out = float(price_completion_per_mtok)

    # ------------------------------------------------------------ images
    def encode(self, image: ImageInput) -> tuple[str, str]:
        """(data URL, sha256) of an image at this backend's size and format (memoised on the part)."""
        from finder.models.images import encode_data_url

        k = (self.max_image_side, self.image_format, self.jpeg_quality)
        if k not in image._encoded:
            url = encode_data_url(image.rgb, self.max_image_side, self.image_format, self.jpeg_quality)
            if len(url) > self.max_image_bytes * 4 // 3 + 64:
                # one more try at half the side before giving up on this image
                url = encode_data_url(image.rgb, max(64, self.max_image_side // 2), "jpeg", 70)
                if len(url) > self.max_image_bytes * 4 // 3 + 64:
                    raise ModelError(
                        "too_large",
                        f"image of {image.rgb.shape} exceeds {self.max_image_bytes} bytes after downscaling",
                        "lower max_image_side or max_image_bytes",
                    )
            image._encoded[k] = (url, hashlib.sha256(url.encode()).hexdigest())
        return image._encoded[k]

    def wire_messages(self, messages: list[dict]) -> list[dict]:
        """OpenAI wire format: images become ``image_url`` data-URL parts (or text labels)."""
        out = []
        for m in messages:
            content = m["content"]
            if isinstance(content, str):
                out.append({"role": m["role"], "content": content})
                continue
            parts: list[dict] = []
            for p in content:
                if isinstance(p, str):
                    parts.append({"type": "text", "text": p})
                    continue
                img = p if isinstance(p, ImageInput) else ImageInput(np.asarray(p))
                if self.vision:
                    url, _ = self.encode(img)
                    parts.append({"type": "image_url", "image_url": {"url": url}})
                else:
                    parts.append({"type": "text", "text": f"[{img.label or 'image'}: not shown, text-only model]"})
            if not self.vision or m["role"] != "user":
                # text-only servers (and assistant turns) want a plain string
                out.append({"role": m["role"], "content": "\n".join(p["text"] for p in parts)})
            else:
                out.append({"role": m["role"], "content": parts})
        return out

    def _key_messages(self, messages: list[dict]) -> list[dict]:
        """Messages for the cache key: images by content hash, never by their bytes."""
        out = []
        for m in messages:
            c = m["content"]
            if isinstance(c, list):
                c = [
                    p
                    if isinstance(p, str)
                    else {
                        "image": self.encode(p if isinstance(p, ImageInput) else ImageInput(np.asarray(p)))[1]
                        if self.vision
                        else (p.label if isinstance(p, ImageInput) else "image")
                    }
                    for p in c
                ]
            out.append({"role": m["role"], "content": c})
        return out

    def sampling(self) -> dict[str, Any]:
        return {"temperature": self.temperature, "max_tokens": self.max_tokens, "seed": self.seed}

    # ------------------------------------------------------------ the call
    def complete_json(
        self, messages: list[dict], schema: dict, name: str, validate: Callable[[dict], Any] | None = None
    ) -> tuple[Any, Usage]:
        """One JSON object answering ``messages`` under ``schema`` (or what ``validate`` makes of it), and its cost.

        ``validate(data)`` is the caller's check: it returns the value to hand back or raises
        ``ModelError("invalid_output", ..., raw=...)``. Only answers it accepts are cached, so a
        fixed server is asked again instead of an invalid answer being replayed.
        Raises ``ModelError`` (reason ``invalid_output`` carries the raw text for a repair).
        The schema sent is ``grammar_safe``: bounds that grammar converters cannot nest are lowered
        (the caller validates the answer against its own, full model).
        """
        with part("model"):  # <stage>.model in the loop's timings (finder.timing)
            schema = grammar_safe(schema)
            key = None
            if self.cache is not None:
                key = cache_key(
                    {
                        "backend": self.backend_name,
                        "endpoint": self.endpoint(),
                        "model": self.model,
                        "messages": self._key_messages(messages),
                        "schema": schema,
                        "name": name,
                        "sampling": self.sampling(),
                        "vision": self.vision,
                    }
                )
                hit = self.cache.get(key)
                if hit is not None:
                    usage = Usage(self.backend_name, self.model, cached=True, attempts=0)
                    return self._accept(hit["text"], hit.get("finish_reason"), usage, validate), usage
            self.prepare()  # client creation / model loading is not the call's latency
            t0 = time.perf_counter()
            comp = self._complete(messages, schema, name)
            usage = Usage(
                self.backend_name,
                self.model,
                comp.prompt_tokens,
                comp.completion_tokens,
                time.perf_counter() - t0,
                False,
                (comp.prompt_tokens * self.price_in + comp.completion_tokens * self.price_out) / 1e6,
                comp.attempts,
            )
            out = self._accept(comp.text, comp.finish_reason, usage, validate)
            if key is not None and self.cache is not None:
                try:
                    self.cache.put(
                        key,
                        {
                            "text": comp.text,
                            "finish_reason": comp.finish_reason,
                            "prompt_tokens": comp.prompt_tokens,
                            "completion_tokens": comp.completion_tokens,
                            "model": self.model,
                        },
                    )
                except OSError as e:  # a full or read-only disk loses the replay, not the answer
                    warnings.warn(f"response cache {self.cache.root} not written: {e}", RuntimeWarning, stacklevel=2)
            return out, usage

    def _accept(
        self, text: str, finish_reason: str | None, usage: Usage, validate: Callable[[dict], Any] | None
    ) -> Any:
        try:
            if finish_reason == "length":
                raise ModelError("invalid_output", f"answer cut at max_tokens={self.max_tokens}", raw=text)
            data = parse_json_object(text)
            return validate(data) if validate is not None else data
        except ModelError as e:
            e.usage = usage  # the tokens were spent even though the answer is unusable
            raise

    def endpoint(self) -> str:
        """Where answers come from (a server's base URL, a model file); part of the cache key."""
        return ""

    def prepare(self) -> None:
        """Make the backend ready (create a client, load weights); called before each timed call."""

    @abstractmethod
    def _complete(self, messages: list[dict], schema: dict, name: str) -> Completion:
        """One uncached request; raise ``ModelError`` on failure."""

    def describe(self) -> str:
        return f"{self.backend_name}:{self.model}"
