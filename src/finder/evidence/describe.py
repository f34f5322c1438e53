"""Describe a candidate so a person can tell it from the others (the inverse of grounding).

For each candidate of a set (the tied candidates of a query), :func:`describe` finds the
shortest description that is true of it and false of every other one, from what the evidence
measures: its colour ("the white chair"), its size and height against the others ("the larger
chair", "the smallest mug", "the highest book"), its room ("the chair in the office"), its place
in the room ("the lamp in the corner", "the chair against the wall", "the table in the middle of
the room"), its left / right place in a view that shows them together ("the chair on the left"),
the nearest distinctive landmark with its relation ("the chair next to the desk", "the chair
closest to the window"), an ordinal from a landmark or a side ("the second chair from the door",
"the second chair from the left"), a colour with a landmark, and two landmarks ("the cup near
the stove and the sink"); where no one of these tells it apart, one of them with its room or its
colour added (:func:`combined`), the landmark it is closest to, searched farther out
(``WIDE_RADIUS``, :func:`told_apart`), else its place among the others themselves - an
ordinal of size or height, a ranking among those of its colour, its side of or distance to
another one named by its colour (``finder.evidence.describe_among``). Wordings are tried
shortest first and each is checked by reading it back (``finder.evidence.readback.Pool``):
Finder's reader makes it a plan and the evidence over the set alone must select that candidate
and exclude the others. When nothing measured separates a candidate, the description says so
and gives its position ("the chair at (1.2, 3.4)", ``distinct`` False).

Landmarks are the larger categories of the vocabulary (``LANDMARK_SIZES``) detected on the frames
that show the candidates, the nearest ones first (box gap at most ``LANDMARK_RADIUS``).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from finder import geometry as geo
from finder.evidence.describe_among import among
from finder.evidence.readback import LANDMARK_RADIUS, Pool, rests_on
from finder.language import vocab as V
from finder.state import Candidate

LANDMARK_SIZES = ("large", "medium")
MAX_LANDMARKS = 3  # nearest landmark categories tried per candidate
MAX_TRIES = 40  # wordings read back per candidate at most
WIDE_RADIUS = 3.0  # metres: landmarks looked for farther out where none nearer told a candidate apart
MAX_COMBINED = 12  # two-fact wordings read back per candidate at most, where no single fact told it apart
# places said relative to the room itself (``finder.plan.room_places``, ``finder.evidence.relations``)
ROOM_PLACES = ("in the corner", "against the wall", "in the middle of the room")
_ORDINALS = {2: "second", 3: "third", 4: "fourth", 5: "fifth", 6: "sixth"}


@dataclass
class Description:
    key: str
    text: str  # "the white chair by the desk"
    distinct: bool  # read back alone, it selects this candidate and excludes the others
    why: str = ""  # what tells it apart, or why nothing does


def noun_of(cands: Sequence[Candidate], fallback: str = "object") -> str:
    """The category word the candidates share (their canonical label), else ``fallback``."""
    names = {V.canonical(c.label) or c.label for c in cands}
    return names.pop() if len(names) == 1 else fallback


def room_words(room: str) -> str:
    """ "living_room" -> "the living room"; "bedroom_2" -> "bedroom 2" (as the world says them)."""
    words = room.replace("_", " ").strip()
    return words if re.search(r"\d$", words) else f"the {words}"


def landmark_vocabulary(exclude: str = "") -> list[str]:
    """The landmark categories searched around the candidates (``LANDMARK_SIZES``)."""
    return sorted(n for n, c in V.CATEGORIES.items() if c.size in LANDMARK_SIZES and n != exclude)


def nearby_landmarks(
    pool: Pool, cand: Candidate, vocabulary: Sequence[str], radius: float = LANDMARK_RADIUS, most: int = MAX_LANDMARKS
) -> list[tuple[str, float, Candidate]]:
    """(category, gap, landmark) of the ``most`` landmark categories nearest ``cand`` (box gap at
    most ``radius``), one per category."""
    out = []
    for name in vocabulary:
        best = None
        for lm in pool.landmarks(name):
            if V.canonical(lm.label) not in (name, None) and V.canonical(lm.label) != V.canonical(name):
                continue
            gap = geo.box_distance(cand.bbox_min, cand.bbox_max, lm.bbox_min, lm.bbox_max)
            if gap <= radius and (best is None or gap < best[1]):
                best = (name, gap, lm)
        if best is not None:
            out.append(best)
    return sorted(out, key=lambda t: (t[1], t[0]))[:most]


def wordings(pool: Pool, cand: Candidate, noun: str, vocabulary: Sequence[str]) -> list[str]:
    """Descriptions worth reading back for ``cand``, shortest first (module docstring)."""
    plain = f"the {noun}"
    card = pool.card(cand.key, plain)
    n = len(pool.candidates)
    out: list[str] = []
    if card is not None and card.color_name:
        out.append(f"the {card.color_name} {noun}")
    sizes = ("larger", "smaller") if n == 2 else ("largest", "smallest")
    out += [f"the {w} {noun}" for w in sizes]
    heights = ("higher", "lower") if n == 2 else ("highest", "lowest")
    out += [f"the {w} {noun}" for w in heights]
    out += [f"the {noun} on the left", f"the {noun} on the right"]
    out += [f"the {_ORDINALS[k]} {noun} from the {side}" for k in range(2, min(n, 6) + 1) for side in ("left", "right")]
    if card is not None and card.room_binding.room:
        out.append(f"the {noun} in {room_words(card.room_binding.room)}")
    out += [f"the {noun} {place}" for place in ROOM_PLACES]
    near = nearby_landmarks(pool, cand, vocabulary)
    for name, _gap, lm in near:
        rels = (["on"] if rests_on(cand, lm) else []) + ["next to", "near"]
        out += [f"the {noun} {r} the {name}" for r in rels]
        out.append(f"the {noun} closest to the {name}")
    for name, _gap, _lm in near[:1]:
        out += [f"the {_ORDINALS[k]} {noun} from the {name}" for k in range(2, min(n, 4) + 1)]
    if card is not None and card.color_name:
        out += [
            f"the {card.color_name} {noun} {r} the {name}" for name, _g, _l in near[:2] for r in ("next to", "near")
        ]
    out += [f"the {noun} near the {a} and the {b}" for (a, _ga, _la), (b, _gb, _lb) in zip(near, near[1:])]
    unique = list(dict.fromkeys(out))
    return sorted(unique, key=lambda t: len(t.split()))[:MAX_TRIES]


def combined(pool: Pool, cand: Candidate, noun: str, tried: Sequence[str]) -> list[str]:
    """Two facts said together, where neither alone tells ``cand`` apart: a tried wording true of
    it, with its room or its colour added when that excludes the candidates the wording left in
    ("the highest bottle in the kitchen", "the second blue mug from the left"), most excluded first."""
    card = pool.card(cand.key, f"the {noun}")
    if card is None:
        return []
    others = set(pool.keys) - {cand.key}
    extra: list[tuple[str, Callable[[str], str]]] = []
    if card.room_binding.room:
        room = f"in {room_words(card.room_binding.room)}"
        extra.append((f"the {noun} {room}", lambda t: f"{t} {room}"))
    if card.color_name:
        colour = card.color_name
        extra.append((f"the {colour} {noun}", lambda t: t.replace(f" {noun}", f" {colour} {noun}", 1)))
    out: list[tuple[int, str]] = []
    for fact, add in extra:
        cut = set(pool.read(fact).excluded)
        for t in tried:
            r = pool.read(t)
            left = others - set(r.excluded)
            if cand.key in r.selected and left and left <= cut and add(t) != t:
                out.append((len(left), add(t)))
    ranked = [t for _n, t in sorted(out, key=lambda p: (-p[0], len(p[1].split())))]
    return list(dict.fromkeys(ranked))[:MAX_COMBINED]


def told_apart(pool: Pool, cand: Candidate, noun: str, vocabulary: Sequence[str]) -> str | None:
    """The first wording that tells ``cand`` apart: one fact (:func:`wordings`), two
    (:func:`combined`), the landmark it is closest to searched farther out (``WIDE_RADIUS``:
    "the chair closest to the window" three metres away), else its place among the others
    (``finder.evidence.describe_among``: "the second highest clock", "the purple book on the
    left", "the gray book left of the purple book"); None when none does."""
    tried = wordings(pool, cand, noun, vocabulary)

    def farther() -> list[str]:
        wide = nearby_landmarks(pool, cand, vocabulary, WIDE_RADIUS, 2 * MAX_LANDMARKS)
        return [t for name, _gap, _lm in wide if (t := f"the {noun} closest to the {name}") not in tried]

    tiers: tuple[Callable[[], Sequence[str]], ...] = (
        lambda: tried,
        lambda: combined(pool, cand, noun, tried),
        farther,
        lambda: among(pool, cand, noun, tried, [name for name, _g, _l in nearby_landmarks(pool, cand, vocabulary)]),
    )
    for tier in tiers:  # each built only when the one before told nothing apart (readings cost)
        found = next((t for t in tier() if pool.tells_apart(t, cand.key)), None)
        if found is not None:
            return found
    return None


def position_text(cand: Candidate, noun: str) -> str:
    x, y, z = cand.centroid
    return f"the {noun} at ({x:.1f}, {y:.1f}, {z:.1f})"


def describe(pool: Pool, noun: str | None = None) -> list[Description]:
    """One description per candidate of ``pool`` (in its order; module docstring)."""
    noun = noun or noun_of(pool.candidates)
    own = {V.canonical(c.label) or c.label for c in pool.candidates}  # a candidate's category is no landmark of it
    vocabulary = [n for n in landmark_vocabulary(exclude=noun) if n not in own]
    pool.prefetch(vocabulary)
    out = []
    for cand in pool.candidates:
        found = told_apart(pool, cand, noun, vocabulary)
        if found is not None:
            out.append(Description(cand.key, found, True, "read back, it selects this one and no other"))
            continue
        others = ", ".join(k for k in pool.keys if k != cand.key)
        out.append(
            Description(
                cand.key,
                position_text(cand, noun),
                False,
                f"nothing measured tells it from {others}: its colour, size, room, side and landmarks agree",
            )
        )
    return out
