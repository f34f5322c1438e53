"""The scene's rooms and floors as the planner and the router see them.

A scene names rooms in two ways: room footprints (``Scene.rooms``) and per-frame labels
(``Frame.room``/``Frame.floor``). Both count; a frame without a label is placed by the room
footprint that holds its camera. Room words resolve to scene room names by exact name
("bedroom 2" ~ "bedroom_2"), then by number in floor-plan order ("kitchen 2": the second
kitchen), then by room type ("the bedroom": every bedroom).

Room words (``room_kind``): the room types of ``finder.language.vocab`` and their aliases, and any word
WordNet reads as a room of a home (``finder.language.senses.wordnet_room``: attic, pantry, loft,
storeroom, game room), which is its own room type. A query's room word the scene has no room
for is refused like ``--room`` (``RulePlanner``), however the scene names its rooms.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

import numpy as np

from finder.geometry import room_of
from finder.language import vocab as V
from finder.language.senses import wordnet_room

if TYPE_CHECKING:
    from finder.scene import Scene

RoomRow = tuple[str, "str | None", "int | None"]  # (name, room type, floor)


def room_kind(text: str) -> str | None:
    """The room type a room word or scene room name means ("lounge" -> "living room", "kitchen_2"
    -> "kitchen", "attic 2" -> "attic"), None for a word that names no room: ``finder.language.vocab``'s
    room types first, then WordNet's rooms (``wordnet_room``), each its own type."""
    rt = V.room_type(text)
    if rt is not None:
        return rt
    base = re.sub(r"(\s*\d+)+$", "", V.normalize(text)).strip()  # "attic 2" -> "attic"
    return base if base and wordnet_room(base) else None


def scene_rooms(scene: Scene) -> list[RoomRow]:
    """(name, room type, floor) of every room the scene knows: its footprints plus frame labels."""
    out: dict[str, RoomRow] = {}
    for r in scene.rooms:
        out[r.name] = (r.name, room_kind(r.category or r.name) or (r.category and V.normalize(r.category)), r.floor)
    t = scene.table  # the frames' labels as columns: each distinct (room, floor) pair once, in frame order
    for room, floor in dict.fromkeys(zip(t.rooms.as_list(), t.floors.as_list())):
        if room and room not in out:
            out[room] = (room, room_kind(room), floor)
    return list(out.values())


def scene_floors(scene: Scene) -> set[int]:
    """Storeys the scene knows about (empty: no floor information)."""
    floors = {r.floor for r in scene.rooms} | {x for x in scene.table.floors.present() if x is not None}
    return {int(x) for x in floors if x is not None}


def resolve_room(word: str, rooms: list[RoomRow]) -> list[str]:
    """Scene room names meant by ``word`` (see module docstring for the order of tries)."""
    w = V.normalize(word)
    exact = [n for n, _, _ in rooms if V.normalize(n) == w]
    if exact:
        return exact
    rt = room_kind(word) or w
    same_type = [n for n, t, _ in rooms if t == rt]
    num = re.search(r"(\d+)$", w)
    if num and same_type:  # "kitchen 2": the second kitchen in floor-plan (natural) order
        k = int(num.group(1))
        ordered = sorted(same_type, key=lambda n: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", n)])
        return [ordered[k - 1]] if 1 <= k <= len(ordered) else []
    return same_type


def room_at(position, scene: Scene) -> str | None:
    """Room whose footprint holds a remembered position (None without footprints)."""
    if position is None or not scene.rooms:
        return None
    return room_of(np.asarray([position], dtype=float), scene.rooms, max_distance=0.5)[0]


def frame_places(scene: Scene, start: int = 0) -> tuple[list[str | None], list[str | None], list[int | None]]:
    """Room name, room type and floor of every frame (labels first, else the camera's room footprint),
    from table row ``start`` on (a live scene's new frames)."""
    frames = scene.frames[start:] if start else scene.frames
    names: list[str | None] = [f.room for f in frames]
    missing = [i for i, n in enumerate(names) if n is None]
    if missing and scene.rooms:
        pos = np.stack([frames[i].position for i in missing])
        for i, r in zip(missing, room_of(pos, scene.rooms, max_distance=0.3)):
            names[i] = r
    by_name = {r.name: r for r in scene.rooms}
    types, floors = [], []
    for f, n in zip(frames, names):
        room = by_name.get(n) if n else None
        types.append(room_kind(room.category or room.name) if room else (room_kind(n) if n else None))
        floors.append(f.floor if f.floor is not None else (room.floor if room else None))
    return names, types, floors
