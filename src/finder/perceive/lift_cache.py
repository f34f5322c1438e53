"""LiftCache: the lifted proposals of one scene, kept across episodes (issue 27, real-resolution cost).

Lifting a mask into 3D points (back-projection, voxel downsampling, clustering) is the costly
part of candidate formation; the same mask on the same frame comes back in later loops, under
other phrases and targets, and in later queries on the same scene. ``GeometricCandidateBuilder``
keeps each detection's proposal here, keyed by its frame, box, mask and the lift settings.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from finder.perceive.candidates import Proposal
    from finder.scene import Scene

LIFT_CACHE_POINTS = 4_000_000  # points of lifted proposals kept across episodes (about 96 MB)


class LiftCache:
    """Lifted proposals (or skips, with their reason) of one scene, least recently used dropped
    past ``max_points`` points.

    A proposal depends only on its detection's frame, box and mask, the lift settings and the
    scene's images, which never change for a frame of one scene object (a live scene's snapshots
    share their ``origin``'s frames), so proposals are kept across episodes on the same scene,
    and all are dropped when a build sees another scene. Skips are kept within an episode only
    (``forget_skips``): a frame's depth may be readable on a later try.
    """

    def __init__(self, max_points: int = LIFT_CACHE_POINTS):
        self.max_points = max_points
        self._scene: weakref.ref | None = None
        self._items: OrderedDict[tuple, tuple[Proposal | None, str]] = OrderedDict()
        self._points = 0

    def __len__(self) -> int:
        return len(self._items)

    def bind(self, scene: Scene) -> None:
        """Use this cache for ``scene``: forget everything when it is another scene."""
        origin = getattr(scene, "origin", scene)
        if self._scene is None or self._scene() is not origin:
            self.clear()
            self._scene = weakref.ref(origin)

    def clear(self) -> None:
        self._items.clear()
        self._points = 0
        self._scene = None

    def get(self, key: tuple) -> tuple[Proposal | None, str] | None:
        hit = self._items.get(key)
        if hit is not None:
            self._items.move_to_end(key)
        return hit

    def put(self, key: tuple, prop: Proposal | None, reason: str) -> None:
        self._items[key] = (prop, reason)
        self._points += len(prop.points) if prop is not None else 0
        while self._points > self.max_points and len(self._items) > 1:
            _, (old, _) = self._items.popitem(last=False)
            self._points -= len(old.points) if old is not None else 0

    def forget_skips(self) -> None:
        for key in [k for k, (p, _) in self._items.items() if p is None]:
            del self._items[key]
