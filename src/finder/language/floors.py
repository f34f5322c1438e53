"""Floor words and storey numbers: the one reading the parser and the evidence share.

Storeys are numbered as the scenes number them (``Room.floor``, ``Frame.floor``): 0 is the
ground floor, 1 the storey above it, -1 the basement. Ordinal floor words are read in US usage,
as the synthetic world words its floors (the lowest storey is "the first floor"): the first floor
is storey 0, the ninth storey 8. ``storey`` is the one conversion from an ordinal to a storey
number; a plain number ("2", "floor_2") already is a storey number. "top" / "upper" /
"upstairs" are relative: the planner resolves them against the scene's floors; a scope name
read without the scene (``scope_storey``) takes "upper" / "upstairs" as storey 1, the storey
above the ground.
"""

from __future__ import annotations

import re

# Ordinal words -> their number ("ninth" 9); the parser also reads "9th", "21st" by pattern and
# "twenty first" as a tens word (``TENS``) and a unit ordinal.
ORDINAL_WORDS: dict[str, int] = {
    w: k + 1
    for k, w in enumerate(
        """first second third fourth fifth sixth seventh eighth ninth tenth eleventh twelfth thirteenth
        fourteenth fifteenth sixteenth seventeenth eighteenth nineteenth twentieth""".split()
    )
} | {"thirtieth": 30, "fortieth": 40, "fiftieth": 50, "sixtieth": 60, "seventieth": 70, "eightieth": 80}
ORDINAL_WORDS |= {"ninetieth": 90, "hundredth": 100}
TENS = {"twenty": 20, "thirty": 30, "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90}
GROUND = 0  # the ground floor's storey number
ABOVE_GROUND = GROUND + 1  # "upper" / "upstairs" read without the scene's floors


def storey(ordinal: int) -> int:
    """The storey number of the ``ordinal``-th floor: the first floor is the ground floor."""
    return GROUND + ordinal - 1


# Floor words -> storey number ("ninth floor" storey 8), or the relative words "top" / "upper",
# which the planner resolves against the scene's floors.
FLOOR_ORDINALS: dict[str, int | str] = {w: storey(n) for w, n in ORDINAL_WORDS.items()}
FLOOR_ORDINALS |= {
    "ground": GROUND,
    "1st": storey(1),
    "main": GROUND,
    "bottom": GROUND,
    "lower": GROUND,
    "2nd": storey(2),
    "3rd": storey(3),
    "4th": storey(4),
    "top": "top",
    "upper": "upper",
}
FLOOR_NOUNS = {"floor", "floors", "level", "levels", "storey", "storeys", "story", "stories"}
FLOOR_WORDS: dict[str, int | str] = {"upstairs": "upper", "downstairs": GROUND, "basement": GROUND - 1}
ORDINAL_SUFFIX = re.compile(r"(\d+)(?:st|nd|rd|th)")


def scope_storey(name: str) -> int | None:
    """The storey a floor scope's name says, without the scene: a number is a storey number
    ("2", "floor_1", "-1"); an ordinal or a floor word is read as above ("1st floor", "first
    floor", "ground" -> 0; "basement" -> -1; "upper", "upstairs" -> 1); None when it names no
    storey ("attic"; "top" needs the scene's floors)."""
    low = name.lower()
    m = ORDINAL_SUFFIX.search(low)
    if m:
        return storey(int(m.group(1)))
    m = re.search(r"-?\d+", low)
    if m:
        return int(m.group())
    for w in re.findall(r"[a-z]+", low):
        value = FLOOR_ORDINALS.get(w, FLOOR_WORDS.get(w))
        if isinstance(value, int):
            return value
        if value == "upper":
            return ABOVE_GROUND
    return None
