"""A robot's day: one long recording as several visits of the same apartment.

``finder world generate --long --frames 100000`` spreads the frames over visits of at most
``PER_VISIT`` frames (about 30 fps over a tour of some 2 minutes), starting evenly between 07:30
and 21:00. Each visit is ``finder.world.days.visits``'s: its own camera tour over every room, with a
few small objects moved, removed or added between visits, and every frame of it rendered (no
frame is reused from another visit, only the apartment is shared). At 80x60 that is about
1.2 GB of disk for 100,000 frames.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from finder.progress import ProgressArg

if TYPE_CHECKING:
    from finder.world.scenes.generate import WorldSpec

PER_VISIT = 4000  # most frames in one visit of a long day: ~30 fps over a ~2-minute tour
DAY_HOURS = (7.5, 21.0)  # clock hours the first visit starts and the last one may start
MIN_GAP_MIN = 5  # minutes between two visits' starts (a tour takes about 2.5 minutes)


def long_day(frames: int, visits: int | None = None) -> tuple[int, tuple[str, ...]]:
    """(frames per visit, visit clock times) of a robot's day of ``frames`` frames.

    Without ``visits``: the fewest visits of at most ``PER_VISIT`` frames each that split
    ``frames`` evenly (else ``frames // visits`` per visit, dropping the remainder). Visits start
    evenly spaced between 07:30 and 21:00, at least ``MIN_GAP_MIN`` minutes apart.
    """
    from finder.errors import ConfigError

    if visits is None:
        least = -(-frames // PER_VISIT)
        visits = next((v for v in range(least, least + 64) if frames % v == 0), least)
    span = round((DAY_HOURS[1] - DAY_HOURS[0]) * 60)
    if visits < 1 or (visits > 1 and span // (visits - 1) < MIN_GAP_MIN):
        raise ConfigError(
            f"a day of {visits} visits does not fit between 07:30 and 21:00 at {MIN_GAP_MIN} minutes apart",
            f"use 1 to {span // MIN_GAP_MIN + 1} visits",
        )
    if frames < visits:
        raise ConfigError(f"{frames} frames cannot fill {visits} visits", "ask for at least one frame per visit")
    step = span / max(1, visits - 1)
    start = round(DAY_HOURS[0] * 60)
    clocks = tuple(f"{m // 60:02d}:{m % 60:02d}" for m in (start + round(k * step) for k in range(visits)))
    return frames // visits, clocks


def generate_long_day(
    seed: int,
    out_dir: Path | str,
    spec: WorldSpec | None = None,
    *,
    visits: int | None = None,
    workers: int | None = None,
    name: str | None = None,
    progress: ProgressArg = None,
) -> Path:
    """A robot's day: ``spec.frames`` frames over ``visits`` recorded visits of one apartment
    (``long_day``; between visits a few objects move, vanish or appear:
    ``finder.world.days.visits``). Every visit is its own camera tour, rendered in full (nothing is
    reused between visits but the apartment itself)."""
    from finder.world.days.visits import DaySpec, generate_day_scene
    from finder.world.scenes.generate import WorldSpec

    spec = spec or WorldSpec()
    per_visit, clocks = long_day(spec.frames, visits)
    day = DaySpec(start_clock="07:00", visits=clocks)
    return generate_day_scene(
        seed,
        out_dir,
        spec.model_copy(update={"frames": per_visit}),
        day,
        workers=workers,
        name=name or f"day_{int(seed)}",
        progress=progress,
    )
