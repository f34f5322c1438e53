"""Wording of queries: nouns and synonyms, room phrases, candidate predicates and their text.

A candidate is a :class:`~finder.world.queries.qc.Predicate` *and* the sentence that says
exactly that, built together so the text never claims more or less than what
quality control checks. Nouns are chosen so that, within the scene, each denotes
exactly one canonical category (a synonym such as "couch" is used only when no
other category of the scene answers to it), and hard-query nouns never carry a
room word ("kitchen cabinet" is not used to avoid leaking the room).
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass

from finder.scene.model import GTObject, Scene
from finder.world.queries.qc import Clause, Predicate, Ref, SceneGraph

SYNONYMS: dict[str, list[str]] = {
    "sofa": ["couch"],
    "couch": ["sofa"],
    "tv": ["television"],
    "television": ["tv"],
    "refrigerator": ["fridge"],
    "fridge": ["refrigerator"],
    "trash can": ["bin", "wastebasket"],
    "rug": ["carpet"],
    "nightstand": ["bedside table"],
    "bookshelf": ["bookcase"],
    "bookcase": ["bookshelf"],
    "potted plant": ["plant", "houseplant"],
    "plant": ["houseplant"],
    "mug": ["cup"],
    "cup": ["mug"],
    "pillow": ["cushion"],
    "cushion": ["pillow"],
    "picture": ["framed picture"],
    "painting": ["picture"],
    "wall art": ["picture", "painting"],
    "armchair": ["easy chair"],
    "wardrobe": ["closet"],
    "remote": ["remote control"],
    "remote control": ["remote"],
    "laptop": ["notebook computer"],
    "sink": ["basin"],
    "bathtub": ["tub", "bath"],
    "stove": ["cooker"],
    "backpack": ["rucksack"],
    "blanket": ["throw"],
    "office chair": ["desk chair"],
    "desk chair": ["office chair"],
    "dresser": ["chest of drawers"],
    "side table": ["end table"],
    "stool": ["bar stool"],
    "book": ["paperback"],
    "bottle": ["flask"],
}

# Paper Table 8: coarse target profiles, matched on the category's words
_THIN = {
    "book",
    "books",
    "plate",
    "tray",
    "picture",
    "painting",
    "poster",
    "frame",
    "art",
    "mirror",
    "rug",
    "mat",
    "magazine",
    "notebook",
    "laptop",
    "tablet",
    "board",
    "cutting",
    "paper",
    "folder",
    "envelope",
    "placemat",
    "carpet",
    "doormat",
    "photo",
    "calendar",
    "map",
    "menu",
    "keyboard",
}
_SOFT = {
    "pillow",
    "cushion",
    "towel",
    "bag",
    "backpack",
    "blanket",
    "shirt",
    "jacket",
    "coat",
    "clothes",
    "clothing",
    "sweater",
    "hat",
    "scarf",
    "curtain",
    "duvet",
    "quilt",
    "throw",
    "handbag",
    "purse",
    "sock",
    "socks",
    "dress",
    "teddy",
    "plush",
    "robe",
    "sheet",
    "apron",
    "glove",
    "gloves",
}
_LARGE = {
    "bed",
    "sofa",
    "couch",
    "cabinet",
    "table",
    "desk",
    "wardrobe",
    "closet",
    "dresser",
    "shelf",
    "bookshelf",
    "bookcase",
    "armchair",
    "chair",
    "stool",
    "bench",
    "refrigerator",
    "fridge",
    "stove",
    "oven",
    "sink",
    "toilet",
    "bathtub",
    "shower",
    "counter",
    "nightstand",
    "sideboard",
    "tv",
    "television",
    "piano",
    "washing",
    "washer",
    "dryer",
    "dishwasher",
    "radiator",
    "fireplace",
    "door",
    "window",
    "ottoman",
    "cupboard",
    "island",
    "stand",
    "rack",
}


def object_type(o: GTObject) -> str:
    """Table 8 profile of a target: large_fixed | small_clutter | thin_flat | soft."""
    words = set(o.category.replace("-", " ").split())
    if words & _SOFT:
        return "soft"
    if words & _THIN:
        return "thin_flat"
    if o.kind == "furniture" or words & _LARGE:
        return "large_fixed"
    return "small_clutter"


_ORDINALS = ["first", "second", "third", "fourth", "fifth", "sixth"]


class Lexicon:
    """Scene-specific nouns and room/floor phrases."""

    def __init__(self, scene: Scene, graph: SceneGraph):
        self.cats = {o.category for o in graph.objects.values()}
        words = {graph.room_cat[r.name] for r in scene.rooms} | {r.name.replace("_", " ") for r in scene.rooms}
        words |= {re.sub(r"\s*\d+$", "", w) for w in words}
        self.room_words = sorted(w for w in words if w)
        self._room_re = (
            re.compile(r"\b(" + "|".join(map(re.escape, self.room_words)) + r")\b") if self.room_words else None
        )
        floors = sorted({r.floor for r in scene.rooms} or {0})
        self.multi_floor = len(floors) > 1
        self.floor_phrase = {f: f"on the {_ORDINALS[min(k, 5)]} floor" for k, f in enumerate(floors)}
        self.room_phrase = self._room_phrases(scene, graph)

    def _room_phrases(self, scene: Scene, graph: SceneGraph) -> dict[str, str]:
        by_cat: dict[str, list] = {}
        for r in scene.rooms:
            by_cat.setdefault(graph.room_cat[r.name], []).append(r)
        out = {}
        for cat, rooms in by_cat.items():
            rooms.sort(key=lambda r: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", r.name)])
            for k, r in enumerate(rooms, 1):
                same_floor = [q for q in rooms if q.floor == r.floor]
                if len(rooms) == 1:
                    out[r.name] = f"in the {cat}"
                elif self.multi_floor and len(same_floor) == 1:
                    out[r.name] = f"in the {cat} {self.floor_phrase[r.floor]}"
                else:  # several of a kind: number them as a floor plan would
                    out[r.name] = f"in {cat} {k}"
        return out

    def mentions_room(self, text: str) -> bool:
        return bool(self._room_re and self._room_re.search(text))

    def denotes(self, noun: str) -> set[str]:
        """Categories of this scene a person could mean by ``noun``."""
        if noun in self.cats:
            return {noun}
        return {c for c in self.cats if noun in SYNONYMS.get(c, ()) or self._strip_room(c) == noun}

    def _strip_room(self, cat: str) -> str:
        return re.sub(r"\s+", " ", self._room_re.sub("", cat)).strip() if self._room_re else cat

    def noun(self, cat: str, rng: random.Random, hard: bool) -> str | None:
        """A word for ``cat`` that denotes only it here; None if none exists (hard: room-free)."""
        options = [cat] + SYNONYMS.get(cat, []) + [self._strip_room(cat)]
        ok = [
            n for n in dict.fromkeys(options) if n and self.denotes(n) == {cat} and not (hard and self.mentions_room(n))
        ]
        if not ok:
            return None
        return ok[0] if rng.random() < 0.65 else rng.choice(ok)


@dataclass
class Candidate:
    pred: Predicate
    text: str  # core noun phrase, e.g. "the blue mug on the desk"
    label: str  # what quality control balances on, e.g. "on+attribute"
    relation: str | list[str]
    parts: float  # wording complexity (fewer is preferred)


def _np(o: GTObject, noun: str, attrs: set[str]) -> tuple[str, dict[str, str]]:
    stated = {}
    words = []
    if "size" in attrs and o.attributes.get("size") in ("small", "large"):
        stated["size"] = o.attributes["size"]
        words.append(stated["size"])
    if "color" in attrs and o.attributes.get("color"):
        stated["color"] = o.attributes["color"]
        words.append(stated["color"])
    return " ".join(words + [noun]), stated


def simple_candidates(t: int, g: SceneGraph, lex: Lexicon, rng: random.Random) -> list[Candidate]:
    """Room-scoped (or floor-scoped) wordings of ``t``; they name the room by design."""
    o = g.objects[t]
    noun = lex.noun(o.category, rng, hard=False)
    if noun is None or o.room not in lex.room_phrase:
        return []
    out = []
    for attrs, label, rel, parts in (
        ((), "room", "room", 1.0),
        (("color",), "room+attribute", ["room", "attribute"], 2.0),
    ):
        phrase, stated = _np(o, noun, set(attrs))
        if attrs and not stated:
            continue
        out.append(
            Candidate(
                Predicate(target=Ref(category=o.category, attributes=stated), room=o.room),
                f"the {phrase} {lex.room_phrase[o.room]}",
                label,
                rel,
                parts,
            )
        )
    if lex.multi_floor:
        f = g.floor_of(o)
        out.append(
            Candidate(
                Predicate(target=Ref(category=o.category), floor=f),
                f"the {noun} {lex.floor_phrase[f]}",
                "floor",
                "room",
                1.5,
            )
        )
    return out


# the generator's own wording of each relation (the reader's rules are ``finder.language.relations``)
_REL_TEXT: dict[str, list[str]] = {  # keyed by RelationType (tests/language/test_language_relations.py)
    "on": ["on the {a}", "on top of the {a}", "sitting on the {a}"],
    "inside": ["in the {a}", "inside the {a}"],
    "under": ["under the {a}", "beneath the {a}", "underneath the {a}"],
    "near": ["near the {a}", "close to the {a}", "by the {a}"],
    "beside": ["beside the {a}", "at the side of the {a}"],
    "next_to": ["next to the {a}", "right next to the {a}"],
    "against_wall": ["against the wall", "standing against the wall", "pushed against a wall"],
    "between": ["between the {a} and the {b}"],
}


def _target_attributes(o, g: SceneGraph) -> list[tuple[set[str], float]]:
    """The attribute sets a hard wording of ``o`` may state, each with its parts."""
    targets: list[tuple[set[str], float]] = [(set(), 0.0), ({"color"}, 1.0)]
    sizes = {x.attributes.get("size") for x in g.objects.values() if x.category == o.category}
    if len(sizes) > 1:  # "small" only says something when the category comes in several sizes
        targets.append(({"size", "color"}, 2.0))
    return targets


def _clause_options(t: int, g: SceneGraph, rng: random.Random) -> list[tuple[str, list[int]]]:
    """Clause options: (relation, [anchor ids]) that hold for ``t`` in the scene graph (draws from
    ``rng``: the neighbours' order and beside/next to)."""
    options: list[tuple[str, list[int]]] = []
    for rel in ("on", "inside", "under"):
        options += [(rel, [a]) for a in sorted(g.adj[rel].get(t, ()))]
    prox = sorted(g.adj["near"].get(t, ()))
    rng.shuffle(prox)
    for a in prox[:4]:
        rel = rng.choice(["beside", "next_to"]) if a in g.adj["next_to"].get(t, ()) else "near"
        options.append((rel, [a]))
    if g.against_wall(t):
        options.append(("against_wall", []))
    pairs = [
        (a, b)
        for i, a in enumerate(prox[:4])
        for b in prox[i + 1 : 4]
        if g.objects[a].category != g.objects[b].category and g.between(t, a, b)
    ]
    options += [("between", list(p)) for p in pairs[:1]]
    return options


def hard_candidates(t: int, g: SceneGraph, lex: Lexicon, rng: random.Random) -> list[Candidate]:
    """Room-free wordings of ``t`` by attributes and relations, each with its predicate."""
    o = g.objects[t]
    noun = lex.noun(o.category, rng, hard=True)
    if noun is None:
        return []
    targets = _target_attributes(o, g)
    anchor_np: dict[int, list[tuple[str, dict]]] = {}

    def anchors(a: int) -> list[tuple[str, dict]]:
        if a not in anchor_np:
            ao = g.objects[a]
            an = lex.noun(ao.category, rng, hard=True)
            # a furniture target is placed by furniture ("the fridge next to the mug" is not said)
            unfit = an is None or ao.category == o.category or (o.kind == "furniture" and ao.kind != "furniture")
            anchor_np[a] = (
                []
                if unfit or an is None
                else list({p: (p, s) for p, s in (_np(ao, an, set()), _np(ao, an, {"color"}))}.values())
            )
        return anchor_np[a]

    options = _clause_options(t, g, rng)

    def clause_texts(rel: str, ids: list[int]) -> list[tuple[str, Clause, float]]:
        tmpl = rng.choice(_REL_TEXT[rel])
        if not ids:
            return [(tmpl, Clause(relation=rel), 1.0)]
        per = [anchors(a) for a in ids]
        if not all(per):
            return []
        if rel == "between":  # plain anchor nouns only: keeps the sentence readable
            (pa, sa), (pb, sb) = per[0][0], per[1][0]
            refs = [Ref(category=g.objects[i].category, attributes=s) for i, s in zip(ids, (sa, sb))]
            return [(tmpl.format(a=pa, b=pb), Clause(relation=rel, anchors=refs), 2.0)]
        return [
            (
                tmpl.format(a=p),
                Clause(relation=rel, anchors=[Ref(category=g.objects[ids[0]].category, attributes=s)]),
                1.0 + 0.5 * bool(s),
            )
            for p, s in per[0]
        ]

    out: list[Candidate] = []

    def add(attrs: set[str], tparts: float, clauses: list[tuple[str, str, Clause, float]]) -> None:
        phrase, stated = _np(o, noun, attrs)
        if attrs and len(stated) != len(attrs):
            return
        rels = (["attribute"] if stated else []) + [r for r, *_ in clauses]
        if not rels:
            return
        text = " ".join([f"the {phrase}"] + [c for _, c, *_ in clauses])
        out.append(
            Candidate(
                Predicate(target=Ref(category=o.category, attributes=stated), clauses=[c for *_, c, _ in clauses]),
                text,
                "+".join(sorted(set(rels), key=rels.index)),
                rels[0] if len(rels) == 1 else rels,
                tparts + sum(p for *_, p in clauses),
            )
        )

    for attrs, tparts in targets:
        add(attrs, tparts, [])
        for rel, ids in options:
            for text, clause, p in clause_texts(rel, ids):
                add(attrs, tparts, [(rel, text, clause, p)])
    # two-clause wordings: support relation plus a neighbour ("... on the desk next to the laptop")
    sup = [op for op in options if op[0] in ("on", "inside", "under")]
    near = [op for op in options if op[0] in ("near", "beside", "next_to")]
    for (r1, i1), (r2, i2) in [(s, n) for s in sup[:1] for n in near[:2]]:
        c1, c2 = clause_texts(r1, i1), clause_texts(r2, i2)
        if c1 and c2:
            for attrs, tparts in targets[:2]:
                add(attrs, tparts, [(r1, c1[0][0], c1[0][1], c1[0][2]), (r2, c2[0][0], c2[0][1], c2[0][2])])
    return out


_PREFIX = [
    ("{}", ""),
    ("find {}", ""),
    ("where is {}", "?"),
    ("show me {}", ""),
    ("I'm looking for {}", ""),
    ("locate {}", ""),
    ("can you find {}", "?"),
]


def wrap(core: str, rng: random.Random) -> str:
    """The core phrase as a request, with varied openings."""
    tmpl, end = _PREFIX[rng.randrange(len(_PREFIX))]
    return tmpl.format(core) + end
