"""Object Retrieval metrics (paper Table 1 and Appendix C.1).

- Success@r: the prediction is category-correct and its centroid lies within r metres of
  ANY valid same-category instance under the query's scope (ambiguous queries have several).
- LocErr: mean distance over the Success@1m cases only.
- Results are query-weighted: per scene and split, then pooled over all queries.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

RADII = (0.5, 1.0, 3.0)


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
    extra: dict = Field(default_factory=dict)


def nearest_valid_distance(pred: Sequence[float] | None, valid_centroids: Iterable[Sequence[float]]) -> float | None:
    """Distance from ``pred`` to the nearest valid instance centroid (None if no prediction)."""
    if pred is None:
        return None
    pts = np.asarray(list(valid_centroids), dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        return None
    return float(np.min(np.linalg.norm(pts - np.asarray(pred, dtype=float), axis=1)))


def success(o: Outcome, radius: float) -> bool:
    return bool(o.category_correct and o.distance is not None and o.distance < radius)


class Summary(BaseModel):
    n: int
    s: dict[str, float]  # "S@0.5" -> percent
    loc_err: float | None  # metres, over S@1 successes; None when there are none
    mean_time_s: float
    errors: int = 0  # outcomes with status "error" (counted in n as failures)


def summarize(outcomes: Sequence[Outcome], radii: Sequence[float] = RADII) -> Summary:
    n = len(outcomes)
    s = {f"S@{r:g}": (100.0 * sum(success(o, r) for o in outcomes) / n if n else math.nan) for r in radii}
    hits = [o.distance for o in outcomes if o.distance is not None and success(o, 1.0)]
    return Summary(
        n=n,
        s=s,
        loc_err=(float(np.mean(hits)) if hits else None),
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
