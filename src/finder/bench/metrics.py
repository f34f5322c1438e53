"""Object Retrieval metrics (paper Table 1 and Appendix C.1): the per-query outcome and its summaries.

- Success@r: the prediction is category-correct and its centroid lies within r metres of
  ANY valid same-category instance under the query's scope (ambiguous queries have several).
- LocErr: mean distance over the Success@1m cases only.
- Results are query-weighted: per scene and split, then pooled over all queries.

The measures themselves are defined once, in :mod:`finder.bench.measures`.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, SerializerFunctionWrapHandler, model_serializer

from finder.bench.measures import LOC_ERR, RADII, S_AT, Rate, success_at
from finder.bench.measures import success as success  # re-exported: finder.bench.metrics.success


class OutcomeExtra(BaseModel):
    """What the runner records of one query beyond its score, each field optional; in the JSONL
    log (``"extra"``) only the fields that are set appear, in this order. A key an older or newer
    finder wrote that is not declared here is kept as it was (a log still resumes unchanged)."""

    model_config = ConfigDict(extra="allow")

    timings: dict[str, float] | None = None  # finder.timing lines: stage / "stage.part" -> seconds
    models: dict[str, Any] | None = None  # model-backed stages: finder.models.accounting.Accounting.to_dict()
    frames_per_loop: list[int] | None = None  # frames detected per loop (routed and support)
    hint_kinds: list[str] | None = None  # hint kinds that changed a loop (only when some did)
    fallbacks: list[str] | None = None  # model stages that gave way to their rule stage (only when some did)
    object: str | None = None  # static-map: the key of the map object retrieved
    perturbation: str | None = None  # perturbed set: the query's perturbation ("none" for the clean query)
    clean_id: str | None = None  # perturbed set: the id of the clean query it was made from
    # forms set: the query names nothing in the scene (no valid instance); it succeeds exactly
    # when nothing is returned (status "not_found"), see finder.bench.measures.success
    absent: bool | None = None

    @model_serializer(mode="wrap")
    def _set_only(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        return {k: v for k, v in handler(self).items() if v is not None}


class Outcome(BaseModel):
    """One query's result, as written to the benchmark's JSONL log."""

    model_config = ConfigDict(extra="forbid")

    query_id: str
    scene: str
    method: str
    split: str  # "simple" | "hard"
    form: str = "basic"  # language form of the query (finder.world.queries.spatial.FORMS, or "basic")
    object_type: str = "unknown"
    category: str
    status: str  # "found" | "not_found" | "error"
    pred_label: str | None = None
    pred_centroid: tuple[float, float, float] | None = None
    distance: float | None = None  # to the nearest valid instance; None when nothing predicted
    category_correct: bool = False
    time_s: float = 0.0
    loops: int = 0
    reason: str = ""
    extra: OutcomeExtra = Field(default_factory=OutcomeExtra)


def nearest_valid_distance(pred: Sequence[float] | None, valid_centroids: Iterable[Sequence[float]]) -> float | None:
    """Distance from ``pred`` to the nearest valid instance centroid (None if no prediction)."""
    if pred is None:
        return None
    pts = np.asarray(list(valid_centroids), dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        return None
    return float(np.min(np.linalg.norm(pts - np.asarray(pred, dtype=float), axis=1)))


class Summary(BaseModel):
    n: int
    s: dict[str, float]  # "S@0.5" -> percent
    loc_err: float | None  # metres, over S@1 successes; None when there are none
    mean_time_s: float
    errors: int = 0  # outcomes with status "error" (counted in n as failures)


def _nan(x: float | None) -> float:
    return math.nan if x is None else x


def summarize(outcomes: Sequence[Outcome], radii: Sequence[float] = RADII) -> Summary:
    """The retrieval measures of ``outcomes``; S@r of no outcome is NaN (as summary.json has it)."""
    n = len(outcomes)
    rates: list[Rate] = [S_AT.get(r) or success_at(r) for r in radii]
    return Summary(
        n=n,
        s={m.key: _nan(m(outcomes)) for m in rates},
        loc_err=LOC_ERR(outcomes),
        mean_time_s=(float(np.mean([o.time_s for o in outcomes])) if n else math.nan),
        errors=sum(o.status == "error" for o in outcomes),
    )


def group(outcomes: Iterable[Outcome], *keys: str) -> dict[tuple, list[Outcome]]:
    out: dict[tuple, list[Outcome]] = defaultdict(list)
    for o in outcomes:
        out[tuple(getattr(o, k) for k in keys)].append(o)
    return dict(sorted(out.items()))


def form_table(outcomes: Sequence[Outcome]) -> dict[str, Summary]:
    """Summaries per language form (query-weighted), in the order forms first appear."""
    forms = list(dict.fromkeys(o.form for o in outcomes))
    return {f: summarize([o for o in outcomes if o.form == f]) for f in forms}


def split_table(outcomes: Sequence[Outcome]) -> dict[str, Summary]:
    """Summaries for hard / simple / overall (query-weighted)."""
    res = {sp: summarize([o for o in outcomes if o.split == sp]) for sp in ("hard", "simple")}
    res["overall"] = summarize(outcomes)
    return res
