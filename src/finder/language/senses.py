"""How the rule planner reads a noun the lexicon does not list: WordNet and, where it is
installed, MiniLM (``resolve_noun``), and what WordNet describes a noun with (``described_as``).

The readings, in the order ``resolve_noun`` tries them, are documented there and on
``Resolution``; every threshold is a named constant below. ``finder.language.lexicon`` re-exports
the public names, so callers keep reading them from the planner's vocabulary.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import lru_cache

from finder.language import chat as C
from finder.language import vocab as V
from finder.language.wordnet import WordNet, get_wordnet
from finder.limits import MAX_WORD_CHARS

# Structures are not detection targets; relations to them become primary relations or notes.
STRUCTURES = {"wall", "walls", "floor", "ceiling", "room", "corner"}

DETERMINER_WORDS = frozenset({"a", "an", "the", "any", "some", "one"})
# ``Resolution.source`` of a head noun read as the object words one edit away (a likely typo:
# ``finder.plan.parse``, ``finder.language.spelling.nearest_objects``), then ": " and why
TYPO_SOURCE = "nearest object word"


@lru_cache(maxsize=1024)
def described_as(word: str) -> tuple[str, ...]:
    """Words WordNet describes an unknown noun with, to prompt a detector with when the word
    itself finds nothing: the genus of its household sense's gloss ("platter: a large shallow
    dish used for serving food" -> dish) and its other lemmas; none for a general genus
    ("a piece of furniture") or a word WordNet does not know. The sense is the first household
    one that the compound's modifiers fit best (``_fit``)."""
    wn = get_wordnet()
    words = V.normalize(word).split()
    if wn is None or any(len(w) > MAX_WORD_CHARS for w in words):
        return ()
    lemma = " ".join(words) if wn.is_noun(" ".join(words)) else (words[-1] if words else "")
    if not lemma or not wn.is_noun(lemma):
        return ()
    senses = _fitted_senses(wn, lemma, _context(words[:-1] if lemma != " ".join(words) else []))
    if not senses:
        return ()
    _, offset, _ = max(senses, key=lambda s: (s[2], -s[0]))
    ss = wn.synset(offset)
    gloss = re.sub(r"^(?:a|an|any)\s+(?:kind|type|sort)\s+of\s+", "", ss.gloss.lower())
    head = re.split(r"\b(?:or|and)\b", _genus_text(gloss))[0]
    nouns = [w for w in V.normalize(head).split() if wn.is_noun(w) and w not in DETERMINER_WORDS]
    out = [g for g in nouns[-1:] if g not in GENERAL_WORDS and not _is_general(wn, g) and g != lemma]
    out += [V.normalize(x) for x in ss.lemmas if V.normalize(x) != lemma]
    return tuple(dict.fromkeys(out))[:2]


# ---------------------------------------------------------------- synonyms of unknown head nouns
# How an unknown noun (or compound) is read as a known category; see ``resolve_noun``.
HYPERNYM_DEPTH = 4  # how far up WordNet's hypernyms the first two senses may climb to a known category
RARE_SENSE_DEPTH = 0  # how far a rarer sense may climb: a synonym only, unless the modifiers fit it
CLIMBING_SENSES = 2  # senses (WordNet order) that may climb HYPERNYM_DEPTH levels
HYPONYM_DEPTH = 2  # how far down a general noun may look for its one known category
MAX_SENSES = 12  # senses of a word considered (WordNet orders them by frequency)
MAX_READINGS = 3  # a word covering more known categories than this is too general to read as one
OWN_SENSES = 2  # senses of a category word that are the category ("bed" the furniture, not the flower bed)
# Coordinate terms (``_by_coordinate``): a shared hypernym at most this many levels up, a
# category's sense at most this many levels below it, this many shared definition words, and
# this many more than the runner-up.
COORDINATE_DEPTH, COORDINATE_BELOW, COORDINATE_OVERLAP, COORDINATE_MARGIN = 2, 2, 2, 1
# MiniLM fallback: phrases embedded in a household context; a clear, single winner only.
# Calibrated on tests/support/synonym_cases.py (benchmarks/bench_synonyms.py prints the sweep).
SIMILARITY_TEMPLATE = "a {}, a household object"
SIMILARITY_THRESHOLD, SIMILARITY_MARGIN = 0.75, 0.04  # the middle of the sweep's plateau (0.75-0.82)
# WordNet lexicographer files a household object's sense may come from: noun.artifact,
# noun.communication (books, magazines), noun.food (an apple), noun.plant (a fern)
HOUSEHOLD_LEXFILES = frozenset({6, 10, 13, 20})
ARTIFACT_LEXFILE = 6
TOPS_LEXFILE = 3  # noun.Tops holds "plant, flora", a category's own sense
PERSON_PLACE_LEXFILES = frozenset({14, 15, 18})  # noun.group, noun.location, noun.person
# Words too general to name one category, as a word or as a compound's head ("kitchen appliance").
GENERAL_WORDS = frozenset(
    """thing stuff item object article furniture furnishing furnishings device appliance
    container gadget gizmo contraption machine utensil tool implement equipment apparatus instrument
    fixture fitting vessel receptacle ware kitchenware tableware cookware crockery cutlery dishware
    glassware electronics electronic artifact artefact belonging belongings possession possessions goods
    product commodity decoration decor ornament accessory junk clutter storage seating lighting bedding
    linen linens textile material structure whatsit thingy thingamajig doodad""".split()
)
# Heads that say little ("entertainment unit", "storage set"): no reading alone, MiniLM's as a compound's head.
VAGUE_HEADS = frozenset({"unit", "set", "system", "station", "centre", "center", "piece"})
# Synsets (named by a lemma) too general to climb through: what lies above them is not this word's.
GENERAL_SYNSETS = frozenset(
    """artifact whole object physical object physical entity entity instrumentality furniture furnishing
    device container implement equipment appliance home appliance durables commodity consumer goods
    structure covering decoration""".split("\n")[0].split()
) | frozenset({"physical object", "physical entity", "home appliance", "consumer goods"})
_STOPWORDS = frozenset("a an the of for and or in on to with by as at from is used that which its".split())


@dataclass(frozen=True)
class Resolution:
    """How an unknown head noun was read as a known category.

    ``source``: "alias" (the alias table, for the whole phrase or its last words), "lexicon
    alternative" (one category's alternative phrase, where WordNet does not read it otherwise),
    "wordnet synonym" (a lemma of one of its synsets is a category or alias), "wordnet hypernym"
    (a category ``depth`` levels up, the nearest wins), "wordnet hyponym" (the only category
    below a general word) or "text similarity" (MiniLM, above threshold and ahead of the
    runner-up by the margin). ``others`` are further categories the word may mean (a word
    covering a few categories), which the loop tries when the first is not seen. ``head`` is the head noun the reading came from when the compound
    itself is unknown ("cooking range": the head "range", the sense the modifier fits);
    ``modifiers`` the words before it (kept as attributes by the parser).
    """

    word: str
    category: str
    source: str
    depth: int = 0
    head: str = ""
    modifiers: tuple[str, ...] = ()
    others: tuple[str, ...] = ()  # further readings, nearest first ("portable computer": notebook after laptop)
    tentative: bool = False  # another object that may be meant: the word itself is looked for first

    def describe(self) -> str:
        if self.source.startswith(TYPO_SOURCE):  # "bali -> ball (a word, but no object: ...)"
            why = self.source.partition(": ")[2] or "no object"
            more = f"; else {' or '.join(self.others)}" if self.others else ""
            how = "looked for as itself first" if self.tentative else "read as the nearest object word"
            return f"{self.word} -> {self.category} ({why}: {how}{more})"
        how = f"{self.source} ({self.depth} level{'s' if self.depth != 1 else ''} up)" if self.depth else self.source
        if self.head and self.head != self.word:
            how += f" of its head noun {self.head!r}"
        joined = " or ".join(self.others)
        more = (
            (f", or {joined} as well" if self.source.startswith("purpose") else f", else {joined}")
            if self.others
            else ""
        )
        if self.tentative:
            return f"{self.word!r} may be a {self.category} ({how}{more}): looked for as itself first"
        return f"{self.word!r} read as {self.category} ({how}{more})"


def _stem(token: str) -> str:
    """A crude stem for gloss overlap ("cooking" ~ "cook", "clothes" ~ "cloth")."""
    for suffix in ("ing", "es", "ed", "s"):
        if token.endswith(suffix) and len(token) > len(suffix) + 2:
            return token[: -len(suffix)]
    return token


def _stems(text: str) -> set[str]:
    return {_stem(t) for t in V.normalize(text).split() if t not in _STOPWORDS}


@lru_cache(maxsize=1)
def _alternatives() -> dict[str, str]:
    """Alternative phrases of exactly one category that name no category themselves ("hob" ->
    stove); those more general than their category ("computer" for laptop, "brush" for
    toothbrush) or with a general head noun are left out, and so is the whole table without
    WordNet to tell."""
    wn = get_wordnet()
    if wn is None:
        return {}
    owners: dict[str, set[str]] = {}
    for cat in V.CATEGORIES.values():
        for alt in cat.alternatives:
            owners.setdefault(V.singular_phrase(alt), set()).add(cat.name)
    table: dict[str, str] = {}
    for alt, cats in owners.items():
        if len(cats) != 1 or V.canonical(alt) is not None or alt.split()[-1] in GENERAL_WORDS:
            continue  # "espresso machine": a general head is WordNet's to read, not the list's
        (owner,) = cats
        if not _more_general(wn, alt, owner):
            table[alt] = owner
    return table


def _lookup(phrase: str) -> str | None:
    """The category a WordNet lemma names: the alias table, then the unique alternatives."""
    p = V.singular_phrase(phrase)
    return V.ALIASES.get(p) or _alternatives().get(p)


@lru_cache(maxsize=4096)
def _own_senses(wn: WordNet, lemma: str) -> frozenset[int]:
    """The senses of a category word that are the category: its first household senses, and
    the household senses its category's other words fit best (``_category_context``: "dish" in
    the gloss of plate's fourth sense, "dish on which food is served"; its first two are the
    baseball plate and a metal sheet)."""
    offsets = wn.senses(lemma).offsets[:OWN_SENSES]
    own = {o for k, o in enumerate(offsets) if _household(wn, o, k) or wn.synset(o).lexfile == TOPS_LEXFILE}
    return frozenset(own | _context_senses(wn, lemma))


@lru_cache(maxsize=4096)
def _context_senses(wn: WordNet, lemma: str) -> frozenset[int]:
    """The household senses of a category word that its category's other words fit best
    (``_category_context``); none when they fit no sense."""
    cat = V.ALIASES.get(lemma)
    if cat is None:
        return frozenset()
    fitted = _fitted_senses(wn, lemma, _category_context(cat))
    best = max((f for _, _, f in fitted), default=0)
    return frozenset(o for _, o, f in fitted if best and f == best)


@lru_cache(maxsize=512)
def _category_context(category: str) -> frozenset[str]:
    """Stems of the words the lexicon names a category with besides its name: its phrases'
    modifiers, its alternatives, its confusable categories (plate: dinner, dish, saucer, bowl)."""
    cat = V.CATEGORIES[category]
    own = set(category.split())
    words = [w for p in (*cat.phrases, *cat.alternatives, *cat.confusable) for w in V.normalize(p).split()]
    return _context([w for w in words if w not in own])


@lru_cache(maxsize=512)
def _category_ancestors(wn: WordNet, category: str) -> frozenset[int]:
    """Synsets more general than the category's own senses ("fruit" above apple, "seat" above chair)."""
    return frozenset(a for o in _own_senses(wn, category) for a in wn.ancestors(o))


def _category_of_synset(
    wn: WordNet, offset: int, head_only: bool = False, climbed: bool = False, head: str = ""
) -> str | None:
    """The known category one of the synset's lemmas (or only its head lemma) names exactly (no
    singularising: WordNet's "glasses" are spectacles, not drinking glasses), where the synset is
    that word's own household sense (the flower bed is no bed). Reached by climbing, a synset
    more general than the category ("seat" above chair) does not count, unless it is named by
    the category's own name or the compound's own head noun ("litter bin" is a bin, and the
    lexicon's bin a trash can). A general word's hyponyms (``head_only``) count by aliases only,
    and only in the sense the category's other words fit (``_context_senses``) where they fit one."""
    lemmas = wn.synset(offset).lemmas
    for lemma in lemmas[:1] if head_only else lemmas:
        name = V.normalize(lemma)
        # an alternative phrase is a looser word for the category: never reached by climbing
        # (a hair dryer is a dryer, and the lexicon's "dryer" an alternative of the washing machine)
        cat = V.ALIASES.get(name) or (None if head_only or climbed else _alternatives().get(name))
        # below a general word, only the sense the category's other words fit ("notebook" the
        # book, not the notebook computer under "portable computer")
        own = (_context_senses(wn, name) or _own_senses(wn, name)) if head_only else _own_senses(wn, name)
        if not cat or offset not in own:
            continue
        if climbed and name not in (cat, head) and offset in _category_ancestors(wn, cat):
            continue
        return cat
    return None


def _in_phrase_sets(word: str, category: str) -> bool:
    """Whether the lexicon lists ``word`` among the category's phrases (a tie-breaker only)."""
    cat = V.CATEGORIES[category]
    return V.singular_phrase(word) in {V.singular_phrase(p) for p in (*cat.phrases, *cat.alternatives)}


def _general_synset(wn: WordNet, offset: int) -> bool:
    return any(lemma in GENERAL_SYNSETS or lemma in GENERAL_WORDS for lemma in wn.synset(offset).lemmas)


def _precisely_placed(wn: WordNet, word: str) -> bool:
    """Whether WordNet files a household word precisely, so that MiniLM may not read it: a word
    WordNet places under a specific synset without reaching a category ("hat": headdress,
    "camera": photographic equipment, "switch": control) is some other object, however close
    MiniLM finds it to one of ours. Filed directly under a general synset ("sideboard":
    furniture, "comforter": bedding), or no household object at all to WordNet ("cubicle", a
    room), it is left to MiniLM."""
    if word in VAGUE_HEADS:
        return False
    offsets = [o for k, o in enumerate(wn.senses(word).offsets[:MAX_SENSES]) if _household(wn, o, k)]
    if not offsets:
        return False
    return not any(_general_synset(wn, h) for o in offsets[:CLIMBING_SENSES] for h in wn.synset(o).hypernyms)


@lru_cache(maxsize=1)
def _place_roots(wn: WordNet) -> frozenset[int]:
    """Synsets under which a sense is a place, not an object: a room's "area", a building."""
    roots: set[int] = set()
    for word in ("room", "building"):
        offsets = wn.senses(word).offsets
        if offsets:
            first = wn.synset(offsets[0])
            roots.update(first.hypernyms if word == "room" else (first.offset,))
    return frozenset(roots)


@lru_cache(maxsize=1)
def _room_roots(wn: WordNet) -> frozenset[int]:
    """The synsets a room word's first sense lies under: "room" (an area within a building
    enclosed by walls) and "floor, level, storey" (an attic, a loft, a cellar)."""
    return frozenset(wn.senses(w).offsets[0] for w in ("room", "storey") if wn.senses(w).offsets)


@lru_cache(maxsize=4096)
def wordnet_room(word: str) -> bool:
    """Whether WordNet reads ``word`` as a room of a home: its first noun sense under "room" or
    "storey" (``_room_roots``: pantry, attic, scullery, storeroom, game room) and none of its
    first ``CLIMBING_SENSES`` senses a household object (a bar is also a counter). A category
    of the lexicon (closet: wardrobe, toilet) or a structure word is an object, never a room;
    without WordNet no word is."""
    wn = get_wordnet()
    w = V.normalize(word)
    if wn is None or not w or V.canonical(w) or w in STRUCTURES or len(w) > MAX_WORD_CHARS:
        return False
    offsets = wn.senses(w).offsets[:CLIMBING_SENSES]
    roots = _room_roots(wn)
    rooms = [bool(roots & (wn.ancestors(o) | {o})) for o in offsets]
    if not rooms or not rooms[0]:
        return False
    return not any(_household(wn, o, k) and not room for k, (o, room) in enumerate(zip(offsets, rooms)))


def _household(wn: WordNet, offset: int, rank: int = 0) -> bool:
    """Whether a sense can be a household object: an artifact, or as a word's first sense (``rank``
    0) a food, plant or publication (an apple, a fern, a book: "coffee" the shrub is no plant);
    never a place (a room, a building, or under a location: the flower bed is a plot of ground)."""
    lexfile = wn.synset(offset).lexfile
    if lexfile not in HOUSEHOLD_LEXFILES or (rank > 0 and lexfile != ARTIFACT_LEXFILE):
        return False
    above = wn.ancestors(offset)
    if _place_roots(wn) & (above | {offset}):
        return False
    return not any(wn.synset(a).lexfile in PERSON_PLACE_LEXFILES for a in above)


def _climb(wn: WordNet, offset: int, depth: int) -> list[list[int]]:
    """Like ``WordNet.hypernym_levels``, but never above a general synset (GENERAL_SYNSETS)."""
    levels = [[offset]]
    seen = {offset}
    for _ in range(depth):
        nxt = [h for o in levels[-1] if not _general_synset(wn, o) for h in wn.synset(o).hypernyms if h not in seen]
        if not nxt:
            break
        seen.update(nxt)
        levels.append(nxt)
    return levels


def _fit(wn: WordNet, offset: int, context: frozenset[str]) -> int:
    """How many modifier words a sense's gloss, lemmas or hypernyms' lemmas mention."""
    if not context:
        return 0
    ss = wn.synset(offset)
    words = _stems(ss.gloss) | {s for lemma in ss.lemmas for s in _stems(lemma)}
    words |= {s for h in ss.hypernyms for lemma in wn.synset(h).lemmas for s in _stems(lemma)}
    return len(context & words)


def _context(modifiers: list[str] | tuple[str, ...]) -> frozenset[str]:
    """The stems of a compound's modifier words, which ``_fit`` matches against a sense."""
    return frozenset(s for m in modifiers for s in _stems(m))


def _fitted_senses(wn: WordNet, lemma: str, context: frozenset[str]) -> list[tuple[int, int, int]]:
    """(rank, offset, fit) of the lemma's household senses among its first ``MAX_SENSES``."""
    offsets = wn.senses(lemma).offsets[:MAX_SENSES]
    return [(r, o, _fit(wn, o, context)) for r, o in enumerate(offsets) if _household(wn, o, r)]


_GENUS_END = re.compile(
    r"\b(?:with|for|that|which|who|used|consisting|having|made|in|on|of|to|where|from"
    r"|over|under|above|below|beside|around|across|at|by|into|onto|between|against|near|behind|inside|through)\b|[,;(]"
)


def _genus_text(gloss: str) -> str:
    """A gloss's first clause up to its first qualifier: "a large shallow dish used for serving
    food" -> "a large shallow dish" (lower case)."""
    return _GENUS_END.split(gloss.split(";")[0].lower(), maxsplit=1)[0]


def _by_hypernyms(wn: WordNet, word: str, context: frozenset[str] = frozenset()) -> Resolution | None:
    """The nearest category at or above the word's household senses.

    Ranking: how many modifier words the sense fits (``context``, a compound's modifiers), the
    sense's frequency rank (untagged senses share one rank), then depth, then the lexicon's own
    phrase sets. Once the modifiers fit some sense, the senses they fit less give no reading (a
    "display screen" is the electronic display, never a screen door). The first
    ``CLIMBING_SENSES`` senses (and a sense the modifiers fit) may climb ``HYPERNYM_DEPTH``
    levels, never through a general synset ("furniture", "device"); a rarer sense counts only
    as a synonym or a direct hyponym ("coffee" the bean is a seed, a fruit: not an apple)."""
    senses = wn.senses(word)
    head = V.singular_phrase(word).split()[-1] if " " in word else ""
    whole = _by_holonym(wn, senses.offsets[0]) if head and senses.offsets else None
    if whole is not None and V.canonical(V.normalize(word).split()[0]) == whole:
        return Resolution(word, whole, "wordnet holonym", 1)  # "toilet seat": a part named by its whole, not a chair
    found: list[tuple[tuple[int, int, int, int, int], Resolution]] = []
    household = _fitted_senses(wn, word, context)
    best_fit = max((f for _, _, f in household), default=0)
    for rank, offset, fit in household:
        if fit < best_fit:  # the modifiers chose a sense ("display" screen): not this one
            continue
        sense_rank = min(rank, senses.tagged)
        climb = HYPERNYM_DEPTH if rank < CLIMBING_SENSES or fit else RARE_SENSE_DEPTH
        for depth, level in enumerate(_climb(wn, offset, climb)):
            cats = [c for c in (_category_of_synset(wn, o, climbed=depth > 0, head=head) for o in level) if c]
            if cats:
                src = "wordnet synonym" if depth == 0 else "wordnet hypernym"
                key = (-fit, sense_rank, depth, 0 if _in_phrase_sets(word, cats[0]) else 1, rank)
                found.append((key, Resolution(word, cats[0], src, depth)))
                break
        else:
            if not climb and V.normalize(wn.synset(offset).lemmas[0]) != V.singular_phrase(word):
                continue  # a rarer sense where the word is short for another name ("screen" door)
            genus, src = _by_gloss(wn, offset), "wordnet gloss"
            if genus is None and rank == 0:  # only a word's first sense names its whole
                genus, src = _by_holonym(wn, offset), "wordnet holonym"
            if genus:  # a gloss's genus is tentative: the word itself first ("stand": a small table)
                key = (-fit, sense_rank, 1, 0 if _in_phrase_sets(word, genus) else 1, rank)
                found.append((key, Resolution(word, genus, src, 1, tentative=src == "wordnet gloss")))
    if not found:
        return None
    ranked = [r for _, r in sorted(found, key=lambda kv: kv[0])]
    others = tuple(dict.fromkeys(r.category for r in ranked[1:] if r.category != ranked[0].category))
    return replace(ranked[0], others=others[: MAX_READINGS - 1])  # the word's other senses: further readings


def _by_holonym(wn: WordNet, offset: int) -> str | None:
    """The category of the one whole a sense is a part of, where WordNet names exactly one
    (a bedstead is part of a bed, a tabletop of a table: people name the whole by its part);
    a part of several wholes (a drawer: of a desk, a dresser, a sideboard) is no reading."""
    wholes = wn.synset(offset).part_holonyms
    cat = _category_of_synset(wn, wholes[0]) if len(wholes) == 1 else None
    # the whole must be a sense of the category's own name (a spectacles frame is no picture frame)
    return cat if cat is not None and wholes[0] in _own_senses(wn, cat) else None


def _by_gloss(wn: WordNet, offset: int) -> str | None:
    """The category a sense's gloss names as its genus: the noun phrase before the first
    qualifier ("a baby bed with sides and rockers" -> bed), where WordNet's hypernym is more
    general ("furniture"). A genus more general than its category ("a seat for the rider") is no reading."""
    gloss = wn.synset(offset).gloss.lower()
    if gloss.startswith(("a kind of", "any of", "a type of", "one of")):
        return None
    words = V.normalize(_genus_text(gloss)).split()
    for n in (3, 2, 1):
        if len(words) < n:
            continue
        phrase = " ".join(words[-n:])
        cat = V.canonical(phrase)
        if cat is None:
            continue
        return None if _more_general(wn, phrase, cat) else cat
    return None


# words of a definition that say nothing of what the object is
_DEFINITION_FILLERS = frozenset(
    {_stem(w) for w in "where usually often especially one can be into etc something".split()}
)
_KIND_OF = re.compile(r"(?:a|an|any)\s+(?:kind|type|sort|variety)\s+of\b")
_GENUS_OF = frozenset({"piece", "kind", "type", "sort", "article", "item", "form"})


@lru_cache(maxsize=8192)
def _definition(wn: WordNet, offset: int) -> frozenset[str]:
    """Stems of a sense's definition (its gloss without the quoted examples), fillers left out."""
    return frozenset(_stems(re.sub(r'"[^"]*"?', " ", wn.synset(offset).gloss)) - _DEFINITION_FILLERS)


@lru_cache(maxsize=8192)
def _genus(wn: WordNet, offset: int) -> tuple[str, ...]:
    """The words of a definition's genus, the noun phrase it starts with, determiners left out:
    "a large shallow dish used for serving food" -> (large, shallow, dish); "a piece of
    furniture ..." -> (furniture); "a kind of sideboard or buffet" -> (sideboard)."""
    gloss = re.sub(r'"[^"]*"?', " ", wn.synset(offset).gloss).lower().split(";")[0]
    words = V.normalize(gloss).split()
    while words and words[0] in DETERMINER_WORDS:
        words = words[1:]
    if len(words) > 2 and words[0] in _GENUS_OF and words[1] == "of":
        words = words[2:]
        while words and words[0] in DETERMINER_WORDS:
            words = words[1:]
    text = re.split(r"\b\w+ing\s+(?:a|an|the)\b", " ".join(words))[0]  # "furniture resembling a cupboard"
    head = V.normalize(_genus_text(text)).split()
    return tuple(re.split(r"\b(?:or|and)\b", " ".join(head))[0].split())


def _same_genus(a: tuple[str, ...], b: tuple[str, ...]) -> bool:
    """Whether one genus ends the other: (large, shallow, dish) and (dish); not (stringed,
    instrument) and (keyboard, instrument)."""
    n = min(len(a), len(b))
    return n > 0 and a[len(a) - n :] == b[len(b) - n :]


@lru_cache(maxsize=1)
def _category_senses(wn: WordNet) -> dict[int, frozenset[str]]:
    """Each category's sense (of its name and aliases): offset -> the categories it is. Where
    the category's other words fit some senses, only those ("plate": the dish, not the metal
    sheet), else its own senses (``_own_senses``)."""
    out: dict[int, set[str]] = {}
    for name, cat in V.ALIASES.items():
        for offset in _context_senses(wn, name) or _own_senses(wn, name):
            out.setdefault(offset, set()).add(cat)
    return {o: frozenset(c) for o, c in out.items()}


def _coordinate_scores(wn: WordNet, offset: int) -> tuple[int, dict[str, int]]:
    """(depth, category -> shared definition words) for the sense's hypernyms, whose other
    hyponyms (``COORDINATE_BELOW`` levels down) include some category's sense of the same
    genus sharing ``COORDINATE_OVERLAP`` definition words with it; (0, {}) when none does.
    The hypernyms' own words are not counted (every piece of furniture is "a piece of
    furniture"). Under a specific hypernym, WordNet has already said what both are, and two
    of its kinds are two objects (headphones and a loudspeaker, both "electro-acoustic
    transducers"): there the two definitions must share a genus other than the hypernym
    (platter and plate, filed under flatware, are both "dish"). A sense defined as a kind of its hypernym ("credenza: a kind of sideboard")
    is read through that hypernym, up to ``COORDINATE_DEPTH`` levels, never above a general synset."""
    own = _category_senses(wn)
    text = _definition(wn, offset) | {t for lemma in wn.synset(offset).lemmas for t in _stems(lemma)}
    genera = {_genus(wn, offset)}
    level = [offset]
    for depth in range(1, COORDINATE_DEPTH + 1):
        parents = [h for o in level for h in wn.synset(o).hypernyms]
        if not parents:
            break
        common = {t for p in parents for lemma in wn.synset(p).lemmas for t in _stems(lemma)}
        scores: dict[str, int] = {}
        for p in parents:
            general = _general_synset(wn, p)
            for q in wn.hyponyms_within(p, COORDINATE_BELOW, limit=4000):
                shared = [g for g in genera if q in own and _same_genus(g, _genus(wn, q))]
                if not shared:
                    continue  # another kind of thing ("a keyboard instrument" beside "a stringed instrument")
                if not general and all(_stem(g[-1]) in common for g in shared):
                    continue  # two kinds of one specific thing: a loudspeaker is no headphone
                for cat in own[q]:
                    scores[cat] = max(scores.get(cat, 0), len((text & _definition(wn, q)) - common))
        if any(v >= COORDINATE_OVERLAP for v in scores.values()):
            return depth, scores
        if any(_general_synset(wn, p) for p in parents) or not _KIND_OF.match(wn.synset(level[0]).gloss.lower()):
            break  # only a sense defined as a kind of its hypernym is read through that hypernym
        text |= {t for p in parents for t in _definition(wn, p)}  # "a kind of sideboard": its definition too
        genera |= {_genus(wn, p) for p in parents}
        level = parents
    return 0, {}


def _by_coordinate(wn: WordNet, word: str, context: frozenset[str] = frozenset()) -> Resolution | None:
    """A tentative reading of a word WordNet files beside our categories, not under one: the
    coordinate term (a hyponym of the same hypernym) whose definition shares the most words
    with the word's, ``COORDINATE_MARGIN`` more than any other ("sideboard: a piece of furniture
    that stands at the side of a dining room; has shelves and drawers" ~ "cabinet: a piece of
    furniture resembling a cupboard with doors and shelves and drawers"; "platter: a large
    shallow dish used for serving food" ~ "plate: dish on which food is served"). Tentative:
    a coordinate term is another object, so the loop looks for the word itself first and for
    the category only when nothing of that name is seen (``Resolution.tentative``). Only the
    household senses the modifiers fit best are read, and of a word whose first senses carry
    corpus frequencies, only the first ``CLIMBING_SENSES``."""
    household = _fitted_senses(wn, word, context)
    best_fit = max((f for _, _, f in household), default=0)
    tagged = wn.senses(word).tagged
    found: list[tuple[int, int, str]] = []  # (-shared, depth, category)
    for rank, offset, fit in household:
        if fit < best_fit or (rank >= CLIMBING_SENSES and tagged >= CLIMBING_SENSES and not fit):
            continue  # a sense the frequencies rank below two others ("screen": the screen door)
        depth, scores = _coordinate_scores(wn, offset)
        ranked = sorted(scores.items(), key=lambda kv: -kv[1])
        if not ranked or ranked[0][1] < COORDINATE_OVERLAP:
            continue
        if len(ranked) > 1 and ranked[0][1] - ranked[1][1] < COORDINATE_MARGIN:
            continue  # two categories as close: no reading
        found.append((-ranked[0][1], depth, ranked[0][0]))
    if not found:
        return None
    cats = list(dict.fromkeys(c for _, _, c in sorted(found)))
    if len(cats) > 1 and sorted(found)[0][0] == sorted(found)[1][0] and cats[0] != sorted(found)[1][2]:
        return None  # two senses, two categories, equally close
    depth = min(d for _, d, c in found if c == cats[0])
    return Resolution(word, cats[0], "wordnet coordinate term", depth, tentative=True)


def _more_general(wn: WordNet, phrase: str, category: str) -> bool:
    """Whether one of the phrase's household senses lies above the category ("seat" above chair)."""
    senses = wn.senses(phrase).offsets[:MAX_SENSES]
    return bool({o for o in senses if wn.synset(o).lexfile == ARTIFACT_LEXFILE} & _category_ancestors(wn, category))


def _by_hyponyms(wn: WordNet, word: str) -> Resolution | None:
    """A word whose first sense covers one known category ("timepiece" -> clock), or a few
    (``MAX_READINGS``: "portable computer" -> laptop, notebook): the nearest first, the others
    kept as further readings for the loop to try (``Resolution.others``)."""
    senses = wn.senses(word)
    if not senses.offsets or not _household(wn, senses.offsets[0]):
        return None
    below = wn.hyponyms_within(senses.offsets[0], HYPONYM_DEPTH)
    cats = list(dict.fromkeys(c for c in (_category_of_synset(wn, o, head_only=True) for o in below) if c))
    if not cats or len(cats) > MAX_READINGS:
        return None
    return Resolution(word, cats[0], "wordnet hyponym", others=tuple(cats[1:]))


def _is_general(wn: WordNet | None, word: str) -> bool:
    """Too general to be one category: a listed general word, or one whose first sense is a general synset."""
    w = V.singular_phrase(word)
    if w in GENERAL_WORDS or word in GENERAL_WORDS or w in VAGUE_HEADS:
        return True
    if wn is None:
        return False
    offsets = wn.senses(word).offsets
    return bool(offsets) and _general_synset(wn, offsets[0])


def _person_or_place(wn: WordNet | None, word: str) -> bool:
    """A room or structure word, or one WordNet knows only as a person, place, group or room."""
    if V.room_type(word) or V.singular_phrase(word) in STRUCTURES:
        return True
    if wn is None or V.singular_phrase(word) in _alternatives():  # the lexicon's word for an object
        return False
    offsets = wn.senses(word).offsets[:MAX_SENSES]
    if not offsets:
        return False
    first = wn.synset(offsets[0]).lexfile
    return first in PERSON_PLACE_LEXFILES and not any(_household(wn, o) for o in offsets[:CLIMBING_SENSES])


def _by_wordnet(wn: WordNet, phrase: str, context: frozenset[str] = frozenset()) -> Resolution | None:
    """WordNet's reading of a word it knows: synonyms and hypernyms, a single hyponym, and the
    lexicon's alternative phrases where WordNet's own reading is weak or absent."""
    found = _by_hypernyms(wn, phrase, context) or _by_hyponyms(wn, phrase)
    alt = _alternatives().get(V.singular_phrase(phrase))
    if alt and (found is None or (found.category != alt and found.depth > 0)):
        return Resolution(phrase, alt, "lexicon alternative")
    return found


def _refine(res: Resolution, modifiers: list[str]) -> Resolution:
    """A more specific category the modifiers and the head's category name together:
    "bedside" + table -> "bedside table" (nightstand), "television" + stand -> tv stand."""
    if not modifiers:
        return res
    mod = " ".join(modifiers)
    heads = [res.category, *(res.category.split()[-1:]), *([res.head] if res.head else [])]
    mod_cat = V.canonical(mod)
    mods = [mod, *([a for a, c in V.ALIASES.items() if c == mod_cat] if mod_cat else [])]
    for m in mods:
        for h in heads:
            cat = V.canonical(f"{m} {h}")
            if cat and cat != res.category:
                return Resolution(res.word, cat, res.source, res.depth, res.head, res.modifiers)
    return res


@lru_cache(maxsize=1)
def _category_definitions(wn: WordNet) -> dict[str, frozenset[str]]:
    """Each category's definition words: those of its senses (``_category_senses``)."""
    out: dict[str, set[str]] = {}
    for offset, cats in _category_senses(wn).items():
        for cat in cats:
            out.setdefault(cat, set()).update(_definition(wn, offset))
    return {c: frozenset(d) for c, d in out.items()}


def _refine_by_definition(wn: WordNet, res: Resolution, modifiers: list[str]) -> Resolution:
    """A neighbour of the head's category (``_family``) whose definition names what the
    modifiers say and the category's does not: "clothes cupboard" -> wardrobe ("a tall piece
    of furniture that provides storage space for clothes"; a cupboard is "a small room or
    cabinet used for storage space", and "clothes" is not in cabinet's definition). Ranked by
    the modifier words the neighbour's definition shares, then the head noun's own definition
    words; a clear winner only (one word ahead), else the head's category. A modifier that is a
    category, a room or a structure places the thing and picks no neighbour."""
    context = _context(modifiers)
    defs = _category_definitions(wn)
    if not context or context & defs.get(res.category, frozenset()):
        return res
    if any(V.canonical(m) or m in STRUCTURES or V.room_type(m) for m in modifiers):
        return res  # a modifier that places it says where, not what ("table fan", "wall clock")
    head = res.head or ""
    # the head noun's first senses, household or not (WordNet files a cupboard under rooms)
    head_text = {t for o in wn.senses(head).offsets[:OWN_SENSES] for t in _definition(wn, o)} if head else set()
    scores = sorted(
        (
            (len(context & defs[c]) + len((head_text - context) & defs[c]), c)
            for c in _family(res.category) - {res.category}
            if context & defs.get(c, frozenset())
        ),
        reverse=True,
    )
    if not scores or (len(scores) > 1 and scores[0][0] - scores[1][0] < 1):
        return res
    return replace(res, category=scores[0][1], source=f"{res.source}, refined by its definition")


def _family(category: str) -> set[str]:
    """The category and its neighbours (confusable, related, sharing the head word): where a
    compound may land when its head noun is this category ("club chair": chair -> armchair)."""
    head = category.split()[-1]
    out = {category, *V.confusable(category)}
    out |= {c for c in V.CATEGORIES if c.split()[-1] == head or V.related(c, category)}
    return out


@lru_cache(maxsize=1)
def _similarity_labels() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(label texts, their categories): every alias and unique alternative in the household template."""
    pairs = sorted({*V.ALIASES.items(), *_alternatives().items()})
    return tuple(SIMILARITY_TEMPLATE.format(a) for a, _ in pairs), tuple(c for _, c in pairs)


def similarity_scores(word: str) -> list[tuple[float, str]] | None:
    """MiniLM similarity of the word to each category (the best of its aliases), best first;
    None when "auto" is not MiniLM."""
    from finder.language.textsim import get_text_similarity

    sim = get_text_similarity("auto")
    if sim.name != "minilm":  # the lexical measure adds nothing to the alias table
        return None
    texts, cats = _similarity_labels()
    row = sim.matrix([SIMILARITY_TEMPLATE.format(word)], list(texts))[0]
    best: dict[str, float] = {}
    for score, cat in zip(row.tolist(), cats):
        best[cat] = max(best.get(cat, 0.0), score)
    return sorted(((s, c) for c, s in best.items()), reverse=True)


def _by_similarity(word: str, head: Resolution | None = None) -> Resolution | None:
    """MiniLM's category for the word, when MiniLM is what "auto" gives: above the threshold and
    ahead of the runner-up by the margin; for a compound whose head noun is known, only a
    category of the head's family (``_family``)."""
    scores = similarity_scores(word)
    if not scores or len(scores) < 2:
        return None
    (best, cat), (second, _) = scores[0], scores[1]
    if best < SIMILARITY_THRESHOLD or best - second < SIMILARITY_MARGIN:
        return None
    if head is not None and cat not in _family(head.category):
        return None
    if _echoes_modifier(word, cat):
        return None
    return Resolution(word, cat, "text similarity", 0, head.head if head else "", head.modifiers if head else ())


def _echoes_modifier(word: str, cat: str) -> bool:
    """Whether a compound's similarity reading is the category its modifier names, while its head
    is another thing ("phone charger" is no phone: an English compound names its last noun), not
    a part of it ("lamp shade": a part of a lamp, which the lamp answers)."""
    words = word.split()
    wn = get_wordnet()
    if len(words) < 2 or wn is None or V.canonical(" ".join(words[:-1])) != cat or not wn.is_noun(words[-1]):
        return False
    whole = set(words[:-1])
    holonyms = {h for o in wn.senses(words[-1]).offsets for h in wn.synset(o).part_holonyms}
    return not any(whole & set(wn.synset(h).lemmas) for h in holonyms)


def _resolve_wordnet(wn: WordNet, words: list[str]) -> tuple[Resolution | None, bool]:
    """WordNet's reading of a phrase: the longest ending the alias table, the lexicon's
    alternatives or WordNet knows as one lemma ("big hand basin" -> handbasin), read with the
    words before it as context. Returns (reading, whether WordNet knows the whole phrase)."""
    phrase = " ".join(words)
    for i in range(len(words)):
        tail, mods = " ".join(words[i:]), words[:i]
        context = _context(mods)
        known = V.canonical(tail) if i else None
        alt = _alternatives().get(V.singular_phrase(tail))
        if known or (alt and not wn.is_noun(tail)):
            src = "alias" if known else "lexicon alternative"
            res = _refine(Resolution(phrase, known or alt or "", src, 0, tail if i else "", tuple(mods)), mods)
            if wn is not None and res.category == (known or alt) and mods:
                res = _refine_by_definition(wn, res, mods)
            return res, False
        if not wn.is_noun(tail):
            continue
        if i and (_is_general(wn, tail) or _person_or_place(wn, tail)):
            return None, False  # "kitchen appliance", "entertainment unit": no WordNet reading
        read = _by_wordnet(wn, tail, context)
        if read is None:
            return _known_compound_head(wn, words) if i == 0 else None, i == 0
        if i:
            read = replace(read, word=phrase, head=tail, modifiers=tuple(mods))
        return _refine(read, mods), i == 0
    return None, False


def modifiers_choose_sense(words: list[str]) -> bool:
    """Whether a compound's modifiers fit one of its head noun's household senses ("display" the
    screen that is a video display): the head read alone would then be a guess against them."""
    wn = get_wordnet()
    if wn is None or len(words) < 2 or not wn.is_noun(words[-1]):
        return False
    return any(fit for _, _, fit in _fitted_senses(wn, words[-1], _context(words[:-1])))


MIN_PART = 3  # letters of each part of a closed compound ("bar" + "stool")


def _by_parts(wn: WordNet, word: str) -> Resolution | None:
    """A closed compound WordNet does not know, read as its two parts spaced ("barstool" ->
    "bar stool" -> stool, "coffeemaker" -> coffee maker, "hatbox" -> box): both parts nouns
    WordNet or the lexicon knows, the longest head first; the reading of the spaced compound
    (``resolve_noun``), never a tentative one. A word over ``finder.limits.MAX_WORD_CHARS`` is
    not split (each split point costs a look-up in the word's length: quadratic in it)."""
    if len(word) > MAX_WORD_CHARS:
        return None
    splits = [
        (word[:k], word[k:])
        for k in range(MIN_PART, len(word) - MIN_PART + 1)
        if (wn.is_noun(word[:k]) or V.canonical(word[:k])) and (wn.is_noun(word[k:]) or V.canonical(word[k:]))
    ]
    for mod, head in sorted(splits, key=lambda s: -len(s[1])):
        res = resolve_noun(f"{mod} {head}")
        if res is not None and not res.tentative:
            return replace(res, word=word, head=res.head or head, modifiers=res.modifiers or (mod,))
    return None


def _by_modifier(words: list[str]) -> Resolution | None:
    """A compound whose head says little (``VAGUE_HEADS``: "unit", "centre", "set") read by its
    modifiers: the one category among whose phrases they head another noun ("entertainment
    unit", "media unit" -> tv stand: "entertainment center", "media console"). Modifiers that
    are a room, a structure or a category themselves ("kitchen", "wall", "desk unit") place
    the thing rather than say what it is: no reading."""
    mods = words[:-1]
    mod = " ".join(mods)
    if V.room_type(mod) or V.canonical(mod) or any(m in STRUCTURES for m in mods):
        return None
    cats = {
        c.name
        for c in V.CATEGORIES.values()
        for p in (*c.phrases, *c.alternatives, *c.aliases)
        if V.normalize(p).split()[:-1] == mods
    }
    if len(cats) != 1:
        return None
    return Resolution(" ".join(words), next(iter(cats)), "lexicon phrase with its modifier", 0, words[-1], tuple(mods))


def _known_compound_head(wn: WordNet, words: list[str]) -> Resolution | None:
    """A compound WordNet knows but reads as no category: its head noun's alias, when the
    compound is a household object ("litter bin" -> bin -> trash can, but the flower bed,
    a plot of ground, is no bed)."""
    if len(words) < 2:
        return None
    cat = V.canonical(words[-1])
    first = wn.senses(" ".join(words)).offsets[:1]
    if cat is None or not first or not _household(wn, first[0]):
        return None
    return Resolution(" ".join(words), cat, "alias", 0, words[-1], tuple(words[:-1]))


@lru_cache(maxsize=4096)
def resolve_noun(word: str) -> Resolution | None:
    """The known category an unknown noun (or compound) means, or None (see ``Resolution``).

    In turn: the alias table of ``finder.language.vocab`` (a known word is never read as anything else);
    a closed compound WordNet lacks, by its parts (``_by_parts``: "barstool"); nothing for a
    word too general for one category ("furniture", "appliance") or a person or place word;
    WordNet (``_resolve_wordnet``: the compound as one lemma, spaced, joined or hyphenated,
    else its head noun in the sense its modifiers fit; synonyms, the nearest hypernym, a
    gloss's genus, a single hyponym, the lexicon's alternative phrases; a known head's
    neighbour whose definition names the modifier, ``_refine_by_definition``); a vague head
    by its modifier (``_by_modifier``: "entertainment unit"); MiniLM, and for a compound
    whose head WordNet reads, only to a category of that head's family (tentative for one word
    WordNet lacks: "whiteboard" is looked for as itself before the cutting board); last, a tentative
    coordinate term (``_by_coordinate``: "sideboard" may be a cabinet), which the loop tries
    only after the word itself. Cached: the similarity in use is fixed for a process (tests
    clear the cache when they change it). A word over ``finder.limits.MAX_WORD_CHARS`` characters
    is no English word: it is not read (None), so reading a phrase stays linear in its length.
    """
    word = V.normalize(word)
    if not word or any(len(w) > MAX_WORD_CHARS for w in word.split()):
        return None
    known = V.canonical(word)
    if known:
        return Resolution(word, known, "alias")
    words = word.split()
    if words[-1] in C.FUNCTION_WORDS | C.OTHER_WORDS:  # "the others", "that one": a pronoun names nothing
        return None
    wn = get_wordnet()
    if wn is not None and len(words) == 1 and not wn.is_noun(word):
        joined = _by_parts(wn, word)  # "barstool", "coffeemaker": a closed compound WordNet lacks
        if joined is not None:
            return joined
    if _is_general(wn, word) or _person_or_place(wn, word):
        return _by_shared_sense(wn, word)  # "flora": a group first, but also the plant's own sense
    found, whole_known = _resolve_wordnet(wn, words) if wn is not None else (None, False)
    if found is not None and not (found.head and len(words) > 1):
        return found  # the word itself, or the compound as one lemma
    if whole_known and found is None:  # WordNet knows the compound, and it is none of our categories
        return _by_shared_sense(wn, word) or _tentative(wn, words, whole=True)
    if found is None and len(words) > 1 and _is_general(wn, words[-1]) and words[-1] not in VAGUE_HEADS:
        return None  # "kitchen appliance", "storage thing"
    if found is None and len(words) > 1 and words[-1] in VAGUE_HEADS:
        return _by_modifier(words) or _by_similarity_or_none(word)  # "entertainment unit": the modifier says it
    if found is not None and V.canonical(found.head) not in (None, found.category):
        return found  # the modifiers already chose a neighbour of the head's category ("clothes cupboard")
    if found is None and wn is not None and _precisely_placed(wn, word if wn.is_noun(word) else words[-1]):
        return _tentative(wn, words)  # WordNet knows what it (or its head: "light switch") is, and it is none of ours
    similar = _by_similarity_or_none(word, found)
    if similar is not None and found is None and len(words) == 1 and wn is not None and not _misspelt(word, similar):
        return replace(similar, tentative=True)  # a word WordNet lacks ("whiteboard"): itself first
    if similar is not None and (found is None or similar.category != found.category):
        return similar
    return found if found is not None else _tentative(wn, words)


def _misspelt(word: str, res: Resolution) -> bool:
    """Whether ``word`` is the resolved category's own word misspelt ("towelss", "bookks": within
    a third of its letters of the category's name, an alias or an alternative, or their plural),
    not a word of its own that WordNet lacks ("whiteboard", "stovetop")."""
    from finder.language.spelling import osa_distance

    names = {res.category, *(a for a, c in V.ALIASES.items() if c == res.category)}
    limit = max(1, len(word) // 3)
    return any(osa_distance(word, n) <= limit or osa_distance(word, n + "s") <= limit for n in names)


SHARED_SENSES = 2  # senses of a word (WordNet order) that may be a category's own sense


def _by_shared_sense(wn: WordNet | None, word: str) -> Resolution | None:
    """A word that shares one of its first ``SHARED_SENSES`` senses with one category (a lemma of
    the category's own synset, ``_category_senses``), whatever lexicographer file holds it: "plant
    life" and "flora" are lemmas of "plant, flora, plant life" (noun.Tops, no household file), and
    "flora" is a group ("vegetation") first. Read where no other reading is found; None when the
    sense is several categories' or none's."""
    if wn is None:
        return None
    own = _category_senses(wn)
    for offset in wn.senses(word).offsets[:SHARED_SENSES]:
        cats = own.get(offset, frozenset())
        if len(cats) == 1:
            return Resolution(word, next(iter(cats)), "wordnet synonym")
    return None


def _by_similarity_or_none(word: str, head: Resolution | None = None) -> Resolution | None:
    """MiniLM's reading (``_by_similarity``), None when the model cannot load."""
    try:
        return _by_similarity(word, head)
    except Exception:  # a model that cannot load is no synonym
        return None


def _tentative(wn: WordNet | None, words: list[str], whole: bool = False) -> Resolution | None:
    """The coordinate-term reading (``_by_coordinate``) of a phrase WordNet knows as one lemma;
    never of a compound's head alone (a "television stand" is no coordinate term of a stand)."""
    if wn is None or not words:
        return None
    phrase = " ".join(words)
    return _by_coordinate(wn, phrase) if whole or wn.is_noun(phrase) else None
