"""ScopeRouter: executes a ScopePlan, choosing the frames the detector sees this loop (paper App. A).

Order of work, per loop:

1. inventory: every usable frame; with hard scopes only frames whose room/floor match
   (``Frame.room``/``Frame.floor``, or the room whose footprint holds the camera);
2. stride: every ``config.frame_stride``-th frame of each scope's inventory, starting at an
   offset that changes with the loop index (van der Corput order), so loops see new frames;
3. exclusion: frames already explored (``LoopState.explored_frames``, "frames"/"room"
   constraints) and frames looking at explored points/regions are deprioritised: used only
   when nothing fresh is left;
4. budgets: each soft scope gets its frame budget, the global reserve (plus whatever soft
   scopes could not use) covers the rest of the inventory;
5. coverage: an inventory larger than its budget is pose-sampled by farthest-point
   sampling over camera position and viewing direction (seeded by config.seed and the loop).

Never more than ``config.frame_cap`` frames; the result is sorted by frame index.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from finder import vocab as V
from finder.config import StageOptions
from finder.errors import StageError
from finder.geometry import project
from finder.plan.rooms import frame_places
from finder.registry import register
from finder.stages import FrameRouter
from finder.stages import local_frames as local_frames  # re-exported: it lives with the interfaces
from finder.state import ExploredConstraint, LoopState, Scope, SearchPlan

if TYPE_CHECKING:
    from finder.config import FinderConfig
    from finder.scene import Scene


def van_der_corput(n: int, base: int = 2) -> float:
    """n-th element of the base-2 van der Corput sequence: 0, .5, .25, .75, .125 ..."""
    q, denom = 0.0, 1.0
    while n:
        n, r = divmod(n, base)
        denom *= base
        q += r / denom
    return q


def _matches(scope: Scope, name: str | None, rtype: str | None, floor: int | None) -> bool:
    if scope.kind == "floor":
        try:
            return floor is not None and int(scope.name) == floor
        except ValueError:
            return False
    want = V.normalize(scope.name)
    return (name is not None and V.normalize(name) == want) or (rtype is not None and rtype == want)


def _looks_at(
    scene: Scene, frames: Sequence[int], centers: np.ndarray, radii: np.ndarray, max_range: float
) -> set[int]:
    """Frames whose view cone contains any centre (widened by its radius), within ``max_range``."""
    out: set[int] = set()
    if len(centers) == 0:
        return out
    K = scene.color_intrinsics
    for fi in frames:
        uv, z = project(centers, K, scene.frame(fi).pose)
        with np.errstate(invalid="ignore", divide="ignore"):
            margin = np.minimum(K.fx * radii / np.maximum(z, 1e-6), K.width / 2)
            ok = (
                (z > 0)
                & (z <= max_range + radii)
                & (uv[:, 0] >= -margin)
                & (uv[:, 0] < K.width + margin)
                & (uv[:, 1] >= -margin)
                & (uv[:, 1] < K.height + margin)
            )
        if ok.any():
            out.add(fi)
    return out


def coverage_sample(
    features: np.ndarray, k: int, seeds: np.ndarray | None = None, rng: np.random.Generator | None = None
) -> list[int]:
    """Farthest-point sampling: ``k`` row indices of ``features`` (N, D), spread away from ``seeds`` (M, D)."""
    n = len(features)
    if k >= n:
        return list(range(n))
    if k <= 0:
        return []
    d = np.full(n, np.inf)
    if seeds is not None and len(seeds):
        for s in seeds:  # one seed at a time: O(N) memory however many frames are already chosen
            d = np.minimum(d, np.linalg.norm(features - s, axis=1))
        first = int(np.argmax(d))
    else:
        first = int((rng or np.random.default_rng(0)).integers(n))
    chosen = [first]
    d = np.minimum(d, np.linalg.norm(features - features[first], axis=1))
    while len(chosen) < k:
        nxt = int(np.argmax(d))
        chosen.append(nxt)
        d = np.minimum(d, np.linalg.norm(features - features[nxt], axis=1))
    return chosen


@register("router", "scope")
class ScopeRouter(FrameRouter):
    """The default frame router (see module docstring).

    Options: ``direction_weight`` (metres that one unit of viewing-direction difference is
    worth in coverage sampling), ``explored_range`` (how far a camera counts as looking at an
    explored point, metres). After ``route`` the attribute ``last_allocation`` maps each scope
    key (and "global") to the number of frames it contributed, for the loop trace.
    """

    name = "scope"

    class Options(StageOptions):
        direction_weight: float = 1.0
        explored_range: float = 6.0

    def __init__(self, direction_weight: float = 1.0, explored_range: float = 6.0):
        self.direction_weight = direction_weight
        self.explored_range = explored_range
        self.last_allocation: dict[str, int] = {}

    def _features(self, scene: Scene, frames: Sequence[int]) -> np.ndarray:
        poses = np.stack([scene.frame(i).pose for i in frames]) if frames else np.zeros((0, 4, 4))
        return np.concatenate([poses[:, :3, 3], self.direction_weight * poses[:, :3, 2]], axis=1)

    def _tiers(
        self,
        scene: Scene,
        pool: list[int],
        constraints: list[ExploredConstraint],
        explored: set[int],
        names: dict[int, str | None],
    ) -> tuple[list[int], list[int], list[int]]:
        """(fresh, deprioritised, explored) parts of ``pool``, each in pool order."""
        hard_out = set(explored)
        rooms_out = {V.normalize(c.room) for c in constraints if c.kind == "room" and c.room}
        for c in constraints:
            if c.kind == "frames":
                hard_out.update(c.frame_indices)
        pts = [c for c in constraints if c.kind in ("point", "region") and c.center is not None]
        centers = np.array([c.center for c in pts], dtype=float).reshape(-1, 3)
        radii = np.array([c.radius for c in pts], dtype=float)
        rest = [i for i in pool if i not in hard_out]
        looked = _looks_at(scene, rest, centers, radii, self.explored_range)
        soft_out = {i for i in rest if i in looked or ((n := names.get(i)) and V.normalize(n) in rooms_out)}
        return (
            [i for i in rest if i not in soft_out],
            [i for i in rest if i in soft_out],
            [i for i in pool if i in hard_out],
        )

    def routable(self, plan: SearchPlan, scene: Scene) -> list[int]:
        """The frames inside every hard scope (all frames without one)."""
        if not plan.scope_plan.hard_scopes:
            return list(scene.frame_indices)
        return self._inventory(plan, scene, frame_places(scene))

    @staticmethod
    def _inventory(plan: SearchPlan, scene: Scene, places: tuple[list, list, list]) -> list[int]:
        """``routable`` from the frames' (room name, room type, floor), which ``route`` computes once."""
        sp, indices = plan.scope_plan, scene.frame_indices
        if not sp.hard_scopes:
            return list(indices)
        names, types, floors = places
        place = {fi: (n, t, f) for fi, n, t, f in zip(indices, names, types, floors)}
        kinds = {s.kind for s in sp.hard_scopes}
        inventory = [
            i for i in indices if all(any(_matches(s, *place[i]) for s in sp.hard_scopes if s.kind == k) for k in kinds)
        ]
        if not inventory:
            have = sorted({str(n) for n in names if n}) or ["none"]
            raise StageError(
                f"no frame of scene {scene.name!r} lies in the hard scope {', '.join(s.key for s in sp.hard_scopes)}",
                f"frame rooms in this scene: {', '.join(have)}",
            )
        return inventory

    def route(self, plan: SearchPlan, scene: Scene, state: LoopState, config: FinderConfig) -> list[int]:
        sp = plan.scope_plan
        indices = scene.frame_indices
        places = frame_places(scene)
        names, types, floors = places
        place = {fi: (n, t, f) for fi, n, t, f in zip(indices, names, types, floors)}
        inventory = self._inventory(plan, scene, places)
        total = min(config.frame_cap, sp.total_budget or config.frame_cap)
        hard_keys = {s.key for s in sp.hard_scopes}
        room_names = {i: place[i][0] for i in indices}
        explored = set(state.explored_frames)
        offset_v = van_der_corput(state.loop_index)
        rng = np.random.default_rng([config.seed, state.loop_index])
        chosen: list[int] = []
        chosen_set: set[int] = set()
        alloc: dict[str, int] = {}

        def strided(pool: list[int]) -> list[int]:
            step = config.frame_stride
            off = int(offset_v * step) % max(1, min(step, len(pool)))
            return pool[off::step]

        def pick(pool: list[int], budget: int, fallback: bool) -> list[int]:
            pool = [i for i in pool if i not in chosen_set]
            if budget <= 0 or not pool:
                return []
            s = strided(pool)
            fresh_s, dep_s, exp_s = self._tiers(scene, s, sp.explored_constraints, explored, room_names)
            fresh_a, dep_a, exp_a = self._tiers(scene, pool, sp.explored_constraints, explored, room_names)
            # Unexplored strided frames, those away from explored points first; frames that see an
            # explored point still fill what budget is left (the target may stand right beside a
            # rejected candidate). Explored frames only when nothing unexplored is left anywhere.
            tiers = [fresh_s, dep_s] if (fresh_s or dep_s) else [fresh_a, dep_a]
            if fallback and not any(tiers):
                tiers = [exp_s, exp_a]
            out: list[int] = []
            for cand in tiers:
                room = budget - len(out)
                if room <= 0:
                    break
                cand = [c for c in cand if c not in out]
                if not cand:
                    continue
                seeds = self._features(scene, chosen + out) if (chosen or out) else None
                sel = coverage_sample(self._features(scene, cand), min(room, len(cand)), seeds, rng)
                out += [cand[j] for j in sel]
            return out

        for scope in sp.soft_scopes:
            budget = min(sp.frame_budgets.get(scope.key, 0), total - len(chosen))
            pool = [i for i in inventory if _matches(scope, *place[i])]
            got = pick(pool, budget, fallback=False)
            chosen += got
            chosen_set.update(got)
            alloc[scope.key] = len(got)
        # the reserve, unspent soft budget and the hard scopes' budgets all cover the remaining inventory
        got = pick(inventory, total - len(chosen), fallback=not chosen)
        chosen += got
        alloc["global" if not hard_keys else "hard"] = len(got)
        self.last_allocation = alloc
        return sorted(chosen[: config.frame_cap])
