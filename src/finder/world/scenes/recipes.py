"""Furnishing recipes: which pieces a room type gets and how they relate to each other.

Each recipe takes a ``RoomFurnisher`` and an RNG. Optional pieces appear with a probability,
so two bedrooms differ; any helper may fail quietly (returns None) when the room is too
small, which simply leaves that piece out.
``furnish`` applies them to every room of an apartment.
"""

from __future__ import annotations

import numpy as np

from finder.world.scenes.furniture import Placed, RoomFurnisher
from finder.world.scenes.layout import Apartment


def _p(rng, prob: float) -> bool:
    return bool(rng.uniform() < prob)


def _long_walls(f: RoomFurnisher) -> list[int]:
    (x0, y0), (x1, y1) = f.inner
    return [0, 2] if x1 - x0 >= y1 - y0 else [1, 3]


def bedroom(f: RoomFurnisher, rng) -> None:
    bed = f.against_wall("bed", front_clear=0.5)
    if bed is None:  # small room: a narrower bed
        bed = f.against_wall("bed", dims=f.dims("bed", (0.95, 1.95, None)), front_clear=0.4)
    f.beside(bed, "nightstand", which=1)
    if _p(rng, 0.7):
        f.beside(bed, "nightstand", which=-1)
    if _p(rng, 0.9):
        f.against_wall("wardrobe", front_clear=0.6)
    if _p(rng, 0.6):
        dresser = f.against_wall("dresser", front_clear=0.5)
        if dresser is not None and _p(rng, 0.5):
            c = (dresser.lo + dresser.hi) / 2  # centred above the dresser
            f.against_wall("mirror", ks=[dresser.k], z=1.15, front_clear=0.0, along=float(c[dresser.k % 2]))
    if _p(rng, 0.35):
        desk = f.against_wall("desk", front_clear=0.0)
        f.facing_piece(desk, "chair", gap=0.02, turn=True)
    if _p(rng, 0.5) and bed is not None:
        c = (bed.lo[:2] + bed.hi[:2]) / 2
        f.try_place(
            "rug",
            c + (bed.hi[:2] - bed.lo[:2]) * 0.25 * np.array([-np.sin(bed.k * np.pi / 2), np.cos(bed.k * np.pi / 2)]),
            bed.k,
            f.dims("rug"),
            front_clear=0.0,
        )
    for cat, prob in (("floor lamp", 0.3), ("potted plant", 0.3), ("armchair", 0.2), ("ottoman", 0.15)):
        if _p(rng, prob):
            (f.corner if cat in ("floor lamp", "potted plant") else f.against_wall)(cat)


def living_room(f: RoomFurnisher, rng) -> None:
    sofa = f.against_wall("sofa", ks=_long_walls(f), front_clear=0.0)
    if sofa is not None:
        table = f.facing_piece(sofa, "coffee table", gap=0.4, turn=False)
        across = (sofa.k + 2) % 4
        c = (sofa.lo[:2] + sofa.hi[:2]) / 2
        stand = f.against_wall("tv stand", ks=[across], along=float(c[sofa.k % 2]), front_clear=0.5)
        if stand is not None:
            dims = f.dims("tv")
            f.try_place(
                "tv",
                (stand.lo[:2] + stand.hi[:2]) / 2,
                stand.k,
                dims,
                z=float(stand.hi[2] - f.room.z0),
                front_clear=0.0,
                support=stand,
                relation="on",
            )
        if table is not None and _p(rng, 0.6):
            w, d, h = f.dims("rug")
            tw = float((table.hi[:2] - table.lo[:2]).max())
            f.try_place("rug", (table.lo[:2] + table.hi[:2]) / 2, table.k, (max(w, tw + 0.6), d, h), front_clear=0.0)
        if _p(rng, 0.7):
            f.beside(sofa, "side table", gap=0.05)
        if _p(rng, 0.5):
            f.against_wall("armchair", front_clear=0.3)
    else:
        f.against_wall("armchair")
    for cat, prob in (
        ("bookshelf", 0.7),
        ("floor lamp", 0.6),
        ("potted plant", 0.6),
        ("cabinet", 0.3),
        ("ottoman", 0.25),
        ("bookshelf", 0.25),
    ):
        if _p(rng, prob):
            (f.corner if cat in ("floor lamp", "potted plant") else f.against_wall)(cat)


def _counter_run(f: RoomFurnisher, k: int, modules: list[str]) -> int:
    (x0, y0), (x1, y1) = f.inner
    lo, hi = (x0, x1) if k % 2 == 0 else (y0, y1)
    cursor, placed = lo, 0
    for cat in modules:
        dims = f.dims(cat)
        while cursor + dims[0] <= hi + 1e-6:
            p = f.try_place(
                cat, f.wall_pos(k, cursor + dims[0] / 2, dims[1]), k, dims, front_clear=0.5, relation="against_wall"
            )
            if p is not None:
                cursor += dims[0]
                placed += 1
                break
            cursor += 0.1
    return placed


def kitchen(f: RoomFurnisher, rng) -> None:
    (x0, y0), (x1, y1) = f.inner
    walls = sorted(range(4), key=lambda k: -((x1 - x0) if k % 2 == 0 else (y1 - y0)) + rng.uniform(0, 0.5))
    first = ["fridge", "kitchen counter", "sink", "kitchen counter", "stove", "kitchen counter", "kitchen counter"]
    if _p(rng, 0.5):
        first = first[::-1]
    k_main = walls[0]
    for k in walls:  # the longest wall that takes most of the run; a failed try is undone
        n_before = len(f.items)
        if _counter_run(f, k, first) >= 4:
            k_main = k
            break
        del f.items[n_before:]
    else:
        _counter_run(f, k_main, first)
    for must in ("fridge", "sink", "stove"):  # every kitchen has these, wherever they fit
        if not any(it.category == must for it in f.items):
            f.against_wall(must, front_clear=0.5)
    if _p(rng, 0.6):
        _counter_run(f, (k_main + 1) % 4 if _p(rng, 0.5) else (k_main + 3) % 4, ["kitchen counter"] * 3)
    if f.room.area >= 9.0 and _p(rng, 0.7):
        table = f.center("dining table", dims=f.dims("dining table", (rng.uniform(0.9, 1.2), 0.75, None)), jitter=0.4)
        f.around(table, "chair", int(rng.integers(2, 5)))
    if _p(rng, 0.3):
        f.against_wall("cabinet", front_clear=0.5)


def bathroom(f: RoomFurnisher, rng) -> None:
    if _p(rng, 0.85):
        if f.against_wall("bathtub", front_clear=0.3) is None:  # small bathroom: a short tub
            f.against_wall("bathtub", dims=f.dims("bathtub", (1.4, 0.7, None)))
    f.against_wall("toilet", front_clear=0.5)
    sink = f.against_wall("sink", dims=f.dims("sink", (rng.uniform(0.6, 0.8), 0.48, 0.85)), front_clear=0.5)
    if sink is not None:
        c = (sink.lo[:2] + sink.hi[:2]) / 2
        f.against_wall("mirror", ks=[sink.k], z=1.25, front_clear=0.0, along=float(c[sink.k % 2]))
    if _p(rng, 0.4):
        f.against_wall("washing machine", front_clear=0.5)
    if _p(rng, 0.3):
        f.against_wall("cabinet", dims=f.dims("cabinet", (0.6, 0.35, None)), front_clear=0.4)


def office(f: RoomFurnisher, rng) -> None:
    desk = f.against_wall("desk", front_clear=0.0)
    f.facing_piece(desk, "office chair", gap=0.02, turn=True)
    f.against_wall("bookshelf", front_clear=0.5)
    for cat, prob in (
        ("bookshelf", 0.5),
        ("cabinet", 0.5),
        ("floor lamp", 0.4),
        ("potted plant", 0.5),
        ("armchair", 0.25),
        ("rug", 0.3),
    ):
        if _p(rng, prob):
            if cat == "rug":
                f.center("rug")
            else:
                (f.corner if cat in ("floor lamp", "potted plant") else f.against_wall)(cat)


def dining_room(f: RoomFurnisher, rng) -> None:
    table = f.center("dining table")
    if table is None:
        table = f.center("dining table", dims=f.dims("dining table", (1.2, 0.8, None)), jitter=0.5)
    if table is not None and _p(rng, 0.5):
        w = float((table.hi[:2] - table.lo[:2]).max())
        dd = float((table.hi[:2] - table.lo[:2]).min())
        f.try_place("rug", (table.lo[:2] + table.hi[:2]) / 2, table.k, (w + 1.0, dd + 1.0, 0.01), front_clear=0.0)
    f.around(table, "chair", int(rng.integers(4, 7)))
    for cat, prob in (("cabinet", 0.8), ("potted plant", 0.5), ("bookshelf", 0.3), ("floor lamp", 0.3)):
        if _p(rng, prob):
            (f.corner if cat in ("floor lamp", "potted plant") else f.against_wall)(cat)


def hallway(f: RoomFurnisher, rng) -> None:
    f.against_wall("shoe rack", front_clear=0.5)
    for cat, prob in (
        ("coat rack", 0.7),
        ("console table", 0.6),
        ("bench", 0.5),
        ("potted plant", 0.4),
        ("cabinet", 0.3),
    ):
        if _p(rng, prob):
            if cat in ("coat rack", "potted plant"):
                f.corner(cat)
            else:
                f.against_wall(cat, front_clear=0.5)
    if _p(rng, 0.6):
        f.against_wall("mirror", z=1.0, front_clear=0.0)


RECIPES = {
    "bedroom": bedroom,
    "living room": living_room,
    "kitchen": kitchen,
    "bathroom": bathroom,
    "office": office,
    "dining room": dining_room,
    "hallway": hallway,
}


def furnish(apt: Apartment, rng: np.random.Generator) -> list[Placed]:
    """Furniture for every room of ``apt``, each room by the recipe of its type."""
    out: list[Placed] = []
    for room in apt.rooms:
        f = RoomFurnisher(room, rng)
        RECIPES[room.category](f, rng)
        out.extend(f.items)
    return out
