"""Moving a small object of a generated apartment to a free spot on another surface (the layout
changes between the visits of a recorded day: :mod:`finder.world.days.visits`,
:mod:`finder.world.days.ranged`)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np


def _translate(p, delta: np.ndarray, room: str, support, relation: str | None):
    """A copy of Placed ``p`` moved by ``delta`` (its parts and surfaces follow)."""
    from finder.world.scenes.meshes import Part, Surface

    q = copy.copy(p)
    parts = []
    for part in p.parts:
        m = part.mesh.copy()
        m.apply_translation(delta)
        parts.append(Part(m, part.rgb, part.mat))
    q.parts = parts
    q.surfaces = [
        Surface(
            s.tag,
            s.relation,
            (s.rect[0] + delta[0], s.rect[1] + delta[1], s.rect[2] + delta[0], s.rect[3] + delta[1]),
            s.z + delta[2],
            s.clear,
        )
        for s in p.surfaces
    ]
    q.lo, q.hi = p.lo + delta, p.hi + delta
    q.room, q.support, q.relation = room, support, relation
    return q


def _overlap(lo, hi, blo, bhi) -> bool:
    return bool(np.all(lo[:2] < bhi[:2]) and np.all(blo[:2] < hi[:2]))


def _try_move(obj, furniture, layout: dict[int, Any], rng: np.random.Generator):
    """``obj`` moved to a free spot on an "on" surface of other furniture, or None."""
    from finder.world.scenes.catalog import OBJECTS

    spec = OBJECTS.get(obj.category)
    tags = set(spec.supports) if spec is not None else set()
    size = obj.hi - obj.lo
    holders = [(s, f) for f in furniture for s in f.surfaces if s.relation == "on" and (not tags or s.tag in tags)]
    holders = [(s, f) for s, f in holders if f is not obj.support and s.clear >= size[2]]
    if not holders:
        return None
    # another room first: a move that changes the room makes "which room" questions temporal
    order = sorted(rng.permutation(len(holders)).tolist(), key=lambda i: holders[int(i)][1].room == obj.room)
    for i in order[:10]:
        s, f = holders[int(i)]
        x0, y0, x1, y1 = s.rect
        if x1 - x0 < size[0] + 0.04 or y1 - y0 < size[1] + 0.04:
            continue
        for _ in range(8):
            lo = np.array(
                [rng.uniform(x0 + 0.02, x1 - 0.02 - size[0]), rng.uniform(y0 + 0.02, y1 - 0.02 - size[1]), s.z]
            )
            hi = lo + size
            if any(_overlap(lo, hi, o.lo - 0.02, o.hi + 0.02) for o in layout.values() if o.support is f):
                continue
            return _translate(obj, lo - obj.lo, f.room, f, "on")
    return None


def movable_objects(world) -> list:
    """The objects a day may move: small objects standing on furniture that hold nothing themselves."""
    holders_of = {o.support.id for o in world.objects if o.support is not None}
    return [
        o
        for o in world.objects
        if o.kind == "object" and o.support is not None and o.support.kind == "furniture" and o.id not in holders_of
    ]
