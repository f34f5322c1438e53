"""A sentence cut at its relation phrases: the subject, each landmark with its relation, negation,
alternatives, choices, asides and relative clauses on a landmark."""

from __future__ import annotations

from dataclasses import replace

from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import spelling as S
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan import objecthood as O
from finder.plan.parse.model import ParsedQuery, ParsedRanking, ParsedTarget, ScopeMention
from finder.plan.parse.noun_phrase import (
    NOUN_POSITION,
    _after_object,
    _head_span,
    _merge_attributes,
    _negated,
    _not_an_object,
    _read_attributes,
    _split_np,
    parse_np,
)
from finder.plan.parse.scopes import _match_room, _negation_before
from finder.plan.parse.words import (
    _ATTRIBUTE_WORDS,
    _AUXILIARIES,
    _REL_FIRST,
    _REL_KEYS,
    DEMONSTRATIVES,
    DETERMINERS,
    FILLERS,
    LIGHT_NOUNS,
    NEGATORS,
    NOUN_TERMINATORS,
    PART_NOUNS,
    PRONOUNS,
    RELATIVES,
)
from finder.plan.rooms import room_kind
from finder.state import RelationSpec, RelationType, TargetAttributes

Segment = tuple[RelationType | None, tuple[str, ...], list[str], bool]  # relation, phrase, tokens, negated


def _segments(tok: list[str]) -> list[Segment]:
    """Cut tokens at relation phrases: [(None, (), subject tokens, False), (relation, phrase, tokens,
    negated), ...]. The longest relation phrase wins at each position, so "on the left of" beats
    "on"; the "and" of "between X and Y" stays inside its segment and splits it into two supports.
    A "not" before a relation phrase, or a negative phrase ("far from", "without"), negates it."""
    segs: list[Segment] = [(None, (), [], False)]
    i = 0
    while i < len(tok):
        hit = None
        if tok[i] in _REL_FIRST and not _particle(tok, i):
            hit = next(((k, r) for k, r in _REL_KEYS if tuple(tok[i : i + len(k)]) == k), None)
        if hit:
            key, rel = hit
            negated = _negation_before(segs[-1][2]) != (" ".join(key) in L.NEGATIVE_RELATIONS)
            segs.append((rel, key, [], negated))
            i += len(key)
            continue
        segs[-1][2].append(tok[i])
        i += 1
    return segs


def _particle(tok: list[str], i: int) -> bool:
    """Whether ``tok[i]`` is no relation word here: "made from oak", "made out of metal" (a material), "switched off"
    ("off" after a word WordNet knows only as a verb: a state, not a place), "off-white" (a shade)."""
    if tok[i] == "off" and tok[i + 1 : i + 2] and tok[i + 1] in L.COLORS:  # "the off-white vase": a shade
        return True
    if not i:
        return False
    if tok[i] in ("from", "out"):  # "made out of metal"
        return tok[i - 1] == "made"
    if tok[i] == "off":
        wn = get_wordnet()
        return wn is not None and not wn.is_noun(tok[i - 1]) and bool(wn.verb_bases(tok[i - 1]))
    return False


def _attach(out: ParsedQuery, rel: RelationType, key: tuple[str, ...], part: list[str], negated: bool) -> None:
    """One landmark noun phrase of a relation segment: a support, a structure relation or a feature."""
    part, *strays = _clause_pieces(part)
    out.strays += strays  # "around the bedroom for my laptop": a phrase that may name the target
    if not part and strays:
        return
    if _denied(out, rel, key, part, negated):
        return
    np_ = parse_np(part)
    said_not = negated != (" ".join(key) in L.NEGATIVE_RELATIONS)  # "not near", not "far from"
    clause = " ".join([*(["not"] if said_not else []), *key, *part])
    room_head = np_ is not None and bool(np_.rooms) and not np_.known and room_kind(np_.name) is not None
    if np_ is None or not np_.name or room_head:  # a pronoun, or a room named as the landmark
        if np_ is not None and np_.rooms and rel == "inside":  # "in the bathroom with the blue tiles"
            out.add_scope(ScopeMention("room", list(np_.rooms), clause, negated))
        elif np_ is None or not np_.rooms:
            out.pronoun_relations.append((rel, negated))
        elif rel in R.PROXIMITY and not negated and out.primary is not None:
            out.primary.rooms += [r for r in np_.rooms if r not in out.primary.rooms]  # a likely room
            out.notes.append(f"{clause!r}: a room, read as a likely room (no relation to a room is measured)")
        else:  # "left of the kitchen": no relation to a room is measured, and a room is no object
            out.notes.append(f"{clause!r} not applied: a relation to a room is not measured")
        return
    head = np_.name.split()[-1]
    if head in L.STRUCTURES:
        _structure(out, rel, head, negated, clause)
        if np_.rooms and not negated:  # "on the kitchen floor", "on the bedroom wall": in that room
            out.add_scope(ScopeMention("room", list(np_.rooms), clause, negated))
        return
    said = [t for t in part if t not in DETERMINERS]
    if said and not V.canonical(said[-1]) and O.dwelling(said[-1]):  # "anywhere in the house": the whole recording
        out.notes.append(f"{clause!r}: the whole recording, no landmark")
        return
    if not np_.known and np_.name.split()[-1:] and np_.name.split()[-1] in PART_NOUNS:  # "the foot of the stairs",
        # "the far side of the room": a part of nothing named (a room's part WordNet names is no landmark either)
        out.notes.append(f"not read: {clause!r} (a part of no object named: no landmark)")
        return
    if not np_.known and np_.name in G.GROUP_NOUNS:  # "the last chair in the row": its own group
        out.notes.append(f"not read: {clause!r} (the group of the target's own kind: no landmark)")
        return
    weak = np_.resolution is not None and (np_.resolution.tentative or np_.resolution.source == "wordnet gloss")
    made = np_.attributes.material is not None and not np_.count and not any(t in DETERMINERS for t in part)
    if key == ("with",) and (
        not np_.known or weak or made or _pattern_of(said)
    ):  # "with a red handle", "with glass doors"
        out.structure_notes.append("feature: " + " ".join(t for t in part if t not in DETERMINERS))
        return
    if _colour_said(out, key, said):  # "a round velvet one in dark green": its colour, no landmark
        return
    bare = not any(t in DETERMINERS for t in part)
    why = None if np_.known or np_.resolution is not None else O.no_landmark(np_.name, said[-1:], bare)
    if why is not None:  # "in this morning", "by any chance": a landmark names an object too
        out.notes.append(f"not read: {clause!r} ({why}: no landmark)")
        return
    np_.relation = "near" if rel == "in_middle" else rel  # "in the middle of the table": near it
    np_.negated = np_.negated or negated
    np_.clause = clause
    out.supports.append(np_)


def _colour_said(out: ParsedQuery, key: tuple[str, ...], said: list[str]) -> bool:
    """Whether an "in" phrase says the target's colour ("the sofa in dark grey", "one in navy
    blue"): colour words only, the last one a colour; the target takes it where it has none."""
    p = out.primary
    if key != ("in",) or p is None or not said or said[-1] not in L.COLORS or said[-1] in L.COLOR_MODIFIERS:
        return False
    if not all(w in L.COLORS or w in L.COLOR_MODIFIERS for w in said):
        return False
    if p.attributes.color is None:
        p.attributes.color = " ".join(said)
    return True


def _pattern_of(said: list[str]) -> bool:
    """Whether a "with" phrase ends in a noun of no thing after an object's name: "the cushion with
    the flower pattern", "a mug with a cat design", "with polka dots": how it looks, no flower."""
    wn = get_wordnet()
    last = said[-1] if len(said) >= 2 else ""
    if wn is None or not last.isalpha() or V.canonical(last) or not wn.is_noun(last) or wn.is_adjective(last):
        return False
    return bool(O.abstract(last)) or O.concrete(last) is False


def _denial_at(part: list[str]) -> int | None:
    """Where a "not" opens another object in a landmark's words ("the sink not the glass", and
    "not the glass" after a comma or an "and"), or None."""
    for k, t in enumerate(part[:-1]):
        if t == "not" and part[k + 1] in DETERMINERS:
            named = parse_np(part[k + 1 :])
            if named is not None and named.name:  # not "not the one on the counter": a denial of its own
                return k
    return None


def _set_against(target: ParsedTarget | None, other: ParsedTarget) -> bool:
    """Whether ``other`` is an object the target could be taken for (the same category, one the
    lexicon lists as confusable with it, or another small object): "the bottle on the table, not
    the glass" sets the glass against the bottle, where "near the sink, not the fridge" denies
    the relation to the fridge. Unknown categories count as set against (nothing is measured)."""
    have, said = V.canonical(target.name) if target else None, V.canonical(other.name)
    if have is None or said is None:
        return True
    a, b = V.CATEGORIES[have], V.CATEGORIES[said]
    return have == said or said in a.confusable or have in b.confusable or a.size == b.size == "small"


def _denied(out: ParsedQuery, rel: RelationType, key: tuple[str, ...], part: list[str], negated: bool) -> bool:
    """A landmark's words holding "not" and another object (``_denial_at``), read: the words
    before it are a landmark as said; the object after it, when it could be taken for the target
    (``_set_against``), is noted and not measured (a relation to it was never said, and denied it
    could rule out the meant object standing by it); else the relation is denied of it ("near the
    sink, not the fridge": not near the fridge). False when there is no such "not"."""
    k = _denial_at(part)
    if k is None:
        return False
    if any(t != "," for t in part[:k]):
        _attach(out, rel, key, [t for t in part[:k] if t != ","], negated)
    rest = part[k + 1 :]
    if _set_against(out.primary, parse_np(rest) or ParsedTarget(name="", known=False)):
        out.notes.append(f"not read: {'not ' + ' '.join(rest)!r} (an object set against the target: no landmark)")
    else:
        _attach(out, rel, key, rest, True)
    return True


def _structure(out: ParsedQuery, rel: RelationType, head: str, negated: bool, clause: str = "") -> None:
    """A relation to a wall or corner is a relation of the primary; others are notes. The same
    relation said and denied ("against the wall ... not against the wall") is a conflict."""
    kind = R.structure_relation(head) or (rel if R.family(rel) == "structural" else None)  # in_middle
    if kind is None:
        out.structure_notes.append(f"{'not ' if negated else ''}{rel} {head}")
        return
    spec = RelationSpec(type=kind, reference=head.rstrip("s"), negated=negated)
    _primary_relation(out, spec, clause or f"{'not ' if negated else ''}{kind.replace('_', ' ')}")


def _primary_relation(out: ParsedQuery, spec: RelationSpec, clause: str) -> None:
    """Set the target's relation to the room's structure, or add a second one as a goal note; a
    relation and its own negation are recorded in ``out.conflicts``."""
    first = out.primary_relation
    if first is None:
        out.primary_relation, out.primary_clause = spec, clause
    elif first.type == spec.type and first.negated != spec.negated:
        out.conflicts.append((out.primary_clause or first.type.replace("_", " "), clause))
    elif first.type != spec.type or first.negated != spec.negated:
        out.structure_notes.append(f"{'not ' if spec.negated else ''}{spec.type}")


def _ranking(match: G.RankMatch | None, out: ParsedQuery) -> ParsedRanking | None:
    if match is None:
        return None
    viewer = match.reference[-1:] in (["me"], ["us"], ["viewer"])  # "the cup closest to me": the viewer
    ref = parse_np(match.reference) if match.reference and not viewer else None
    quantity, order = match.quantity, match.order
    if quantity == "distance" and (ref is None or not ref.name):
        if not viewer and match.reference[-1:] != ["camera"]:
            out.notes.append(f"'{match.word}': no landmark named; ranked by distance from the viewer")
        quantity, ref = "depth", None
    return ParsedRanking(match.form, quantity, order, match.word, match.index, match.group, ref)


def _read_segments(out: ParsedQuery, tok: list[str]) -> None:
    """The subject noun phrase (the segment without a relation) and every landmark of ``tok``."""
    host: ParsedTarget | None = None  # the landmark a relative clause describes ("the table that ...")
    bare: ParsedTarget | None = None  # a holder named last, with nothing after it ("on the table")
    segments = _segments(tok)
    if _object_relative(out, segments):
        return
    or_before = False  # the segment before ended with "or": "on the table or on the counter"
    for rel, key, seg, negated in segments:
        parts = _split_np(seg)
        if rel is not None and seg is segments[-1][2]:
            parts = _fronted_target(out, seg, parts)
        if rel is None:
            out.primary = _subject(out, parts[0]) if parts else None
            rest = _attribute_alternatives(out, seg, _appositives(out, parts[1:], "or" in seg))
            _choices(out, seg, rest)
            _pronoun_named(out, rest)
            _listed_places(out, rest, seg)
            continue
        parts = _appositives(out, parts, "or" in seg)
        before = len(out.supports)
        for part in parts:
            _attach(out, rel, key, part, negated)
        added = out.supports[before:]
        _between_structure(out, rel, parts, added)
        _alternatives(out, added, seg, negated, out.supports[before - 1] if or_before and before else None)
        or_before = _ends_with_or(seg)
        # "the book on the table with a lamp on it": what the holder has may be the holder's too
        unmarked = host is None and bare is not None and (rel in R.PROXIMITY or rel == "holds") and not negated
        for np_ in added if host is not None or unmarked else []:
            np_.of, np_.unmarked = (host or bare).name, unmarked  # type: ignore[union-attr]
            out.notes.append(f"{np_.clause!r} may describe the {np_.of}: both readings are measured")
        host = added[-1] if added and parts and _opens_relative(parts[-1]) else None
        # "the book on the coffee table beside the pillow": a proximity phrase right after a
        # holder may describe the holder too (the prepositional phrase's attachment is open)
        alone = len(added) == 1 and len(parts) == 1 and not set(seg) & {"and", "or", ",", "but", "nor"}
        bare = added[-1] if alone and rel in HOLDERS and not negated else None


def _between_structure(out: ParsedQuery, rel: RelationType, parts: list[list[str]], added: list[ParsedTarget]) -> None:
    """ "between the bed and the wall": one end of a "between" is the room's structure (read as its
    relation: against the wall), so the object end is measured as near, not between two beds."""
    walls = [p for p in parts if p and p[-1] in L.STRUCTURES]
    if rel != "between" or not walls or len(added) != 1:
        return
    added[0].relation = "near"
    out.notes.append(f"{added[0].clause!r}: the other end is the {walls[0][-1]}: near the {added[0].name}")


def _object_relative(out: ParsedQuery, segments: list[Segment]) -> bool:
    """ "the table the lamp is on", "the shelf the books are sitting on": a relative clause with no
    pronoun, a known object and a copula or a verb of position, its preposition stranded at the
    end, says where that object is, so the first one bears the inverse relation to it (the table
    holds the lamp; ``relations.inverse``). Sets ``out.primary`` and the landmark; False when the
    sentence is not of that shape ("the lamp the kids knocked over")."""
    if len(segments) != 2 or segments[1][2]:
        return False
    rel, subject = segments[1][0], segments[0][2]
    k = next((i for i in range(1, len(subject)) if subject[i] in DETERMINERS), None)
    inverse = R.inverse(rel) if rel is not None and not segments[1][3] else None
    if k is None or inverse is None:
        return False
    end = len(subject)
    while end > k + 1 and subject[end - 1] in FILLERS | _AUXILIARIES:  # "the books are (sitting) on"
        end -= 1
    first, second = parse_np(subject[:k]), parse_np(subject[k:end])
    if first is None or second is None or not first.name or not second.name or end == len(subject):
        return False  # "the lamp the kids knocked over": a verb of its own
    if not second.known and _not_an_object(second) is not None:
        return False  # "the kids": no object
    if _not_an_object(first) is not None:
        return False
    second.relation, second.clause = inverse, " ".join([*subject[k:], *segments[1][1]])
    out.primary = first
    out.supports.append(second)
    out.notes.append(f"{second.clause!r} is said of the {second.name}: measured as the {first.name} '{inverse}' it")
    return True


_MAYBE = frozenset({"maybe", "perhaps", "possibly", "probably"})

_MIGHT = frozenset({"might", "may", "could"})


def _ends_with_or(seg: list[str]) -> bool:
    """Whether a segment's words end with "or" (a hedge after it allowed: "or maybe"), or with a
    "but" and a modal ("usually on the desk but might be on the shelf"): the next place is an
    alternative."""
    words = [t for t in seg if (t not in FILLERS or t in _MIGHT) and t not in _MAYBE and t not in PRONOUNS]
    return words[-1:] == ["or"] or (len(words) >= 2 and words[-2] == "but" and words[-1] in _MIGHT)


def _alternatives(
    out: ParsedQuery, added: list[ParsedTarget], seg: list[str], negated: bool, before: ParsedTarget | None
) -> None:
    """Landmarks said as alternatives, "or" between them ("on the desk or the nightstand", "on the
    table or on the counter"): each later one is ``either`` to the first (the target needs meet
    one). Not of denied ones ("not on the desk or the shelf" denies both), nor where "and" joins
    them too."""
    first = before or (added[0] if "or" in seg and "and" not in seg else None)
    if first is None or negated or first.negated or first.relation == "between":
        return
    later = [np_ for np_ in added if np_ is not first and not np_.negated and np_.relation != "between"]
    for np_ in later:
        np_.either = first.name
        out.notes.append(f"{first.clause!r} or {np_.clause!r}: either place answers")


RELATIVE_PRONOUNS = {"that", "which", "who", "whose"}

# the relations of a landmark that holds the target, after which a proximity phrase may describe
# the landmark instead of the target ("on the bed beside the rug")
HOLDERS: frozenset[str] = frozenset({"on", "inside"})


def _opens_relative(part: list[str]) -> bool:
    """Whether a landmark phrase ends by opening a relative clause on it ("the table that stands",
    "the shelf which is"): a relative pronoun after its first word, and nothing after it but
    fillers (the clause's relation phrase is the next segment)."""
    at = max((i for i, t in enumerate(part) if t in RELATIVE_PRONOUNS), default=0)
    return at > 0 and all(t in FILLERS or t in NEGATORS for t in part[at + 1 :])


CHOICE_WORDS = {"or", "either", "whether", "nor"}


def _fronted_target(out: ParsedQuery, seg: list[str], parts: list[list[str]]) -> list[list[str]]:
    """ "on the counter, the kettle", "in the kitchen, by the sink, the mug": places said first,
    then after a comma the object, ending the sentence. When the subject names nothing, that last
    noun phrase is the target (set in ``out.primary``); the parts left are the landmarks."""
    named = out.primary is not None and out.primary.name and out.primary.name not in O.INDEFINITES
    named = named and not out.light_subject  # "the doohickey on the counter, the toaster"
    if not named and parts and (inverted := _inverted(out, parts[-1])) is not None:
        return [*parts[:-1], inverted]  # "between the bed and the wardrobe there's a rug": the last part
    if named or "," not in seg or len(parts) < 2:  # "whatever is on the nightstand, the lamp": named
        return parts
    last = seg[len(seg) - 1 - seg[::-1].index(",") + 1 :]
    np_ = parse_np(last) if last == parts[-1] else None
    if np_ is None or not np_.name or _not_an_object(np_) is not None:
        return parts
    out.primary = np_
    out.notes.append(f"read {np_.name!r} as the object: named after the places it is in")
    return parts[:-1]


_COPULAS = frozenset({"is", "are", "was", "were", "s", "sits", "stands"})


def _inverted(out: ParsedQuery, seg: list[str]) -> list[str] | None:
    """ "by the sofa is a lamp", "on the desk there's a mug": a place, a copula and the object said
    last (a locative inversion). Sets the object as ``out.primary`` (and ``promoted``: a later
    sentence that names another object makes it a landmark again); the landmark's words, or None."""
    k = next((i for i in range(1, len(seg) - 1) if seg[i] in _COPULAS | {"there"} and seg[i + 1] in DETERMINERS), None)
    if k is None:
        return None
    place = seg[: k - 1] if seg[k - 1] == "there" else seg[:k]  # "there is a", "there's a" (read "there a")
    np_ = parse_np(seg[k + 1 :])
    if not place or np_ is None or not np_.name or _not_an_object(np_) is not None:
        return None
    np_.relation, np_.clause = "near", " ".join(seg[k + 1 :])
    out.primary, out.promoted, out.inverted = replace(np_, relation=None, clause=""), np_, True
    out.notes.append(f"read {np_.name!r} as the object: said as a landmark of a subject that names none")
    return place


def _appositives(out: ParsedQuery, parts: list[list[str]], offered: bool = False) -> list[list[str]]:
    """The parts that are no appositive of the target (``_appositive`` merges those). Two that say
    different values of one attribute ("which chair is further from the door, the red one or the
    blue one"), or one that says another value than the target after an "or" (``offered``: "the
    red mug or the blue one"), offer a choice: that attribute is no constraint then."""
    p = out.primary
    before = {f: getattr(p.attributes, f) for f in _CHOSEN} if p is not None and offered else {}
    kept: list[list[str]] = []
    said: list[list[str]] = []
    for part in parts:
        (said if _appositive(out, part) else kept).append(part)
    if not said or out.primary is None:
        return kept
    nps = [parse_np([t for t in part if t not in FILLERS and t != "not"]) for part in said]
    _not_chosen(out, [TargetAttributes(**before), *(n.attributes for n in nps if n is not None)])
    return kept


_CHOSEN = ("color", "size", "material")  # the attributes a choice between two of one kind may differ in


def _appositive(out: ParsedQuery, part: list[str]) -> bool:
    """ "the lamp, the tall one", "the pot on the stove, the big one": a noun phrase after a comma
    that is "the" / "a", attribute words and "one", said of the target: its attributes are the
    target's (merged into ``out.primary``). False for any other part, or with no target yet."""
    words = [("one" if t == "ones" else t) for t in part if t not in FILLERS]  # "the grey ones"
    negated = words[:1] == ["not"]  # "the mug, not the white one": the colour it is not
    words = words[1:] if negated else words
    said = words[1:-1]
    if out.primary is None or not out.primary.name or len(words) < 3 or words[0] not in {"the", "a"}:
        return False
    if words[-1] != "one" or not all(t in _ATTRIBUTE_WORDS for t in said):
        return False
    np_ = parse_np(words)
    if np_ is None or np_.name:
        return False
    _merge_attributes(out.primary.attributes, _negated(np_.attributes) if negated else np_.attributes)
    return True


# words that offer furniture after a smaller object as guesses at where it is, not as choices
PLACE_GUESSES = frozenset({"where", "maybe", "probably", "perhaps", "possibly", "prob", "prolly"})
REFERENCE_PREPS = frozenset({"to", "from", "than"})  # a phrase that names a ranking's reference, no choice


def _choices(out: ParsedQuery, seg: list[str], rest: list[list[str]]) -> None:
    """The other objects a subject offers as the answer ("the lamp or the chair", "which is
    bigger, the mug or the bowl", "which of the lamp and the chair is closer to the sofa"): kept
    in ``out.choices`` when they are joined by "or", or compared by a ranking, and each names an
    object of a category other than the target's. A subject that is only a question word or a
    pronoun ("which one is closer ..., the plant or the lamp") gives way to the first choice."""
    if not rest or not (CHOICE_WORDS & set(seg) or out.ranking is not None):
        return
    said = out.primary
    for part in rest:
        if part[0] in REFERENCE_PREPS and out.ranking is not None:  # "closer to the bed or to the desk"
            out.notes.append(
                f"not read: {'or ' + ' '.join(part)!r} (a second reference: the ranking measures the first)"
            )
            continue
        if _set_aside(out, part):  # "the lamp closest to the door, (but) not the floor lamp"
            continue
        np_ = parse_np(part)
        if _attribute_choice(out, np_):
            continue
        if np_ is None or not np_.name or _not_an_object(np_) is not None:
            continue
        p = out.primary
        if p is None or not p.name or (p is said and _not_an_object(p) is not None):
            out.primary = np_
        elif V.canonical(np_.name) != V.canonical(p.name) and np_.name != p.name:
            if out.ranking is None and PLACE_GUESSES & set(seg) and _larger(np_.name, p.name):
                continue  # "where's my laptop, maybe the desk or the couch": where it is (``_listed_places``)
            if all(np_.name != c.name for c in out.choices):
                out.choices.append(np_)
    if not out.choices:
        return
    names = ", ".join(n.name for n in [out.primary, *out.choices] if n is not None)
    out.notes.append(f"a choice between {names}: candidates of each are searched and compared")
    if said is not None and said is not out.primary and said.text:  # "which is softer, the pillow or ..."
        graded = [w for w in said.text.split() if S.graded(w)]
        what = f"{', '.join(graded)}: a comparison no stage measures, any of them may answer" if graded else ""
        out.notes.append(f"not read: {said.text!r}" + (f" ({what})" if what else ""))


def _attribute_choice(out: ParsedQuery, np_: ParsedTarget | None) -> bool:
    """ "is the red chair or the blue chair closer to the door", "which is bigger, the red mug or
    the blue one": a choice between two of one kind told apart by colour, size or material. The
    target's own word for what differs is no constraint then (it would rule out the other one):
    dropped from the target and noted, and the ranking compares every candidate of the kind."""
    p = out.primary
    if np_ is None or p is None or not p.name:
        return False
    same = np_.name in {"one", "ones"} or V.canonical(np_.name) == V.canonical(p.name) or np_.name == p.name
    if not same:
        return False
    return _not_chosen(out, [p.attributes, np_.attributes])


_HEDGES = frozenset({"or", "maybe", "perhaps", "probably", "possibly"})


def _attribute_alternatives(out: ParsedQuery, seg: list[str], rest: list[list[str]]) -> list[list[str]]:
    """ "the blue or green mug", "the mug, blue or green", "the blue mug, or maybe green": values
    of one attribute offered with "or" are no constraint (``_not_chosen``), and a colour word is
    never the target or a choice ("the blue" before "or green mug" is the mug's). The parts left."""
    p = out.primary
    if "or" not in seg or p is None:
        return rest
    offered = [p.attributes]
    if p.name in _ATTRIBUTE_WORDS:  # "the blue or green mug": the subject was the colour alone
        named = next(
            (n for n in map(parse_np, rest) if n is not None and n.name and n.name not in _ATTRIBUTE_WORDS), None
        )
        if named is None:
            return rest
        lone = TargetAttributes()
        _read_attributes([p.name], [False], lone)
        out.primary, offered, p = named, [lone, named.attributes], named
        rest = [r for r in rest if parse_np(r) is not named and " ".join(r) != named.text]
    kept = []
    for part in rest:
        words = [t for t in part if t not in DETERMINERS and t not in _HEDGES]
        an_object = any(t in DETERMINERS for t in part) and V.canonical(" ".join(words)) is not None
        if words and set(words) <= _ATTRIBUTE_WORDS and not an_object:  # "or the glass": an object, no material
            said = TargetAttributes()
            _read_attributes(words, [False] * len(words), said)
            if said.color in L.COLOR_MODIFIERS:  # "the lamp or light": a name, no shade offered
                continue
            if p.attributes.not_color and said.color and not p.attributes.color:  # "not white or grey"
                p.attributes.other.append(f"not {said.color}")  # denied too: a detail, never a colour asked
                continue
            offered.append(said)
        else:
            kept.append(part)
    if len(offered) > 1 and not _not_chosen(out, offered):
        for said in offered[1:]:
            _merge_attributes(p.attributes, said)
    return kept


def _not_chosen(out: ParsedQuery, offered: list[TargetAttributes]) -> bool:
    """Clear each of the target's attributes the ``offered`` ones give two or more values of (a
    choice between them: no constraint), noting it; whether any was cleared."""
    assert out.primary is not None
    cleared = False
    for f in _CHOSEN:
        values = list(dict.fromkeys(v for v in (getattr(a, f) for a in offered) if v))
        if len(values) > 1:
            setattr(out.primary.attributes, f, None)
            name, cleared = out.primary.name, True
            out.notes.append(
                f"a choice between {' and '.join(values)} {name}s: any {name} may answer ({f} not applied)"
            )
    return cleared


def _larger(place: str, target: str) -> bool:
    """Whether category ``place`` is large furniture or a fixture (the vocabulary's size class) and
    ``target`` is not (an unknown target counts as small: "keys, kitchen table")."""
    a, b = V.canonical(place), V.canonical(target)
    return a is not None and V.CATEGORIES[a].size == "large" and (b is None or V.CATEGORIES[b].size != "large")


def _set_aside(out: ParsedQuery, part: list[str]) -> bool:
    """Whether a listed phrase sets an object aside ("..., not the floor lamp", "except the
    armchair": a denial, ``chat.contrasts``): noted, never offered as a choice or a place."""
    if "not" not in part[:2]:
        return False
    note = f"not read: {' '.join(part)!r} (an object set aside, not offered: the target is another)"
    if note not in out.notes:
        out.notes.append(note)
    return True


def _listed_places(out: ParsedQuery, rest: list[list[str]], seg: list[str]) -> None:
    """ "blue mug, desk", "keys, kitchen table": a bare noun phrase after a comma, naming a larger
    category than the target's and nothing else, says where the target is (near it); joined by
    "or" in the subject's words ``seg`` ("my laptop, maybe the desk or the couch"), either place
    answers. Attribute words alone after a comma describe the target ("the lamp, tall", "it is
    grey and small")."""
    p = out.primary
    if p is None or out.choices:
        return
    before = len(out.supports)
    for part in rest:
        if set(part) <= _ATTRIBUTE_WORDS:  # "the lamp, tall", "it is grey and small": the target's own
            said = TargetAttributes()
            _read_attributes(part, [False] * len(part), said)
            _merge_attributes(p.attributes, said)
            continue
        if not p.name or _set_aside(out, part):  # "any chair except the armchair": never where it is
            continue
        np_ = parse_np(part)
        if np_ is None or not np_.known or np_.count or np_.negated or not _larger(np_.name, p.name):
            continue
        a = np_.attributes
        if a.color or a.size or a.material or a.other:
            continue
        np_.relation, np_.clause = "near", " ".join(part)
        out.supports.append(np_)
        out.notes.append(f"{np_.clause!r}: a larger object listed after the target, read as where it is (near it)")
    if len(out.supports) > before:
        _alternatives(out, out.supports[before:], seg, False, None)


def _pronoun_named(out: ParsedQuery, rest: list[list[str]]) -> None:
    """ "the blue one, the mug": a subject that is a pronoun with its description, and after a
    comma the object it means; that object is the target, with the pronoun's attributes."""
    said = out.primary
    if said is None or said.name or out.choices:
        return
    for part in rest:
        np_ = parse_np(part)
        if np_ is not None and np_.name and _not_an_object(np_) is None:
            _merge_attributes(np_.attributes, said.attributes)
            np_.same, np_.other = np_.same or said.same, np_.other or said.other
            out.primary = np_
            return


def _clause_pieces(tokens: list[str]) -> list[list[str]]:
    """``tokens`` cut at the words that open another clause (``NOUN_TERMINATORS``): "the cellar
    for a bucket" -> [the cellar], [a bucket]; the first piece always (maybe empty), then every
    later piece that has words."""
    pieces: list[list[str]] = [[]]
    for t in tokens:
        if t in NOUN_TERMINATORS:
            pieces.append([])
        else:
            pieces[-1].append(t)
    return [pieces[0], *(p for p in pieces[1:] if p)]


def _lead_words(tok: list[str], wrapper: str = "") -> int:
    """How many words before the noun phrase's last determiner are no part of it: a verb phrase
    the wrapper left ("wanna grab my phone", "take a look", "mind fetching the box"). None are
    where those words hold a category, a room or a pronoun ("the mug the kid uses"), or "of" ends
    them ("a cup of the tea")."""
    k = max((i for i, t in enumerate(tok) if t in DETERMINERS), default=0)
    lead, rest = tok[:k], [t for t in tok[k + 1 :] if t not in FILLERS | DETERMINERS | PRONOUNS]
    verb_said = len(lead) >= 3 or bool(wrapper and wrapper not in DETERMINERS and wrapper not in LEAD_NOUNS)
    if rest and len(lead) >= 2 and lead[-1] == "of" and verb_said and not any(t in DETERMINERS for t in lead):
        return k  # "i lost track of a white bowl", "took care of the plant": a verb, a bare noun, "of"
    if not lead or not rest or lead[-1] == "of" or any(t in PRONOUNS for t in lead) or _head_span(lead):
        return 0  # "which flora is the (tallest)": no noun after the determiner
    if any((t in RELATIVES or t == "where") and _after_object(lead, j) for j, t in enumerate(lead)):
        return 0  # "the drawer where i keep my socks": an object, then a clause on it
    return 0 if any(_match_room(lead, i) for i in range(len(lead))) else k


LEAD_NOUNS = {"which", "what", "whichever", "me", "us", "please"}  # a wrapper word that is no verb


def _subject(out: ParsedQuery, tokens: list[str]) -> ParsedTarget | None:
    """The subject noun phrase of a sentence's first segment. Words before it that are no part
    of it (``_lead_words``) are noted as not read; the phrases after a clause word ("check the
    cellar for a bucket") are kept in ``out.strays`` for ``_choose_target``. A subject that
    names no object gives way to its "of" phrase where that names one ("thinking of a mug")."""
    first, *strays = _clause_pieces(tokens)
    out.strays += strays
    k = _lead_words(first, out.lead)
    said = [out.lead] if not k and out.lead in DETERMINERS else []  # "find the counted": a noun's place
    np_ = parse_np(said + first[k:]) if first[k:] else None
    if k and first[k - 1] == "not" and np_ is not None and np_.attributes.color:  # "not the white mug"
        np_.attributes = _negated(np_.attributes)
        k -= 1
    if k:
        out.notes.append(f"not read: {' '.join(first[:k])!r} (no object named there)")
    head = np_.name.split()[-1:] if np_ is not None else []
    light_head = bool(head) and (head[0] in LIGHT_NOUNS or O.placeholder(head[0]))  # "that stuff", "the doohickey"
    out.light_subject = (
        light_head
        or bool(LIGHT_NOUNS & set(first[k:]))
        and (
            bool(light_head)
            or (
                np_ is None and set(first[k:]) <= LIGHT_NOUNS | DETERMINERS | DEMONSTRATIVES
            )  # "that thing on the desk"
        )
    )
    if np_ is not None and not k and not said and out.lead in NOUN_POSITION and np_.text:  # "which flora"
        np_.text = f"{out.lead} {np_.text}"
    if np_ is not None and _not_an_object(np_) is not None and "of" in first[k:]:  # "i thinking of a mug"
        j = len(first) - first[::-1].index("of")
        after = parse_np(first[j:]) if first[j:] else None
        if after is not None and after.name and _not_an_object(after) is None:
            out.notes.append(f"not read: {' '.join(first[k : j - 1])!r} (no object named there)")
            return after
    return np_
