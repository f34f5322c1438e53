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

Parts never overlap: a part opened inside another part pauses the outer one until it closes
(``detect.post`` around mask making, ``detect.forward`` for the segmenter inside it: the
segmenter's seconds are forward, not post), so a stage's parts add up to at most the stage.
Code that does not know which stage calls it (a chat-model backend) marks ``part("model")``,
which records ``<current stage>.model`` - ``plan.model``, ``select.model``, ... - and nothing
outside a stage. A collector belongs to one thread (the loop's).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

# the loop's stages in the order they run (reports list them so; unknown names follow, sorted)
STAGES = ("plan", "route", "detect", "candidates", "evidence", "selection_plan", "select", "judge")
TOTAL = "total"  # FinderResult.timings' whole-query wall time (not a stage)


class _Collector:
    __slots__ = ("open_part", "stage", "timings")

    def __init__(self, timings: dict[str, float]):
        self.timings = timings
        self.stage: str | None = None  # the innermost open top-level section
        self.open_part: list | None = None  # [name, clock start] of the innermost open part

    def add(self, name: str, seconds: float) -> None:
        self.timings[name] = self.timings.get(name, 0.0) + seconds


_ACTIVE: ContextVar[_Collector | None] = ContextVar("finder_timings", default=None)


@contextmanager
def collect(timings: dict[str, float]) -> Iterator[dict[str, float]]:
    """Sections opened inside the block add their seconds to ``timings`` (nested collectors: the
    innermost one collects)."""
    token = _ACTIVE.set(_Collector(timings))
    try:
        yield timings
    finally:
        _ACTIVE.reset(token)


@contextmanager
def section(name: str) -> Iterator[None]:
    """Add the block's wall time to ``name`` in the active collector (also when the block raises);
    nothing when no collector is active. A top-level name also becomes the current stage (for
    ``part``); a dotted name pauses the part it is nested in (module docstring)."""
    c = _ACTIVE.get()
    if c is None:
        yield
        return
    if "." not in name:
        outer_stage, c.stage = c.stage, name
        t0 = time.perf_counter()
        try:
            yield
        finally:
            c.add(name, time.perf_counter() - t0)
            c.stage = outer_stage
        return
    outer = c.open_part
    now = time.perf_counter()
    if outer is not None:  # pause the enclosing part
        c.add(outer[0], now - outer[1])
    mine = c.open_part = [name, now]
    try:
        yield
    finally:
        end = time.perf_counter()
        c.add(name, end - mine[1])
        c.open_part = outer
        if outer is not None:  # and resume it
            outer[1] = end


@contextmanager
def part(name: str) -> Iterator[None]:
    """``section("<current stage>.<name>")``; nothing outside a stage (or a collector)."""
    c = _ACTIVE.get()
    if c is None or c.stage is None:
        yield
        return
    with section(f"{c.stage}.{name}"):
        yield


def collecting() -> bool:
    """Whether a collector is active (e.g. to pay for a device sync only when someone measures)."""
    return _ACTIVE.get() is not None


def current_stage() -> str | None:
    """The innermost open top-level section of the active collector (None outside one)."""
    c = _ACTIVE.get()
    return None if c is None else c.stage


def add(name: str, seconds: float) -> None:
    """Add ``seconds`` measured elsewhere (e.g. a model server's reported latency) to ``name``."""
    c = _ACTIVE.get()
    if c is not None:
        c.add(name, seconds)


def stages_of(timings: Mapping[str, float]) -> dict[str, float]:
    """The top-level (stage) entries only: these may be summed."""
    return {k: v for k, v in timings.items() if "." not in k}


def merged(many: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Name-wise sums of several timings (e.g. the loops of one query)."""
    out: dict[str, float] = {}
    for t in many:
        for k, v in t.items():
            out[k] = out.get(k, 0.0) + v
    return out


@dataclass
class StageTime:
    """One stage of a breakdown: its seconds and its parts' (part names without the stage prefix)."""

    name: str
    seconds: float
    parts: dict[str, float] = field(default_factory=dict)

    @property
    def unattributed(self) -> float:
        """Stage time no part claims (glue, caching, rule logic); never negative."""
        return max(0.0, self.seconds - sum(self.parts.values()))


def ordered(names: Iterable[str]) -> list[str]:
    """Stage names in loop order (:data:`STAGES`), unknown ones sorted after."""
    names = set(names)
    return [s for s in STAGES if s in names] + sorted(names - set(STAGES))


def breakdown(timings: Mapping[str, float]) -> list[StageTime]:
    """``timings`` as stages in loop order, each with its parts (biggest first). A part whose stage
    has no entry (an old or partial log) still shows, under a stage of its parts' sum."""
    stages = {k: v for k, v in stages_of(timings).items() if k != TOTAL}
    parts: dict[str, dict[str, float]] = {}
    for k, v in timings.items():
        if "." in k:
            stage, p = k.split(".", 1)
            parts.setdefault(stage, {})[p] = v
    out = []
    for s in ordered({*stages, *parts}):
        ps = dict(sorted(parts.get(s, {}).items(), key=lambda kv: -kv[1]))
        out.append(StageTime(s, stages.get(s, sum(ps.values())), ps))
    return out


OTHER = "other"  # a stage's time that none of its parts claims
MODEL_CALLS = "model calls"  # every stage's ``.model`` part together
OUTSIDE = "outside stages"  # total minus the stages: request parsing, the loop's own glue


@dataclass(frozen=True)
class Line:
    """One display line of a breakdown: a stage (``part == ""``), one of its parts, or a summary."""

    stage: str
    part: str
    seconds: float
    share: float  # of the total (the stages' sum when ``timings`` has no total)


def lines(timings: Mapping[str, float]) -> list[Line]:
    """The breakdown as display lines (``finder find --timings``, the HTML report, the benchmark
    table): each stage, then its parts and its ``other`` rest; then the model calls of all stages,
    the time outside the stages and the total (these three only when there is something to show)."""
    stages = breakdown(timings)
    inside = sum(st.seconds for st in stages)
    total = float(timings.get(TOTAL, inside))

    def line(stage: str, part: str, s: float) -> Line:
        return Line(stage, part, s, s / total if total > 0 else 0.0)

    out = []
    for st in stages:
        out.append(line(st.name, "", st.seconds))
        out += [line(st.name, p, v) for p, v in st.parts.items()]
        if st.parts:
            out.append(line(st.name, OTHER, st.unattributed))
    models = sum(v for k, v in timings.items() if k.endswith(".model"))
    if models > 0:
        out.append(line(MODEL_CALLS, "", models))
    if TOTAL in timings:
        out.append(line(OUTSIDE, "", max(0.0, total - inside)))
        out.append(line(TOTAL, "", total))
    return out
