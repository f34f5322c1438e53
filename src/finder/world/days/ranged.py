"""A day with range: what changes between visits beyond version 1's moves, removals and additions.

``plan_ranged_day`` plans the visits of a :class:`~finder.world.days.visits.DaySpec` that uses its
range fields (``DaySpec.ranged``); a day without them keeps ``plan_day``'s plan (its random stream,
layouts and changes), so suites built before stay what they were. Between two visits:

- ``moves`` objects move; a share ``within_room`` of them to another surface of the same room,
  the others to another room first (as in version 1);
- ``removals`` objects are taken away and ``additions`` appear (as in version 1);
- ``returns`` objects are taken away at one visit and come back at a later one, half of them to
  the very spot they left, half to another free spot (``changes[k]["returned"]``);
- ``clutter`` objects lie about in one visit only (added before it, removed after it;
  ``changes[k]["clutter"]``);
- ``lights_off`` rooms are dark in a visit: their ceiling light is off, only the ambient and
  fill light remain (``changes[k]["lights_off"]``, room names; :func:`lights_off` on the mesh).

Every change is in ``metadata["object_timeline"]`` too, so the ground truth of chains and
questions reads only the timeline and the changes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from finder.world.days.moves import _try_move, movable_objects


def lights_off(mesh, rooms: list[int]):
    """A copy of the render mesh ``mesh`` with the ceiling lights of rooms ``rooms`` (indices) off."""
    import dataclasses

    face_light = mesh.face_light.copy()
    face_light[np.isin(face_light, np.asarray(rooms, dtype=face_light.dtype))] = -1
    return dataclasses.replace(mesh, face_light=face_light)


def _move(obj, world, layout: dict[int, Any], rng: np.random.Generator, within: bool):
    """``obj`` moved to another surface: of its own room when ``within`` (else, or when none
    has room, another room first: ``_try_move``)."""
    if within:
        same = [f for f in world.furniture if f.room == obj.room]
        q = _try_move(obj, same, layout, rng)
        if q is not None:
            return q
    return _try_move(obj, world.furniture, layout, rng)


class _Roles:
    """Which movable object plays which part of the day: added, removed, returning or clutter."""

    def __init__(self, pool: list[int], day, n: int, rng: np.random.Generator):
        self.added: dict[int, int] = {}
        self.removed: dict[int, int] = {}
        self.back: dict[int, tuple[int, int]] = {}  # id -> (visit taken away, visit back)
        self.clutter: dict[int, int] = {}  # id -> the one visit it lies about in
        for v in range(1, n):
            for _ in range(day.additions):
                if pool:
                    self.added[pool.pop()] = v
            for _ in range(day.removals):
                if pool:
                    self.removed[pool.pop()] = v
            for _ in range(day.clutter):
                if pool:
                    self.clutter[pool.pop()] = v
        for _ in range(day.returns if n >= 3 else 0):
            if pool:
                away = int(rng.integers(1, n - 1))
                self.back[pool.pop()] = (away, int(rng.integers(away + 1, n)))

    def present(self, oid: int, v: int) -> bool:
        if oid in self.added and v < self.added[oid]:
            return False
        if oid in self.removed and v >= self.removed[oid]:
            return False
        if oid in self.clutter and v != self.clutter[oid]:
            return False
        if oid in self.back and self.back[oid][0] <= v < self.back[oid][1]:
            return False
        return True


def plan_ranged_day(world, day, seed: int) -> tuple[list[dict[int, Any]], list[dict[str, Any]]]:
    """Per visit the layout (object id -> Placed) and the changes made before it (module docstring)."""
    rng = np.random.default_rng([int(seed), 32])
    movable = movable_objects(world)
    place: dict[int, Any] = {o.id: o for o in world.objects}
    n = len(day.visits)
    pool = [o.id for o in movable]
    rng.shuffle(pool)
    roles = _Roles(pool, day, n, rng)
    rooms = sorted({r.name for r in world.apartment.rooms})
    layouts: list[dict[int, Any]] = []
    changes: list[dict[str, Any]] = []
    for v in range(n):
        ch: dict[str, Any] = {"visit": v, "moved": [], "removed": [], "added": [], "returned": [], "clutter": []}
        dark: list[str] = rng.choice(rooms, size=min(day.lights_off, len(rooms)), replace=False).tolist() if v else []
        ch["lights_off"] = sorted(str(r) for r in dark)
        if v > 0:
            _moves(world, day, v, n, pool, place, roles, rng, ch)
            _comebacks(world, v, place, roles, rng, ch)
        for oid in place if v > 0 else []:
            was, now = roles.present(oid, v - 1), roles.present(oid, v)
            if was and not now:
                ch["removed"].append(oid)
            elif now and not was and oid not in roles.back:
                ch["added"].append(oid)
        ch["clutter"] = sorted(oid for oid, at in roles.clutter.items() if at == v)
        layouts.append({oid: p for oid, p in place.items() if roles.present(oid, v)})
        changes.append(ch)
    return layouts, changes


def _moves(world, day, v: int, n: int, pool: list[int], place, roles: _Roles, rng, ch) -> None:
    """Up to ``day.moves`` objects of ``pool`` (present before and now) moved before visit ``v``."""
    moved = 0
    for oid in list(pool):
        if moved >= day.moves:
            break
        if rng.uniform() < 0.5 and len(pool) > day.moves * (n - v):
            continue
        o = place[oid]
        within = bool(rng.uniform() < day.within_room)
        q = _move(o, world, {k: p for k, p in place.items() if roles.present(k, v)}, rng, within)
        if q is None:
            continue
        pool.remove(oid)
        place[oid] = q
        ch["moved"].append({"id": oid, "from": o.room, "to": q.room, "onto": q.support.id})
        moved += 1


def _comebacks(world, v: int, place, roles: _Roles, rng, ch) -> None:
    """The objects coming back at visit ``v``: half to the spot they left, half elsewhere."""
    for oid, (_away, at) in sorted(roles.back.items()):
        if at != v:
            continue
        o = place[oid]
        q = None
        if rng.uniform() < 0.5:
            q = _move(o, world, {k: p for k, p in place.items() if roles.present(k, v)}, rng, True)
        same = q is None
        if q is not None:
            place[oid] = q
        p = place[oid]
        ch["returned"].append({"id": oid, "to": p.room, "onto": p.support.id, "same_place": same})
