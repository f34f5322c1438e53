"""Where each frame of a scene is, as the router tests it: ``frame_places`` once per scene.

``FramePlaces`` holds ``finder.plan.rooms.frame_places`` for every row of the scene's frame table
and codes each distinct (room name, room type, floor), so that testing a scope (or a demoted
room) costs one test per distinct place and one array lookup per frame, not one Python call per
frame and loop.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from finder.language import vocab as V
from finder.plan.rooms import frame_places

if TYPE_CHECKING:
    from finder.scene import Scene


class FramePlaces:
    """``frame_places`` of every table row, each distinct (room name, room type, floor) coded, so
    a test of a scope runs once per distinct place instead of once per frame."""

    def __init__(self, scene: Scene, grown: FramePlaces | None = None):
        """``grown``: the places of the scene's first rows (a live scene that grew since), kept;
        only the rows after them are placed."""
        start = len(grown.names) if grown is not None else 0
        names, types, floors = frame_places(scene, start)
        prev = grown or _NONE
        self.names: list[str | None] = prev.names + names
        self.types: list[str | None] = prev.types + types
        self.floors: list[int | None] = prev.floors + floors
        self.distinct: list[tuple] = list(prev.distinct)
        code: dict[tuple, int] = {key: i for i, key in enumerate(self.distinct)}
        codes = []
        for key in zip(names, types, floors):
            c = code.get(key)
            if c is None:
                c = code[key] = len(self.distinct)
                self.distinct.append(key)
            codes.append(c)
        self.codes: np.ndarray = np.concatenate([prev.codes, np.asarray(codes, dtype=np.int64)])

    def where(self, test: Callable[[str | None, str | None, int | None], bool]) -> np.ndarray:
        """(N,) bool over table rows: ``test(name, type, floor)`` of each row's place."""
        return np.array([bool(test(*p)) for p in self.distinct], dtype=bool)[self.codes]

    def in_rooms(self, rooms: set[str]) -> np.ndarray:
        """(N,) bool: the row's room name normalises into ``rooms``."""

        def inside(name: str | None, _type: str | None, _floor: int | None) -> bool:
            return bool(name) and V.normalize(name or "") in rooms

        return self.where(inside)


def frame_places_of(scene: Scene) -> FramePlaces:
    """The scene's ``FramePlaces``, built once per frame table and set of rooms (cached on the
    table: a write to a frame, or other rooms, builds them again; a live scene's new frames are
    placed alone, the places of the earlier ones kept)."""
    rooms = tuple(r.model_dump_json() for r in scene.rooms)
    return scene.table.derived(
        ("router.places", rooms), lambda _t: FramePlaces(scene), lambda old, _t, _m: FramePlaces(scene, old)
    )


class _NoPlaces:
    names: list = []
    types: list = []
    floors: list = []
    distinct: list = []
    codes = np.zeros(0, dtype=np.int64)


_NONE = _NoPlaces()
