"""A household that changes over a day: several recorded visits of one apartment.

``generate_day_scene`` builds one apartment (layout, furniture, objects: ``build_world``) and
records it over ``DaySpec.visits`` visits (e.g. morning, noon, evening). Between two visits
some small objects are *moved* (to a free spot on another surface, often in another room),
*removed* (absent from then on) or *added* (absent in the visits before). Each visit re-uses the
existing renderer with that visit's layout and its own camera tour over every room, so a visit
costs what a static scene of ``frames_per_visit`` frames costs.

Time: ``Frame.timestamp`` is seconds since the day's start (``metadata["day"]["start_clock"]``,
e.g. "07:00"); visit ``k`` starts at ``DaySpec.visits[k]`` (a clock time) and lasts as long as its
camera tour. Ground truth: ``scene.objects`` holds each object where it was last present;
``metadata["object_timeline"]`` maps every object id to its intervals ``{start, end, visit, room,
support, centroid, bbox_min, bbox_max}`` (an interval starts at the visit the object appeared
there and ends at the start of the visit where it was no longer there, or at the day's end);
``metadata["day"]["changes"]`` lists the moves, removals and additions per visit.

Range (``DaySpec.within_room``, ``returns``, ``clutter``, ``lights_off``; planned by
:mod:`finder.world.days.ranged`): moves to another surface of the same room, objects that come
back, objects lying about in one visit only, and rooms left dark in a visit. A day that uses none
of them is planned, rendered and written exactly as before.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from finder.harness.clock import clock_seconds
from finder.progress import ProgressArg, as_reporter
from finder.world.days.moves import _try_move, movable_objects  # (shared with the ranged planner)

DAY_VERSION = 1
RANGE_FIELDS = ("within_room", "returns", "clutter", "lights_off")  # DaySpec fields of finder.world.days.ranged


class DaySpec(BaseModel):
    """The visits of a recorded day and how much changes between them."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    start_clock: str = "07:00"  # what timestamp 0 is on the clock
    visits: tuple[str, ...] = ("08:00", "12:30", "19:00")  # clock times the visits start
    moves: int = Field(3, ge=0, description="objects moved between two visits")
    removals: int = Field(1, ge=0, description="objects removed between two visits")
    additions: int = Field(1, ge=0, description="objects that appear between two visits")
    # range (finder.world.days.ranged); all at their defaults the day is planned as version 1 planned it
    within_room: float = Field(0.0, ge=0.0, le=1.0, description="share of moves to another surface of the same room")
    returns: int = Field(0, ge=0, description="objects taken away at one visit that come back at a later one")
    clutter: int = Field(0, ge=0, description="objects lying about in one visit only, per visit")
    lights_off: int = Field(0, ge=0, description="rooms whose ceiling light is off, per visit after the first")

    @property
    def ranged(self) -> bool:
        """Whether the day uses any of the range fields (planned by ``finder.world.days.ranged``)."""
        return bool(self.within_room or self.returns or self.clutter or self.lights_off)


def plan_day(world, day: DaySpec, seed: int) -> tuple[list[dict[int, Any]], list[dict[str, Any]]]:
    """Per visit the layout (object id -> Placed) and the changes made before it."""
    rng = np.random.default_rng([int(seed), 31])
    movable = movable_objects(world)
    layout: dict[int, Any] = {o.id: o for o in world.objects}
    n = len(day.visits)
    # objects added later are absent from the first visits
    pool = [o.id for o in movable]
    rng.shuffle(pool)
    added_at: dict[int, int] = {}
    for v in range(1, n):
        for _ in range(day.additions):
            if pool:
                added_at[pool.pop()] = v
    removed_at: dict[int, int] = {}
    for v in range(1, n):
        for _ in range(day.removals):
            if pool:
                removed_at[pool.pop()] = v
    layouts: list[dict[int, Any]] = []
    changes: list[dict[str, Any]] = []
    for v in range(n):
        ch: dict[str, Any] = {"visit": v, "moved": [], "removed": [], "added": []}
        if v > 0:
            moved = 0
            for oid in list(pool):
                if moved >= day.moves:
                    break
                if rng.uniform() < 0.5 and len(pool) > day.moves * (n - v):
                    continue
                o = layout.get(oid)
                if o is None:
                    continue
                q = _try_move(o, world.furniture, layout, rng)
                if q is None:
                    continue
                pool.remove(oid)
                layout[oid] = q
                ch["moved"].append({"id": oid, "from": o.room, "to": q.room, "onto": q.support.id})
                moved += 1
        for oid, at in removed_at.items():
            if at == v:
                layout.pop(oid, None)
                ch["removed"].append(oid)
        visible = {oid: p for oid, p in layout.items() if added_at.get(oid, 0) <= v}
        ch["added"] = [oid for oid, at in added_at.items() if at == v]
        layouts.append(dict(visible))
        changes.append(ch)
    return layouts, changes


# ---------------------------------------------------------------- the scene
def generate_day_scene(
    seed: int,
    out_dir: Path | str,
    spec=None,
    day: DaySpec | None = None,
    *,
    workers: int | None = None,
    name: str | None = None,
    progress: ProgressArg = None,
) -> Path:
    """A day of visits of the apartment of ``seed`` into ``out_dir``; ``spec.frames`` is per visit."""
    from finder.world.scenes.generate import (
        GENERATOR_VERSION,
        WorldSpec,
        _prepare_out,
        build_world,
        default_workers,
        write_world_index,
    )
    from finder.world.scenes.layout import FLOOR_HEIGHT, wall_segments

    spec = spec or WorldSpec()
    day = day or DaySpec()
    w = build_world(seed, spec)
    out = _prepare_out(out_dir)
    if day.ranged:
        from finder.world.days.ranged import plan_ranged_day

        layouts, changes = plan_ranged_day(w, day, seed)
    else:
        layouts, changes = plan_day(w, day, seed)
    task = as_reporter(progress).task("rendering visits", spec.frames * len(day.visits), "frames")
    frames, visits = _record_visits(seed, w, out, day, layouts, changes, workers or default_workers(), task)
    day_end = float(visits[-1]["end"] or 0.0)
    timeline, last = _object_timeline(w, layouts, visits, day_end)
    metadata = {
        "generator": {
            "seed": int(seed),
            "spec": spec.model_dump(mode="json"),
            "version": GENERATOR_VERSION,
            # a day without range is written as version 1 wrote it (its scene.json unchanged)
            "day": day.model_dump(mode="json", exclude=None if day.ranged else set(RANGE_FIELDS)),
            "day_version": DAY_VERSION,
        },
        "walls": wall_segments(w.apartment),
        "floors": w.apartment.floors(),
        "camera_height": round(w.camera_height, 3),
        "floor_height": FLOOR_HEIGHT,
        "pose_jitter": False,
        "day": {"start_clock": day.start_clock, "visits": visits, "changes": changes, "end": day_end},
        "object_timeline": timeline,
    }
    write_world_index(out, w, frames, [last[oid] for oid in sorted(last)], name or f"day_{int(seed)}", metadata)
    return out


def _record_visits(
    seed: int,
    w,
    out: Path,
    day: DaySpec,
    layouts: list[dict[int, Any]],
    changes: list[dict[str, Any]],
    workers: int,
    task,
) -> tuple[list[Any], list[dict[str, Any]]]:
    """Render every visit with its layout and its own camera tour: the frames and the visits' records."""
    from finder.scene.model import Frame
    from finder.world.scenes.generate import _run_jobs, frame_job, scene_mesh
    from finder.world.scenes.trajectory import plan_frames

    apt = w.apartment
    day0 = clock_seconds(day.start_clock)
    frames: list[Frame] = []
    visits: list[dict[str, Any]] = []
    for v, (clock, layout) in enumerate(zip(day.visits, layouts)):
        start = clock_seconds(clock) - day0
        cams = plan_frames(apt, w.furniture, w.spec.frames, w.camera_height, np.random.default_rng([int(seed), 40, v]))
        mesh = scene_mesh(apt, w.furniture + [p for _, p in sorted(layout.items()) if p.kind == "object"])
        dark = changes[v].get("lights_off") if v < len(changes) else None
        if dark:  # a ranged day: some rooms' ceiling lights are off in this visit
            from finder.world.days.ranged import lights_off

            mesh = lights_off(mesh, [i for i, r in enumerate(apt.rooms) if r.name in set(dark)])
        jobs = []
        first = len(frames)
        for c in cams:
            job, frame = frame_job(out, w, c, first + c.index, timestamp=round(start + c.t, 3))
            jobs.append(job)
            frames.append(frame)
        _run_jobs(mesh, jobs, workers, task)
        visits.append(
            {
                "visit": v,
                "clock": clock,
                "start": round(start, 3),
                "end": frames[-1].timestamp,
                "frames": [first, len(frames) - 1],
            }
        )
    return frames, visits


def _object_timeline(
    w, layouts: list[dict[int, Any]], visits: list[dict[str, Any]], day_end: float
) -> tuple[dict[str, list[dict[str, Any]]], dict[int, Any]]:
    """Ground truth: per object its intervals, and each object where it was last present."""
    from finder.world.scenes.generate import _mesh_stats, _r

    timeline: dict[str, list[dict[str, Any]]] = {}
    last: dict[int, Any] = {p.id: p for p in w.furniture}
    for v, layout in enumerate(layouts):
        nxt = visits[v + 1]["start"] if v + 1 < len(visits) else day_end
        for oid, p in layout.items():
            if p.kind != "object":
                continue
            last[oid] = p
            cen, lo, hi = _mesh_stats(p.parts)
            rec = {
                "start": visits[v]["start"],
                "end": nxt,
                "visit": v,
                "room": p.room,
                "support": p.support.id if p.support is not None else None,
                "centroid": list(_r(cen)),
                "bbox_min": list(_r(lo)),
                "bbox_max": list(_r(hi)),
            }
            ivs = timeline.setdefault(str(oid), [])
            if ivs and ivs[-1]["end"] == rec["start"] and ivs[-1]["centroid"] == rec["centroid"]:
                ivs[-1]["end"] = nxt
            else:
                ivs.append(rec)
    return timeline, last


# ---------------------------------------------------------------- reading the ground truth
def timeline(scene) -> dict[int, list[dict[str, Any]]]:
    """``scene.timeline`` (``metadata["object_timeline"]``) as records by int id; for a static scene
    every object has one interval."""
    if scene.timeline:
        return {k: [iv.as_dict() for iv in ivs] for k, ivs in scene.timeline.items()}
    ts = [f.timestamp for f in scene.frames if f.timestamp is not None]
    t0, t1 = (min(ts), max(ts)) if ts else (0.0, 0.0)
    return {
        o.id: [
            {
                "start": t0,
                "end": t1,
                "visit": 0,
                "room": o.room,
                "support": o.support,
                "centroid": list(o.centroid),
                "bbox_min": list(o.bbox_min),
                "bbox_max": list(o.bbox_max),
            }
        ]
        for o in scene.objects
    }


def state_at(scene, obj_id: int, t: float, tl: dict[int, list[dict[str, Any]]] | None = None) -> dict[str, Any] | None:
    """The interval of object ``obj_id`` holding time ``t`` (None: absent then)."""
    for iv in (tl or timeline(scene)).get(obj_id, []):
        if iv["start"] <= t <= iv["end"]:
            return iv
    return None
