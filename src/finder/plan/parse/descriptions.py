"""A description that names no object, read whole against the categories' descriptions (issue
26: never invent a target; long descriptions; objects named by their use).

People describe what they want instead of naming it: "round and white, hangs on the wall, tells
you when to leave for school", "Big soft grey thing with three seats and a bunch of cushions.
That's where I want to sit.", "Woven wicker, oval, with a handle on each side. That's where the
dirty laundry goes." The sentence reader then finds no object, a light noun ("thing", "one"), an
adjective left in the head's place ("round"), or a part said as a landmark of the light subject
("covered in buttons": the buttons); a plain lookup of any of those finds nothing.

``read_description`` gives such a request one more reading, after the need reading: the whole
request, without its room and floor mentions, is scored against every category's WordNet
description (``finder.language.purpose.serving``: the same resource, similarity, threshold and
margin as a purpose phrase; categories the request names are landmarks, never the answer). It is
tried only when

- the target is no object: none, a light noun, or an unknown word WordNet reads first as an
  adjective or as no thing ("round", "heavy"); or a landmark taken as the target because a light
  subject ("a little black plastic thing covered in buttons") named none;
- no purpose or need reading was made;
- the request describes the object: at least ``MIN_DESCRIBING`` content words outside its
  landmarks' clauses and its room mentions ("the thing on the left of the tv" says only a place,
  and stays a query that names no object).

Where no target was read but the request names one category that is no landmark, that category is
the target instead (a plain lookup of the named object: "So I was thinking, right, and I need the
notebook, the one from yesterday... anyway where is it"), and nothing is scored.

A category that clears the threshold becomes the target, the others that serve within the margin
its alternatives; its reading is a purpose reading ("purpose (a description said whole)"), so a
later loop looks for the next serving categories when none is seen. The target's details stay;
a promoted landmark becomes a detail ("covered in buttons"). When nothing clears the threshold,
the request keeps what the sentence reader made of it, and an adjective in the head's place is
dropped ("round": the query then names no object), never searched for.
"""

from __future__ import annotations

from finder.language import chat as C
from finder.language import lexicon as L
from finder.language import purpose as P
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan import objecthood as O
from finder.plan.parse.model import ParsedQuery, ParsedTarget, tokenize
from finder.plan.parse.needs import NO_USE_VERBS
from finder.plan.parse.sentence import _restore_landmark

MIN_DESCRIBING = 2  # distinct content words that describe the object, at least ("oval", "wicker")
PROMOTED = "said as a landmark of a subject that names none"


def read_description(out: ParsedQuery, text: str) -> None:
    """Read the request ``text`` whole when it describes an object it does not name (module
    docstring): the best serving category becomes the target, the others its alternatives."""
    p = out.primary
    promoted = _promoted_from_described(out, text)
    if not (promoted or _no_object(p)) or _purpose_read(p):
        return
    said = _described_text(out, text)
    if p is None and _named_alone(out, said):  # "... and I need the notebook, the one from yesterday"
        return
    found = P.read_description(said) if len(set(_describing(said))) >= MIN_DESCRIBING else None
    if found is None:
        if p is not None and p.name and _adjective_head(p):
            out.notes.append(f"not read as the object: {p.name!r} (an adjective: it describes, names no object)")
            out.primary = None  # "round and white, ...": never "round"
        return
    target = ParsedTarget(name=found.category, known=True, text=found.category, resolution=found)
    if p is not None:
        target.attributes = p.attributes
    if (
        promoted and p is not None and p.name in V.CATEGORIES
    ):  # "a wooden thing with a lamp on it": the lamp stays a landmark
        _restore_landmark(out)
    elif p is not None and p.name:  # "covered in buttons", "round": details of the object
        target.attributes.other = [*target.attributes.other, p.text or p.name]
        out.promoted = None
    out.primary = target
    out.notes = [n for n in out.notes if not n.endswith(PROMOTED)]
    out.notes.append(
        "the request read as a description of the object" + (f": {p.name!r} names none" if p and p.name else "")
    )


def _named_alone(out: ParsedQuery, said: str) -> bool:
    """Where no target was read but the request names one category that is no landmark, that
    category is the target, as a plain lookup of the named object would have it (the sentence
    reader lost its clause: "So I was thinking, right, and I need the notebook"); True when so."""
    landmarks = {s.name for s in out.supports}
    named = sorted(P.named_categories(said) - landmarks)
    if len(named) != 1:
        return False
    out.primary = ParsedTarget(name=named[0], known=True, text=named[0])
    out.notes.append(f"read {named[0]!r} as the object: the one object the request names, its sentence not read")
    return True


def _no_object(p: ParsedTarget | None) -> bool:
    """Whether the target names no object: none, a light noun, or an unknown adjective-like head."""
    if p is None or not p.name:
        return True
    return not p.known and p.resolution is None and _adjective_head(p)


def _adjective_head(p: ParsedTarget) -> bool:
    """Whether an unknown head is an adjective said as one ("round and white", "oval"): WordNet
    knows it as an adjective, and it names no concrete thing or no determiner puts it in a noun's
    place ("the round" would be one)."""
    wn = get_wordnet()
    words = V.normalize(p.name).split()
    if p.known or wn is None or len(words) != 1 or not wn.is_adjective(words[0]):
        return False
    return not O.concrete(words[0]) or not any(t in O.DETERMINERS for t in p.text.split())


def _purpose_read(p: ParsedTarget | None) -> bool:
    return p is not None and p.resolution is not None and p.resolution.source.startswith("purpose")


def _promoted_from_described(out: ParsedQuery, text: str) -> bool:
    """Whether the target is a landmark promoted because the subject, described but named by no
    noun ("little black plastic thing covered in buttons", "woven wicker, oval, with a handle"),
    named none: an adjective (no verb, colour or size) is said before the landmark."""
    if out.promoted is None or not any(n.endswith(PROMOTED) for n in out.notes):
        return False
    wn = get_wordnet()
    tok = tokenize(text)
    first = out.promoted.text.split()[:1]
    at = next((k for k, t in enumerate(tok) if tok[k : k + 1] == first), len(tok))
    return wn is not None and any(
        wn.is_adjective(t) and not wn.verb_bases(t) and not _attribute(t) for t in _describing(" ".join(tok[:at]))
    )


def _described_text(out: ParsedQuery, text: str) -> str:
    """The request as scored: without its room and floor mentions (the plan's scopes)."""
    for m in out.mentions:
        text = text.replace(m.text, " ")
    return " ".join(text.split())


def _describing(text: str) -> list[str]:
    """The content words of ``text`` that may describe an object: no function, light or chat
    word, no pronoun, no verb of finding, fetching or going, no category's or room's name (a
    landmark, a scope), no relation's word, no colour or size."""
    words = [w for w in tokenize(text) if w.isalpha() and len(w) > 1]
    skip = C.FUNCTION_WORDS | O.LIGHT_NOUNS | O.DETERMINERS | O.PERSONAL | P.LIGHT_WORDS | NO_USE_VERBS | _PLACE_WORDS
    skip = skip | frozenset(G.COMPARATIVES) | frozenset(G.SUPERLATIVES)  # "higher": a measure, no kind
    return [w for w in words if w not in skip and not (V.canonical(w) or V.room_type(w) or _attribute(w))]


def _attribute(word: str) -> bool:
    """Whether ``word`` is a colour or a size, which the reader checks as the object's attributes
    ("the big red one" describes an object named before, not one kind)."""
    return word in L.COLORS or word in L.SIZES


_PLACE_WORDS = frozenset(  # a place or a comparison describes no kind
    """left right front back behind near next beside top bottom under over above below between side
    middle corner wall floor ceiling close closer far further nearest""".split()
) | frozenset("like other others else same different odd out not".split())  # a comparison says no kind
