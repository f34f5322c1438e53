"""The benchmarks' measures, each defined once and registered by key (after habitat-lab's
``Measure`` / ``registry.register_measure``); every report reads them from :data:`MEASURES`.

A :class:`Measure` has a ``key`` (its key in summaries and summary.json), a ``label`` (its
column header), a ``doc``, how it is computed from a list of outcomes (:meth:`Measure.compute`;
``None`` when it is undefined: no outcome counts) and its format in a table
(:meth:`Measure.format`: ``digits`` decimals, ``--`` when undefined). Two kinds:

- :class:`Rate`: the share (%) of items that ``hit`` (the items of an outcome list: the outcomes
  themselves, or e.g. the steps of task chains);
- :class:`Mean`: the mean of the values of the outcomes that have one (``value`` not None).

Object Retrieval (``finder bench retrieval``, :class:`finder.bench.metrics.Outcome`): S@0.5,
S@1, S@3 and LocErr; Sequential Grounding (:class:`finder.bench.sequential.ChainOutcome`): s-acc,
t-acc; object QA (:class:`finder.bench.qa.QAOutcome`): QA Acc, PosErr, TempErr.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

M = TypeVar("M", bound="Measure")

MEASURES: dict[str, Measure] = {}


def fmt(x: float | None, digits: int = 2) -> str:
    """A table cell: ``digits`` decimals; ``--`` for None and NaN."""
    return "--" if x is None or x != x else f"{x:.{digits}f}"


def percent(hits: Sequence[bool]) -> float | None:
    """The share of true values in %, None for none."""
    return 100.0 * sum(hits) / len(hits) if hits else None


def mean(xs: Sequence[float]) -> float | None:
    """The arithmetic mean (sum / count), None for none."""
    return sum(xs) / len(xs) if xs else None


def np_mean(xs: Sequence[float]) -> float | None:
    """numpy's mean (pairwise summation), None for none."""
    return float(np.mean(xs)) if xs else None


def upper_median(xs: Sequence[float]) -> float | None:
    """The middle value (the upper one of an even count), None for none."""
    return sorted(xs)[len(xs) // 2] if xs else None


@dataclass(frozen=True)
class Measure:
    """A benchmark measure: ``key`` in summaries, ``label`` as a column header (``short`` in
    narrow tables), ``doc``, computed from an outcome list, shown with ``digits`` decimals."""

    key: str
    label: str
    doc: str
    digits: int = 2
    short: str = ""

    def compute(self, outcomes: Sequence[Any]) -> float | None:
        raise NotImplementedError

    def __call__(self, outcomes: Sequence[Any]) -> float | None:
        return self.compute(outcomes)

    def format(self, value: float | None) -> str:
        return fmt(value, self.digits)


@dataclass(frozen=True)
class Rate(Measure):
    """The share (%) of the items of an outcome list (``items``; the outcomes themselves by
    default) that ``hit``."""

    hit: Callable[[Any], bool] = bool
    items: Callable[[Sequence[Any]], Sequence[Any]] = list

    def share(self, items: Sequence[Any]) -> float | None:
        """The measure over items already taken from their outcomes (e.g. one kind's steps)."""
        return percent([self.hit(x) for x in items])

    def compute(self, outcomes: Sequence[Any]) -> float | None:
        return self.share(self.items(outcomes))


@dataclass(frozen=True)
class Mean(Measure):
    """``reduce`` (the mean by default) of the values of the outcomes that have one."""

    value: Callable[[Any], float | None] = lambda o: None
    reduce: Callable[[Sequence[float]], float | None] = field(default=mean)

    def compute(self, outcomes: Sequence[Any]) -> float | None:
        return self.reduce([v for v in map(self.value, outcomes) if v is not None])


def register_measure(m: M) -> M:
    """Add ``m`` to :data:`MEASURES` under its key (a key is registered once)."""
    if m.key in MEASURES:
        raise ValueError(f"measure {m.key!r} is registered already")
    MEASURES[m.key] = m
    return m


def measure(key: str) -> Measure:
    """The registered measure of ``key``."""
    return MEASURES[key]


# ---------------------------------------------------------------- Object Retrieval
RADII = (0.5, 1.0, 3.0)


def success(o: Any, radius: float) -> bool:
    """Success@r of one retrieval outcome: category right and nearest valid instance < r m; for
    a query with no valid instance (``extra.absent``, the forms set's absent queries): nothing
    returned (status ``not_found``), at every radius."""
    if getattr(getattr(o, "extra", None), "absent", None):
        return o.status == "not_found"
    return bool(o.category_correct and o.distance is not None and o.distance < radius)


def success_key(radius: float) -> str:
    return f"S@{radius:g}"


def success_at(radius: float) -> Rate:
    """A new Success@``radius`` measure (the registered ones, of :data:`RADII`: :data:`S_AT`)."""
    return Rate(
        key=success_key(radius),
        label=success_key(radius),
        doc=f"Success@{radius:g}m (%): the prediction is category-correct and its centroid lies within "
        f"{radius:g} m of a valid same-category instance under the query's scope",
        hit=lambda o: success(o, radius),
    )


S_AT = {r: register_measure(success_at(r)) for r in RADII}
LOC_ERR = register_measure(
    Mean(
        key="loc_err",
        label="LocErr",
        short="Err",
        doc="LocErr (m): mean distance to the nearest valid instance over the Success@1m cases",
        digits=3,
        value=lambda o: o.distance if o.distance is not None and success(o, 1.0) else None,
        reduce=np_mean,
    )
)


# ---------------------------------------------------------------- Sequential Grounding
def _steps(chains: Sequence[Any]) -> list[Any]:
    return [s for c in chains for s in c.steps]


def chain_correct(c: Any) -> bool:
    """A task chain is correct when every step is."""
    return all(s.correct for s in c.steps)


def refers_back(c: Any) -> bool:
    """A task chain with a step that refers back (a step kind other than ``describe``)."""
    return any(s.kind != "describe" for s in c.steps)


S_ACC = register_measure(
    Rate(
        key="s_acc",
        label="s-acc",
        doc="s-acc (%): steps whose predicted position lies inside the step's ground-truth box grown by the tolerance",
        hit=lambda s: s.correct,
        items=_steps,
    )
)
T_ACC = register_measure(
    Rate(key="t_acc", label="t-acc", doc="t-acc (%): chains with every step correct", hit=chain_correct)
)
T_ACC_BACKREF = register_measure(
    Rate(
        key="t_acc_backref",
        label="t-acc (back-ref chains)",
        doc="t-acc (%) over the chains with a step that refers back (a step kind other than describe)",
        hit=chain_correct,
        items=lambda cs: [c for c in cs if refers_back(c)],
    )
)


# ---------------------------------------------------------------- object QA
QA_ACC = register_measure(
    Rate(key="qa_acc", label="QA Acc", doc="QA Acc (%): questions answered correctly", hit=lambda o: o.correct)
)
QA_ACC_TEMPORAL = register_measure(
    Rate(
        key="qa_acc_temporal",
        label="QA Acc temporal",
        doc="QA Acc (%) over the temporal questions",
        hit=lambda o: o.correct,
        items=lambda os: [o for o in os if o.temporal],
    )
)
QA_ACC_NON_TEMPORAL = register_measure(
    Rate(
        key="qa_acc_non_temporal",
        label="QA Acc non-temporal",
        doc="QA Acc (%) over the questions that are not temporal",
        hit=lambda o: o.correct,
        items=lambda os: [o for o in os if not o.temporal],
    )
)
POS_ERR = register_measure(
    Mean(
        key="pos_err_m",
        label="PosErr m",
        doc="PosErr (m): mean position error over the answered questions with spatial supervision",
        digits=3,
        value=lambda o: o.pos_err,
    )
)
TEMP_ERR = register_measure(
    Mean(
        key="temp_err_min",
        label="TempErr min",
        doc="TempErr (min): mean time error over the answered questions with temporal supervision",
        value=lambda o: o.temp_err_min,
    )
)
TEMP_ERR_WHEN = register_measure(
    Mean(
        key="temp_err_when_last_seen_min",
        label="TempErr when last seen min",
        doc="TempErr (min) over the answered when-last-seen questions",
        value=lambda o: o.temp_err_min if o.kind == "when_last_seen" else None,
    )
)
TEMP_ERR_MEDIAN = register_measure(
    Mean(
        key="temp_err_median_min",
        label="TempErr median min",
        doc="TempErr (min): the median (upper middle value) over the answered questions with temporal supervision",
        value=lambda o: o.temp_err_min,
        reduce=upper_median,
    )
)

RETRIEVAL = (*S_AT.values(), LOC_ERR)
SEQUENTIAL = (S_ACC, T_ACC, T_ACC_BACKREF)
QA = (QA_ACC, QA_ACC_TEMPORAL, QA_ACC_NON_TEMPORAL, POS_ERR, TEMP_ERR, TEMP_ERR_WHEN, TEMP_ERR_MEDIAN)
QA_TABLE = (QA_ACC, QA_ACC_TEMPORAL, QA_ACC_NON_TEMPORAL, POS_ERR, TEMP_ERR, TEMP_ERR_MEDIAN)  # the report's columns
