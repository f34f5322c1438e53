"""One sentence parsed whole, and how a later sentence adds to the first (merged, a place given
back, another object's relation to the target)."""

from __future__ import annotations

from finder.language import relations as R
from finder.language import vocab as V
from finder.language.purpose import find_purpose, read_purpose
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan import room_places
from finder.plan.parse.clauses import _primary_relation, _ranking, _read_segments
from finder.plan.parse.model import ParsedQuery, ParsedTarget, ScopeMention
from finder.plan.parse.noun_phrase import _merge_attributes, _read_attributes, strip_lead
from finder.plan.parse.requests import going, placing_goal, searched_for, whose
from finder.plan.parse.scopes import _cut_scopes, _match_room, _room_mentions
from finder.plan.parse.target import (
    _choose_target,
    _contents_compound,
    _group_target,
    _side_of_group,
    _unserved_purpose,
)
from finder.plan.parse.words import _ATTRIBUTE_WORDS, _REL_FIRST, BOUNDARY, DETERMINERS, FILLERS, PLACE_STARTS
from finder.state import TargetAttributes


def _landmark_ranking(out: ParsedQuery, tok: list[str], match: G.RankMatch | None) -> bool:
    """Whether a superlative is said of a landmark ("the chair next to the biggest table", "the mug
    on the smallest shelf": before a noun, after a relation phrase, no comma between): no ranking
    of the target then; noted, not measured (the word stays with the landmark as a detail)."""
    if match is None or match.form != "superlative" or match.reference or match.word not in G.SUPERLATIVES:
        return False
    at = tok.index(match.word) if match.word in tok else None
    if at is None or at + 1 >= len(tok) or tok[at + 1] in BOUNDARY or "," in tok[:at]:
        return False
    if not any(t in _REL_FIRST for t in tok[1:at]):
        return False
    out.notes.append(f"{match.word!r} is said of a landmark ('{' '.join(tok[at - 1 : at + 2])}'): not measured")
    return True


# the grammar's rewrites of a sentence's tokens, in order, before its relations are read
REWRITES = (
    G.denied_object,
    G.which_verb,
    G.place_after_choice,
    G.than_choice,
    G.speaker_clause,
    G.copula_apposition,
    G.coloured,
    G.pronoun_verb,
    G.pied_piped,
    G.vocative,
    G.softened,
    G.side_of_group,
    G.within_distance,
    G.far_side,
    G.goal_place,
    G.laid_over,
    G.other_side_of,
    G.opposite_from,
    G.where_is,
    G.leaning,
    G.keyword_places,
)


def parse_sentence(tok: list[str]) -> ParsedQuery:
    """One sentence: subject noun phrase, landmarks with relations, ranking, rooms and floors."""
    out = ParsedQuery(primary=None)
    # "something to sit on", "where the dirty plates go": read as the categories that serve it,
    # before "where'd the lamp go" loses the question's final verb (a past question is no use)
    purpose = read_purpose(tok)
    if purpose is None and find_purpose(tok) is None:
        tok = G.drop_question_tail(tok)
        purpose = read_purpose(tok)
    tok = whose(out, purpose[0] if purpose is not None else _unserved_purpose(out, tok))
    tok = [t for i, t in enumerate(tok) if not _adverb_particle(tok, i)]  # "pushed in under": under
    for rewrite in REWRITES:  # "within a metre of", "on the far left of", "moved to", "mug desk", ...
        tok = rewrite(tok)
    tok, before = G.errand(tok)
    errand_rooms = _room_mentions(before)
    if errand_rooms:  # "go to the kitchen and find ...": where to go
        out.add_scope(ScopeMention("room", errand_rooms, " ".join(before)))
    tok, stance = G.viewpoint(tok)
    if stance:
        sided = {"left", "right", "behind", "front"} & set(tok)  # "the mug I use when I work": no side said
        why = "viewpoint {!r} not modelled: left / right are the recording's view" if sided else "not read: {!r}"
        out.notes.append(why.format(" ".join(stance)) + ("" if sided else " (said of the speaker, not of the object)"))
        tok = _stance_antecedent(tok, stance)
    tok, compared = G.compared_with(tok)
    if compared:
        out.notes.append(f"not read: {' '.join(compared)!r} (another object it is compared with: not measured)")
    tok, past = G.past_places(tok)
    if past:
        out.notes.append(f"not read: {' '.join(past)!r} (where it was, not where it is)")
    tok, away = G.facing_away(tok, BOUNDARY)
    if away:
        out.notes.append(f"{' '.join(away)!r} not measured: which way an object faces is unknown (axis boxes)")
    tok = G.not_but_other(G.either_side(G.drop_introducer(tok)), _REL_FIRST)
    bare = strip_lead(placing_goal(out, searched_for(tok)))
    out.lead = tok[len(tok) - len(bare) - 1] if len(bare) < len(tok) else ""  # "find the": "the"
    bare = bare if out.lead in DETERMINERS else going(out, bare)  # "the light by the bed": a noun
    bare, room_notes = room_places.read(bare, _match_room, BOUNDARY)  # "mid-room", "in any room", "the back wall"
    out.notes += room_notes
    tok = G.possession(_cut_scopes(bare, out), BOUNDARY)
    said, (tok, group) = tok, G.cut_partitive(tok, DETERMINERS | {"all"})
    tok, out.group = G.cut_group(tok, BOUNDARY, DETERMINERS)  # before the rankings: "whichever of the four"
    ranked, match = G.cut_ranking(tok, BOUNDARY, DETERMINERS)
    tok, match = (tok, None) if _landmark_ranking(out, tok, match) else (ranked, match)
    if _denied_ranking(out, said, match):  # "the lamp that is not the tallest": no ranking
        tok, match = G.cut_ranking(tok, BOUNDARY, DETERMINERS)  # "not the one on the left but ... right"
        match = None if match is not None and _denied_ranking(out, said, match) else match
    tok = _further_rankings(out, tok) if match is not None else tok
    if match is None and group:  # "which of the two is nearer the window, the desk or the bookshelf"
        match = G.cut_ranking(said, BOUNDARY, DETERMINERS)[1]  # the ranking said inside the partitive
    out.ranking = _ranking(match or (out.group.rank if out.group is not None else None), out)
    _read_segments(out, tok)
    _choose_target(out, group=bool(group))
    _contents_compound(out)
    if group and (out.primary is None or not out.primary.name):  # "of all the chairs, the one ..."
        _group_target(out, group)
        _choose_target(out)
    _side_of_group(out)
    if purpose is not None and out.primary is not None and out.primary.name == purpose[1].category:
        out.primary.resolution = purpose[1]
    features = [n.removeprefix("feature: ") for n in out.structure_notes if n.startswith("feature: ")]
    out.structure_notes = [n for n in out.structure_notes if not n.startswith("feature: ")]
    if out.primary is not None:
        out.primary.attributes.other.extend(features)
    return out


def _further_rankings(out: ParsedQuery, tok: list[str]) -> list[str]:
    """The tokens without any ranking said after the first ("the lamp nearest the bed and
    furthest from the door", "the leftmost chair nearest the window"): the plan measures one
    ranking, the first; each later one is cut and noted, never read as a relation ("from the
    door" as near it) or its landmark as the target."""
    for _ in range(3):
        rest, match = G.cut_ranking(tok, BOUNDARY, DETERMINERS)
        if match is None:
            return tok
        kept = iter(rest)
        nxt = next(kept, None)
        cut: list[str] = []
        for t in tok:
            if t == nxt:
                nxt = next(kept, None)
            else:
                cut.append(t)
        while rest and rest[-1] in CONJOINING:  # "... and" left behind
            rest = rest[:-1]
        out.notes.append(f"not read: {' '.join(cut)!r} (a second ranking: the plan measures the first)")
        tok = rest
    return tok


CONJOINING = frozenset({"and", "but", ",", "or"})


ADVERB_PARTICLES = frozenset({"in", "up", "out", "over", "down"})
PLACING_WORDS = frozenset(
    {"on", "under", "by", "behind", "between", "beside", "near", "against", "underneath", "beneath"}
)


def _adverb_particle(tok: list[str], i: int) -> bool:
    """Whether ``tok[i]`` is an adverb before the relation word that places the object ("pushed in
    under the table", "up on the shelf", "over by the window", "in between the lamps"): said
    with it, no relation of its own, and no detail."""
    if tok[i] not in ADVERB_PARTICLES or not i or tok[i + 1 : i + 2] == [] or tok[i + 1] not in PLACING_WORDS:
        return False
    wn = get_wordnet()  # "upside down on the counter": one word of WordNet's, kept
    said = [f"{tok[i - 1]}{j}{tok[i]}" for j in (" ", "-")]
    return wn is None or not any(wn.is_adjective(w) or wn.is_noun(w) for w in said)


def _stance_antecedent(tok: list[str], stance: list[str]) -> list[str]:
    """ "looking at the tv, the speaker to the left of it": "it" after a relation word is the
    object the viewpoint names (the stance's last noun phrase that names a known category)."""
    at = max((k for k, t in enumerate(stance) if t in DETERMINERS), default=None)
    named = stance[at:] if at is not None else []
    if not named or not any(V.canonical(t) for t in named):
        return tok
    for i, t in enumerate(tok):
        if t == "it" and i and (tok[i - 1] in _REL_FIRST or tok[i - 1] in ("of", "to", "from")):
            return [*tok[:i], *named, *tok[i + 1 :]]
    return tok


DENYING = frozenset({"not", "neither", "nor", "never"})


def _denied_ranking(out: ParsedQuery, tok: list[str], match: G.RankMatch | None) -> bool:
    """Whether the ranking is denied ("the lamp that is not the tallest", "neither the closest nor
    the farthest from the door"): it says which one is not meant, so it is not measured (noted)."""
    words = match.word.split() if match is not None else []
    at = next((i for i in range(len(tok)) if words and tok[i : i + len(words)] == words), None)
    if match is None or at is None:
        return False
    before = tok[max(0, at - 3) : at]
    if not DENYING & set(before) or "one" in before:  # not "not the one ..., the tallest"
        return False
    out.notes.append(f"'{' '.join([*before, match.word])}': a ranking denied is not measured")
    return True


def _merge_clause(out: ParsedQuery, clause: ParsedQuery) -> None:
    """Add a later sentence's relations, ranking and scopes to the target (see the grammar)."""
    out.supports += clause.supports
    for m in clause.mentions:
        if m not in out.mentions:
            out.add_scope(m)
    out.structure_notes += clause.structure_notes
    out.notes += clause.notes
    out.conflicts += clause.conflicts
    if clause.primary_relation is not None:
        _primary_relation(out, clause.primary_relation, clause.primary_clause)
    if out.ranking is not None and clause.ranking is not None and clause.ranking != out.ranking:
        out.notes.append(
            f"ranking {clause.ranking.word!r} of a later sentence not applied: ranked {out.ranking.word!r}"
        )
    out.ranking = out.ranking or clause.ranking
    out.group = out.group or clause.group
    out.choices += [c for c in clause.choices if all(c.name != o.name for o in out.choices)]
    if out.primary is not None and clause.primary is not None:
        _merge_attributes(out.primary.attributes, clause.primary.attributes)
        out.primary.rooms += [r for r in clause.primary.rooms if r not in out.primary.rooms]


def _give_back(clause: ParsedQuery) -> None:
    """A later sentence whose subject named nothing ("Should be near the coffee maker.") had its
    landmark read as its object (``ParsedQuery.promoted``); said after the target, it says where
    the target is: the landmark is a landmark again, and the sentence has no subject."""
    _restore_landmark(clause)
    clause.primary = None


def _restore_landmark(q: ParsedQuery) -> ParsedTarget:
    """The landmark read as ``q``'s object (``ParsedQuery.promoted``) made a landmark again: first
    of ``q.supports``, its note gone; returned."""
    landmark, q.promoted = q.promoted, None
    assert landmark is not None
    q.notes = [n for n in q.notes if not n.startswith(f"read {landmark.name!r} as the object")]
    q.supports.insert(0, landmark)
    return landmark


def _named_later(out: ParsedQuery, clause: ParsedQuery) -> None:
    """ "what's on top of the fridge? the bowl": the first sentence named no object, so its
    landmark stood in as the target (``ParsedQuery.promoted``); a later sentence that names one
    and says nothing of where gives the object, and the landmark its relation back."""
    assert clause.primary is not None
    landmark = _restore_landmark(out)
    if out.inverted and out.primary_relation is not None:  # "in the middle of the room there is a table"
        out.notes.append(f"{out.primary_clause!r} is said of the {landmark.name}, not measured")
        out.primary_relation, out.primary_clause = None, ""
    if out.inverted:  # "next to the bed there's a nightstand; find the lamp on it": the bed is the nightstand's
        for s in out.supports[1:]:
            s.of = landmark.name
            out.notes.append(f"{s.clause or s.name!r} may describe the {landmark.name}: both readings are measured")
        if clause.pronoun_relations:  # "on it": the landmark's relation to the object named
            landmark.relation, landmark.negated = clause.pronoun_relations[0]
    out.notes.append(f"{clause.primary.name!r} named after: {landmark.clause!r} is where it is")
    out.primary = clause.primary
    _merge_clause(out, clause)


def _bare_description(sentence: list[str], subject: ParsedTarget | None) -> bool:
    """A later sentence opening with attribute words and naming no object ("white, ceramic,
    chipped, on the counter", "tall and white, by the sofa"): its subject, if any, is one of
    them (a colour or size word read as a name)."""
    if not sentence or sentence[0] not in _ATTRIBUTE_WORDS:
        return False
    return subject is None or not subject.name or subject.name in _ATTRIBUTE_WORDS


def _described(sentence: list[str]) -> TargetAttributes:
    """The attributes said before a bare description's first place ("white, ceramic, chipped"):
    colour, size and material, and the other words as details."""
    end = next((k for k, t in enumerate(sentence) if t in PLACE_STARTS), len(sentence))
    words = [t for t in sentence[:end] if t not in {",", "and", "."}]
    attrs = TargetAttributes()
    rest = _read_attributes(words, [False] * len(words), attrs)
    attrs.other += [words[k] for k in rest if words[k] not in FILLERS]
    return attrs


def _about_other_object(out: ParsedQuery, clause: ParsedQuery, text: str) -> None:
    """A sentence whose subject is another object: "A lamp is on it" -> the target is under a lamp."""
    subject = clause.primary
    assert subject is not None
    added = False
    for rel, negated in clause.pronoun_relations:
        inverse = R.inverse(rel)  # seen from the target: "a lamp is on it" -> it holds the lamp
        if inverse is not None:
            subject.relation, subject.negated = inverse, negated
            out.supports.append(subject)
            added = True
            break
    if not added and _bare_place(out, clause):  # "mug?? kitchen counter i think": where it is
        subject.relation, subject.clause = "near", text
        out.supports.append(subject)
        out.notes.append(f"{text!r}: a large object named alone after the target, read as where it is (near it)")
    elif not added:
        out.notes.append(f"sentence about another object ({subject.name}) not applied: {text!r}")


_SIZE_RANK = {"small": 0, "medium": 1, "large": 2}


def _bare_place(out: ParsedQuery, clause: ParsedQuery) -> bool:
    """Whether a later sentence is only a noun phrase, with no colour, size or material, naming a
    large category (the vocabulary's size class: furniture, fixtures) when the target is smaller
    (an unknown target counts as small): "keys? kitchen table probably", "the remote. sofa."
    name where the target is, not another object to find."""
    subject = clause.primary
    said = V.canonical(subject.name) if subject is not None else None
    have = V.canonical(out.primary.name) if out.primary is not None else None
    if said is None or subject is None or clause.supports or clause.ranking is not None or clause.pronoun_relations:
        return False
    a = subject.attributes
    if a.color or a.size or a.material or V.CATEGORIES[said].size != "large":
        return False  # "The sofa is red.": a description of another object; "the lamp": no place
    return _SIZE_RANK[V.CATEGORIES[have].size] < _SIZE_RANK["large"] if have else True


# a later sentence that asks for an object: "find the cabinet below it", "can you get me the bag by it"
REQUEST_VERBS = frozenset({"find", "locate", "show", "get", "grab", "fetch", "bring", "choose", "select", "pick"})
_REQUEST_LEADS = frozenset({"please", "pls", "now", "then", "so", "and", "also", "can", "could", "would", "you", "u"})


def _requests(sentence: list[str]) -> bool:
    """Whether a sentence asks for an object: a verb of fetching or finding after polite words
    ("now find ...", "could you get ..."), or "where is" / "where's"."""
    words = [t for t in sentence if t != ","]
    k = next((i for i, t in enumerate(words) if t not in _REQUEST_LEADS), len(words))
    wanting = words[k : k + 2] in (
        ["i", "need"],
        ["i", "want"],
        ["we", "need"],
        ["we", "want"],
    )  # "i need the lamp on it"
    return k < len(words) and (
        words[k] in REQUEST_VERBS or wanting or words[k : k + 2] in (["where", "is"], ["where", "s"])
    )


# a first sentence that points the listener at an object they know ("you know the sofa in the
# living room?"): a landmark for what a later sentence asks for
PRESENTERS = (("you", "know"), ("do", "you", "know"), ("remember",), ("you", "remember"), ("do", "you", "remember"))


def _presents(first: list[str]) -> bool:
    """Whether the first sentence points at an object the listener knows (``PRESENTERS``)."""
    return any(tuple(first[: len(p)]) == p and first[len(p) : len(p) + 1] in (["the"], ["that"]) for p in PRESENTERS)


def _asked_after(out: ParsedQuery, clause: ParsedQuery, sentence: list[str], first: list[str] | None = None) -> bool:
    """A later sentence that asks for another object by its place from the earlier one ("there is
    a tv on the wall. find the cabinet below it"; "you know the sofa? the remote is on the arm of
    it": ``_presents``): the object asked for is the target, and the
    earlier one its landmark with the pronoun's relation; what the earlier sentence said of its
    own object is noted, not measured. False (nothing changed) when the sentence asks for nothing
    or says nothing of "it"."""
    asks = _requests(sentence) or _presents(first or [])
    if out.primary is None or clause.primary is None or not clause.pronoun_relations or not asks:
        return False
    rel, negated = clause.pronoun_relations[0]
    landmark, earlier = out.primary, [s.clause or s.name for s in out.supports]
    if out.primary_clause:
        earlier.append(out.primary_clause)
    landmark.relation, landmark.negated, landmark.clause = rel, negated, " ".join(sentence)
    out.notes.append(
        f"{clause.primary.name!r} asked for after: the {landmark.name} is its landmark"
        + (f" ({', '.join(repr(e) for e in earlier)} said of the {landmark.name}, not measured)" if earlier else "")
    )
    _read_instead(out, clause, [landmark])
    return True


def _asked_by_name(out: ParsedQuery, clause: ParsedQuery, sentence: list[str]) -> bool:
    """A later request that names another known object and nothing else ("there is a bed with a
    lamp next to it. find the lamp."; "the cabinet is white. on top of it is a microwave. find the
    microwave."): the object asked for is the target. Where the earlier sentences placed it by
    their object, that object is its landmark, seen from it (``relations.inverse``: the lamp next
    to the bed, the microwave on the cabinet); what they said of their own object is noted, not
    measured. False (nothing changed) when the sentence asks for nothing, or places its object itself."""
    subject, first = clause.primary, out.primary
    if first is None or subject is None or not subject.known or clause.supports or clause.pronoun_relations:
        return False
    if not _requests(sentence):
        return False
    said = next((s for s in out.supports if V.canonical(s.name) == V.canonical(subject.name) and s.relation), None)
    supports: list[ParsedTarget] = []
    inverse = R.inverse(said.relation) if said is not None and said.relation else None
    if said is not None and not said.negated:
        first.relation, first.clause = inverse or "near", said.clause
        supports = [first]
        _merge_attributes(subject.attributes, said.attributes)
    out.notes.append(
        f"{subject.name!r} asked for by name after: "
        + (f"the {first.name} is its landmark" if supports else f"the {first.name} is noted, not measured")
    )
    _read_instead(out, clause, supports)
    return True


def _scene_then_target(out: ParsedQuery, clause: ParsedQuery, sentence: list[str], first: list[str]) -> bool:
    """A description that sets the scene first and names its object after ("in the bedroom there
    is a bed with a nightstand on either side. the lamp is on the left nightstand"): the first
    sentence presents an object ("there is", or said after its place), and a later one names
    another known object with "the" and where it is, saying nothing of "it". The later object is
    the target; the scene's object is noted, not measured. False (nothing changed) otherwise."""
    subject = clause.primary
    there = next((k for k, t in enumerate(first[:6]) if t == "there"), None)  # "(in the bedroom) there is"
    presented = out.inverted or (there is not None and first[there + 1 : there + 2] in (["is"], ["are"], ["s"]))
    if not presented or subject is None or out.primary is None or not clause.supports or clause.pronoun_relations:
        return False
    if sentence[:1] != ["the"] or not subject.known or any(t in ("it", "its", "itself") for t in sentence):
        return False
    out.notes.append(f"{out.primary.name!r} sets the scene: the object is {subject.name!r}, named after")
    subject.rooms += [r for r in out.primary.rooms if r not in subject.rooms]  # the scene's room is its room
    _read_instead(out, clause, [])
    return True


def _read_instead(out: ParsedQuery, clause: ParsedQuery, supports: list[ParsedTarget]) -> None:
    """The later sentence's object is the target (``_asked_after``, ``_scene_then_target``): what
    the earlier sentence said of its own object goes, but for ``supports``; the scopes stay."""
    out.primary, out.supports, out.promoted = clause.primary, supports, None
    out.primary_relation, out.primary_clause, out.structure_notes = None, "", []
    out.ranking, out.group, out.choices = None, None, []
    _merge_clause(out, clause)
