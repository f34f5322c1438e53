"""A yes/no question comparing two objects with "than", said again as the choice the reader
measures (issue 26, choice questions): "is the microwave higher than the oven?" -> "is the
microwave or the oven higher", "is the laptop closer to the monitor than the keyboard is?" -> "is
the laptop or the keyboard closer to the monitor". Whichever of the two the measure ranks first
answers, by the same margin rule as any choice.

Only a question opened by a copula ("is", "are", "was", "were") is a choice: "the mug that is
bigger than the cup" describes one object by another, which ``compared_with`` notes. The object
after "than" must be a noun phrase (a determiner first: "than the oven"); "than it looks", "than
usual" are no objects. ``which_verb`` reads a verb of position after "which" as the copula,
``place_after_choice`` says a place between the measure and the objects after them, and
``denied_object`` a category denied right after the one meant as set aside ("the kettle not the
teapot").
"""

from __future__ import annotations

from finder.language import vocab as V
from finder.language.purpose import COPULAS
from finder.plan.grammar.words import _DETS, COMPARATIVES

# verbs of position or seeming after "which": said as the copula ("which stands further from the
# window, the piano or the bookshelf" -> "which is further ..."; before: a target 'stand')
WHICH_VERBS = frozenset({"stands", "sits", "lies", "hangs", "rests", "looks", "seems", "appears", "is"})
TAILS = frozenset({"is", "are", "was", "were", "does", "do", "s"})  # "... than the keyboard is"
ENDS = frozenset({",", ".", "?"})


def than_choice(tok: list[str]) -> list[str]:
    """The tokens of "is the A COMPARATIVE [phrase] than the B" said as "is the A or the B
    COMPARATIVE [phrase]"; any other sentence as it is (module docstring)."""
    if not tok or tok[0] not in COPULAS or "than" not in tok:
        return tok
    t = tok.index("than")
    comp = next((k for k in range(2, t) if tok[k] in COMPARATIVES or (tok[k] in {"more", "less"} and k + 1 < t)), None)
    if comp is None or t + 1 >= len(tok) or tok[t + 1] not in _DETS:
        return tok
    end = next((k for k in range(t + 1, len(tok)) if tok[k] in ENDS), len(tok))
    other = tok[t + 1 : end]
    while other and other[-1] in TAILS:
        other = other[:-1]
    if len(other) < 2:
        return tok
    return [tok[0], *tok[1:comp], "or", *other, *tok[comp:t], *tok[end:]]


def which_verb(tok: list[str]) -> list[str]:
    """ "which stands taller, the lamp or the plant" -> "which is taller, ...": a verb of position
    or seeming right after "which" / "whichever" is no noun (``WHICH_VERBS``)."""
    return ["is" if k and tok[k - 1] in {"which", "whichever"} and t in WHICH_VERBS else t for k, t in enumerate(tok)]


# the first words of a place phrase said between a choice's measure and its objects
PLACE_FIRST = frozenset({"on", "in", "inside", "near", "by", "against", "under", "above", "below", "at", "along"})


def place_after_choice(tok: list[str]) -> list[str]:
    """ "which is higher on the wall, the clock or the painting" -> "which is higher, the clock or
    the painting on the wall": a place said between the measure and the choice's objects is said
    after them, where it places both (before: the clock, and the painting read as a place)."""
    if tok[:1] not in (["which"], ["whichever"]) or "," not in tok:
        return tok
    k = tok.index(",")
    rest = tok[k + 1 :]
    j = next((i for i in range(3, k) if tok[i] in PLACE_FIRST and tok[i - 1] in COMPARATIVES), None)
    if j is None or "or" not in rest or k - j < 2:
        return tok
    end = next((i for i, t in enumerate(rest) if t in (".", "?")), len(rest))
    return [*tok[:j], ",", *rest[:end], *tok[j:k], *rest[end:]]


DENIAL_DETS = frozenset({"the", "a", "an", "that", "this", "my"})


def _category_ends(tok: list[str], k: int) -> bool:
    """Whether a category's name ends at ``tok[k]`` (one or two words: "teapot", "floor lamp")."""
    return k >= 0 and any(V.canonical(" ".join(tok[max(0, k - n + 1) : k + 1])) for n in (1, 2))


def denied_object(tok: list[str]) -> list[str]:
    """ "the kettle not the teapot" -> "the kettle , not the teapot": a category denied right after
    the one meant, with no comma, is set aside as with one (before: the teapot, the kettle its
    detail)."""
    for i in range(1, len(tok) - 2):
        if tok[i] == "not" and tok[i + 1] in DENIAL_DETS and _category_ends(tok, i - 1):
            if any(V.canonical(" ".join(tok[i + 2 : i + 2 + n])) for n in (1, 2)):
                return [*tok[:i], ",", *tok[i:]]
    return tok
