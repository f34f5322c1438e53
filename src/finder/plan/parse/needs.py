"""A request that names no object, read as a need (issue 26: never invent a target; objects named
by their use).

People often say what they want to do rather than what they want: "I really need to pee", "i want
to cook dinner", "the thing that makes a latte", "gotta print my boarding pass". The sentence
reader then finds no object, or only the words of the clause ("need", "cook dinner", "got"), which
a plain lookup would search for in vain.

``read_need`` gives such a query one more reading, after the sentences are parsed: the request
from its verb of use on (``use_verb``: a verb's base or third-person form in a verb's place, not a
verb of finding, fetching, going, having or being, nor a past form: "the thing you bought" tells an
event; a light verb before an act, "take a nap", and a verb of finding said of no object, "to check
what time it is", are verbs of use; so is the first word of a target that is a clause, "I want make
coffee"), within its own sentence and cut before a clause of time or cause ("... before we leave"),
said as a purpose phrase is ("something to print my boarding pass", "something that
makes a latte"), without its room mentions, is scored against every category's WordNet description
(``finder.language.purpose.serving``: the same resource, similarity, threshold and margin as
"something to sit on"). It is tried only when the purpose reader found no purpose phrase, a verb
of use is said, and the target is not an object:

- no target at all (the reader would answer "no object named in the query"); or
- a target that is no vocabulary category and no reading of one, and no sure thing: a light or
  general noun ("a low surface"), a clause ("makes latte", "fix hair": a verb before a noun, no
  compound WordNet lists), the verb's particle ("sit down"), or a head whose first WordNet sense
  is no concrete thing ("need", "rinse"); a word WordNet lacks is a thing after a determiner
  ("the roomba").

A sure thing stays the target, as said: a plain lookup of it is what the query asks for ("where's
the cat" keeps the cat, "I need the charger" the charger). Food or a substance said after the verb
of use is no sure thing: it is what the use is done to ("I need to roast a chicken", "to heat up
my leftovers": the oven, the microwave, where one serves; else the chicken, as said). The reading is noted with its
scores. When nothing clears the threshold, a target said in no noun's place (no determiner before
it: "i really need to pee" -> "need") is dropped with a note, so the query names no object rather
than a made-up one; anything else keeps what the sentence reader made of it.
"""

from __future__ import annotations

from finder.language import purpose as P
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import objecthood as O
from finder.plan.parse.model import ParsedQuery, ParsedTarget, tokenize

# verbs that ask for the object itself or a way to it, say how things are, or only carry another verb
NO_USE_VERBS = (
    P.FINDING_VERBS
    | P.COPULAS
    | frozenset(
        """be been being am do does did done have has had having need needs needed want wants wanted
        bring brought fetch give gave hand pass show tell let know think wonder try going gonna wanna
        gotta got get gets like please help mind can could would should will may might must take took
        go goes went come came walk head lead guide follow return stay wait point""".split()
    )
)
# words before a verb that make it one: "to pee", "i spilled", "can i wash", "we watch"
VERB_LEADS = frozenset({"to", "i", "we", "you", "can", "could", "do", "should", "will", "ll", "d"})
RELATIVES = frozenset({"that", "which", "what", "who"})  # before a verb in the third person
# food and substances said after a verb of use are what the use is done to, not what is sought
CONSUMED = frozenset({13, 27})  # noun.food, noun.substance
# words that open a clause of time, cause or condition after the need ("... before we leave")
SUBORDINATORS = frozenset({"before", "after", "when", "while", "because", "since", "until", "so", "if", "as"})
# verbs that say a use through their noun ("take a nap", "get some rest", "have a lie down")
LIGHT_VERBS = frozenset({"take", "get", "have", "catch", "do"})


def use_verb(tok: list[str]) -> int | None:
    """Where the first verb of use in ``tok`` stands: a verb's base or third-person form
    (``_verb_form``; not ``NO_USE_VERBS``, not a past form: "the thing you bought" tells an event,
    not a use) after ``VERB_LEADS`` or opening a clause ("boil water for the noodles"); None when
    there is none."""
    for k, t in enumerate(tok):
        if t in LIGHT_VERBS and _act_after(tok, k):  # "take a nap", "get some rest"
            return k
        if t in P.FINDING_VERBS and k and tok[k - 1] in VERB_LEADS and _no_thing_sought(tok[k + 1 :]):
            return k  # "to check what time it is", "to check my hair": what is seen is no object
        if t in NO_USE_VERBS or not t.isalpha():
            continue
        lead = tok[k - 1] if k else ","
        if lead in VERB_LEADS | {",", "."} and _verb_form(t, adjective=lead in ("to", "i", "we")):
            return k  # "to warm up my soup": an adjective's word said as a verb after "to"
        if lead in RELATIVES and t.endswith("s") and _verb_form(t):  # "the thing that makes a latte", not "that stuff"
            return k
    return None


def _act_after(tok: list[str], k: int) -> bool:
    """Whether a light verb at ``k`` takes a noun of an act or a state, not a thing ("take a nap",
    "get some rest", "have a lie down"; not "take the remote", "have a drink", "get me ..."): its noun's first
    WordNet sense is no concrete thing (``objecthood.THINGS``)."""
    wn = get_wordnet()
    rest = [t for t in tok[k + 1 : k + 4] if t not in O.DETERMINERS]
    if wn is None or not rest or not rest[0].isalpha() or V.canonical(rest[0]) or rest[0] in O.PERSONAL:
        return False
    files = O.lexfiles(wn, rest[0])
    return bool(files) and files[0] not in O.THINGS


def _clause_verb(p: ParsedTarget, tok: list[str]) -> int | None:
    """Where the target's first word stands when the target is a clause, a verb before its object
    ("make coffee", "dice onion": a verb's base form, no compound WordNet lists, no verb of finding
    or fetching, no determiner before it); None otherwise."""
    wn = get_wordnet()
    words = V.normalize(p.name).split()
    if wn is None or len(words) < 2 or wn.is_noun(" ".join(words)) or words[0] in NO_USE_VERBS or _noun_position(p):
        return None  # "the black display screen": a determiner says it is a noun phrase
    if not _verb_form(words[0]) or words[0] not in tok:
        return None
    return tok.index(words[0])


def _no_thing_sought(rest: list[str]) -> bool:
    """Whether a verb of finding is said of no object: a question after it ("check what time it
    is", "see if ...") or a noun WordNet reads first as no thing ("check my hair", "see my
    reflection"); not "find my keys", "get the mug"."""
    wn = get_wordnet()
    if not rest or wn is None:
        return False
    if rest[0] in P.QUESTION_WORDS | {"if", "whether"}:
        return True
    words = [t for t in rest[:3] if t not in O.DETERMINERS]
    if not words or not words[0].isalpha() or V.canonical(words[0]) or words[0] in O.PERSONAL:
        return False
    files = O.lexfiles(wn, words[0])
    return bool(files) and files[0] not in O.THINGS | {O.PERSON}


def _sure_thing(p: ParsedTarget, tok: list[str], verb: int | None) -> bool:
    """Whether the target's words name a concrete thing (module docstring): not a light or general
    noun ("a low surface", "a piece of furniture"), not a clause ("makes latte", "fix hair": a verb
    before a noun, no compound WordNet lists), not a particle right after the verb of use ("sit
    down"), and its head's first WordNet sense a thing."""
    wn = get_wordnet()
    words = V.normalize(p.name).split()
    if wn is None or not words:
        return True  # without WordNet, the phrase as said is the object
    if words[-1] in P.LIGHT_HEADS or P.general_head(words[-1]):
        return False
    compound = wn.is_noun(" ".join(words))  # "sleeping bag", "water bottle"
    if not compound and len(words) > 1 and _verb_form(words[0]):
        return False
    if verb is not None and tok[verb + 1 : verb + 2] == words[:1] and len(words) == 1:
        return False  # "sit down": the verb's particle
    files = O.lexfiles(wn, " ".join(words) if compound else words[-1])
    if not files:  # a word WordNet lacks is a name where a determiner says so ("the roomba")
        return _noun_position(p)
    if files[0] in CONSUMED and verb is not None and words[-1] in tok[verb + 1 :]:
        return False  # "to heat up my leftovers", "to roast a chicken": what the use is done to
    return files[0] in O.THINGS


def _noun_position(p: ParsedTarget) -> bool:
    """Whether a determiner stands before the target's head as said ("the flak", "a piece of
    cookware"): a noun the query names, not the verb of a clause ("really need")."""
    return any(t in O.DETERMINERS for t in p.text.split()[:-1])


def _verb_form(word: str, adjective: bool = False) -> bool:
    """Whether ``word`` is a verb's base or third-person form ("make", "makes", "fix"), not an -ing
    or -ed form (those are said before nouns as adjectives: "heating pad") nor, unless
    ``adjective`` (after "to" or a subject: "to dry my hair"), an adjective ("dry towel")."""
    wn = get_wordnet()
    if wn is None or word.endswith(("ing", "ed")) or (not adjective and wn.is_adjective(word)):
        return False
    bases = wn.verb_bases(word)
    return word in bases or (word.endswith("s") and word[:-1] in bases) or (word.endswith("es") and word[:-2] in bases)


def read_need(out: ParsedQuery, text: str) -> None:
    """Read the request ``text`` as a need when its target is no object (module docstring): the
    best serving category becomes the target, the others its alternatives, the reading noted."""
    p = out.primary
    raw = tokenize(text)
    tok = [t if t != "." else "," for t in raw]
    verb = use_verb(tok)
    read = p is not None and p.resolution is not None and not p.resolution.tentative
    if p is not None and p.name and (p.known or read or _sure_thing(p, tok, verb)):
        return
    if verb is None and p is not None and p.name:
        verb = _clause_verb(p, tok)  # "I want make coffee": the target is the clause itself
    if verb is None or P.find_purpose(tok) is not None:  # no use said, or the purpose reader's own
        return
    end = next((k for k in range(verb, len(raw)) if raw[k] == "."), len(raw))  # the need's own sentence
    said = _need_text(out, tok[verb:end], agent=verb > 0 and tok[verb - 1] in RELATIVES)
    found = P.read_need(said)
    if found is None:
        if p is not None and p.name and not _noun_position(p):
            out.notes.append(f"not read as the object: {p.text or p.name!r} (said of what is to be done: no object)")
            out.primary = None  # "i really need to pee": never "need"
        return
    was = f": {p.text or p.name!r} names no object" if p is not None and p.name else ""
    out.primary = ParsedTarget(name=found.category, known=True, text=found.category, resolution=found)
    out.notes = [n for n in out.notes if not _read_now(n, said)]
    out.notes.append(f"the request read as a need{was}")


def _need_text(out: ParsedQuery, words: list[str], agent: bool) -> str:
    """The need as scored: its words from the verb of use on, said as a purpose phrase is
    ("gotta print my boarding pass" -> "something to print my boarding pass", "the thing that
    makes a latte" -> "something that makes a latte": the forms the thresholds were calibrated on),
    without the room and floor mentions (the plan's scopes)."""
    cut = next((k for k, w in enumerate(words) if k and w in SUBORDINATORS), len(words))
    text = " ".join(words[:cut])  # "print my boarding pass before we leave": the need, not when
    for m in out.mentions:
        text = text.replace(m.text, " ")
    return " ".join(["something", "that" if agent else "to", *text.split()]).strip(" ,")


def _read_now(note: str, said: str) -> bool:
    """Whether ``note`` says words of the need ``said`` were not read (they are, now)."""
    for lead in ("not read: '", "not read as the object: '"):
        if note.startswith(lead):
            words = note[len(lead) :].partition("'")[0]
            return bool(words) and words in said
    return False
