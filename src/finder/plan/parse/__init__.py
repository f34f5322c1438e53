"""Scene-independent parsing of a referring expression into target, landmarks, relations,
ranking, attributes, rooms and floors (the grammar is documented in ``finder.plan.grammar``).

"the blue mug on the desk next to the laptop in the office" becomes::

    primary  mug (color blue)
    supports desk (on), laptop (next_to)
    hard rooms ["office"]

and "This is a white cabinet. It is under the window, not next to the sink." a white cabinet
under the window and NOT next_to the sink. Per sentence: wrapper words are dropped, room and
floor mentions cut out (so "on the second floor" and "in the kitchen" are not object
relations; each is kept as a ``ScopeMention`` with its "or" alternatives and its negation, "not
in the bathroom", for the planner to intersect and to refuse a conflict), the ranking phrase ("the tallest", "closest to the door", "second from the left")
cut out, and the rest cut at relation phrases (longest first); the first piece is the subject
noun phrase, every later piece a landmark noun phrase (split at "and"/"or"/","), and every
relation attaches to the target. A "not" right before a relation negates it ("that isn't next
to"); "far from", "away from" and "without" are negated proximity; a number in a landmark
phrase is a count ("with two chairs"). Sentences are merged as the grammar describes. An
unknown head noun is read as a known category through ``lexicon.resolve_noun`` (WordNet).
The target always names an object (``plan.objecthood``, ``_choose_target``): a subject that is a
room ("check the cellar for a bucket"), a verb phrase or a filler ("take a look for my candle")
gives way to the phrase that names one, the words not read listed in the notes; with none, the
sentence has no target. A "with" / "has" landmark that is a part of the target ("with drawers")
is a detail of the target (``_parts_as_details``), not an object beside it.
The rule planner turns the result into a SearchPlan against a concrete scene.

The package reads in layers, each module using only those before it: ``words`` (closed word
sets), ``model`` (the parsed types, the tokenizer), ``scopes`` (rooms and floors), ``noun_phrase``
(one noun phrase), ``clauses`` (a sentence cut at its relation phrases), ``target`` (which phrase
is the target), ``sentence`` (one sentence, and how a later one merges); this module reads the
query's sentences in turn (corrections, hedges, merges).
"""

from __future__ import annotations

from finder.language import chat as C
from finder.language import vocab as V
from finder.language.normalize import normalize
from finder.plan import grammar as G
from finder.plan import objecthood as O
from finder.plan.parse.clauses import _segments
from finder.plan.parse.descriptions import read_description
from finder.plan.parse.model import ParsedQuery, ParsedRanking, ParsedTarget, ScopeMention, tokenize
from finder.plan.parse.needs import read_need
from finder.plan.parse.noun_phrase import _NAMES, _merge_attributes, _not_an_object, parse_np, strip_lead
from finder.plan.parse.scopes import _except_rooms
from finder.plan.parse.sentence import (
    _about_other_object,
    _asked_after,
    _asked_by_name,
    _bare_description,
    _described,
    _give_back,
    _merge_clause,
    _named_later,
    _scene_then_target,
    parse_sentence,
)
from finder.plan.parse.target import _parts_as_details, _same_object
from finder.plan.parse.words import (
    _AUXILIARIES,
    _REL_FIRST,
    CONTENT_WORDS,
    DETERMINERS,
    LIGHT_NOUNS,
    PLACE_STARTS,
    PRONOUNS,
    READER_WORDS,
)

__all__ = [
    "CONTENT_WORDS",
    "READER_WORDS",
    "ParsedQuery",
    "ParsedRanking",
    "ParsedTarget",
    "ScopeMention",
    "parse_np",
    "parse_query",
    "parse_sentence",
    "strip_lead",
    "tokenize",
]


def parse_query(query: str) -> ParsedQuery:
    """Parse a find-query (see module docstring). Never raises; an unusable query has primary None.
    The reader's pre-pass (``language.normalize``) first drops chat and corrects spelling."""
    read = normalize(query, READER_WORDS, CONTENT_WORDS)
    said_names = _NAMES.set(read.names)
    try:
        out = _parse_sentences(read.text)
    finally:
        _NAMES.reset(said_names)
    out.corrections, out.dropped = read.corrections, read.dropped
    remnant = (
        O.clause_remnant(out.primary.name, out.primary.text)
        if out.primary is not None and not out.primary.known
        else None
    )
    if remnant is not None and out.primary is not None and out.primary.resolution is None:
        out.notes.append(f"not read as the object: {out.primary.text or out.primary.name!r} ({remnant})")
        out.primary = None  # "the thing you bought": no object named, never "you bought"
    read_need(out, read.text)  # "i really need to pee": no object named, but a use said
    read_description(out, read.text)  # "round and white, hangs on the wall": described, not named
    return out


def _repair_at(tok: list[str], i: int) -> int:
    """The length of the correction marker at ``tok[i]`` (``chat.REPAIR_PHRASES``; a
    ``REPAIR_WORDS`` word after a comma, "no" between commas), 0 for none."""
    for phrase in C.REPAIR_PHRASES:
        if tuple(tok[i : i + len(phrase)]) == phrase:
            # "the one I mean is ...": a relative clause on a pronoun, no correction
            return 0 if phrase[0] == "i" and tok[i - 1] in PRONOUNS | DETERMINERS | LIGHT_NOUNS else len(phrase)
    if tok[i] in C.REPAIR_WORDS and tok[i - 1] == "," and (tok[i] != "no" or tok[i + 1 : i + 2] == [","]):
        return 1
    return 0


def _self_repair(tok: list[str]) -> tuple[list[str], str | None]:
    """A sentence corrected by its speaker, and the note saying so; ``tok`` and None when there is
    no correction. After the last marker (``_repair_at``), words that name an object replace
    what was said before ("the lamp, no wait, the vase on the shelf" -> "the vase on the shelf");
    words that open with a relation replace the earlier place ("the mug on the table, no, on the
    counter" -> "the mug on the counter"); anything else leaves the sentence as it was. "not the
    mug, the cup" sets the first object aside the same way."""
    cuts = [(i, n) for i in range(1, len(tok)) if (n := _repair_at(tok, i))]
    if cuts:
        i, n = cuts[-1]
    elif (
        tok[:1] == ["not"] and "," in tok and tok[1] not in _REL_FIRST | {"in", "inside"}
    ):  # not "not in the bathroom, ..."
        i, n = tok.index(","), 1
    else:
        return tok, None
    before = [t for t in tok[:i] if t != ","]
    after = tok[i + n :]
    while after and after[0] == ",":
        after = after[1:]
    if before and not after and tok[i] == "i":  # "the blue one, the mug I mean": the marker ends it
        return tok[:i], None
    if not before or not after or after[0] in _AUXILIARIES:  # "..., I mean is it on the desk"
        return tok, None
    if after[0] in _REL_FIRST:
        head = before[: next((k for k, t in enumerate(before) if k and t in _REL_FIRST), len(before))]
        return head + after, f"corrected by the speaker: {' '.join(before)!r} -> {' '.join(head + after)!r}"
    after_read = parse_sentence(after)
    said, prior = after_read.primary, parse_sentence(before).primary
    if said is not None and said.name and prior is not None and not prior.name:  # "the red one, I mean the cup"
        return [*before, ",", *after], None  # no correction: the object the description was said of
    unnamed = said is None or not said.name  # "the other one", "the second biggest"
    ranked = said is None and after_read.ranking is not None  # "..., the second biggest"
    if unnamed and prior is not None and prior.name and ("one" in after or ranked):
        k = after.index("one") if "one" in after else len(after)
        named = [*after[:k], *prior.name.split(), *after[k + 1 :]]
        place = next((k for k, t in enumerate(before) if k > 1 and t in _REL_FIRST), None)
        if tok[0] == "not" and place is not None:  # "not the mug on the table, the other one": not there
            named += ["not", *before[place:]]
        return named, f"corrected by the speaker: {' '.join(before)!r} -> {' '.join(named)!r}"  # "the blue one"
    if said is not None and said.name and _not_an_object(said) is None:
        return after, f"corrected by the speaker: {' '.join(before)!r} set aside for {' '.join(after)!r}"
    return tok, None


def _unhedged(tok: list[str], later: bool) -> list[str]:
    """A sentence without its opening hedges (``chat.HEDGES``: "I think it was on the dresser" ->
    "it was on the dresser", repeatedly: "I'm sure, I think"); a later sentence that is only a
    place ("probably by the front door") is said of the object: "it by the front door"."""
    while True:
        n = next((len(h) for h in C.HEDGES if tuple(tok[: len(h)]) == h and len(tok) > len(h)), 0)
        if not n:
            break
        tok = tok[n:]
        while tok and tok[0] in {",", "that"}:
            tok = tok[1:]
    if later and tok and tok[0] in _REL_FIRST and not _segments(tok)[0][2]:
        return ["it", *tok]
    return tok


def _named_after(tok: list[str]) -> list[str]:
    """A sentence opened by a pronoun and closed by the object it means, after a comma ("that one
    over there, the chair", "it's in the kitchen, the kettle") -> the object first ("the chair
    over there"); other sentences as they are."""
    if "," not in tok:
        return tok
    k = len(tok) - 1 - tok[::-1].index(",")
    head, tail = tok[:k], tok[k + 1 :]
    n = 2 if head[:2] in (["that", "one"], ["this", "one"], ["the", "one"]) else int(head[:1] in (["it"], ["that"]))
    if not n or not tail or tail[0] == "of" or any(t in _REL_FIRST or t == "," for t in tail):
        return tok  # "the one nearer the ottoman, of the two balls": a partitive, read as one
    named = parse_np(tail)
    if named is None or not named.name or _not_an_object(named) is not None:
        return tok
    return tail + head[n:]


def _remnant(p: ParsedTarget) -> bool:
    """Whether an earlier sentence's subject is what is left of a clause ("the thing I need is on
    the desk": "i need"), so a later sentence that names the object names the target."""
    return not p.known and p.resolution is None and O.clause_remnant(p.name, p.text) is not None


# words a request or a question opens with, after a place said first ("on the counter, which is bigger ...")
_ASKING = frozenset(
    """which what where find is are can could get bring show locate there please fetch look i""".split()
)


def _place_last(tok: list[str]) -> list[str]:
    """A place said first and closed by a comma, before a request or a question, said after it
    ("on the counter, which is bigger, the bowl or the plate" -> "which is bigger, the bowl or
    the plate on the counter"; "next to the sofa, where is the lamp"): the request's subject is
    then its object, not the landmark. A room or a floor said first stays (a scope)."""
    if not tok or tok[0] not in PLACE_STARTS - {"between", "among", "of"} or "," not in tok:
        return tok  # "between the armchair and the sofa, which ...": the choice itself
    k = tok.index(",")
    place, rest = tok[:k], tok[k + 1 :]
    spans = (" ".join(place[i:j]) for i in range(len(place)) for j in range(i + 1, min(len(place), i + 3) + 1))
    if len(place) < 2 or not rest or rest[0] not in _ASKING or any(V.room_type(t) or O.place_word(t) for t in spans):
        return tok
    return [*rest, *place]


def _repairs_joined(sentences: list[list[str]]) -> list[list[str]]:
    """Sentences with a correction word opening a later one (``chat.REPAIR_WORDS``; not "I mean",
    which goes on describing: "there are two toys; I mean the lower one") joined to the one it
    corrects ("there's a toilet... no, the sink": one sentence with its marker, ``_self_repair``)."""
    out: list[list[str]] = []
    for s in sentences:
        joined = [*out[-1], ",", *s] if out and out[-1] and len(s) > 1 and s[0] in C.REPAIR_WORDS else []
        if joined and _repair_at([",", *s], 1) and _self_repair(joined)[1] is not None:
            out[-1] = joined  # only where it corrects: "Actually, it's in the kitchen" stays a sentence
        else:
            out.append(s)
    return out


def _restarted(out: ParsedQuery, subject: ParsedTarget | None) -> bool:
    """Whether a later sentence's object says the earlier target's words again, completed (a
    restart: "the trash... trash can"): the earlier names no category and its words begin the
    later's, which names one."""
    p = out.primary
    if p is None or subject is None or p.known or not subject.known or not p.name:
        return False
    said = [t for t in subject.text.split() if t not in DETERMINERS]
    earlier = p.name.split()
    return len(said) > len(earlier) and said[: len(earlier)] == earlier


def _parse_sentences(query: str) -> ParsedQuery:
    out: ParsedQuery | None = None
    first: list[str] = []  # the first sentence's words
    tokens = G.side_one(
        G.named_for(C.denials(C.fallbacks(C.contrasts(_except_rooms(tokenize(query))), PLACE_STARTS), PLACE_STARTS))
    )
    for sentence in _repairs_joined(G.split_sentences(tokens)):
        sentence, repaired = _self_repair(_place_last(_unhedged(sentence, later=out is not None)))
        sentence = _named_after(sentence)  # after the correction: "it's the vase, no wait, the jar"
        clause = parse_sentence(sentence)
        if repaired is not None:
            clause.notes.insert(0, repaired)
        subject = clause.primary
        if out is None:
            out, first = clause, sentence
        elif out.primary is None or not out.primary.name or _remnant(out.primary):  # "the thing i need is ..."
            earlier = out.primary.attributes if out.primary is not None else None
            if subject is not None and subject.name:
                out.primary = subject
            _merge_clause(out, clause)
            if earlier is not None and out.primary is not None:
                _merge_attributes(out.primary.attributes, earlier)
        elif _bare_description(sentence, None if clause.promoted is not None else subject):  # "the mug: white, ..."
            _merge_attributes(out.primary.attributes, _described(sentence))
            if clause.promoted is not None:  # "tall and white, by the sofa": the sofa is where it is
                _give_back(clause)
            _merge_clause(out, clause)
            out.notes = [n for n in out.notes if not n.startswith(f"not read as the object: {sentence[0]!r}")]
        elif clause.promoted is not None:  # "Should be near the coffee maker.": no subject, the target's place
            _give_back(clause)
            _merge_clause(out, clause)
        elif subject is None or not subject.name or _same_object(subject, out.primary):
            _merge_clause(out, clause)
        elif out.promoted is not None and not clause.supports:
            _named_later(out, clause)
        elif _restarted(out, subject):  # "the trash... trash can, where is": the speaker began again
            out.notes.append(f"restarted by the speaker: {out.primary.text or out.primary.name!r} -> {subject.text!r}")
            out.primary = subject
            _merge_clause(out, clause)
        elif _asked_after(out, clause, sentence, first):  # "there is a tv on the wall. find the cabinet below it"
            pass
        elif _scene_then_target(out, clause, sentence, first):  # "there is a bed ... . the lamp is on ..."
            pass
        elif _asked_by_name(out, clause, sentence):  # "there is a bed with a lamp next to it. find the lamp."
            pass
        else:
            _about_other_object(out, clause, " ".join(sentence))
    if out is not None:
        _parts_as_details(out)
    return out if out is not None else ParsedQuery(primary=None)
