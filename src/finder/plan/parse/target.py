"""Which phrase is the target: a subject that names no object gives way to the phrase that does;
parts said of the target are details; groups, contents compounds and purposes."""

from __future__ import annotations

from dataclasses import replace

from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import vocab as V
from finder.language.kinds import kind_of
from finder.language.purpose import find_purpose, named_categories
from finder.plan import objecthood as O
from finder.plan.parse.clauses import _read_segments
from finder.plan.parse.model import ParsedQuery, ParsedRanking, ParsedTarget, ScopeMention
from finder.plan.parse.noun_phrase import _after_determiner, _not_an_object, parse_np
from finder.plan.parse.words import CLAUSE_SUBJECTS, DETERMINERS
from finder.plan.rooms import room_kind
from finder.state import RankQuantity


def _choose_target(out: ParsedQuery, group: bool = False) -> None:
    """Keep the sentence's subject as its target only where it names an object (``objecthood``):
    otherwise the first phrase after a clause word that does ("could you check the cellar for a
    bucket" -> bucket), the subject a room then the room to search (hard, as "in the cellar").
    A subject that is no object and no room, and every phrase not used, is listed in the notes;
    with no object named at all the sentence has no target (``primary`` None). With a ``group``
    said before ("out of all the towels, the one by the sink") no landmark stands in: the group
    names the target."""
    subject, strays, out.strays = out.primary, out.strays, []
    why = _not_an_object(subject) if subject is not None else "no noun phrase"
    found: ParsedTarget | None = None
    if why is not None:
        for k, stray in enumerate(strays):
            np_ = parse_np(stray)
            if np_ is not None and np_.name and _not_an_object(np_) is None:
                found, strays = np_, strays[:k] + strays[k + 1 :]
                break
    for stray in strays:
        out.notes.append(f"not read: {' '.join(stray)!r}")
    if why is None:
        return
    if subject is not None and why in O.WEAK and subject.rooms and not room_kind(subject.name):
        if _after_determiner(subject):  # "the bathroom vanity": a room's kind of thing, as "the picture fame"
            return
    rooms = [r for r in (subject.rooms or [subject.name]) if room_kind(r)] if subject is not None else []
    if subject is not None and found is None and _described_as_object(out, subject, why, bool(rooms)):
        return  # "the red lounge pushed against the wall", "the lowest lam": said as a thing
    indefinite = subject is not None and subject.name in O.INDEFINITES  # "something left of the sofa"
    if found is None:  # "between the lamp and the plant, show me the taller one": a choice
        found = _between_as_choice(out)
    # "in the kitchen, have you seen the mug?": said as a landmark (not "the thing left of the tv":
    # a light noun says the object is not named, and its landmark is no guess at it)
    structure = why == "a part of the room"  # "the wall by the door": the door is no guess at a wall
    asked = subject is not None and subject.text.split()[:1] in (["which"], ["what"]) and subject.name == "room"
    structure = structure and not asked  # "which room has the piano": the piano, asked for its room
    if why == "a room" and subject is not None and _room_as_thing(out, subject):
        return
    if found is None and not indefinite and not out.light_subject and not group and not structure:
        found = _landmark_as_target(out)
    if subject is not None and rooms and not subject.known:  # "check the cellar", "the living room"
        out.add_scope(ScopeMention("room", rooms, subject.text or " ".join(rooms)))
    elif subject is not None:
        out.notes.append(f"not read as the object: {subject.text or subject.name!r} ({why})")
    out.primary = found


def _room_as_thing(out: ParsedQuery, subject: ParsedTarget) -> bool:
    """ "the stairs by the door", "the hallway next to the bathroom": a room's word said after a
    determiner as the subject of a place is the thing there (scans label stairs), never a guess
    that its landmark is the object meant: looked for as said, the place kept; no room scope."""
    if not out.supports or not _after_determiner(subject) or subject.known:
        return False
    subject.rooms = []
    out.notes.append(f"{subject.name!r} is looked for as said: a room's word, said as the subject of a place")
    return True


def _between_as_choice(out: ParsedQuery) -> ParsedTarget | None:
    """ "between the shoe rack and the plant, show me the taller one": a ranking whose target
    names no object, over the two objects of a "between": they are the choice (the first the
    target, the second in ``out.choices``), not the landmarks of a third object; so is a
    "between" said beside another place of the target ("between the mug and the cup, which one
    is on the desk": the other place says which; "what's between the lamp and the plant" asks
    for a third object)."""
    framed = [s for s in out.supports if s.relation == "between"]
    pair = [s for s in framed if s.name and _not_an_object(s) is None]
    last = max((k for k, s in enumerate(out.supports) if s.relation == "between"), default=len(out.supports))
    placed = any(s.relation not in (None, "between") for s in out.supports[last + 1 :])  # said after it
    if (out.ranking is None and not placed) or len(pair) != 2:
        return None
    first, second = (replace(s, relation=None, clause="") for s in pair)
    out.supports = [s for s in out.supports if s.relation != "between"]
    out.notes += [f"not read: {s.text or s.name!r}" for s in framed if s not in pair]
    if V.canonical(first.name) != V.canonical(second.name):
        out.choices.append(second)
    how = "the ranking compares them" if out.ranking is not None else "the places say which"
    out.notes.append(f"a choice between {first.name}, {second.name}: {how}")
    return first


def _landmark_as_target(out: ParsedQuery) -> ParsedTarget | None:
    """The first landmark that names an object, taken out of ``out.supports`` to be the target,
    when the subject names none: its relation to a subject that is no object ("in the kitchen,
    have you seen the mug": kitchen near mug) means nothing; None when no landmark names one."""
    for k, np_ in enumerate(out.supports):
        if np_.name and not np_.negated and _not_an_object(np_) is None:  # not "not the one by the door"
            out.supports.pop(k)
            out.promoted = np_
            out.notes.append(f"read {np_.name!r} as the object: said as a landmark of a subject that names none")
            for s in out.supports:  # "have you seen the backpack that's under the desk": its own clause
                s.either = None if s.either == np_.name else s.either
                if s.of == np_.name:
                    s.of = None
                    out.notes = [
                        n
                        for n in out.notes
                        if n != f"{s.clause!r} may describe the {np_.name}: both readings are measured"
                    ]
            np_.attributes.other = [w for w in np_.attributes.other if w not in CLAUSE_SUBJECTS]  # "you (seen)"
            return replace(np_, relation=None, clause="")
    return None


def _described_as_object(out: ParsedQuery, subject: ParsedTarget, why: str, room: bool) -> bool:
    """Whether the sentence describes its subject as a thing, against the objection ``why``: a
    colour, size or material, or a relation to the room's structure ("the red lounge against the
    wall": no room has those); for a noun WordNet reads as an abstraction or does not know
    (``objecthood.WEAK``) in noun position, also a relation to a landmark, a ranking or a count
    ("the phon on the bed", "the lowest lam", "there are two lams"; not "show me the lower one")."""
    a = subject.attributes
    if a.color is not None or a.size is not None or a.material is not None or out.primary_relation is not None:
        return room or why in O.WEAK
    said = bool(out.supports or out.ranking is not None or subject.count)
    return not room and why in O.WEAK and said and _after_determiner(subject)


def _parts_as_details(out: ParsedQuery) -> None:
    """A landmark "with" / "has" / "without" names that is a part of the target ("the nightstand
    with drawers", "it has two doors", "the mug without a handle": ``objecthood.part_of``), or
    that its own name says ("a picture ... it has a black frame"), is a detail of the target, not
    an object beside it: kept with its attributes (``TargetAttributes.other``) and noted as
    unverifiable, never searched for (a drawer of another nightstand could only contradict the
    right one). So is a part no category names, related to the target in any way (``_unknown_part``:
    "a chip on the handle")."""
    p = out.primary
    if p is None or not p.name:
        return
    for s in list(out.supports):
        head = s.text.split()[-1:] if s.text else []
        clause = s.clause.removeprefix("not ")
        without = clause.startswith("without ")  # "the table without drawers": no drawers, a detail too
        if not head:
            continue
        if s.relation != "near" or not (clause.startswith("with ") or without):
            if not s.negated and _unknown_part(s, head[0], p.name):  # "a chip on the handle"
                out.supports.remove(s)
                p.attributes.other.append(" ".join(t for t in s.clause.split() if t not in DETERMINERS) or s.name)
            continue
        own = head[0] in p.name.split() or V.canonical(head[0]) == V.canonical(p.name)  # "it has a black frame"
        if O.part_of(head[0], p.name) or own:
            out.supports.remove(s)
            said = " ".join(t for t in s.text.split() if t not in DETERMINERS) or s.name
            p.attributes.other.append(f"without {said}" if without else said)


def _unknown_part(s: ParsedTarget, head: str, target: str) -> bool:
    """Whether a landmark related to the target in any other way than "with" is a part of it that
    no category names, one word that WordNet files as a part of the target (``meronym_of``: "a
    chip on the handle" of a mug, the handle read only as a likely typo):
    a detail of the target, not an object beside it. A part that is a category ("the pillow on
    the bed", "the oven under the stove") stays a landmark."""
    read = s.resolution is not None and not s.resolution.tentative and not s.resolution.source.startswith(L.TYPO_SOURCE)
    if V.canonical(head) or read or len(s.name.split()) > 1:  # "the door handle": the door's
        return False
    return O.meronym_of(head, target)


def _group_target(out: ParsedQuery, group: list[str]) -> None:
    """The target named by a partitive group, which may carry its own landmarks: "of the counters
    near the stove, the one that's closest" -> counter, near stove; a distance superlative
    without a landmark of its own ("closest") is then measured to the group's landmark, not to
    the viewer."""
    before = len(out.supports)
    out.lead = "the"  # the group was said after "of (the)": a noun phrase ("of the two toyss")
    _read_segments(out, group)
    near = [s for s in out.supports[before:] if s.relation in R.PROXIMITY and s.name]
    r = out.ranking
    if r is not None and r.quantity == "depth" and r.reference is None and len(near) == 1 and r.word:
        if any(w in r.word for w in ("close", "near", "far", "further")):
            r.quantity, r.reference = "distance", near[0]
            out.notes = [n for n in out.notes if not n.startswith(f"'{r.word}': no landmark named")]


# "the monitor on the right of the two monitors": a side relation to the target's own category,
# in the plural, is a superlative over that group, not a relation to another monitor
_SIDE_RANKINGS: dict[str, tuple[RankQuantity, str, str]] = {
    "left_of": ("lateral", "min", "leftmost"),
    "right_of": ("lateral", "max", "rightmost"),
    "in_front_of": ("depth", "min", "frontmost"),
    "behind": ("depth", "max", "backmost"),
}


def _side_of_group(out: ParsedQuery) -> None:
    if out.ranking is not None or out.primary is None or not out.primary.name:
        return
    for s in list(out.supports):
        plural = (s.count or 0) >= 2 or (s.text.split()[-1:] != [s.name] and V.singular_phrase(s.text) != s.text)
        if s.relation in _SIDE_RANKINGS and not s.negated and _same_object(s, out.primary) and plural:
            quantity, order, word = _SIDE_RANKINGS[s.relation]
            # the extreme of all: one of the two ("on the right of the two") or right of both
            out.ranking = ParsedRanking("superlative", quantity, order, word)
            out.supports.remove(s)
            return


def _contents_compound(out: ParsedQuery) -> None:
    """ "the box full of tissues" is a tissue box, as "a box of tissues" is: a container whose
    contents name a category with it (contents + container) is that category, no landmark."""
    p = out.primary
    if p is None or not p.name:
        return
    for s in out.supports:
        words = [t for t in s.text.split() if t not in DETERMINERS]
        known = V.canonical(f"{V.singular_phrase(' '.join(words))} {p.name}") if words else None
        full = s.clause.startswith(R.CONTENTS_WORDS)  # not "the shelf with books on it"
        if s.relation == "holds" and full and not s.negated and s.count is None and known:
            p.name, p.known = known, True
            out.supports.remove(s)
            return


def _unserved_purpose(out: ParsedQuery, tok: list[str]) -> list[str]:
    """A purpose phrase no category serves ("somewhere to work at" with no desk reading) is cut
    and noted: its words ("work") are no object to look for. One that names an object itself
    ("where the dirty plates go" with no serving category) is read as an ordinary phrase instead,
    noted: the object it names is what a plain lookup would find, and the reading falls no lower
    than that."""
    span = find_purpose(tok)
    if span is None:
        return tok
    if named_categories(span.text) or _names_a_thing(tok[span.start : span.end]):
        out.notes.append(f"{span.text!r}: a use no category serves, read by the object it names")
        return tok
    out.notes.append(f"not read: {span.text!r} (a use no category serves)")
    return tok[: span.start] + tok[span.end :]


def _names_a_thing(words: list[str]) -> bool:
    """Whether a noun said after a determiner in a purpose phrase reads as a category through
    WordNet ("what can I arrange these tulips in": tulips, a plant), not tentatively."""
    for k in range(1, len(words)):
        if words[k - 1] in DETERMINERS and words[k] not in DETERMINERS:
            res = L.resolve_noun(words[k])
            if res is not None and not res.tentative and not res.source.startswith(L.TYPO_SOURCE):
                return True
    return False


def _same_object(subject: ParsedTarget, target: ParsedTarget) -> bool:
    """Whether a later sentence's subject names the target again: the same head ("the chair"
    again, "the couch" for a sofa) or a more general word for it ("This is an office chair. The
    chair is ...": the target's head noun alone, or a category the target is a kind of,
    ``plan.kinds``)."""
    cs, ct = V.canonical(subject.name) or subject.name, V.canonical(target.name) or target.name
    return subject.name == target.name or cs == ct or ct.split()[-1] == cs or kind_of(ct, cs)
