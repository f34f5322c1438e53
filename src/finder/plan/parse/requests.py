"""A request's verb that is no part of the object's description (issue 26: never a made-up
target, never a constraint the query did not say): a verb of going names its object by the
place it goes to ("park next to the dishwasher"), and a verb of putting says where its object
is to go, not where it is ("put the book back on the shelf"). WordNet says which verbs are which
(``WordNet.verb_lexfiles``, ``WordNet.verb_kinds``)."""

from __future__ import annotations

from finder.language import purpose as P
from finder.language import vocab as V
from finder.language.wordnet import THING_LEXFILES, get_wordnet
from finder.plan import grammar as G
from finder.plan.parse.model import ParsedQuery
from finder.plan.parse.words import _REL_FIRST

# what follows a verb of going in a request ("head over to", "swing by", "park next to")
GOING_PARTICLES = frozenset({"to", "towards", "toward", "over", "by", "past", "next", "into", "up", "down", "around"})
GOING_ADVERBS = frozenset({"over", "up", "down", "back", "around", "round", "across", "along", "on"})
MOTION_LEXFILE, CONTACT_LEXFILE = 38, 35  # WordNet's verb.motion, verb.contact
HELD = frozenset({"this", "that", "these", "those", "it", "them"})  # what is in hand


def going(out: ParsedQuery, tok: list[str]) -> list[str]:
    """ "park next to the dishwasher", "head over to the printer", "swing by the coffee table": a
    request opened by a verb of going (WordNet: a motion sense among its first three) and a
    particle of direction names its object by the place it goes to. The verb is no object (not a
    park, a head, a swing toy): cut and noted, with an adverb before "to" ("over to"). A noun
    WordNet reads first as a thing ("skis by the door", "stuff on the table") or a category
    stays the object said. A verb of motion or contact, what is in hand and a place ("throw this
    in the trash") names the place's object the same way."""
    wn = get_wordnet()
    if wn is None or len(tok) < 3 or tok[0] not in wn.verb_bases(tok[0]):
        return tok
    verb, senses = tok[0], wn.senses(tok[0]).offsets[:1]
    held = tok[1] in HELD and tok[2] in _REL_FIRST  # a pronoun after it: a verb, whatever else it names
    if held and {MOTION_LEXFILE, CONTACT_LEXFILE} & set(wn.verb_lexfiles(verb)[:3]):
        out.notes.append(f"not read: '{verb} {tok[1]}' (what is put there: the place names the object)")
        return tok[2:]  # "throw this in the trash", "toss it in the recycling bin": the bin is wanted
    if V.canonical(verb) or (senses and wn.synset(senses[0]).lexfile in THING_LEXFILES):
        return tok
    if tok[1] not in GOING_PARTICLES or MOTION_LEXFILE not in wn.verb_lexfiles(verb)[:3]:
        return tok
    rest = tok[1:]
    if rest[0] in GOING_ADVERBS and len(rest) > 2 and rest[1] in ("to", "towards", "toward"):
        rest = rest[1:]
    if rest[0] in ("to", "towards", "toward"):
        rest = rest[1:]
    out.notes.append(f"not read: {verb!r} (a verb of going: the place it goes to names the object)")
    return rest


# a verb of putting (WordNet: put, move or attach among its kinds): the place after its object is
# where the object is to go ("put the book back on the shelf"); a verb of fetching is no such verb
PLACING_KINDS = frozenset({"put", "move", "attach"})
FETCHING = frozenset(G.COMMAND_VERBS | {"take", "carry", "pull"})
REQUEST_WORDS = frozenset({"please", "can", "could", "would", "will", "you", "u", "kindly", "just", "go", "and", "now"})
GOAL_STARTS = frozenset({"back", "away"})
NOT_GOALS = frozenset({"with", "from", "without", "holding", "containing", "full", "filled", "packed", "left", "right"})


def placing_goal(out: ParsedQuery, tok: list[str]) -> list[str]:
    """The tokens without the place an object is to be put ("put the book back on the shelf",
    "hang the towel on the hook", "... and put it in the toy box"): a request's verb of putting
    (``PLACING_KINDS``, in its base form, first or after "and" / "then" or request words), its
    object, then a relation phrase to the clause's end is where the object goes, not where it is
    (it would rule the object out): cut and noted. After a relative clause the last relation
    phrase is the goal ("put the mug that is on the desk in the sink"). "I put my keys on the
    table" says where they are; a verb of fetching ("bring me the mug on the table") leaves its place."""
    wn = get_wordnet()
    for i, verb in enumerate(tok):
        lead = i == 0 or tok[i - 1] in ("and", "then") or all(t in REQUEST_WORDS for t in tok[:i])
        if not lead or wn is None or verb in FETCHING or verb not in wn.verb_bases(verb):
            continue
        if not PLACING_KINDS & wn.verb_kinds(verb) or tok[i + 1 : i + 2] in ([], *([w] for w in GOING_PARTICLES)):
            continue  # "roll over to the whiteboard": going
        if tok[i + 1] in HELD and not (i and tok[i - 1] in ("and", "then")):
            continue  # "throw this in the trash": the place is wanted (``going``)
        end = next((k for k in range(i + 1, len(tok)) if tok[k] in ("and", "then", ",")), len(tok))
        starts = [
            k for k in range(i + 2, end) if (tok[k] in _REL_FIRST or tok[k] in GOAL_STARTS) and tok[k] not in NOT_GOALS
        ]
        if not starts:
            continue
        relative = any(t in ("that", "which", "thats", "who") for t in tok[i + 1 : starts[0]] + tok[starts[0] : end])
        j = starts[-1] if relative else starts[0]
        j -= j > starts[0] and tok[j - 1] in GOAL_STARTS  # "back" before the last phrase
        out.notes.append(f"not read: {' '.join(tok[j:end])!r} (where it is to go, not where it is)")
        return [*tok[:j], *tok[end:]]
    return tok


# whose it is, said as a predicate ("which chair is mine", "the towel that's hers")
OWNERS = frozenset({"mine", "yours", "his", "hers", "ours", "theirs"})
COPULAS = P.COPULAS | {"be"}


def whose(out: ParsedQuery, tok: list[str]) -> list[str]:
    """The tokens without a possessive pronoun said as a predicate ("which chair is mine", "the
    towel that's hers, the blue one"): whose an object is is not measured, and "mine" is no mine
    (a pit). Cut with its copula and noted."""
    for i in range(1, len(tok)):
        if (
            tok[i] in OWNERS
            and tok[i - 1] in COPULAS
            and (i + 1 == len(tok) or tok[i + 1] in (",", "and", "or", "but"))
        ):
            out.notes.append(f"not read: '{tok[i - 1]} {tok[i]}' (whose it is: not measured)")
            return [*tok[: i - 1], *tok[i + 1 :]]
    return tok


SEARCH_VERBS = frozenset({"check", "search", "inspect", "scan"})


def searched_for(tok: list[str]) -> list[str]:
    """ "check the fridge for milk", "search the desk for my keys": a request to search a place
    for an object asks for the object, at the place ("find milk at the fridge"); "could you check
    the cellar for a bucket" the same (a room is its scope). Other tokens are left."""
    for i, verb in enumerate(tok):
        if verb not in SEARCH_VERBS or not all(t in REQUEST_WORDS for t in tok[:i]) or tok[i + 1 : i + 2] == ["for"]:
            continue
        j = next((k for k in range(i + 2, len(tok)) if tok[k] == "for"), None)
        if j is None or j + 1 >= len(tok):
            return tok
        end = next((k for k in range(j + 1, len(tok)) if tok[k] in (",", "and", "then")), len(tok))
        return [*tok[:i], "find", *tok[j + 1 : end], "at", *tok[i + 1 : j], *tok[end:]]
    return tok
