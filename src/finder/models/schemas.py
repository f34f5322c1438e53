"""JSON Schema helpers for constrained model output.

Stages ask models for small *response* models (defined beside each stage) rather than
the full state objects: the response holds only what the model decides, the stage
adds what code knows (roles, explored regions, hard constraints). Strings carry a
``maxLength`` that a grammar-constrained decoder honours; on validation, over-long
strings are clipped rather than rejected, so a verbose big model is not punished.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, GetCoreSchemaHandler, ValidationError
from pydantic_core import CoreSchema


def _clip(n: int) -> Callable[[Any], Any]:
    def f(v: Any) -> Any:
        return v[:n] if isinstance(v, str) else v

    return f


@dataclass(frozen=True)
class Clip:
    """``Annotated[str, Clip(n)]``: a string of at most ``n`` characters (longer answers are
    clipped, not rejected), and of at least ``min_length``; the schema carries both bounds."""

    max_length: int
    min_length: int = 0

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> CoreSchema:
        if source is not str:
            raise TypeError(f"Clip applies to str, not {source!r}")
        return handler(
            Annotated[
                str,
                BeforeValidator(_clip(self.max_length)),
                Field(max_length=self.max_length, min_length=self.min_length),
            ]
        )


def _clamp01(v: Any) -> Any:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return min(1.0, max(0.0, float(v)))
    return v


# A value in [0, 1] (a usefulness, a weight, a confidence). Grammar-constrained decoders
# (llama.cpp) cannot enforce number ranges, and small models write "2" for "high": such
# answers are clamped, like over-long strings are clipped, rather than rejected.
Unit01 = Annotated[float, BeforeValidator(_clamp01), Field(ge=0.0, le=1.0)]


class ResponseModel(BaseModel):
    """Base of the model-facing response schemas: unknown fields are errors."""

    model_config = ConfigDict(extra="forbid")


# Keywords OpenAI's strict structured outputs reject; validation still enforces them.
_STRICT_DROP = {"default", "minLength", "maxLength", "title", "examples"}


def _walk(schema: dict, drop: set[str], strict: bool) -> dict:
    s = copy.deepcopy(schema)

    def walk(node: Any) -> None:
        """``node`` is a schema; the keys of a ``properties``/``$defs`` mapping are names, not keywords."""
        if isinstance(node, list):
            for v in node:
                walk(v)
            return
        if not isinstance(node, dict):
            return
        for k in list(node):
            if k in drop:
                node.pop(k)
        if strict and node.get("type") == "object" and "properties" in node:
            node["additionalProperties"] = False
            node["required"] = list(node["properties"])
        for k, v in node.items():
            if k in ("properties", "$defs", "definitions") and isinstance(v, dict):
                for sub in v.values():
                    walk(sub)
            elif isinstance(v, (dict, list)):
                walk(v)

    walk(s)
    return s


# Grammar converters (llama.cpp's JSON-Schema-to-GBNF, in llama-cpp-python's server and in
# process) turn ``maxLength: n`` / ``maxItems: n`` into n nested optional groups, and llama.cpp's
# grammar parser refuses nesting deeper than 256 (its server then exits; in process it crashed).
# Schemas sent to a model keep every bound at or under this; validation still clips to the real one.
GRAMMAR_MAX_REPEAT = 100


def grammar_safe(schema: dict, max_repeat: int = GRAMMAR_MAX_REPEAT) -> dict:
    """A copy of ``schema`` whose ``maxLength``/``maxItems``/``minLength``/``minItems`` are at most
    ``max_repeat`` (and the minimums never above the maximums)."""
    s = copy.deepcopy(schema)

    def walk(node: Any) -> None:
        if isinstance(node, list):
            for v in node:
                walk(v)
            return
        if not isinstance(node, dict):
            return
        for lo, hi in (("minLength", "maxLength"), ("minItems", "maxItems")):
            if isinstance(node.get(hi), int) and node[hi] > max_repeat:
                node[hi] = max_repeat
            if isinstance(node.get(lo), int):
                node[lo] = min(node[lo], node.get(hi, max_repeat), max_repeat)
        for k, v in node.items():
            if k in ("properties", "$defs", "definitions") and isinstance(v, dict):
                for sub in v.values():
                    walk(sub)
            elif isinstance(v, (dict, list)):
                walk(v)

    walk(s)
    return s


def strict_schema(schema: dict) -> dict:
    """A copy usable with ``json_schema`` + ``strict: true`` (OpenAI structured outputs).

    Every object gets ``additionalProperties: false`` and all its properties required;
    unsupported keywords are dropped. Fields that had defaults become required, so a
    strict model always writes them - their defaults are valid values, nothing is lost.
    """
    return _walk(schema, _STRICT_DROP, strict=True)


def compact_schema(schema: dict) -> dict:
    """The schema without ``title`` keywords (pydantic adds one per field): a shorter prompt."""
    return _walk(schema, {"title"}, strict=False)


def response_schema(model: type[BaseModel]) -> dict:
    """The schema sent with a request for ``model`` (compact; validation uses the model itself)."""
    return compact_schema(model.model_json_schema())


def validation_message(err: ValidationError, limit: int = 1500) -> str:
    """A compact list of what failed, for the repair turn and the trace."""
    lines = []
    for e in err.errors():
        loc = ".".join(str(x) for x in e.get("loc", ())) or "(root)"
        lines.append(f"- {loc}: {e.get('msg', '')}")
    text = "\n".join(lines)
    return text if len(text) <= limit else text[:limit] + "\n- ..."
