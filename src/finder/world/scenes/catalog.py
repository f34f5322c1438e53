"""What a synthetic household contains: colours, room types, furniture and small objects.

Pure data. Shapes live in ``finder.world.scenes.meshes`` (furniture) and ``finder.world.scenes.shapes``
(small objects), keyed by the category names used here; placement rules live in
``finder.world.scenes.furniture`` and ``finder.world.scenes.objects``.

Support *tags* connect the two: a furniture piece offers surfaces with a tag ("table",
"shelf", "counter", ...) and a small object lists the tags it may stand on. Categories are
lower-case words a person would use, because queries are generated from them.
"""

from __future__ import annotations

from dataclasses import dataclass

# Colour names a person would say, with an sRGB value typical of that name.
PALETTE: dict[str, tuple[int, int, int]] = {
    "red": (196, 38, 38),
    "orange": (236, 128, 28),
    "yellow": (236, 204, 46),
    "green": (56, 148, 62),
    "blue": (36, 82, 200),
    "purple": (128, 58, 170),
    "pink": (236, 128, 172),
    "brown": (122, 78, 42),
    "black": (32, 32, 34),
    "white": (236, 236, 232),
    "gray": (128, 128, 130),
}
ALL_COLORS = tuple(PALETTE)
BRIGHT = ("red", "orange", "yellow", "green", "blue", "purple", "pink")
NEUTRAL = ("black", "white", "gray")

# Surface materials (per-face texture codes used by the renderer).
MAT_PLAIN, MAT_WOOD_FLOOR, MAT_TILE, MAT_FABRIC, MAT_WALL, MAT_SCREEN, MAT_WINDOW, MAT_WOOD, MAT_RUG, MAT_METAL = range(
    10
)


@dataclass(frozen=True)
class RoomType:
    """A kind of room: target floor area (m^2), paint and floor finish."""

    category: str
    area: float
    walls: tuple[tuple[int, int, int], ...]  # paint choices
    floor_mat: int
    floor_rgb: tuple[int, int, int]


ROOM_TYPES: dict[str, RoomType] = {
    "living room": RoomType(
        "living room", 22.0, ((226, 218, 200), (205, 214, 222), (214, 224, 206)), MAT_WOOD_FLOOR, (168, 120, 78)
    ),
    "kitchen": RoomType("kitchen", 12.0, ((238, 236, 226), (222, 232, 226)), MAT_TILE, (196, 192, 184)),
    "bedroom": RoomType(
        "bedroom", 13.0, ((220, 206, 214), (206, 220, 230), (232, 222, 196)), MAT_WOOD_FLOOR, (150, 104, 66)
    ),
    "bathroom": RoomType("bathroom", 6.5, ((214, 232, 236), (240, 240, 240)), MAT_TILE, (222, 224, 226)),
    "office": RoomType("office", 10.0, ((212, 216, 202), (224, 214, 196)), MAT_WOOD_FLOOR, (138, 98, 64)),
    "dining room": RoomType("dining room", 12.0, ((230, 212, 190), (218, 204, 214)), MAT_WOOD_FLOOR, (160, 110, 70)),
    "hallway": RoomType("hallway", 7.0, ((232, 230, 222),), MAT_TILE, (170, 160, 150)),
}

# Which room types an apartment of n rooms has, in order of importance.
ROOM_ORDER = (
    "living room",
    "kitchen",
    "bedroom",
    "bathroom",
    "hallway",
    "office",
    "dining room",
    "bedroom",
    "bathroom",
    "bedroom",
    "office",
    "bedroom",
)


@dataclass(frozen=True)
class FurnitureSpec:
    """A furniture category: size ranges (w across, d deep, h tall; metres) and looks."""

    category: str
    w: tuple[float, float]
    d: tuple[float, float]
    h: tuple[float, float]
    colors: tuple[str, ...]
    material: str
    size: str = "large"


def _f(cat, w, d, h, colors, material, size="large"):
    return FurnitureSpec(cat, w, d, h, tuple(colors), material, size)


FURNITURE: dict[str, FurnitureSpec] = {
    s.category: s
    for s in [
        _f("bed", (1.4, 1.7), (1.95, 2.1), (0.5, 0.6), ("white", "gray", "blue", "brown"), "wood"),
        _f("nightstand", (0.4, 0.5), (0.38, 0.45), (0.5, 0.6), ("brown", "white", "black"), "wood", "small"),
        _f("wardrobe", (0.9, 1.4), (0.55, 0.62), (1.9, 2.1), ("brown", "white", "gray"), "wood"),
        _f("dresser", (0.9, 1.3), (0.42, 0.5), (0.75, 0.95), ("brown", "white", "black"), "wood"),
        _f("desk", (1.1, 1.5), (0.6, 0.75), (0.72, 0.76), ("brown", "white", "black"), "wood"),
        _f("office chair", (0.55, 0.62), (0.55, 0.62), (0.95, 1.1), ("black", "gray", "blue"), "fabric", "medium"),
        _f("chair", (0.42, 0.48), (0.45, 0.5), (0.85, 0.95), ("brown", "white", "black", "green"), "wood", "medium"),
        _f("dining table", (1.4, 1.9), (0.85, 1.0), (0.73, 0.77), ("brown", "white", "black"), "wood"),
        _f("coffee table", (0.9, 1.2), (0.5, 0.65), (0.38, 0.46), ("brown", "white", "black"), "wood", "medium"),
        _f("side table", (0.4, 0.5), (0.4, 0.5), (0.5, 0.6), ("brown", "white", "black"), "wood", "small"),
        _f("sofa", (1.8, 2.3), (0.85, 0.95), (0.8, 0.9), ("gray", "blue", "green", "brown", "red"), "fabric"),
        _f("armchair", (0.8, 0.9), (0.8, 0.9), (0.8, 0.9), ("gray", "blue", "green", "brown", "yellow"), "fabric"),
        _f("tv stand", (1.3, 1.7), (0.4, 0.45), (0.45, 0.55), ("brown", "black", "white"), "wood"),
        _f("tv", (0.95, 1.25), (0.06, 0.08), (0.58, 0.75), ("black",), "plastic"),
        _f("bookshelf", (0.8, 1.0), (0.3, 0.35), (1.6, 1.9), ("brown", "white", "black"), "wood"),
        _f("cabinet", (0.7, 1.0), (0.4, 0.45), (0.8, 1.0), ("brown", "white", "gray"), "wood"),
        _f("kitchen counter", (0.8, 1.2), (0.6, 0.62), (0.88, 0.92), ("white", "gray", "brown"), "wood"),
        _f("sink", (0.8, 0.9), (0.6, 0.62), (0.88, 0.92), ("white", "gray"), "ceramic"),
        _f("stove", (0.6, 0.62), (0.6, 0.62), (0.88, 0.92), ("white", "black", "gray"), "metal"),
        _f("fridge", (0.68, 0.75), (0.65, 0.7), (1.75, 1.9), ("white", "gray"), "metal"),
        _f("toilet", (0.38, 0.42), (0.65, 0.72), (0.75, 0.8), ("white",), "ceramic", "medium"),
        _f("bathtub", (1.6, 1.7), (0.7, 0.75), (0.55, 0.6), ("white",), "ceramic"),
        _f("washing machine", (0.6, 0.6), (0.58, 0.6), (0.85, 0.85), ("white",), "metal"),
        _f("rug", (1.4, 2.2), (1.0, 1.6), (0.01, 0.01), ("red", "blue", "gray", "green", "purple", "brown"), "fabric"),
        _f("floor lamp", (0.35, 0.4), (0.35, 0.4), (1.5, 1.7), ("white", "black", "yellow"), "metal", "medium"),
        _f("shoe rack", (0.7, 0.9), (0.3, 0.35), (0.45, 0.55), ("brown", "white", "black"), "wood", "medium"),
        _f("coat rack", (0.45, 0.5), (0.45, 0.5), (1.7, 1.8), ("brown", "black"), "wood", "medium"),
        _f("bench", (0.9, 1.2), (0.35, 0.4), (0.45, 0.48), ("brown", "white", "black"), "wood", "medium"),
        _f("console table", (0.9, 1.2), (0.3, 0.36), (0.78, 0.82), ("brown", "white", "black"), "wood", "medium"),
        _f("mirror", (0.5, 0.7), (0.03, 0.03), (0.7, 0.9), ("white", "black", "brown"), "glass", "medium"),
        _f(
            "potted plant",
            (0.45, 0.55),
            (0.45, 0.55),
            (1.0, 1.4),
            ("white", "gray", "brown", "blue"),
            "ceramic",
            "medium",
        ),
        _f(
            "ottoman",
            (0.5, 0.6),
            (0.5, 0.6),
            (0.4, 0.45),
            ("gray", "blue", "brown", "yellow", "purple"),
            "fabric",
            "medium",
        ),
    ]
}


@dataclass(frozen=True)
class ObjectSpec:
    """A small-object category.

    ``dims`` are nominal (w, d, h) metres (scaled per instance by 0.85-1.15); ``supports`` are
    the surface tags it may rest on; ``floor`` says whether it may stand on the floor
    (against a wall or free); ``wall`` whether it may hang on a wall.
    """

    category: str
    dims: tuple[float, float, float]
    colors: tuple[str, ...]
    material: str
    supports: tuple[str, ...]
    floor: bool = False
    wall: bool = False
    size: str = "small"


TABLES = ("table", "desk", "nightstand", "dresser", "counter", "top")
SHELF = ("shelf",)


def _o(cat, dims, colors, material, supports, floor=False, wall=False, size="small"):
    return ObjectSpec(cat, dims, tuple(colors), material, tuple(supports), floor, wall, size)


OBJECTS: dict[str, ObjectSpec] = {
    s.category: s
    for s in [
        _o("mug", (0.11, 0.08, 0.1), ALL_COLORS, "ceramic", TABLES + SHELF + ("tv stand",)),
        _o("cup", (0.08, 0.08, 0.09), ALL_COLORS, "plastic", TABLES + SHELF),
        _o(
            "bottle",
            (0.08, 0.08, 0.26),
            ("green", "blue", "white", "brown", "red", "yellow"),
            "plastic",
            TABLES + SHELF + ("basin", "tub"),
        ),
        _o("vase", (0.14, 0.14, 0.28), ALL_COLORS, "ceramic", ("table", "dresser", "shelf", "tv stand", "top")),
        _o("book", (0.16, 0.24, 0.04), ALL_COLORS, "paper", TABLES + SHELF + ("bed", "seat", "tv stand")),
        _o("bowl", (0.18, 0.18, 0.08), ALL_COLORS, "ceramic", ("table", "counter", "shelf", "basin")),
        _o(
            "plate",
            (0.26, 0.26, 0.025),
            ("white", "blue", "red", "green", "yellow", "black"),
            "ceramic",
            ("table", "counter", "shelf", "basin"),
        ),
        _o("laptop", (0.34, 0.24, 0.22), ("black", "gray", "white"), "metal", ("desk", "table", "bed", "seat")),
        _o(
            "remote",
            (0.05, 0.18, 0.025),
            ("black", "gray", "white"),
            "plastic",
            ("table", "seat", "tv stand", "nightstand"),
        ),
        _o("pillow", (0.45, 0.15, 0.4), ALL_COLORS, "fabric", ("bed", "seat"), size="medium"),
        _o("towel", (0.35, 0.25, 0.06), ALL_COLORS, "fabric", ("counter", "top", "shelf", "tub", "bed")),
        _o(
            "plant",
            (0.18, 0.18, 0.32),
            ("white", "gray", "brown", "blue", "red", "yellow"),
            "ceramic",
            ("table", "desk", "shelf", "dresser", "counter", "nightstand", "tv stand", "top"),
            floor=True,
        ),
        _o(
            "toy",
            (0.16, 0.12, 0.22),
            BRIGHT + ("brown",),
            "fabric",
            ("bed", "seat", "shelf", "tub", "rug", "under"),
            floor=True,
        ),
        _o(
            "box",
            (0.3, 0.24, 0.2),
            ("brown", "white", "red", "blue", "green"),
            "cardboard",
            ("shelf", "top", "compartment", "under", "dresser"),
            floor=True,
            size="medium",
        ),
        _o(
            "lamp",
            (0.26, 0.26, 0.45),
            ("white", "black", "yellow", "blue", "green"),
            "metal",
            ("nightstand", "desk", "table", "dresser", "top"),
            size="medium",
        ),
        _o(
            "clock",
            (0.22, 0.05, 0.22),
            ("white", "black", "red", "blue", "brown"),
            "plastic",
            ("shelf", "nightstand", "dresser", "top", "tv stand"),
            wall=True,
        ),
        _o(
            "picture frame",
            (0.2, 0.04, 0.25),
            ("black", "white", "brown", "gray"),
            "wood",
            ("shelf", "nightstand", "dresser", "desk", "top", "tv stand"),
            wall=True,
        ),
        _o(
            "shoe",
            (0.11, 0.28, 0.11),
            ("black", "white", "brown", "red", "blue", "gray"),
            "leather",
            ("shoe rack", "under"),
            floor=True,
        ),
        _o(
            "bag",
            (0.34, 0.16, 0.28),
            ("black", "brown", "red", "blue", "green", "pink"),
            "leather",
            ("seat", "bed", "top", "under"),
            floor=True,
            size="medium",
        ),
        _o(
            "basket",
            (0.34, 0.26, 0.22),
            ("brown", "white", "gray", "green"),
            "wicker",
            ("shelf", "top", "compartment", "under"),
            floor=True,
            size="medium",
        ),
        _o(
            "candle",
            (0.07, 0.07, 0.12),
            ("white", "red", "yellow", "purple", "pink"),
            "wax",
            ("table", "shelf", "dresser", "nightstand", "tv stand", "top"),
        ),
        _o("keyboard", (0.44, 0.14, 0.025), ("black", "white", "gray"), "plastic", ("desk",)),
        _o("monitor", (0.55, 0.18, 0.42), ("black", "gray", "white"), "plastic", ("desk",), size="medium"),
        _o(
            "phone",
            (0.075, 0.15, 0.01),
            ("black", "white", "blue", "red", "pink"),
            "glass",
            ("table", "desk", "nightstand", "seat", "bed", "counter"),
        ),
        _o(
            "toothbrush",
            (0.02, 0.19, 0.02),
            ("blue", "green", "pink", "white", "red", "yellow"),
            "plastic",
            ("ledge", "counter", "shelf"),
        ),
        _o(
            "soap",
            (0.09, 0.06, 0.03),
            ("white", "pink", "green", "yellow", "blue"),
            "soap",
            ("ledge", "tub", "counter"),
        ),
        _o("pan", (0.28, 0.46, 0.06), ("black", "gray", "red"), "metal", ("stove", "counter")),
        _o("kettle", (0.2, 0.16, 0.22), ("white", "black", "red", "gray", "blue"), "metal", ("stove", "counter")),
        _o("toaster", (0.28, 0.18, 0.2), ("white", "black", "red", "gray"), "metal", ("counter",)),
        _o("microwave", (0.48, 0.36, 0.28), ("white", "black", "gray"), "metal", ("counter",), size="medium"),
        _o("cutting board", (0.36, 0.24, 0.02), ("brown", "white", "green"), "wood", ("counter", "table")),
        _o(
            "jar",
            (0.1, 0.1, 0.15),
            ("white", "yellow", "red", "green", "brown"),
            "glass",
            ("counter", "shelf", "table"),
        ),
        _o(
            "tissue box",
            (0.24, 0.12, 0.1),
            ("white", "blue", "pink", "green", "yellow"),
            "cardboard",
            ("nightstand", "table", "top", "dresser", "ledge"),
        ),
        _o(
            "trash can",
            (0.3, 0.3, 0.45),
            ("gray", "white", "black", "green", "blue"),
            "plastic",
            (),
            floor=True,
            size="medium",
        ),
        _o("ball", (0.2, 0.2, 0.2), BRIGHT + ("white",), "rubber", ("rug", "under", "bed", "tub"), floor=True),
        _o(
            "backpack",
            (0.3, 0.2, 0.42),
            ("black", "blue", "red", "green", "gray", "purple"),
            "fabric",
            ("seat", "bed", "under"),
            floor=True,
            size="medium",
        ),
        _o("mouse", (0.06, 0.1, 0.035), ("black", "white", "gray"), "plastic", ("desk",)),
        _o("apple", (0.08, 0.08, 0.08), ("red", "green", "yellow"), "fruit", ("table", "counter", "bowl")),
        _o(
            "teapot",
            (0.22, 0.16, 0.18),
            ("white", "blue", "red", "green", "brown"),
            "ceramic",
            ("table", "counter", "shelf", "stove"),
        ),
        _o(
            "speaker",
            (0.16, 0.16, 0.24),
            ("black", "white", "gray", "blue"),
            "plastic",
            ("shelf", "tv stand", "desk", "top", "dresser"),
        ),
    ]
}

# Which small objects each room type holds, with relative frequency. Concentrating
# weight on a few categories is deliberate: it yields several instances per category,
# so the category alone rarely identifies a target.
ROOM_OBJECTS: dict[str, dict[str, float]] = {
    "kitchen": {
        "mug": 4,
        "cup": 2,
        "bottle": 3,
        "bowl": 3,
        "plate": 3,
        "kettle": 1.5,
        "pan": 1.5,
        "toaster": 1,
        "microwave": 1,
        "cutting board": 1,
        "jar": 2,
        "apple": 2,
        "teapot": 1,
        "plant": 1,
        "towel": 1,
        "trash can": 1,
    },
    "living room": {
        "book": 4,
        "remote": 2,
        "vase": 2,
        "plant": 2,
        "pillow": 3,
        "candle": 2,
        "picture frame": 2,
        "clock": 1,
        "toy": 1.5,
        "basket": 1,
        "mug": 2,
        "speaker": 1,
        "box": 1,
        "ball": 0.7,
        "bag": 0.7,
        "phone": 1,
    },
    "bedroom": {
        "pillow": 3,
        "book": 3,
        "lamp": 2,
        "clock": 1.5,
        "phone": 1.5,
        "picture frame": 1.5,
        "toy": 1.5,
        "bag": 1.5,
        "backpack": 1,
        "shoe": 1.5,
        "tissue box": 1,
        "box": 1,
        "candle": 1,
        "mug": 1,
        "laptop": 0.7,
        "basket": 0.7,
        "ball": 0.5,
    },
    "bathroom": {
        "towel": 3,
        "toothbrush": 2,
        "soap": 2,
        "bottle": 3,
        "tissue box": 1,
        "basket": 1,
        "toy": 0.5,
        "trash can": 1,
        "plant": 0.5,
    },
    "office": {
        "book": 4,
        "laptop": 1.5,
        "monitor": 1.2,
        "keyboard": 1.2,
        "mouse": 1.2,
        "mug": 2,
        "lamp": 1.5,
        "plant": 1,
        "box": 1.5,
        "picture frame": 1,
        "phone": 1,
        "speaker": 1,
        "clock": 1,
        "backpack": 1,
        "trash can": 1,
    },
    "dining room": {
        "plate": 3,
        "bowl": 2,
        "cup": 2,
        "mug": 1.5,
        "vase": 2,
        "candle": 2,
        "bottle": 2,
        "apple": 1.5,
        "teapot": 1,
        "plant": 1,
        "book": 1,
    },
    "hallway": {
        "shoe": 4,
        "bag": 2,
        "backpack": 1.5,
        "box": 1.5,
        "basket": 1,
        "plant": 1,
        "clock": 1,
        "picture frame": 1.5,
        "vase": 1,
        "trash can": 0.5,
    },
}


def color_rgb(name: str, jitter: float = 0.0) -> tuple[int, int, int]:
    """RGB of a palette colour, brightened/darkened by ``jitter`` (e.g. 0.05) so instances vary a little."""
    r, g, b = (int(max(0, min(255, round(c * (1.0 + jitter))))) for c in PALETTE[name])
    return r, g, b
