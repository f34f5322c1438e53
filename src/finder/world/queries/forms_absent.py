"""The ``long_description`` and ``absent`` forms of the "forms" query set (:mod:`finder.world.queries.forms`).

``absent``: queries no instance of the scene satisfies; the right answer is "not found". Their
``target_id`` is :data:`ABSENT_TARGET` (-1: Query.target_id is an int) and ``valid_ids`` is
empty; the bench counts one a success exactly when Finder returns no object (status
``not_found``). Four kinds (``form_detail["kind"]``):

- ``category``: a category of finder.language.vocab that no object of the scene has, and that
  is no alternative, confusable or word-sharing relative of a scene category (so "table" is
  never absent beside a "coffee table"); doors, windows, curtains and radiators are never
  used (a recording shows them without annotation). Scoped to a room where the category
  usually is, sometimes to any room or none;
- ``on``: "the X on the Y": X and Y in scope, no X on or in any Y (support graph) and every X
  at least ``absent_gap`` (0.5 m) from every Y, so no looser reading holds either;
- ``next_to``: "the X next to the Y": every X at least ``absent_far`` (1.5 m) from every Y;
- ``room``: "the X in the kitchen": X occurs in the scene, never in the room named.

Every X and Y of a configuration must be visible (anchor views), so its absence can be seen.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from finder.language import vocab as V
from finder.world.queries import forms_wording as fw
from finder.world.queries.basic import Query
from finder.world.queries.phrasing import object_type
from finder.world.queries.qc import Clause, Predicate, Ref, ground
from finder.world.queries.spatial import Item

# a finder.world.queries.forms.FormsWriter (not imported: that module imports this one)
FormsWriter = Any

ABSENT_TARGET = -1  # target_id of an absent query: no instance is meant
ABSENT_KINDS = ("category", "on", "next_to", "room")
NEVER_ABSENT = {"window", "door", "curtain", "radiator", "shelf", "table", "plant", "lamp"}
MATERIALS = {"wood", "metal", "plastic", "glass", "ceramic", "fabric", "leather", "paper", "rubber", "wicker", "stone"}
ABSENT_GAP = 0.5
ABSENT_FAR = 1.5


# ---------------------------------------------------------------- long descriptions


def long_description(w: FormsWriter) -> list[Item]:
    """One description per visible target with a passing hard wording (see the module docstring
    of finder.world.queries.forms)."""
    items: list[Item] = []
    for t in w._visible_targets():
        passing, reasons = w._passing_preds(t)
        if not passing:
            w.drop("long_description", max(sorted(set(reasons)), key=reasons.count) if reasons else "no_wording")
            continue
        pred, _valid, support = w.rng.choice(passing)
        o = w.g.objects[t]
        if "color" not in pred.target.attributes and o.attributes.get("color") and w.rng.random() < 0.7:
            pred = pred.model_copy(deep=True)
            pred.target.attributes["color"] = o.attributes["color"]
        if w.rng.random() < 0.4 and o.room in w.lex.room_phrase:
            pred = pred.model_copy(update={"room": o.room})
        valid = ground(pred, w.g)
        if len(valid) > w.cfg.max_valid or len({w.g.objects[i].room for i in valid}) > 1:
            w.drop("long_description", "ambiguous")
            continue
        if not w.all_seen("long_description", valid):
            continue
        noun, clauses = w.noun(o.category), w._clauses_text(pred)
        if noun is None or clauses is None:
            w.drop("long_description", "no_noun")
            continue
        material = o.attributes.get("material")
        material = material if material in MATERIALS else None
        text, n = fw.long_text(w._target_np(pred, noun), clauses, w.scope_phrase(pred.room) or None, material, w.rng)
        rel = (["room"] if pred.room else []) + [c.relation for c in pred.clauses]
        detail = {"kind": f"clauses{len(pred.clauses)}", "sentences": n, "unverifiable": True}
        items.append(Item("long_description", t, valid, text, rel, pred.room, support, detail, pred))
    return items


# ---------------------------------------------------------------- absent


def absent_categories(scene_cats: set[str]) -> list[str]:
    """Vocabulary categories that no scene category could be taken for (see the module docstring)."""
    words = {x for c in scene_cats for x in c.split()}
    out = []
    for c in V.CATEGORIES:
        if c in scene_cats or c in NEVER_ABSENT or set(c.split()) & words:
            continue
        if any(V.related(c, s) or c in V.confusable(s) or s in V.confusable(c) for s in scene_cats):
            continue
        out.append(c)
    return out


def _category_options(w: FormsWriter) -> list[dict[str, Any]]:
    out = []
    for c in absent_categories({o.category for o in w.scene.objects}):
        likely = [r for r in sorted(w.lex.room_phrase) if w.g.room_cat.get(r) in V.likely_rooms(c)]
        roll = w.rng.random()
        room = w.rng.choice(likely) if likely and roll < 0.6 else None
        if room is None and roll < 0.8 and w.lex.room_phrase:
            room = w.rng.choice(sorted(w.lex.room_phrase))
        out.append({"kind": "category", "x": c, "room": room})
    return out


def _in_scope(w: FormsWriter, cat: str, room: str | None) -> list[int]:
    return [i for i in w.by_cat.get(cat, []) if room is None or w.g.objects[i].room == room]


def _config_holds(w: FormsWriter, kind: str, xs: Sequence[int], ys: Sequence[int]) -> bool:
    """Does any X stand in the relation (or a looser reading of it) to any Y?"""
    g = w.g
    if kind == "on":
        return any(g.objects[x].support in ys or g.gap(x, y) < ABSENT_GAP for x in xs for y in ys)
    return any(g.gap(x, y) < ABSENT_FAR for x in xs for y in ys)


def _config_options(w: FormsWriter) -> list[dict[str, Any]]:
    cats = sorted(w.by_cat)
    out: list[dict[str, Any]] = []
    pairs = [(x, y) for x in cats for y in cats if x != y]
    w.rng.shuffle(pairs)
    for x, y in pairs[:60]:
        kinds = (w.g.objects[w.by_cat[x][0]].kind, w.g.objects[w.by_cat[y][0]].kind)
        kind = "on" if kinds == ("object", "furniture") and w.rng.random() < 0.6 else "next_to"
        rooms = sorted({w.g.objects[i].room for i in w.by_cat[x]} & {w.g.objects[i].room for i in w.by_cat[y]})
        room = w.rng.choice(rooms) if rooms and w.rng.random() < 0.6 else None
        if room is not None and room not in w.lex.room_phrase:
            continue
        xs, ys = _in_scope(w, x, room), _in_scope(w, y, room)
        if not xs or not ys or not all(w.anchor_seen(i) for i in [*xs, *ys]):
            continue
        if _config_holds(w, kind, xs, ys):
            continue
        out.append({"kind": kind, "x": x, "y": y, "room": room})
    for x in cats:
        have = {w.g.objects[i].room for i in w.by_cat[x]}
        free = [r for r in sorted(w.lex.room_phrase) if r not in have]
        if free and all(w.anchor_seen(i) for i in w.by_cat[x]):
            out.append({"kind": "room", "x": x, "room": w.rng.choice(free)})
    return out


def _absent_text(w: FormsWriter, opt: dict[str, Any]) -> str | None:
    scope = w.scope_phrase(opt["room"])
    if opt["kind"] == "category":
        return fw.absent_category_text(opt["x"], scope, w.rng)
    nx = w.noun(opt["x"])
    ny = w.noun(opt["y"]) if "y" in opt else None
    if nx is None or ("y" in opt and ny is None):
        w.drop("absent", "no_noun")
        return None
    return fw.absent_relation_text(opt["kind"], nx, ny, scope, w.rng)


def _absent_query(w: FormsWriter, n: int, opt: dict[str, Any], text: str) -> Query:
    x = opt["x"]
    clauses = [Clause(relation=opt["kind"], anchors=[Ref(category=opt["y"])])] if "y" in opt else []
    if opt["kind"] == "category":
        cat = V.CATEGORIES[x]
        otype = "large_fixed" if cat.size == "large" else "small_clutter"
    else:
        otype = object_type(w.g.objects[w.by_cat[x][0]])
    return Query(
        id=f"{w.scene.name}-fm{n:04d}",
        scene=w.scene.name,
        query=text,
        split="hard",  # the room, where named, is in the text only: no prior narrows the search
        target_id=ABSENT_TARGET,
        valid_ids=[],
        category=x,
        relation=["absent", opt["kind"]],
        object_type=otype,
        predicate=Predicate(target=Ref(category=x), clauses=clauses, room=opt["room"]),
        form="absent",
        form_detail={k: v for k, v in opt.items() if v is not None},
    )


def absent_queries(w: FormsWriter, n_per_form: int, start: int) -> list[Query]:
    """Up to ``n_per_form`` absent queries, the kinds taken in turn; ids numbered from ``start``."""
    by_kind: dict[str, list[dict[str, Any]]] = {k: [] for k in ABSENT_KINDS}
    for opt in _category_options(w) + _config_options(w):
        by_kind[opt["kind"]].append(opt)
    for opts in by_kind.values():
        w.rng.shuffle(opts)
    out: list[Query] = []
    while len(out) < n_per_form and any(by_kind.values()):
        for kind in ABSENT_KINDS:
            if by_kind[kind] and len(out) < n_per_form:
                opt = by_kind[kind].pop()
                text = _absent_text(w, opt)
                if text is not None:
                    out.append(_absent_query(w, start + len(out), opt, text))
    return out
