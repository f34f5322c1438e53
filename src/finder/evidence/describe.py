"""Describe a candidate so a person can tell it from the others (the inverse of grounding).

For each candidate of a set (the tied candidates of a query), :func:`describe` finds the
shortest description that is true of it and false of every other one, from what the evidence
measures: its colour ("the white chair"), its size against the others ("the larger chair", "the
smallest mug"), its room ("the chair in the office"), its left / right place in a view that
shows them together ("the chair on the left"), the nearest distinctive landmark with its
relation ("the chair next to the desk", "the chair closest to the window"), an ordinal from a
landmark or a side ("the second chair from the door", "the second chair from the left"), a colour
with a landmark, and two landmarks ("the cup near the stove and the sink"). Wordings are tried
shortest first and each is checked by reading it back (``finder.evidence.readback.Pool``):
Finder's reader makes it a plan and the evidence over the set alone must select that candidate
and exclude the others. When nothing measured separates a candidate, the description says so
and gives its position ("the chair at (1.2, 3.4)", ``distinct`` False).

Landmarks are the larger categories of the vocabulary (``LANDMARK_SIZES``) detected on the frames
that show the candidates, the nearest ones first (box gap at most ``LANDMARK_RADIUS``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from finder import geometry as geo
from finder.evidence.readback import LANDMARK_RADIUS, Pool
from finder.language import vocab as V
from finder.state import Candidate

LANDMARK_SIZES = ("large", "medium")
MAX_LANDMARKS = 3  # nearest landmark categories tried per candidate
MAX_TRIES = 30  # wordings read back per candidate at most
_ORDINALS = {2: "second", 3: "third", 4: "fourth"}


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


def nearby_landmarks(pool: Pool, cand: Candidate, vocabulary: Sequence[str]) -> list[tuple[str, float, Candidate]]:
    """(category, gap, landmark) of the landmark categories nearest ``cand``, one per category."""
    out = []
    for name in vocabulary:
        best = None
        for lm in pool.landmarks(name):
            if V.canonical(lm.label) not in (name, None) and V.canonical(lm.label) != V.canonical(name):
                continue
            gap = geo.box_distance(cand.bbox_min, cand.bbox_max, lm.bbox_min, lm.bbox_max)
            if gap <= LANDMARK_RADIUS and (best is None or gap < best[1]):
                best = (name, gap, lm)
        if best is not None:
            out.append(best)
    return sorted(out, key=lambda t: (t[1], t[0]))[:MAX_LANDMARKS]


def _on_top(cand: Candidate, lm: Candidate) -> bool:
    """``cand`` rests on ``lm``: its bottom near the landmark's top, their footprints overlapping."""
    overlap = all(cand.bbox_min[i] < lm.bbox_max[i] and lm.bbox_min[i] < cand.bbox_max[i] for i in (0, 1))
    return overlap and abs(cand.bbox_min[2] - lm.bbox_max[2]) < 0.1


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
    out += [f"the {noun} on the left", f"the {noun} on the right"]
    out += [f"the {_ORDINALS[k]} {noun} from the {side}" for k in range(2, min(n, 3) + 1) for side in ("left", "right")]
    if card is not None and card.room_binding.room:
        out.append(f"the {noun} in {room_words(card.room_binding.room)}")
    near = nearby_landmarks(pool, cand, vocabulary)
    for name, _gap, lm in near:
        rels = (["on"] if _on_top(cand, lm) else []) + ["next to", "near"]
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


def position_text(cand: Candidate, noun: str) -> str:
    x, y, z = cand.centroid
    return f"the {noun} at ({x:.1f}, {y:.1f}, {z:.1f})"


def describe(pool: Pool, noun: str | None = None) -> list[Description]:
    """One description per candidate of ``pool`` (in its order; module docstring)."""
    noun = noun or noun_of(pool.candidates)
    vocabulary = landmark_vocabulary(exclude=noun)
    pool.prefetch(vocabulary)
    out = []
    for cand in pool.candidates:
        found = next((t for t in wordings(pool, cand, noun, vocabulary) if pool.tells_apart(t, cand.key)), None)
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
