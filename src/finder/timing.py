"""Where a query's time goes: named sections of wall time, collected per loop.

The loop opens a collector for each loop (``collect(timings)``); any code below it, in any
stage or backend, adds its own time with ``section(name)`` without a timings dict being passed
through every call. Outside a collector a section costs one context-variable read and records
nothing, so library code can always mark its sections.

Names are dotted: a top-level name is a loop stage (``plan``, ``route``, ``detect``,
``candidates``, ``evidence``, ``selection_plan``, ``select``, ``judge``); a dotted name is a
part of the stage before its first dot (``detect.forward``, ``candidates.lift``), so the
top-level names add up to about the loop's time and each stage's parts to about the stage's.
Time in a part is also in its stage: never add a dotted name to a top-level total.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

_ACTIVE: ContextVar[dict[str, float] | None] = ContextVar("finder_timings", default=None)


@contextmanager
def collect(timings: dict[str, float]) -> Iterator[dict[str, float]]:
    """Sections opened inside the block add their seconds to ``timings`` (nested collectors: the
    innermost one collects)."""
    token = _ACTIVE.set(timings)
    try:
        yield timings
    finally:
        _ACTIVE.reset(token)


@contextmanager
def section(name: str) -> Iterator[None]:
    """Add the block's wall time to ``name`` in the active collector (also when the block raises);
    nothing when no collector is active."""
    timings = _ACTIVE.get()
    if timings is None:
        yield
        return
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[name] = timings.get(name, 0.0) + time.perf_counter() - t0


def add(name: str, seconds: float) -> None:
    """Add ``seconds`` measured elsewhere (e.g. a model server's reported latency) to ``name``."""
    timings = _ACTIVE.get()
    if timings is not None:
        timings[name] = timings.get(name, 0.0) + seconds


def stages_of(timings: dict[str, float]) -> dict[str, float]:
    """The top-level (stage) entries only: these may be summed."""
    return {k: v for k, v in timings.items() if "." not in k}
