"""The "forms" query set: generated queries for the language forms of issue 26, derived when read.

Every query is tagged with its form (``Query.form``) and its valid set is computed from the
scene's ground truth (GT boxes, categories, rooms and their polygons, the support graph of
:class:`~finder.world.queries.qc.SceneGraph`) and the visibility QC the other generators use
(every valid instance, not only the target, must be seen in ``min_views`` views; the landmarks
a wording names in ``anchor_min_views``). Wordings come from :mod:`finder.world.queries.forms_wording`.
Scopes are the spatial set's (:meth:`finder.world.queries.spatial._SpatialWriter.scopes`): a
named room (``split="simple"``, the room prior given), or the whole scene for a category in
one room. Forms and their definitions:

- ``purpose``: the target named by its use ("something to sit on in the dining room"); the
  table of purposes and the categories that serve each is :data:`~forms_wording.PURPOSES`.
  Valid set = every instance, in scope, of every category serving the purpose (a room scope
  when they occur in several rooms); dropped when more than ``max_purpose_valid`` (3).
- ``choice``: "which is closer to the sofa, the lamp or the chair?": two instances of
  different categories of one kind (furniture or small objects), each unique in scope,
  compared on box volume (furniture only), vertical extent, or box gap to a landmark unique
  in scope; the spatial set's margins (:class:`SpatialConfig` ``rel_margin`` for volume and
  extent, ``distance_margin`` for gaps). Valid set = the winner.
- ``group``: "the lone X", "one of the pair of Xs", "the middle X of the row", as defined in
  :mod:`finder.world.queries.forms_geometry`. Every instance of the scope must be seen as an
  anchor is (a member in no frame leaves the group undecidable from the recording).
- ``two_hop``: "the X on the Y that stands by the Z": X on Y (support graph) where Y is near
  Z (scene graph ``near``: box gap < ``near_gap``). Valid set = the X in scope on a Y near a Z.
  Kept only when the second hop decides (the one-hop reading "X on a Y" has more instances;
  ``form_detail["kind"]`` "second_hop_decides") or the direct reading "X near a Z" is false for
  the target ("direct_reading_false"); the two kinds are balanced when the quota is drawn. A
  category in several rooms is also scoped to the whole home (valid set in one room); a Y
  whose gap to a Z lies between ``near_gap`` and ``near_gap + hop_clear`` is too close to call.
- ``room_relative``: "the X in the corner / in the middle of the room / against the wall",
  from the room polygon (:func:`forms_geometry.place_state`); only categories whose every
  instance in scope stands on the floor (no support); scope a room, or the whole home for a
  category in several rooms (the valid set then in one room); kept when the valid set is a strict, non-empty subset of the instances in scope.
- ``long_description``: three or more sentences: the target (its size and colour words), its
  checkable clauses (the hard set's relations, and sometimes its room) and one or two details
  no stage measures (its material from the GT attributes, a remark). Valid set = grounding of
  the checkable clauses (:func:`qc.ground`).
- ``absent`` (:mod:`finder.world.queries.forms_absent`): nothing in the scene fits, the right
  answer is "not found". ``target_id`` is -1 and ``valid_ids`` is empty.

Everything is drawn from random streams seeded by the scene name and form, so a scene always
gives the same set. The set is derived from the native scene folder when read
(:func:`load_forms`), so already built suites get it without rendering; it is written as
``forms_queries.jsonl`` beside the scene where that file is missing or differs.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, Field

from finder.scene.model import Scene
from finder.world.queries import forms_absent as fa
from finder.world.queries import forms_geometry as fg
from finder.world.queries import forms_wording as fw
from finder.world.queries.basic import Query, write_derived
from finder.world.queries.forms_absent import ABSENT_TARGET as ABSENT_TARGET  # re-exported
from finder.world.queries.qc import Clause, Predicate, QCConfig, Ref
from finder.world.queries.spatial import Item, SpatialConfig, _SpatialWriter, decisive, measure

FORMS_SET = "forms"
FORMS_VERSION = 1  # bump when the same scene gives other queries
FORMS_FILE = "forms_queries.jsonl"
FORM_NAMES = ("purpose", "choice", "group", "two_hop", "room_relative", "long_description", "absent")


class FormsSet(BaseModel):
    queries: list[Query]
    drops: dict[str, dict[str, int]] = Field(default_factory=dict)  # form -> reason -> count
    available: dict[str, int] = Field(default_factory=dict)


class FormsWriter(_SpatialWriter):
    """The spatial writer's scene graph, visibility, lexicon and scopes, with the new forms."""

    def __init__(self, scene: Scene, seed: int, qc: QCConfig, cfg: SpatialConfig, gcfg: fg.GroupConfig):
        super().__init__(scene, seed, qc, cfg)
        self.gcfg = gcfg
        self.drops = {f: {} for f in FORM_NAMES}
        self.polys = {r.name: r.footprint() for r in scene.rooms if r.polygon or r.box}

    def all_seen(self, form: str, valid: Sequence[int]) -> bool:
        if valid and all(self.seen(i) for i in valid):
            return True
        self.drop(form, "valid_not_visible")
        return False

    # -- purpose
    def purpose(self) -> list[Item]:
        items: list[Item] = []
        for k, (phrasings, cats) in enumerate(fw.PURPOSES):
            ids = [i for c in cats for i in self.by_cat.get(c, [])]
            rooms: dict[str, list[int]] = {}
            for i in ids:
                rooms.setdefault(self.g.objects[i].room or "", []).append(i)
            one_room = len(rooms) == 1
            for room, valid in sorted(rooms.items()):
                named = None if one_room and self.rng.random() < 0.5 else room
                if named is not None and named not in self.lex.room_phrase:
                    continue
                if len(valid) > self.gcfg.max_purpose_valid:
                    self.drop("purpose", "too_many")
                    continue
                if not self.all_seen("purpose", valid):
                    continue
                text = fw.purpose_text(self.rng.choice(phrasings), self.scope_phrase(named))
                served = sorted({self.g.objects[i].category for i in valid})
                detail = {"kind": f"purpose{k}", "categories": served}
                items.append(self._item("purpose", sorted(valid)[0], valid, text, named, detail, "purpose"))
        return items

    # -- choice
    def choice(self) -> list[Item]:
        items: list[Item] = []
        for room in sorted(self.polys):
            cats = sorted(
                c for c, ids in self.by_cat.items() if len([i for i in ids if self.g.objects[i].room == room]) == 1
            )
            pairs = [(a, b) for k, a in enumerate(cats) for b in cats[k + 1 :]]
            self.rng.shuffle(pairs)
            for a, b in pairs[:8]:
                items += self._choice_pair(room, a, b)
        return items

    def _choice_pair(self, room: str, ca: str, cb: str) -> list[Item]:
        (a,) = [i for i in self.by_cat[ca] if self.g.objects[i].room == room]
        (b,) = [i for i in self.by_cat[cb] if self.g.objects[i].room == room]
        oa, ob = self.g.objects[a], self.g.objects[b]
        if oa.kind != ob.kind or not (self.seen(a) and self.seen(b)):
            return []
        named: str | None = room
        if len(self.by_cat[ca]) == len(self.by_cat[cb]) == 1 and self.rng.random() < 0.5:
            named = None
        if named is not None and named not in self.lex.room_phrase:
            return []
        na, nb = self.noun(ca), self.noun(cb)
        if na is None or nb is None:
            self.drop("choice", "no_noun")
            return []
        options: list[tuple[str, str, int | None]] = [("height", self.rng.choice(["max", "min"]), None)]
        if oa.kind == "furniture":
            options.append(("volume", self.rng.choice(["max", "min"]), None))
        y = next(iter(self.landmarks(room, named, ca, oa.kind == "furniture")), None)
        if y is not None and self.g.objects[y].category != cb:
            options.append((self.rng.choice(["near", "far"]), "", y))
        kind, order, y = self.rng.choice(options)
        return self._choice_item(a, b, kind, order, y, named, na, nb)

    def _choice_item(
        self, a: int, b: int, kind: str, order: str, y: int | None, named: str | None, na: str, nb: str
    ) -> list[Item]:
        if y is None:
            va, vb = measure(self.g.objects[a], kind), measure(self.g.objects[b], kind)
            ok = decisive(va, vb, kind, self.cfg)
            win = a if (va > vb) == (order == "max") else b
        else:
            va, vb = self.g.gap(a, y), self.g.gap(b, y)
            ok = abs(va - vb) >= self.cfg.distance_margin
            win = a if (va < vb) == (kind == "near") else b
        if not ok:
            self.drop("choice", "margin")
            return []
        ynoun = self.noun(self.g.objects[y].category) if y is not None else None
        if y is not None and ynoun is None:
            self.drop("choice", "no_noun")
            return []
        text = fw.choice_text(kind, order, na, nb, ynoun, self.scope_phrase(named), self.rng)
        detail: dict[str, Any] = {"kind": f"{kind}:{order}", "pair": [a, b], "values": [round(va, 4), round(vb, 4)]}
        if y is not None:
            detail["landmark_id"] = y
        return [self._item("choice", win, [win], text, named, detail, "choice", [] if y is None else [y])]

    # -- group
    def group(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            for _room, named, ids in self.scopes(cat):
                for kind in ("lone", "pair", "middle"):
                    items += self._group(cat, named, ids, kind)
        return items

    def _group(self, cat: str, named: str | None, ids: list[int], kind: str) -> list[Item]:
        if kind == "lone":
            x, reason = fg.lone_member(self.g, ids, self.gcfg)
            valid = [] if x is None else [x]
        elif kind == "pair":
            valid, reason = fg.pair_members(self.g, ids, self.gcfg)
        else:
            order, reason = fg.row_order(self.g, ids, self.gcfg)
            valid = [order[len(order) // 2]] if order else []
        if not valid:
            if reason not in ("too_few", "none", "count"):
                self.drop("group", f"{kind}:{reason}")
            return []
        if not self.all_seen("group", valid):
            return []
        # the group is read from the recording: a member in no frame makes the answer undecidable
        # from it (a vase hidden behind its twin makes the other vase look lone)
        if not all(self.anchor_seen(i) for i in ids):
            self.drop("group", "member_not_visible")
            return []
        noun = self.noun(cat)
        if noun is None:
            self.drop("group", "no_noun")
            return []
        text = fw.group_text(kind, noun, len(ids), self.scope_phrase(named), self.rng)
        detail = {"kind": kind, "instances": sorted(ids)}
        return [self._item("group", valid[0], valid, text, named, detail, kind)]

    # -- two hops
    def two_hop(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            scopes = self.scopes(cat)
            if len(scopes) > 1:  # a category in several rooms: also the whole home (the chain may decide)
                scopes.append(("", None, list(self.by_cat[cat])))
            for room, named, ids in scopes:
                on = {
                    i: y
                    for i in ids
                    if (y := self.g.objects[i].support) in self.g.objects and self.g.objects[i].support_relation == "on"
                }
                ycats = sorted({self.g.objects[y].category for y in on.values()})
                for ycat in ycats:
                    items += self._two_hop(cat, room, named, ids, on, ycat)
        return items

    def _two_hop(
        self, cat: str, room: str, named: str | None, ids: list[int], on: dict[int, int], ycat: str
    ) -> list[Item]:
        g = self.g
        one = sorted(i for i, y in on.items() if g.objects[y].category == ycat)
        ys = sorted({on[i] for i in one})
        zcats = sorted({g.objects[z].category for y in ys for z in g.adj["near"].get(y, ())} - {cat, ycat})
        out = []
        for zcat in zcats[:3]:
            zs = [z for z, o in g.objects.items() if o.category == zcat and (not room or o.room == room)]
            near = {y: any(z in g.adj["near"].get(y, ()) for z in zs) for y in ys}
            clear = self.qc.near_gap + self.gcfg.hop_clear
            if not zs or any(not near[y] and min(g.gap(y, z) for z in zs) < clear for y in ys):
                self.drop("two_hop", "borderline")
                continue
            valid = [i for i in one if near[on[i]]]
            t = next((i for i in valid if self.seen(i)), None)
            if t is None or len(valid) > self.cfg.max_valid:
                self.drop("two_hop", "too_many" if valid else "none")
                continue
            if len({g.objects[i].room for i in valid}) > 1:
                self.drop("two_hop", "across_rooms")
                continue
            direct = any(z in g.adj["near"].get(t, ()) for z in zs)
            if len(valid) == len(one) and direct:
                self.drop("two_hop", "second_hop_idle")
                continue
            item = self._two_hop_item(t, valid, one, on, zs, named, direct)
            if item is not None:
                out.append(item)
        return out

    def _two_hop_item(
        self,
        t: int,
        valid: list[int],
        one: list[int],
        on: dict[int, int],
        zs: list[int],
        named: str | None,
        direct: bool,
    ) -> Item | None:
        g = self.g
        y = on[t]
        z = min((z for z in zs if z in g.adj["near"].get(y, ())), key=lambda z: g.gap(y, z))
        if not (self.all_seen("two_hop", valid) and self.anchor_seen(y) and self.anchor_seen(z)):
            return None
        nx, ny, nz = (self.noun(g.objects[i].category) for i in (t, y, z))
        if nx is None or ny is None or nz is None:
            self.drop("two_hop", "no_noun")
            return None
        text = fw.two_hop_text(nx, ny, nz, self.scope_phrase(named), self.rng)
        kind = "second_hop_decides" if len(valid) < len(one) else "direct_reading_false"
        detail = {"kind": kind, "one_hop": one, "direct_near": direct, "chain": [t, y, z]}
        pred = Predicate(
            target=Ref(category=g.objects[t].category),
            clauses=[Clause(relation="on", anchors=[Ref(category=g.objects[y].category)])],
            room=named,
        )
        it = self._item("two_hop", t, valid, text, named, detail, ["on", "near"], [y, z])
        it.pred = pred
        return it

    # -- room-relative places
    def room_relative(self) -> list[Item]:
        items: list[Item] = []
        for cat in sorted(self.by_cat):
            scopes = self.scopes(cat)
            if len(scopes) > 1:  # a category in several rooms: also the whole home ("the shelf in the corner")
                scopes.append(("", None, list(self.by_cat[cat])))
            for room, named, ids in scopes:
                floor = [i for i in ids if self.g.objects[i].support is None]  # standing on the floor
                if not floor or len(floor) < len(ids) or any(self.g.objects[i].room not in self.polys for i in ids):
                    continue
                edges = {i: fg.room_edges(self.polys[str(self.g.objects[i].room)]) for i in floor}
                for kind in ("corner", "middle", "wall"):
                    items += self._place(cat, room, named, floor, kind, edges)
        return items

    def _place(
        self, cat: str, room: str, named: str | None, ids: list[int], kind: str, edges: dict[int, Any]
    ) -> list[Item]:
        states = {i: fg.place_state(self.g, i, kind, edges[i], self.gcfg) for i in ids}
        valid = sorted(i for i, s in states.items() if s == "yes")
        if not valid:
            return []
        reason = None
        if "borderline" in states.values():
            reason = "borderline"
        elif len(valid) == len(ids):
            reason = "not_strict_subset"
        elif len(valid) > self.cfg.max_valid:
            reason = "too_many"
        elif len({self.g.objects[i].room for i in valid}) > 1:
            reason = "across_rooms"
        if reason is not None:
            self.drop("room_relative", f"{kind}:{reason}")
            return []
        noun = self.noun(cat)
        if noun is None or not self.all_seen("room_relative", valid):
            return []
        text = fw.room_relative_text(kind, noun, self.scope_phrase(named), self.rng)
        detail = {"kind": kind, "instances": ids, "scope": "room" if room else "home"}
        return [self._item("room_relative", valid[0], valid, text, named, detail, kind)]

    def to_query(self, n: int, it: Item) -> Query:
        return super().to_query(n, it).model_copy(update={"id": f"{self.scene.name}-fm{n:04d}"})


def generate_forms_set(
    scene: Scene,
    seed: int = 0,
    n_per_form: int = 12,
    qc: QCConfig | None = None,
    cfg: SpatialConfig | None = None,
    gcfg: fg.GroupConfig | None = None,
) -> FormsSet:
    """Up to ``n_per_form`` queries of every form of :data:`FORM_NAMES` for ``scene``, with drop counts."""
    w = FormsWriter(scene, seed, qc or QCConfig(), cfg or SpatialConfig(), gcfg or fg.GroupConfig())
    queries: list[Query] = []
    available: dict[str, int] = {}
    for form in FORM_NAMES:
        w.rng = random.Random(f"forms:{seed}:{scene.name}:{form}")
        if form == "absent":
            got = fa.absent_queries(w, n_per_form, len(queries))
            available[form] = len(got)
            queries += got
            continue
        items = fa.long_description(w) if form == "long_description" else getattr(w, form)()
        available[form] = len(items)
        for it in w.pick(items, n_per_form):
            queries.append(w.to_query(len(queries), it))
    drops = {f: dict(sorted(d.items())) for f, d in w.drops.items() if d}
    return FormsSet(queries=queries, drops=drops, available=available)


def _scene_seed(scene_dir: Path) -> int:
    import json

    for p in (scene_dir / "build.json", scene_dir.parent / "build.json"):
        try:
            return int(json.loads(p.read_text())["seed"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return 0


def load_forms(scene_dir: Path | str, n_per_form: int = 12) -> list[Query] | None:
    """The forms set of a native scene folder, derived from its ground truth (no rendering) and
    written as ``forms_queries.jsonl`` beside it where missing or different (skipped where the
    folder cannot be written); None for a folder without a scene."""
    from finder.scene import load_scene

    d = Path(scene_dir)
    if not (d / "scene.json").is_file():
        return None
    queries = generate_forms_set(load_scene(d), _scene_seed(d), n_per_form).queries
    write_derived(d / FORMS_FILE, queries)
    return queries
