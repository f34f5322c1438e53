"""Wordings that tell a candidate apart among the others themselves (``finder.evidence.describe``).

Where no fact of a candidate alone, with its room or colour added, or a landmark farther out
tells it apart (adjacent instances of one category: books side by side on a shelf, two clocks
one above the other on a wall), :func:`among` offers the wordings that place it among the
others, each still read back before it is used, in this order:

- a ranking of size, height or side among the candidates of its own colour ("the purple book
  on the left", "the larger gray book": the ranking pool leaves out cards measured as another
  colour, ``finder.evidence.ranking``);
- an ordinal of size or height ("the second highest clock", "the third smallest bottle"), or
  counted from a landmark near it ("the second book from the bathtub");
- its place against another candidate of another colour, named by that colour ("the gray book
  left of the purple book", "the black mug closest to the blue mug"): that candidate is the
  landmark, found by the same detector and colour-checked as any coloured landmark;
- the ordinals, and the landmark rankings already tried ("the gray book closest to the
  desk"), among those of its colour.
"""

from __future__ import annotations

from collections.abc import Sequence

from finder.evidence.readback import Pool
from finder.state import Candidate

ORDINALS = {2: "second", 3: "third", 4: "fourth"}
SIZE_WORDS = ("largest", "smallest", "highest", "lowest")
# relations to another candidate, most telling first (left / right in a view both are in,
# the closest of them, one above the other)
RELATIONS = ("left of", "right of", "closest to", "above", "below")
MAX_AMONG = 60  # wordings of this tier read back per candidate at most


def ordinal_sizes(noun: str, n: int) -> list[str]:
    """ "the second largest {noun}" ... for positions 2 to ``n`` - 1 (at most the fourth): the
    last position is the smallest / lowest, said without an ordinal."""
    return [f"the {ORDINALS[k]} {w} {noun}" for k in range(2, min(n - 1, 4) + 1) for w in SIZE_WORDS]


def within_colour(pool: Pool, colour: str, noun: str, ranked: Sequence[str]) -> list[str]:
    """The wordings of ``ranked`` that rank (size, height, side, distance, ordinal) with the
    candidate's colour put before the noun: ranked among the candidates of that colour."""
    out = []
    for t in ranked:
        r = pool.read(t)
        if r.plan is not None and r.plan.ranking is not None and f" {noun}" in t:
            out.append(t.replace(f" {noun}", f" {colour} {noun}", 1))
    return out


def beside_others(pool: Pool, cand: Candidate, noun: str, colour: str | None) -> list[str]:
    """``cand`` placed against each other candidate of a colour other than its own, named by that
    colour (``RELATIONS``), with its own colour where it has one ("the gray book left of the
    purple book"), else plain ("the book left of the purple book")."""
    plain = f"the {noun}"
    theirs = []
    for other in pool.candidates:
        card = pool.card(other.key, plain)
        if other.key != cand.key and card is not None and card.color_name and card.color_name != colour:
            theirs.append(card.color_name)
    head = f"the {colour} {noun}" if colour else plain
    return [f"{head} {rel} the {c} {noun}" for c in dict.fromkeys(theirs) for rel in RELATIONS]


def _no_landmark(pool: Pool, text: str) -> bool:
    r = pool.read(text)
    return r.plan is not None and not r.plan.supports


def among(pool: Pool, cand: Candidate, noun: str, tried: Sequence[str], landmarks: Sequence[str] = ()) -> list[str]:
    """The wordings of this tier for ``cand`` (module docstring), at most ``MAX_AMONG``, not
    among ``tried``: what a person sees first - its side or size among those of its colour, an
    ordinal of size or height, an ordinal from one of the ``landmarks`` near it, its side of or
    distance to one of another colour - then the ordinals and landmark rankings of ``tried``
    among those of its colour."""
    card = pool.card(cand.key, f"the {noun}")
    colour = card.color_name if card is not None else None
    n = len(pool.candidates)
    sizes = ordinal_sizes(noun, n)
    own = [t for t in tried if _no_landmark(pool, t)]  # sizes, heights, sides, rooms
    out = within_colour(pool, colour, noun, own) if colour else []
    out += sizes + [f"the {ORDINALS[k]} {noun} from the {lm}" for lm in landmarks for k in range(2, min(n, 4) + 1)]
    out += beside_others(pool, cand, noun, colour)
    if colour:
        out += within_colour(pool, colour, noun, sizes) + within_colour(pool, colour, noun, tried)
    seen = set(tried)
    return [t for t in dict.fromkeys(out) if t not in seen][:MAX_AMONG]
