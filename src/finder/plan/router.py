"""ScopeRouter: executes a ScopePlan, choosing the frames the detector sees this loop (paper App. A).

Order of work, per loop:

1. inventory: every usable frame; with hard scopes only frames whose room/floor match
   (``Frame.room``/``Frame.floor``, or the room whose footprint holds the camera);
2. stride: every ``config.frame_stride``-th frame of each scope's inventory, starting at an
   offset that changes with the loop index (van der Corput order), so loops see new frames;
3. exclusion: frames already explored (``LoopState.explored_frames``, "frames"/"room"
   constraints) and frames looking at explored points/regions are deprioritised: used only
   when nothing fresh is left;
4. budgets: follow-ups first (fresh views of the judge's follow-up candidates, at most a third
   of the total; with no primary seen yet, views around support candidates: "rescue"), then
   each of several hard rooms and each soft scope gets at most its frame budget; the global
   reserve (plus whatever the scopes could not use) covers the rest of the inventory. The
   plan's ``support:local`` budget is kept out of the route for candidate-local supports
   (``support_frames``), so routed and support frames together never exceed ``frame_cap``;
5. coverage: an inventory larger than its budget is pose-sampled by farthest-point
   sampling over camera position and viewing direction (seeded by config.seed and the loop).

Never more than ``config.frame_cap`` frames; the result is sorted by frame index.

Cost: nothing here loops over frames in Python. Frame places (``frame_places``) and coverage
features are computed once per scene (cached on its frame table), scope tests run once per
distinct (room, type, floor), and view tests are batched over frames
(``finder.scene.views``), so a loop over a day-long recording of 100,000 frames routes in a
fraction of a second, with the same frames as a per-frame loop would choose.

Hints (``finder.plan.hints``): preference "phrase" re-routes the previous loop's frames (only
the phrases change), and so does a new reading of the primary's word (the planner looks for
another category there: "sideboard", then cabinet); "routing"/"both" route fresh frames only;
deprioritized candidates demote the frames that see them; every hint read is one line of
``hint_effects``. With ``config.feedback`` False (No Feedback) neither explored frames nor
the loop's exploration schedule steer the route: a later loop repeats the first one's routing.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.config import StageOptions, configure
from finder.errors import RequestError
from finder.language import vocab as V
from finder.plan.hints import EXPLORED_KINDS, SUPPORT_BUDGET_KEY, effect
from finder.plan.places import FramePlaces, frame_places_of
from finder.registry import register
from finder.scene.views import frames_viewing, looking_at
from finder.stages import FrameRouter
from finder.stages import local_frames as local_frames  # re-exported: it lives with the interfaces
from finder.state import Candidate, ExploredConstraint, HintEffect, LoopState, Scope, SearchPlan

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
    if len(centers) == 0 or not frames:
        return set()
    sees = looking_at(scene, scene.table.rows_of(frames), centers, radii, max_range)
    return set(np.asarray(frames, dtype=np.int64)[sees].tolist())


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

    class Options(StageOptions):
        direction_weight: float = 1.0
        explored_range: float = 6.0

    def __init__(self, config: ScopeRouter.Options | None = None, /, **options: Any):
        c = configure(ScopeRouter.Options, config, options)
        self.direction_weight = c.direction_weight
        self.explored_range = c.explored_range
        self.last_allocation: dict[str, int] = {}
        self.hint_effects: list[HintEffect] = []  # what the judge's hints changed in the last route
        self._previous: list[int] = []  # the last route's frames (re-routed for a "phrase" preference)
        self._routed: list[int] = []

    def _features(self, scene: Scene, frames: Sequence[int]) -> np.ndarray:
        """(len(frames), 6) coverage features: camera position and weighted viewing direction."""
        dw = self.direction_weight

        def rows(t, start: int = 0) -> np.ndarray:
            return np.concatenate([t.positions[start:], dw * t.forwards[start:]], axis=1)

        every = scene.table.derived(  # a live scene grows it by the new frames' rows (FrameTable.derived)
            ("router.features", dw), rows, lambda old, t, m: np.concatenate([old, rows(t, m)])
        )
        return every[scene.table.rows_of(frames)] if len(frames) else np.zeros((0, 6))

    def _tiers(
        self,
        scene: Scene,
        pool: list[int],
        constraints: list[ExploredConstraint],
        explored: set[int],
        places: FramePlaces | None,
    ) -> tuple[list[int], list[int], list[int]]:
        """(fresh, deprioritised, explored) parts of ``pool``, each in pool order (``places``:
        the frames' rooms, for "room" constraints; None: no room is demoted)."""
        hard_out = set(explored)
        rooms_out = {V.normalize(c.room) for c in constraints if c.kind == "room" and c.room}
        for c in constraints:
            if c.kind == "frames":
                hard_out.update(c.frame_indices)
        pts = [c for c in constraints if c.kind in ("point", "region") and c.center is not None]
        centers = np.array([c.center for c in pts], dtype=float).reshape(-1, 3)
        radii = np.array([c.radius for c in pts], dtype=float)
        frames = np.asarray(pool, dtype=np.int64)
        hard = np.isin(frames, np.fromiter(hard_out, dtype=np.int64, count=len(hard_out)))
        rest = frames[~hard]
        rows = scene.table.rows_of(rest)
        soft = looking_at(scene, rows, centers, radii, self.explored_range)
        if rooms_out and places is not None:
            soft |= places.in_rooms(rooms_out)[rows]
        return rest[~soft].tolist(), rest[soft].tolist(), frames[hard].tolist()

    def routable(self, plan: SearchPlan, scene: Scene) -> list[int]:
        """The frames inside every hard scope (all frames without one)."""
        from finder.plan.context import time_filter  # outer harness (issue 14): time window

        if not plan.scope_plan.hard_scopes:
            return time_filter(list(scene.frame_indices), scene, plan.scope_plan.time_window, None)
        return time_filter(
            self._inventory(plan, scene, frame_places_of(scene)), scene, plan.scope_plan.time_window, None
        )

    @staticmethod
    def _inventory(plan: SearchPlan, scene: Scene, places: FramePlaces) -> list[int]:
        """``routable`` from the frames' places (room name, room type, floor)."""
        sp = plan.scope_plan
        if not sp.hard_scopes:
            return scene.frame_indices
        inside = np.ones(len(scene.table), dtype=bool)
        for kind in {s.kind for s in sp.hard_scopes}:  # every kind of hard scope, any scope of a kind
            scopes = [s for s in sp.hard_scopes if s.kind == kind]

            def matches_any(n: str | None, t: str | None, f: int | None, scopes: list[Scope] = scopes) -> bool:
                return any(_matches(s, n, t, f) for s in scopes)

            inside &= places.where(matches_any)
        inventory = scene.table.indices[inside].tolist()
        if not inventory:
            have = sorted({str(n) for n in places.names if n}) or ["none"]
            raise RequestError(  # the request's room / floor fits no frame: bad input (exit 2)
                f"no frame of scene {scene.name!r} lies in the hard scope {', '.join(s.key for s in sp.hard_scopes)}",
                f"frame rooms in this scene: {', '.join(have)}",
            )
        return inventory

    def reset(self) -> None:
        self._previous = []
        self._routed = []

    def route(self, plan: SearchPlan, scene: Scene, state: LoopState, config: FinderConfig) -> list[int]:
        effects: list[HintEffect] = []
        self.hint_effects = effects
        sp = plan.scope_plan
        places = frame_places_of(scene)
        inventory = self._inventory(plan, scene, places)
        from finder.plan.context import time_filter  # outer harness (issue 14): time window

        inventory = time_filter(inventory, scene, sp.time_window, state.loop_index)
        reserved = min(sp.frame_budgets.get(SUPPORT_BUDGET_KEY, 0), config.frame_cap - 1)
        scope_total = sp.total_budget - sp.frame_budgets.get(SUPPORT_BUDGET_KEY, 0)
        total = min(config.frame_cap - reserved, scope_total or config.frame_cap)
        hard_keys = {s.key for s in sp.hard_scopes}
        # No Feedback: nothing carried steers routing (neither explored frames nor hints)
        explored = set(state.explored_frames) if config.feedback else set()
        hints = state.hints if config.feedback and state.loop_index > 0 else None
        seen = state.seen_candidates
        follow = [k for k in (hints.follow_up_candidates if hints else []) if k in seen]
        follow_set = set(follow)
        demote = [k for k in (hints.deprioritized_candidates if hints else []) if k in seen and k not in follow_set]
        constraints = list(sp.explored_constraints) + [
            ExploredConstraint(kind="point", center=seen[k].centroid, radius=0.3, reason=f"deprioritized {k}")
            for k in demote
        ]
        # No Feedback: no exploration schedule either, so a later loop re-runs the same routing
        # (blind repetition; the paper's "No Feedback" clears every carried hint)
        schedule = state.loop_index if config.feedback else 0
        r = _Routing(self, scene, config, places, inventory, constraints, explored, schedule)
        if hints is not None and hints.survey:  # a census: twice the fresh frames of the scopes
            r.stride = max(1, config.frame_stride // 2)
            effects.append(
                effect("survey", f"instances not seen yet decide: frame stride {config.frame_stride} -> {r.stride}")
            )
        if hints is not None:
            self._constraint_effects(scene, inventory, sp.explored_constraints, explored, places, effects)
            if demote:
                self._demote_effect(r, [seen[k].centroid for k in demote], demote, effects)
        again = self._route_again(plan, state, hints, r.in_inventory, total, effects)
        if again is not None:
            return again
        if hints is not None and hints.preference in ("routing", "both"):
            fresh = sum(1 for i in inventory if i not in explored)
            effects.append(
                effect(
                    "preference",
                    f"{hints.preference} -> fresh frames only "
                    f"({len(explored & r.in_inventory)} explored frames held back, {fresh} fresh in the inventory)",
                )
            )
        # follow-ups first: fresh views of the candidates the judge wants to see again
        anchors = follow
        if hints is not None and not follow and not any(c.role == "primary" for c in seen.values()):
            anchors = [k for k, c in seen.items() if c.role == "support"]  # rescue: look around the supports
        if anchors:
            self._route_anchors(r, [seen[k].centroid for k in anchors], anchors, follow, total, effects)
        for scope in sp.hard_scopes:  # per-scope budgets of several hard rooms (one room: the whole budget)
            if len(hard_keys) < 2 or scope.key not in sp.frame_budgets or scope.kind != "room":
                continue
            budget = min(sp.frame_budgets[scope.key], total - len(r.chosen))
            r.take(r.pick(r.in_scope(scope), budget, fallback=False), scope.key)
        for scope in sp.soft_scopes:
            budget = min(sp.frame_budgets.get(scope.key, 0), total - len(r.chosen))
            r.take(r.pick(r.in_scope(scope), budget, fallback=False), scope.key)
        # the reserve, unspent soft budget and the hard scopes' budgets all cover the remaining inventory
        r.take(r.pick(inventory, total - len(r.chosen), fallback=not r.chosen), "global" if not hard_keys else "hard")
        self.last_allocation = r.alloc
        self._previous = self._routed = sorted(r.chosen[:total])
        return list(self._routed)

    def _demote_effect(self, r: _Routing, centroids: list, demote: list[str], effects: list[HintEffect]) -> None:
        """Say how many frames looking at the deprioritized candidates move to the last tier."""
        pts = np.array(centroids, dtype=float)
        n = len(
            _looks_at(
                r.scene,
                [i for i in r.inventory if i not in r.explored],
                pts,
                np.full(len(pts), 0.3),
                self.explored_range,
            )
        )
        effects.append(effect("deprioritized", f"{n} frames looking at {', '.join(demote)} demoted to the last tier"))

    def _route_again(
        self,
        plan: SearchPlan,
        state: LoopState,
        hints: Any,
        in_inventory: set[int],
        total: int,
        effects: list[HintEffect],
    ) -> list[int] | None:
        """The previous loop's frames again when only the phrases change (preference ``phrase``, or
        a new reading of the primary); None otherwise."""
        prev_plan = state.previous_plan if hints is not None else None
        retarget = prev_plan is not None and prev_plan.primary.name != plan.primary.name
        if not (hints is not None and (hints.preference == "phrase" or retarget) and self._previous):
            return None
        again = [i for i in self._previous if i in in_inventory][:total]
        if not again:
            return None
        reading = retarget and hints.preference != "phrase"
        why = f"new reading {plan.primary.name!r}" if reading else "preference: phrase"
        text = f"{why} -> the previous loop's {len(again)} frames re-routed for the new phrases"
        effects.append(HintEffect(kind="reading" if reading else "preference", text=text))
        self.last_allocation = {"previous": len(again)}
        self._previous = self._routed = sorted(again)
        return list(self._routed)

    def _route_anchors(
        self,
        r: _Routing,
        centroids: list,
        anchors: list[str],
        follow: list[str],
        total: int,
        effects: list[HintEffect],
    ) -> None:
        """Fresh frames viewing the follow-up candidates (or, rescuing, the support candidates) first."""
        config = r.config
        pts = np.array(centroids, dtype=float)
        budget = min(total // 3, 2 * config.views_per_candidate * len(anchors))
        radius = 0.5 if follow else config.local_support_radius
        near = frames_viewing(r.scene, pts, radius, len(r.inventory), exclude=r.explored)
        near = spaced([i for i in near if i in r.in_inventory], max(1, config.frame_stride // 2), budget)
        r.take(near, "follow_up" if follow else "rescue")
        if follow:
            effects.append(effect("follow_up", f"{len(near)} fresh frames viewing {', '.join(follow)} routed first"))
        elif near:
            effects.append(
                effect("rescue", f"no primary seen yet, {len(near)} frames around support candidates routed first")
            )

    def _constraint_effects(
        self,
        scene: Scene,
        inventory: list[int],
        constraints: list[ExploredConstraint],
        explored: set[int],
        places: FramePlaces,
        effects: list[HintEffect],
    ) -> None:
        """One hint-effect line per kind of explored constraint: the inventory frames it held back."""
        for kind in ("frames", "point", "region", "room"):
            cs = [c for c in constraints if c.kind == kind]
            if not cs:
                continue
            if kind == "frames":
                held = {i for c in cs for i in c.frame_indices} & set(inventory)
                effects.append(effect("explored_frames", f"{len(held)} frames of the inventory excluded (searched)"))
            elif kind == "room":
                rooms = {V.normalize(c.room) for c in cs if c.room}
                n = int(places.in_rooms(rooms)[scene.table.rows_of(inventory)].sum())
                effects.append(effect("explored_room", f"{n} frames of {', '.join(sorted(rooms))} demoted"))
            else:
                pts = [c for c in cs if c.center is not None]
                centers = np.array([c.center for c in pts], dtype=float).reshape(-1, 3)
                radii = np.array([c.radius for c in pts], dtype=float)
                rest = [i for i in inventory if i not in explored]
                n = len(_looks_at(scene, rest, centers, radii, self.explored_range))
                effects.append(
                    effect(EXPLORED_KINDS[kind], f"{n} fresh frames looking at {len(pts)} {kind}(s) demoted")
                )

    def support_frames(
        self, plan: SearchPlan, scene: Scene, state: LoopState, config: FinderConfig, primaries: list[Candidate]
    ) -> list[int]:
        """Frames for a local_after_primary support: the routed frames that view the primary
        candidates (already counted in the cap), then new views of them, at most the plan's
        ``support:local`` budget and never past ``frame_cap`` with the routed frames, at least
        ``frame_stride`` indices apart."""
        if not primaries:
            return []
        pts = np.array([c.centroid for c in primaries], dtype=float)
        routed = set(self._routed)
        left = config.frame_cap - len(routed)  # a plan without a support budget: what the cap leaves
        budget = min(plan.scope_plan.frame_budgets.get(SUPPORT_BUDGET_KEY, left), left)
        inside = frames_viewing(scene, pts, config.local_support_radius, len(routed), only=routed)
        new = frames_viewing(scene, pts, config.local_support_radius, len(scene), exclude=routed)
        return sorted(set(inside) | set(spaced(new, config.frame_stride, max(0, budget))))


def spaced(frames: list[int], gap: int, k: int) -> list[int]:
    """At most ``k`` of ``frames`` (sorted), each at least ``gap`` indices from the previous one,
    spread evenly over the candidates that pass the gap."""
    out: list[int] = []
    for f in sorted(frames):
        if not out or f - out[-1] >= gap:
            out.append(f)
    if k <= 0:
        return []
    if len(out) <= k:
        return out
    pick = np.unique(np.linspace(0, len(out) - 1, k).round().astype(int))
    return [out[i] for i in pick]


class _Routing:
    """One ``ScopeRouter.route`` call: the inventory, what is explored, the frames chosen so far per
    budget key, and how a pool of frames is sampled (strided from this loop's offset, in tiers)."""

    def __init__(
        self,
        router: ScopeRouter,
        scene: Scene,
        config: FinderConfig,
        places: FramePlaces,
        inventory: list[int],
        constraints: list[ExploredConstraint],
        explored: set[int],
        schedule: int,
    ):
        self.router, self.scene, self.config, self.places = router, scene, config, places
        self.inventory, self.constraints, self.explored = inventory, constraints, explored
        self.in_inventory = set(inventory)
        self.inventory_rows = scene.table.rows_of(inventory)
        self.stride = config.frame_stride  # halved for a survey (``NextLoopHints.survey``)
        self.offset_v = van_der_corput(schedule)
        self.rng = np.random.default_rng([config.seed, schedule])
        self.chosen: list[int] = []
        self.chosen_set: set[int] = set()
        self.alloc: dict[str, int] = {}

    def in_scope(self, scope: Scope) -> list[int]:
        """The inventory's frames inside ``scope``, in inventory order."""
        inside = self.places.where(lambda n, t, f: _matches(scope, n, t, f))[self.inventory_rows]
        return np.asarray(self.inventory, dtype=np.int64)[inside].tolist()

    def strided(self, pool: list[int]) -> list[int]:
        step = self.stride
        off = int(self.offset_v * step) % max(1, min(step, len(pool)))
        return pool[off::step]

    def pick(self, pool: list[int], budget: int, fallback: bool) -> list[int]:
        pool = [i for i in pool if i not in self.chosen_set]
        if budget <= 0 or not pool:
            return []
        router, scene, chosen = self.router, self.scene, self.chosen
        fresh_s, dep_s, exp_s = router._tiers(scene, self.strided(pool), self.constraints, self.explored, self.places)
        # Unexplored strided frames, those away from explored points first; frames that see an
        # explored point still fill what budget is left (the target may stand right beside a
        # rejected candidate). Explored frames only when nothing unexplored is left anywhere.
        tiers = [fresh_s, dep_s]
        if not (fresh_s or dep_s):  # the whole pool's tiers, only when the strided ones are empty
            fresh_a, dep_a, exp_a = router._tiers(scene, pool, self.constraints, self.explored, self.places)
            tiers = [fresh_a, dep_a]
            if fallback and not any(tiers):
                tiers = [exp_s, exp_a]
        out: list[int] = []
        out_set: set[int] = set()
        for cand in tiers:
            room = budget - len(out)
            if room <= 0:
                break
            cand = [c for c in cand if c not in out_set]
            if not cand:
                continue
            seeds = router._features(scene, chosen + out) if (chosen or out) else None
            sel = coverage_sample(router._features(scene, cand), min(room, len(cand)), seeds, self.rng)
            got = [cand[j] for j in sel]
            out += got
            out_set.update(got)
        return out

    def take(self, got: list[int], key: str) -> None:
        self.chosen.extend(got)
        self.chosen_set.update(got)
        self.alloc[key] = self.alloc.get(key, 0) + len(got)
