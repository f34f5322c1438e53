"""Per-stage accounting of model calls: calls, tokens, latency, cache hits, repairs, fallbacks.

Each model-backed stage owns a ``StageUsage`` (cumulative over its life) and reports
every call to the ``Accounting`` objects opened with ``track()`` in the current context,
so a harness can get the figures of exactly one query without knowing the stages::

    with track() as acct:
        result = finder.find(scene, "the mug near the coffee machine")
    acct.to_dict()     # {"planner": {"calls": 1, "prompt_tokens": 812, ...}, ...}
    total = acct_a + acct_b    # sums across queries

``track`` uses a context variable, so concurrent queries in threads or asyncio tasks
each see their own figures.
"""

from __future__ import annotations

import contextvars
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from finder.models.base import Usage


@dataclass
class StageUsage:
    """Counters of one stage. ``calls`` counts requests answered (cache hits included);
    tokens, cost and latency count only real (uncached) requests."""

    calls: int = 0
    cache_hits: int = 0
    http_attempts: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cost_usd: float = 0.0
    errors: int = 0
    repairs: int = 0
    fallbacks: int = 0

    def add_usage(self, u: Usage) -> None:
        self.calls += 1
        self.http_attempts += u.attempts
        if u.cached:
            self.cache_hits += 1
        else:
            self.prompt_tokens += u.prompt_tokens
            self.completion_tokens += u.completion_tokens
            self.latency_s += u.latency_s
            self.cost_usd += u.cost_usd

    def __add__(self, other: StageUsage) -> StageUsage:
        return StageUsage(**{f.name: getattr(self, f.name) + getattr(other, f.name) for f in fields(self)})

    @property
    def total_tokens(self) -> int:
        return self.prompt_tokens + self.completion_tokens

    @property
    def hit_rate(self) -> float:
        return self.cache_hits / self.calls if self.calls else 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["latency_s"] = round(d["latency_s"], 4)
        d["cost_usd"] = round(d["cost_usd"], 6)
        return d


@dataclass
class Accounting:
    """Usage by stage name; ``+`` merges two (e.g. the figures of two queries)."""

    stages: dict[str, StageUsage] = field(default_factory=dict)

    def stage(self, name: str) -> StageUsage:
        return self.stages.setdefault(name, StageUsage())

    def __add__(self, other: Accounting) -> Accounting:
        out = Accounting({k: v + StageUsage() for k, v in self.stages.items()})
        for k, v in other.stages.items():
            out.stages[k] = out.stage(k) + v
        return out

    @property
    def total(self) -> StageUsage:
        t = StageUsage()
        for v in self.stages.values():
            t = t + v
        return t

    def to_dict(self) -> dict:
        return {k: v.to_dict() for k, v in sorted(self.stages.items())} | {"total": self.total.to_dict()}


_ACTIVE: contextvars.ContextVar[tuple[Accounting, ...]] = contextvars.ContextVar("finder_accounting", default=())


@contextmanager
def track() -> Iterator[Accounting]:
    """Collect the usage of every model call made inside the block (nesting allowed)."""
    acct = Accounting()
    token = _ACTIVE.set((*_ACTIVE.get(), acct))
    try:
        yield acct
    finally:
        _ACTIVE.reset(token)


def _each(stage: str, own: StageUsage | None) -> Iterator[StageUsage]:
    if own is not None:
        yield own
    for a in _ACTIVE.get():
        yield a.stage(stage)


def record_usage(stage: str, usage: Usage, own: StageUsage | None = None) -> None:
    for s in _each(stage, own):
        s.add_usage(usage)


def record_event(stage: str, event: str, own: StageUsage | None = None) -> None:
    """``event`` is "errors", "repairs" or "fallbacks"."""
    for s in _each(stage, own):
        setattr(s, event, getattr(s, event) + 1)
