"""The household vocabulary every stage shares: object categories, room types, colour words.

Neutral ground below the planner, perception, evidence and the verifier (``finder.plan``,
``finder.perceive``, ``finder.evidence``, ``finder.verify`` all import it; it imports none
of them):

- categories: each canonical object category with its phrase sets, aliases, size, likely
  rooms and confusable categories, and the name resolution built on them (``normalize``,
  ``singular``, ``canonical``, ``category``, ``related``, ``confusable``, ``likely_rooms``).
  Every category has exactly two phrase sets of exactly two short object phrases: the
  *primary* set (canonical phrase + one synonym or short variant) and an *alternative* set
  used when a later loop retargets phrases (paper App. A: 2 primary phrases, 2 support
  phrases);
- room types: canonical room types and the words that name them (``room_type``,
  ``room_aliases``);
- colour words: base colour names, their aliases and near confusions (``colour_tokens``,
  ``colour_level``), the reading shared by evidence ranking and the verifier.

The planner's own parsing words (attributes, floors, relations) stay in ``finder.language.lexicon``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from finder.state import MatchLevel


# ---------------------------------------------------------------- categories
@dataclass(frozen=True)
class Category:
    """One canonical object category."""

    name: str
    phrases: tuple[str, str]
    alternatives: tuple[str, str]
    aliases: tuple[str, ...] = ()
    size: str = "small"  # small | medium | large: how easily a detector finds it from afar
    rooms: tuple[str, ...] = ()  # likely room types (soft-scope prior)
    confusable: tuple[str, ...] = field(default=())

    @property
    def detectability(self) -> float:
        return {"small": 0.45, "medium": 0.7, "large": 0.9}[self.size]


def _c(name, syn, alts, aliases="", size="small", rooms="", conf=""):
    split = lambda s: tuple(x.strip() for x in s.split(",") if x.strip())  # noqa: E731
    return Category(name, (name, syn), tuple(alts.split(",")), split(aliases), size, split(rooms), split(conf))


# name, synonym, "alt1,alt2", aliases, size, rooms, confusable categories
CATEGORIES: dict[str, Category] = {
    c.name: c
    for c in [
        # ---- small objects
        _c("mug", "coffee mug", "cup,drinking cup", "tea mug", rooms="kitchen,office", conf="cup,bowl,glass"),
        _c("cup", "teacup", "mug,drinking cup", "tea cup", rooms="kitchen,dining room", conf="mug,glass,bowl"),
        _c(
            "glass",
            "drinking glass",
            "tumbler,cup",
            "wine glass,water glass",
            rooms="kitchen,dining room",
            conf="cup,mug,vase",
        ),
        _c(
            "bottle",
            "water bottle",
            "flask,plastic bottle",
            "wine bottle,flask",
            rooms="kitchen",
            conf="vase,jar,glass",
        ),
        _c("vase", "flower vase", "jar,pot", "", rooms="living room", conf="bottle,jar,lamp"),
        _c("jar", "glass jar", "container,canister", "", rooms="kitchen", conf="bottle,vase,mug"),
        _c(
            "book",
            "paperback",
            "novel,hardcover book",
            "hardcover,novel",
            rooms="office,living room,bedroom",
            conf="box,notebook,magazine",
        ),
        _c("notebook", "notepad", "journal,exercise book", "note book", rooms="office", conf="book,magazine"),
        _c("magazine", "journal magazine", "booklet,book", "", rooms="living room", conf="book,notebook"),
        _c("bowl", "serving bowl", "dish,cereal bowl", "salad bowl", rooms="kitchen,dining room", conf="plate,mug,cup"),
        _c("plate", "dinner plate", "dish,saucer", "", rooms="kitchen,dining room", conf="bowl"),
        _c(
            "laptop",
            "notebook computer",
            "computer,laptop computer",
            "macbook",
            rooms="office,bedroom",
            conf="keyboard,monitor,book",
        ),
        _c("remote", "remote control", "tv remote,controller", "remote controller", rooms="living room", conf="phone"),
        _c("pillow", "cushion", "throw pillow,bed pillow", "", rooms="bedroom,living room", conf="towel,blanket"),
        _c("towel", "bath towel", "hand towel,cloth", "", rooms="bathroom", conf="blanket,pillow,rug"),
        _c("blanket", "throw blanket", "quilt,duvet", "throw", rooms="bedroom,living room", conf="towel,pillow"),
        _c(
            "plant",
            "houseplant",
            "flower pot,green plant",
            "flower,flowers,flowerpot",
            rooms="living room",
            conf="vase,potted plant",
        ),
        _c(
            "potted plant",
            "floor plant",
            "plant pot,large plant",
            "pot plant",
            size="medium",
            rooms="living room",
            conf="plant,vase",
        ),
        _c(
            "ball",
            "toy ball",
            "football,rubber ball",
            "soccer ball,basketball",
            rooms="bedroom,living room",
            conf="toy,apple",
        ),
        _c("apple", "fruit", "green apple,piece of fruit", "apples", rooms="kitchen", conf="ball"),
        _c(
            "toy",
            "stuffed animal",
            "teddy bear,plush toy",
            "teddy,plushie",
            rooms="bedroom,living room",
            conf="pillow,box",
        ),
        _c("box", "cardboard box", "container,carton", "storage box", conf="basket,book"),
        _c("basket", "laundry basket", "hamper,wicker basket", "", conf="box,trash can"),
        _c(
            "trash can",
            "garbage bin",
            "waste bin,rubbish bin",
            "trash bin,garbage can,dustbin,bin,wastebasket",
            rooms="kitchen,office",
            conf="basket",
        ),
        _c(
            "lamp",
            "table lamp",
            "desk lamp,light",
            "reading lamp,bedside lamp",
            size="medium",
            rooms="living room,bedroom",
            conf="vase,floor lamp",
        ),
        _c(
            "floor lamp",
            "standing lamp",
            "tall lamp,lamp",
            "standard lamp",
            size="medium",
            rooms="living room",
            conf="lamp,coat rack",
        ),
        _c("clock", "wall clock", "alarm clock,timepiece", "", conf="picture frame,mirror"),
        _c(
            "picture frame",
            "photo frame",
            "photo,framed photo",
            "frame,photograph,framed picture,picture",
            conf="painting,mirror,clock",
        ),
        _c(
            "painting",
            "wall art",
            "picture,poster",
            "artwork",
            size="medium",
            rooms="living room",
            conf="picture frame,mirror",
        ),
        _c("shoe", "sneaker", "boot,footwear", "boots,slipper", rooms="hallway,bedroom", conf="bag"),
        _c("bag", "handbag", "backpack,purse", "tote", rooms="hallway,bedroom", conf="shoe,backpack"),
        _c("backpack", "rucksack", "school bag,bag", "", rooms="hallway,bedroom", conf="bag"),
        _c("candle", "candle holder", "tea light,candlestick", "", rooms="living room,dining room", conf="vase"),
        _c("keyboard", "computer keyboard", "keypad,typing keyboard", "", rooms="office", conf="laptop"),
        _c("mouse", "computer mouse", "wireless mouse,pc mouse", "", rooms="office", conf="phone,remote"),
        _c(
            "monitor",
            "computer monitor",
            "screen,display",
            "computer screen",
            size="medium",
            rooms="office",
            conf="tv,laptop",
        ),
        _c("phone", "cell phone", "smartphone,mobile phone", "cellphone,telephone,mobile", conf="remote"),
        _c("toothbrush", "tooth brush", "brush,electric toothbrush", "", rooms="bathroom", conf="soap"),
        _c("soap", "soap bottle", "soap dispenser,hand soap", "", rooms="bathroom,kitchen", conf="bottle"),
        _c("pan", "frying pan", "skillet,pot", "", rooms="kitchen", conf="pot"),
        _c("pot", "cooking pot", "saucepan,pan", "stock pot", rooms="kitchen", conf="pan,kettle,vase"),
        _c("kettle", "electric kettle", "teapot,tea kettle", "", rooms="kitchen", conf="pot,teapot"),
        _c("teapot", "tea pot", "kettle,tea kettle", "", rooms="kitchen,dining room", conf="kettle,vase"),
        _c("toaster", "bread toaster", "toaster oven,sandwich maker", "", rooms="kitchen", conf="microwave"),
        _c(
            "coffee maker",
            "coffee machine",
            "espresso machine,coffee brewer",
            "",
            rooms="kitchen",
            conf="kettle,toaster",
        ),
        _c("cutting board", "chopping board", "board,wooden board", "", rooms="kitchen", conf="plate"),
        _c("speaker", "loudspeaker", "sound speaker,audio speaker", "", conf="box"),
        _c("tissue box", "tissues", "tissue,napkin box", "", conf="box"),
        # ---- medium / large furniture and fixtures
        _c("bed", "double bed", "mattress,bed frame", "single bed", size="large", rooms="bedroom", conf="sofa"),
        _c("sofa", "couch", "settee,loveseat", "", size="large", rooms="living room", conf="armchair,bed"),
        _c(
            "armchair",
            "lounge chair",
            "recliner,reading chair",
            "arm chair,easy chair",
            size="large",
            rooms="living room",
            conf="sofa,chair",
        ),
        _c(
            "chair",
            "seat",
            "stool,side chair",
            "dining chair,wooden chair",
            size="medium",
            rooms="dining room,kitchen",
            conf="armchair,office chair,stool",
        ),
        _c(
            "office chair",
            "desk chair",
            "swivel chair,computer chair",
            "",
            size="medium",
            rooms="office",
            conf="chair,armchair",
        ),
        _c("stool", "bar stool", "footstool,seat", "", size="medium", rooms="kitchen", conf="chair,ottoman"),
        _c("ottoman", "footrest", "pouf,footstool", "", size="medium", rooms="living room", conf="stool"),
        _c("bench", "seating bench", "settle,long seat", "", size="medium", rooms="hallway", conf="sofa"),
        _c(
            "table",
            "wooden table",
            "tabletop,work table",
            "",
            size="large",
            conf="desk,coffee table,dining table,side table",
        ),
        _c(
            "side table",
            "end table",
            "small table,accent table",
            "",
            size="medium",
            rooms="living room,bedroom",
            conf="nightstand,coffee table,table",
        ),
        _c(
            "console table",
            "hall table",
            "sofa table,narrow table",
            "entry table",
            size="large",
            rooms="hallway,living room",
            conf="side table,desk,tv stand",
        ),
        _c(
            "dining table",
            "kitchen table",
            "table,dinner table",
            "",
            size="large",
            rooms="dining room,kitchen",
            conf="table,desk,coffee table",
        ),
        _c(
            "coffee table",
            "low table",
            "table,center table",
            "",
            size="large",
            rooms="living room",
            conf="table,dining table,tv stand",
        ),
        _c(
            "desk",
            "writing desk",
            "table,computer desk",
            "work desk,office desk",
            size="large",
            rooms="office",
            conf="table,dining table",
        ),
        _c(
            "nightstand",
            "bedside table",
            "night table,bedside cabinet",
            "night stand",
            size="medium",
            rooms="bedroom",
            conf="side table,dresser,cabinet",
        ),
        _c(
            "dresser",
            "chest of drawers",
            "drawer,cabinet",
            "drawers",
            size="large",
            rooms="bedroom",
            conf="cabinet,nightstand,wardrobe",
        ),
        _c("wardrobe", "closet", "armoire,cabinet", "", size="large", rooms="bedroom", conf="cabinet,dresser"),
        _c(
            "bookshelf",
            "bookcase",
            "shelf,shelving unit",
            "book shelf",
            size="large",
            rooms="office,living room",
            conf="shelf,cabinet",
        ),
        _c("shelf", "wall shelf", "shelving,rack", "", size="medium", conf="bookshelf,cabinet"),
        _c(
            "shoe rack",
            "shoe shelf",
            "shoe stand,shoe cabinet",
            "shoe stand",
            size="medium",
            rooms="hallway",
            conf="shelf,bench",
        ),
        _c(
            "coat rack",
            "coat stand",
            "coat hanger,hat stand",
            "coat hook",
            size="medium",
            rooms="hallway",
            conf="floor lamp",
        ),
        _c(
            "cabinet",
            "cupboard",
            "storage cabinet,drawer",
            "",
            size="large",
            rooms="kitchen",
            conf="dresser,wardrobe,nightstand",
        ),
        _c(
            "tv",
            "television",
            "screen,tv screen",
            "telly,tv set",
            size="large",
            rooms="living room,bedroom",
            conf="monitor",
        ),
        _c(
            "tv stand",
            "tv cabinet",
            "media console,entertainment center",
            "tv table,tv unit",
            size="large",
            rooms="living room",
            conf="cabinet,coffee table",
        ),
        _c(
            "counter",
            "countertop",
            "worktop,kitchen worktop",
            "kitchen counter,kitchen island,island",
            size="large",
            rooms="kitchen",
            conf="table,cabinet",
        ),
        _c(
            "sink",
            "wash basin",
            "washbasin,vanity sink",
            "kitchen sink,basin",
            size="large",
            rooms="kitchen,bathroom",
            conf="bathtub",
        ),
        _c("fridge", "refrigerator", "freezer,icebox", "", size="large", rooms="kitchen", conf="cabinet"),
        _c("stove", "cooktop", "range,hob", "cooker", size="large", rooms="kitchen", conf="oven"),
        _c("oven", "wall oven", "stove,range", "", size="large", rooms="kitchen", conf="stove,microwave"),
        _c("microwave", "microwave oven", "oven,toaster oven", "", size="medium", rooms="kitchen", conf="oven,toaster"),
        _c(
            "dishwasher",
            "dish washer",
            "dishwashing machine,washer",
            "",
            size="large",
            rooms="kitchen",
            conf="oven,cabinet",
        ),
        _c(
            "washing machine",
            "washer",
            "laundry machine,dryer",
            "",
            size="large",
            rooms="laundry room,bathroom",
            conf="dishwasher",
        ),
        _c("toilet", "toilet bowl", "commode,wc", "", size="large", rooms="bathroom", conf="sink"),
        _c("bathtub", "bath tub", "tub,bath", "tub,bath", size="large", rooms="bathroom", conf="sink,shower"),
        _c("shower", "shower stall", "shower head,shower cabin", "", size="large", rooms="bathroom", conf="bathtub"),
        _c("rug", "carpet", "mat,floor rug", "doormat", size="large", rooms="living room", conf="towel"),
        _c(
            "mirror",
            "wall mirror",
            "looking glass,vanity mirror",
            "",
            size="medium",
            rooms="bathroom,bedroom",
            conf="picture frame,painting",
        ),
        _c("curtain", "drapes", "window curtain,blind", "curtains,drape", size="large", conf="towel"),
        _c("window", "windowpane", "window frame,glass window", "", size="large", conf="mirror"),
        _c("door", "doorway", "entrance door,wooden door", "", size="large", conf="wardrobe"),
        _c("fireplace", "hearth", "chimney,fire place", "", size="large", rooms="living room", conf="tv stand"),
        _c("piano", "keyboard piano", "upright piano,grand piano", "", size="large", rooms="living room", conf="desk"),
        _c("radiator", "heater", "space heater,heating radiator", "", size="medium", conf="shelf"),
        _c("fan", "ceiling fan", "electric fan,desk fan", "", size="medium", conf="lamp"),
        _c("printer", "office printer", "copier,scanner", "", size="medium", rooms="office", conf="box"),
    ]
}


# ---------------------------------------------------------------- room types
# Canonical room types and the words that name them.
ROOM_TYPES: dict[str, tuple[str, ...]] = {
    "kitchen": ("kitchen", "kitchenette"),
    "living room": ("living room", "livingroom", "lounge", "family room", "sitting room", "tv room"),
    "bedroom": (
        "bedroom",
        "bed room",
        "master bedroom",
        "guest room",
        "guest bedroom",
        "kids room",
        "nursery",
        "childrens room",
    ),
    "bathroom": ("bathroom", "bath room", "restroom", "washroom", "powder room", "lavatory", "toilet room"),
    "office": ("office", "home office", "study", "study room", "workroom", "office room"),
    "hallway": ("hallway", "hall", "corridor", "entryway", "foyer", "entrance hall", "entrance"),
    "dining room": ("dining room", "dining area", "diningroom"),
    "laundry room": ("laundry room", "laundry", "utility room"),
    "garage": ("garage",),
    "balcony": ("balcony", "terrace"),
    "staircase": ("staircase", "stairs", "stairwell"),
}


# ---------------------------------------------------------------- names
_IRREGULAR = {
    "shelves": "shelf",
    "knives": "knife",
    "mice": "mouse",
    "dishes": "dish",
    "boxes": "box",
    "glasses": "glass",
    "benches": "bench",
    "couches": "couch",
    "brushes": "brush",
    "toothbrushes": "toothbrush",
    "watches": "watch",
    "drapes": "drapes",
    "clothes": "clothes",
    "leaves": "leaf",
    "wardrobes": "wardrobe",
    "dresses": "dress",
    "sketches": "sketch",
    "tvs": "tv",
    "people": "person",
    "series": "series",
    "stairs": "stairs",
    "drawers": "drawers",
}


def normalize(text: str) -> str:
    """Lower case, underscores/hyphens/punctuation to spaces, single spaces ("Coffee_Table" -> "coffee table")."""
    text = text.lower().replace("'s", "").replace("’s", "")
    text = re.sub(r"[_\-/]+", " ", text)
    text = re.sub(r"[^a-z0-9 ]+", " ", text)
    return " ".join(text.split())


def singular(word: str) -> str:
    """Singular of one English noun, conservatively (unknown shapes are returned unchanged)."""
    if word in _IRREGULAR:
        return _IRREGULAR[word]
    if len(word) > 3 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 3 and word.endswith("s") and not word.endswith(("ss", "us", "is")):
        return word[:-1]
    return word


def plural(word: str) -> str:
    """Plural of one English noun by the regular rules ("box" -> "boxes", "battery" -> "batteries");
    the synthetic world's wording keeps its own irregular forms (``world.queries.spatial_wording``)."""
    if word.endswith(("s", "x", "ch", "sh")):
        return word + "es"
    if word.endswith("y") and len(word) > 2 and word[-2] not in "aeiou":
        return word[:-1] + "ies"
    return word + "s"


def singular_phrase(text: str) -> str:
    """Normalised phrase with its last word singularised ("coffee mugs" -> "coffee mug")."""
    words = normalize(text).split()
    return " ".join(words[:-1] + [singular(words[-1])]) if words else ""


def _build_alias_table() -> dict[str, str]:
    table: dict[str, str] = {}
    for cat in CATEGORIES.values():
        for p in (cat.name, cat.phrases[1], *cat.aliases):
            table.setdefault(singular_phrase(p), cat.name)
    for cat in CATEGORIES.values():  # canonical names always win ("notebook" is the notebook category)
        table[singular_phrase(cat.name)] = cat.name
    return table


ALIASES: dict[str, str] = _build_alias_table()
_ROOM_ALIASES: dict[str, str] = {normalize(a): rt for rt, names in ROOM_TYPES.items() for a in names}


def canonical(text: str) -> str | None:
    """Canonical category of a phrase or label ("couch" -> "sofa", "Coffee_Mugs" -> "mug"), else None."""
    return ALIASES.get(singular_phrase(text))


def category(name: str) -> Category | None:
    c = canonical(name)
    return CATEGORIES.get(c) if c else None


def related(a: str, b: str) -> bool:
    """True when one category lists the other (or one of its phrases) as an alternative."""
    ca, cb = canonical(a), canonical(b)
    na, nb = singular_phrase(a), singular_phrase(b)
    if ca and nb in {singular_phrase(x) for x in CATEGORIES[ca].alternatives}:
        return True
    if cb and na in {singular_phrase(x) for x in CATEGORIES[cb].alternatives}:
        return True
    return bool(ca and cb and (cb in CATEGORIES[ca].alternatives or ca in CATEGORIES[cb].alternatives))


def confusable(name: str) -> tuple[str, ...]:
    """Categories a detector plausibly mistakes for ``name`` (mug <-> cup <-> bowl, sofa <-> armchair ...)."""
    cat = category(name)
    if not cat:
        return ()
    back = tuple(c.name for c in CATEGORIES.values() if cat.name in c.confusable and c.name not in cat.confusable)
    return cat.confusable + back


def room_type(text: str) -> str | None:
    """Canonical room type of a room word or scene room name ("lounge" -> "living room", "kitchen_2" -> "kitchen")."""
    t = normalize(text)
    if t in _ROOM_ALIASES:
        return _ROOM_ALIASES[t]
    t = re.sub(r"(\s*\d+)+$", "", t).strip()  # "bedroom 2" -> "bedroom"
    return _ROOM_ALIASES.get(t)


def room_aliases() -> dict[str, str]:
    """Every room word (normalised) -> its canonical room type."""
    return dict(_ROOM_ALIASES)


def likely_rooms(name: str) -> tuple[str, ...]:
    """Room types where a category is usually found (the soft-scope prior); () if unknown."""
    cat = category(name)
    return cat.rooms if cat else ()


# ---------------------------------------------------------------- colour words
_COLOUR_MODIFIERS = {"light", "dark", "pale", "bright", "deep", "navy", "off", "dull", "pastel", "matte", "shiny"}
_COLOUR_ALIASES = {
    "grey": "gray",
    "golden": "gold",
    "violet": "purple",
    "cream": "beige",
    "tan": "beige",
    "maroon": "red",
    "crimson": "red",
    "turquoise": "teal",
    "aqua": "cyan",
    "ivory": "white",
    "wooden": "brown",
    "wood": "brown",
    "navy": "blue",
    "magenta": "pink",
    "olive": "green",
    "silvery": "silver",
    "khaki": "beige",
    "burgundy": "red",
}
# Colour names a detector-side colour estimate plausibly confuses (lighting, white
# balance): these count as a "partial" match, never as a mismatch.
_NEAR_COLOURS: dict[str, set[str]] = {
    "red": {"orange", "pink", "brown"},
    "orange": {"red", "yellow", "brown"},
    "yellow": {"orange", "gold", "beige"},
    "gold": {"yellow", "orange", "brown", "beige"},
    "green": {"teal", "cyan"},
    "teal": {"green", "blue", "cyan"},
    "cyan": {"blue", "teal", "green"},
    "blue": {"teal", "cyan", "purple"},
    "purple": {"blue", "pink"},
    "pink": {"red", "purple"},
    "brown": {"orange", "beige", "red", "gold"},
    "beige": {"brown", "white", "yellow", "gold"},
    "white": {"beige", "silver", "gray"},
    "silver": {"gray", "white"},
    "gray": {"silver", "white", "black"},
    "black": {"gray"},
}


def colour_tokens(name: str | None) -> set[str]:
    """Base colour words of a colour phrase: "dark grey/white" -> {"gray", "white"}."""
    if not name:
        return set()
    words = re.findall(r"[a-z]+", name.lower())
    base = {_COLOUR_ALIASES.get(w, w) for w in words if w not in _COLOUR_MODIFIERS or w in _COLOUR_ALIASES}
    return base - {"and", "or", "ish"}


_NOT_LEVEL: dict[str, MatchLevel] = {
    "strong": "mismatch",
    "partial": "weak",
    "mismatch": "strong",
    "unclear": "unclear",
}


def colour_fit(card_colour: str | None, colour: str | None, not_colour: str | None = None) -> MatchLevel:
    """How a measured colour fits the target's: ``colour_level`` against the colour said, or,
    for a colour said to be not the target's ("the mug that isn't white"), the reverse: that
    colour measured is a mismatch, a near one weak, any other strong; unclear when none is said."""
    if colour:
        return colour_level(card_colour, colour)
    return _NOT_LEVEL[colour_level(card_colour, not_colour)] if not_colour else "unclear"


def colour_level(card_colour: str | None, target_colour: str | None) -> MatchLevel:
    """strong: a shared base colour; partial: a near colour; mismatch: neither; unclear: unknown."""
    want, have = colour_tokens(target_colour), colour_tokens(card_colour)
    if not want or not have:
        return "unclear"
    if want & have:
        return "strong"
    if any(_NEAR_COLOURS.get(w, set()) & have for w in want):
        return "partial"
    return "mismatch"
