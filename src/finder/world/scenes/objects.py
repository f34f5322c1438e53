"""Small objects on supports: on counters, shelves and beds, inside sinks, under tables, on the
floor against a wall, hanging on a wall.

Each room draws categories from its type's frequency table (``catalog.ROOM_OBJECTS``), so a
kitchen has several mugs and bowls. Colours repeat on purpose: a category already in the
scene reuses one of its colours now and then (same category + same colour in another place),
otherwise draws a fresh one (same category + different colour). ``populate`` finally makes
sure the scene has enough of both kinds of distractor for referring expressions to matter.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from finder.world.scenes.catalog import OBJECTS, ROOM_OBJECTS, color_rgb
from finder.world.scenes.furniture import Placed, RoomFurnisher, _overlap, instantiate, transform
from finder.world.scenes.layout import Apartment, RoomPlan
from finder.world.scenes.meshes import Surface
from finder.world.scenes.shapes import build_object

FRONTED = {"laptop", "monitor", "picture frame", "clock", "speaker", "microwave", "toaster", "keyboard", "tv"}
RELATION = {"on": "on", "inside": "inside", "under": "under"}


class RoomObjects:
    """Where objects can go in one room, and what is already there."""

    def __init__(self, room: RoomPlan, furniture: list[Placed], rng: np.random.Generator):
        self.room, self.rng = room, rng
        self.furniture = [p for p in furniture if p.room == room.name]
        rf = RoomFurnisher(room, rng)
        self.blocks, self.inner = rf.blocks, rf.inner  # doorways and windows stay free
        self.holders: list[tuple[Surface, Placed | None]] = [(s, p) for p in self.furniture for s in p.surfaces]
        self.objects: list[Placed] = []

    def choices(self, cat: str, h: float, tags=None) -> list[tuple[Surface | str, Placed | None]]:
        spec = OBJECTS[cat]
        out: list = [(s, p) for s, p in self.holders if s.tag in (tags or spec.supports) and s.clear >= h]
        if tags:
            return out
        if spec.floor:
            out += [("wallband", None), ("floor", None)]
        if spec.wall:
            out += [("wall", None)]
        return out

    def _free(self, lo, hi, holder: Placed | None, floor_level: bool) -> bool:
        (x0, y0), (x1, y1) = self.inner
        if lo[0] < x0 or lo[1] < y0 or hi[0] > x1 or hi[1] > y1:
            return False
        for blo, bhi in self.blocks:
            if _overlap(lo, hi, blo, bhi):
                return False
        for p in self.furniture:
            if p is holder or (p.category == "rug" and not floor_level):
                continue
            if _overlap(lo, hi, p.lo - 0.005, p.hi + 0.005):
                return False
        return not any(_overlap(lo, hi, o.lo - 0.01, o.hi + 0.01) for o in self.objects if o is not holder)

    def place(
        self, cat: str, color: str, tries: int = 14, dims=None, tags=None, fronted: bool = False
    ) -> Placed | None:
        """Place one ``cat`` of ``color`` somewhere valid in the room, or return None.

        ``dims`` overrides the drawn size, ``tags`` restricts the supports, ``fronted`` turns the
        object's front the way its holder faces (an upright book shows its spine).
        """
        spec, rng = OBJECTS[cat], self.rng
        s = rng.uniform(0.85, 1.15)
        w, d, h = dims or (round(v * s * rng.uniform(0.92, 1.08), 4) for v in spec.dims)
        options = self.choices(cat, h, tags)
        if not options:
            return None
        rgb = color_rgb(color, rng.uniform(-0.06, 0.06))
        parts, surfaces = build_object(cat, w, d, h, rgb, rng)
        local = np.concatenate([p.mesh.vertices for p in parts])
        # weighted order without replacement: furniture surfaces are preferred over floor and walls
        wts = np.array([1.0 if isinstance(o, Surface) else 0.35 for o, _ in options])
        order = np.argsort(-np.log(rng.uniform(1e-12, 1.0, len(options))) / wts, kind="stable")
        for i in order[:4]:
            where, holder = options[int(i)]
            for _ in range(tries):
                pose = self._pose(where, holder, cat, local, fronted)
                if pose is None:
                    continue
                yaw, pos = pose
                wparts, wsurf, lo, hi = instantiate(parts, surfaces, yaw, pos)
                floor_level = (isinstance(where, str) and where != "wall") or (
                    isinstance(where, Surface) and where.relation == "under"
                )
                if isinstance(where, Surface) and hi[2] > where.z + where.clear:
                    break
                if not self._free(lo, hi, holder, floor_level):
                    continue
                rel: str | None
                if isinstance(where, Surface):
                    rel = RELATION[where.relation]
                else:
                    rel = {"wallband": "against_wall", "wall": "against_wall", "floor": None}[where]
                attrs = {"color": color, "material": spec.material, "size": spec.size}
                p = Placed(
                    cat,
                    "object",
                    self.room.name,
                    color,
                    wparts,
                    wsurf,
                    lo,
                    hi,
                    yaw,
                    attrs,
                    support=holder,
                    relation=rel,
                )
                self.objects.append(p)
                self.holders += [(sf, p) for sf in wsurf]
                return p
        return None

    def _pose(self, where, holder, cat, local, fronted=False):
        rng = self.rng
        fronted = fronted or cat in FRONTED
        if isinstance(where, Surface):
            yaw = (
                (holder.yaw if holder is not None else 0.0) + rng.normal(0, 0.15)
                if fronted
                else rng.uniform(0, 2 * np.pi)
            )
            x0, y0, x1, y1 = where.rect
            z = where.z
        else:
            k = int(rng.integers(4))
            yaw = k * np.pi / 2 + (rng.normal(0, 0.1) if where == "wallband" else 0.0)
            if where == "floor":
                yaw = rng.uniform(0, 2 * np.pi)
            (x0, y0), (x1, y1) = self.inner
            z = self.room.z0
        R = transform(yaw, (0, 0, 0))[:2, :2]
        xy = local[:, :2] @ R.T
        lo, hi = xy.min(0), xy.max(0)
        if where in ("wallband", "wall"):
            band = 0.005
            # back against wall k: the rotated footprint touches the inner wall line
            along_lo, along_hi = (x0, x1) if k % 2 == 0 else (y0, y1)
            a = rng.uniform(along_lo + 0.05, along_hi - 0.05)
            p = np.zeros(2)
            if k == 0:
                p = np.array([a, y0 - lo[1] + band])
            elif k == 2:
                p = np.array([a, y1 - hi[1] - band])
            elif k == 3:
                p = np.array([x0 - lo[0] + band, a])
            else:
                p = np.array([x1 - hi[0] - band, a])
            if where == "wall":
                z = self.room.z0 + rng.uniform(1.35, 1.75)
            return yaw, (p[0], p[1], z)
        ax, bx = x0 - lo[0], x1 - hi[0]
        ay, by = y0 - lo[1], y1 - hi[1]
        if ax > bx or ay > by:
            return None
        return yaw, (rng.uniform(ax, bx), rng.uniform(ay, by), z)


def _color_for(cat: str, scene: list[Placed], rng) -> str:
    spec = OBJECTS[cat]
    used = sorted({o.color for o in scene if o.category == cat})
    if used and rng.uniform() < 0.3:
        return used[int(rng.integers(len(used)))]
    return spec.colors[int(rng.integers(len(spec.colors)))]


def populate(apt: Apartment, furniture: list[Placed], per_room: float, rng: np.random.Generator) -> list[Placed]:
    """Small objects for every room, plus distractors; returned in placement order."""
    rooms = [RoomObjects(r, furniture, rng) for r in apt.rooms]
    placed: list[Placed] = []
    for ro in rooms:
        table = ROOM_OBJECTS[ro.room.category]
        cats = sorted(table)
        wts = np.array([table[c] for c in cats], dtype=float)
        n = max(2, int(round(per_room * np.clip(ro.room.area / 12.0, 0.6, 1.6))) + int(rng.integers(-2, 3)))
        for _ in range(n):
            for _attempt in range(3):
                cat = cats[int(rng.choice(len(cats), p=wts / wts.sum()))]
                p = ro.place(cat, _color_for(cat, placed, rng))
                if p is not None:
                    placed.append(p)
                    break
        for _shelf in [p for p in ro.furniture if p.category == "bookshelf"]:  # shelves hold rows of books
            for _ in range(int(rng.integers(1, 5))):
                dims = (
                    round(rng.uniform(0.03, 0.05), 4),
                    round(rng.uniform(0.15, 0.2), 4),
                    round(rng.uniform(0.2, 0.26), 4),
                )
                color = _color_for("book", placed, rng)
                p = ro.place("book", color, dims=dims, tags=("shelf",), fronted=True)
                if p is not None:
                    placed.append(p)
    _ensure_distractors(rooms, placed, rng)
    return placed


def _ensure_distractors(rooms: list[RoomObjects], placed: list[Placed], rng, n_diff: int = 3, n_same: int = 2) -> None:
    """At least ``n_diff`` categories with two colours and ``n_same`` with a repeated colour."""
    for _ in range(20):
        by_cat: dict[str, list[Placed]] = {}
        for o in placed:
            by_cat.setdefault(o.category, []).append(o)
        diff = [c for c, os in by_cat.items() if len({o.color for o in os}) >= 2]
        same = [c for c, os in by_cat.items() if max(Counter(o.color for o in os).values()) >= 2]
        if len(diff) >= n_diff and len(same) >= n_same:
            return
        want_same = len(same) < n_same
        pool = sorted(c for c in by_cat if (c not in same if want_same else c not in diff))
        if not pool:
            return
        cat = pool[int(rng.integers(len(pool)))]
        first = by_cat[cat][0]
        others = [c for c in OBJECTS[cat].colors if c != first.color]
        color = first.color if want_same or not others else others[int(rng.integers(len(others)))]
        for i in rng.permutation(len(rooms)):
            p = rooms[int(i)].place(cat, color)
            if p is not None:
                placed.append(p)
                break
