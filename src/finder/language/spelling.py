"""Spelling correction of query words against the words Finder knows.

The resource, in two tiers:

- tier 0, the reader's own words: the vocabulary's categories and aliases and room words
  (``finder.language.vocab``), the lexicon's colours, sizes, materials, states, determiners,
  floor words and structures (``finder.language.lexicon``), the relation phrases
  (``finder.language.relations``), the closed-class words of ``finder.language.chat``, and the
  words the caller adds (the planner passes its grammar's words);
- tier 1, WordNet 3.0's lemmas of every part of speech (``index.sense``, with irregular forms
  from the ``*.exc`` files) weighted by how common each is: the sum of its senses' tagged
  corpus counts. Absent when the WordNet data are (the ``lexicon`` extra): the vocabulary alone
  is then the resource, and as any English word it lacks may be meant ("taper", "tome"), only a
  swap of two neighbouring letters ("lapm") or one edit in a word of eight letters or more is
  corrected.

A word is *known* when it, or a regular inflection's base ("lamps", "placed", "sitting",
"taller"), is in either tier; a known word, a word with a digit and a capitalised word inside a
sentence (a name) are never changed. An unknown word is corrected to the known word at the
smallest optimal-string-alignment distance (a transposition costs 1: "lapm" -> "lamp") within
``max_distance`` (a quarter of its length, at least 1); among equally near words tier 0 comes
first (words that alone name a category or room before the reader's other words), then
WordNet's lemmas seen in its tagged corpus, then the rest, and in a tier the more common word; a
tie that commonness does not break is left uncorrected (unless the tied words share a singular:
"mugg" is mug or mugs), and a word of three letters or fewer is corrected only at distance 1: to
the one closed-class word that swaps two of its neighbouring letters ("teh" -> the, "adn" ->
and; "sho" is not "soh"), else to a single candidate of the best-ranked tier present. A plural of an unknown stem is corrected through the stem ("lapms" -> "lamps").

Distances come from rapidfuzz (``rapidfuzz.distance.OSA``); when rapidfuzz is not installed a
pure-Python optimal-string-alignment distance gives the same results, more slowly.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from functools import cache

from finder.language import chat as C
from finder.language import floors as F
from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import vocab as V
from finder.language.wordnet import data_dir
from finder.limits import MAX_CORRECTED_LETTERS

try:  # the maintained implementation; the fallback below keeps the reader working without it
    from rapidfuzz import process as _rf_process
    from rapidfuzz.distance import OSA as _rf_osa

    _rapidfuzz = True
except ImportError:  # pragma: no cover - exercised by monkeypatching ``_rapidfuzz`` in the tests
    _rapidfuzz = False

_WORD = re.compile(r"[a-z]+")


def _words(phrases: Iterable[str]) -> set[str]:
    return {w for p in phrases for w in _WORD.findall(p.lower())}


@cache
def object_words() -> frozenset[str]:
    """The words that alone name a category or a room ("lamp", "couch", "kitchen"), and their plurals."""
    names = [*V.ALIASES, *V.CATEGORIES, *V.room_aliases(), *V.ROOM_TYPES]
    single = {n for n in names if n.isalpha()}
    return frozenset(single | {V.plural(w) for w in single})


@cache
def description_words() -> frozenset[str]:
    """The words that describe an object: the vocabulary's names, rooms, the lexicon's attribute,
    floor and structure words, the relation phrases' words (plurals of the names included)."""
    names: list[str] = [*V.ALIASES, *V.CATEGORIES, *V.room_aliases(), *V.ROOM_TYPES]
    for c in V.CATEGORIES.values():
        names += [*c.phrases, *c.alternatives, *c.aliases]
    lexicon = [*L.COLORS, *L.COLOR_MODIFIERS, *L.SIZES, *L.MATERIALS, *L.STATES, *L.STRUCTURES]
    floors = [*F.FLOOR_ORDINALS, *F.FLOOR_NOUNS, *F.FLOOR_WORDS, *F.TENS]
    words = _words([*names, *lexicon, *floors, *R.WORDS, *R.MARKS])
    return frozenset(words | {V.plural(w) for w in _words(names)} | object_words())


@cache
def vocabulary_words() -> frozenset[str]:
    """Tier 0 without the caller's words: the description words, determiners, closed classes."""
    words = description_words() | _words([*L.DETERMINERS, *C.FUNCTION_WORDS, *C.TEXT_SPEAK.values()])
    return frozenset(w for w in words if len(w) > 1 or w in {"a", "i"})


@cache
def _wordnet_table() -> tuple[dict[str, int], dict[str, str]] | None:
    """WordNet lemma -> summed tagged count of its senses, and -> its parts of speech (index.sense's
    digits: 1 noun, 2 verb, 3 adjective, 4 adverb, 5 adjective satellite; those the tagged corpus
    saw, when it saw any); irregular forms of the ``*.exc`` files count as their base. None when
    the WordNet data are missing."""
    folder = data_dir()
    if folder is None or not (folder / "index.sense").is_file():
        return None
    counts: dict[str, int] = {}
    by_pos: dict[str, dict[str, int]] = {}
    with (folder / "index.sense").open(encoding="utf-8") as f:
        for line in f:
            key, _, rest = line.partition("%")
            if not key.isalpha():  # compounds ("coffee_table") are read word by word by the parser
                continue
            fields = rest.split()
            n = int(fields[-1]) if len(fields) >= 3 else 0
            counts[key] = counts.get(key, 0) + n
            here = by_pos.setdefault(key, {})
            here[rest[:1]] = here.get(rest[:1], 0) + n
    # a word's parts of speech: those seen in the tagged corpus ("nice": an adjective, though a
    # city too), or every one it has when none was seen
    pos = {w: "".join(p for p, n in ps.items() if n > 0) or "".join(ps) for w, ps in by_pos.items()}
    for name in ("noun.exc", "verb.exc", "adj.exc", "adv.exc"):
        path = folder / name
        if path.is_file():
            for line in path.read_text(encoding="utf-8").splitlines():
                parts = line.split()
                if len(parts) >= 2 and parts[0].isalpha():
                    counts.setdefault(parts[0], counts.get(parts[1], 0))
    return counts, pos


def wordnet_counts() -> dict[str, int] | None:
    """Tier 1: WordNet lemma -> summed tagged count of its senses (irregular forms included);
    None when the WordNet data are missing."""
    table = _wordnet_table()
    return table[0] if table is not None else None


# regular inflections: ending, base endings to try ("sitting" -> "sit", "placed" -> "place"), and
# the parts of speech (index.sense digits) a WordNet base must have: "amples" is no form of "ample"
_INFLECTIONS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("ies", ("y",), "12"),
    ("s", ("",), "12"),
    ("ied", ("y",), "2"),
    ("ed", ("", "e"), "2"),
    ("ing", ("", "e"), "2"),
    ("ier", ("y",), "345"),
    ("iest", ("y",), "345"),
    ("er", ("", "e"), "2345"),  # also agent nouns: "clicker", "heater", "opener"
    ("ers", ("", "e"), "2"),
    ("est", ("", "e"), "345"),
    ("ly", ("",), "35"),
)


def _bases(word: str) -> list[tuple[str, str]]:
    """The word (any part of speech: "") and the bases its regular inflections may come from, with
    the parts of speech each must have (doubled consonants undone: "sitting" -> "sit")."""
    out = [(word, "")]
    if re.search(r"(s|x|z|ch|sh|o)es$", word):  # "es" follows a sibilant or an o only: "boxes", not "towes"
        out.append((word[:-2], "12"))
    for ending, repls, pos in _INFLECTIONS:
        if word.endswith(ending) and len(word) > len(ending) + 1:
            stem = word[: -len(ending)]
            out += [(stem + r, pos) for r in repls]
            if len(stem) > 2 and stem[-1] == stem[-2]:
                out.append((stem[:-1], pos))
    return out


_GRADES = ("iest", "ier", "est", "er")


def graded(word: str) -> bool:
    """Whether ``word`` is the comparative or superlative of a WordNet adjective ("taller",
    "softer", "biggest", "happier"): a comparison, never chat. An object word is never one
    ("dresser", "counter"); False without the WordNet data."""
    table = _wordnet_table()
    if table is None or not word.endswith(_GRADES) or word in object_words():
        return False
    pos = table[1]
    return any(
        any(p in "35" for p in pos.get(b, "")) and need and "3" in need
        for b, need in _bases(word)[1:]
        if word.endswith(("er", "est"))
    )


def is_known(word: str, extra: frozenset[str] = frozenset()) -> bool:
    """Whether ``word`` (lower case) or the base of a regular inflection of it is a known word."""
    tier0, bases = vocabulary_words(), [*_bases(word), (V.singular(word), "")]  # "bookshelves"
    if any(b in tier0 or b in extra for b, _ in bases):
        return True  # WordNet is read only for a word the reader's own words do not hold
    table = _wordnet_table()
    if table is None:
        return False
    counts, pos = table
    return any(b in counts and (not need or any(p in need for p in pos.get(b, need))) for b, need in bases)


def parts_of_speech(word: str) -> str | None:
    """WordNet's parts of speech of ``word`` or of the base of a regular inflection of it (index.sense
    digits, "" when WordNet does not know it); None when the WordNet data are missing."""
    table = _wordnet_table()
    if table is None:
        return None
    pos = table[1]
    found = {p for b, need in _bases(word) for p in pos.get(b, "") if not need or p in need}
    return "".join(sorted(found))


def max_distance(word: str) -> int:
    """The largest edit distance a correction of ``word`` may have: a quarter of its length, at least 1."""
    return max(1, len(word) // 4)


def osa_distance(a: str, b: str) -> int:
    """Optimal string alignment distance (Levenshtein with adjacent transpositions), pure Python."""
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        cur = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        prev2, prev = prev, cur
    return prev[len(b)]


@cache
def _choices(extra: frozenset[str]) -> tuple[tuple[str, ...], dict[str, int]]:
    """Candidate words and their rank: 0 words that name a category or room alone, 1 the reader's
    other words (tier 0 of the module docstring), 2 WordNet lemmas seen in its tagged corpus, 3
    the other WordNet lemmas."""
    tier = {w: 2 if n > 0 else 3 for w, n in (wordnet_counts() or {}).items()}
    tier.update(dict.fromkeys(vocabulary_words() | extra, 1))
    tier.update(dict.fromkeys(object_words(), 0))
    return tuple(tier), tier


def _commonness(word: str) -> int:
    """WordNet's tagged count of ``word``, or of its singular (plurals are not lemmas)."""
    counts = wordnet_counts() or {}
    return counts.get(word) or counts.get(V.singular(word), 0)


def _near(word: str, limit: int, extra: frozenset[str]) -> list[tuple[str, int]]:
    """Candidate words within ``limit`` edits of ``word``, with their distances."""
    words, _ = _choices(extra)
    if _rapidfuzz:
        found = _rf_process.extract(word, words, scorer=_rf_osa.distance, score_cutoff=limit, limit=None)
        return [(w, int(d)) for w, d, _ in found]
    out = []
    for w in words:
        if abs(len(w) - len(word)) <= limit and (d := osa_distance(word, w)) <= limit:
            out.append((w, d))
    return out


# spellings of one sound (English orthography), applied in order: "fone" is how "phone" sounds
_SOUNDS = ((r"ph", "f"), (r"ck", "k"), (r"q", "k"), (r"c(?=[eiy])", "s"), (r"c", "k"), (r"x", "ks"), (r"z", "s"))


def sound_key(word: str) -> str:
    """``word`` with its consonants spelled by their sound (``_SOUNDS``) and doubled consonants
    single: "fone" and "phone" are "fone", "cofee" and "coffee" "kofee" (vowels stay as written:
    "boot" is no "botte")."""
    for pattern, sound in _SOUNDS:
        word = re.sub(pattern, sound, word)
    return re.sub(r"([^aeiou])\1+", r"\1", word)


@cache
def _object_words_by(key: Callable[[str], str]) -> dict[str, frozenset[str]]:
    """The words that alone name a category or a room (``object_words``), by ``key`` of each."""
    out: dict[str, set[str]] = {}
    for w in object_words():
        out.setdefault(key(w), set()).add(w)
    return {k: frozenset(v) for k, v in out.items()}


def sound_alike(word: str) -> str | None:
    """The one object word spelled differently with the same sound ("fone" -> phone), or None
    (none, or several that are not one word's forms)."""
    found = {w for w in _object_words_by(sound_key).get(sound_key(word), ()) if w != word}
    return next(iter(found)) if len({V.singular(w) for w in found}) == 1 and len(found) == 1 else None


def skeleton(word: str) -> str:
    """``word``'s consonants, doubled ones single: "phone" and "phn" are "phn", "pillow" "plw"."""
    return re.sub(r"(.)\1+", r"\1", re.sub(r"[aeiouy]", "", word))


MIN_SKELETON_LETTERS = 3  # "bd" or "mg" are too short to say which word was meant


def skeleton_alike(word: str) -> str | None:
    """The one object word a word written without its vowels stands for ("phn" -> phone, "rmt" ->
    remote, "tbl" -> table: text-speak drops vowels), or None (a word with a vowel, too short, or
    standing for none or several words)."""
    if len(word) < MIN_SKELETON_LETTERS or re.search(r"[aeiouy]", word):
        return None
    found = _object_words_by(skeleton).get(skeleton(word), frozenset())
    forms = {V.singular(w) for w in found}
    return min(found, key=len) if len(forms) == 1 else None


def _best(word: str, extra: frozenset[str], noun_slot: bool = False) -> str | None:
    """The single best candidate for an unknown ``word`` (module docstring), or None; in a noun
    slot (after a determiner or an adjective) never a closed-class word ("the pink toem" is no
    "the pink them"). An object word of the same sound (``sound_alike``: "fone") comes first."""
    vowelless = skeleton_alike(word)  # "phn": the object word without its vowels
    if vowelless is not None:
        return vowelless
    short = len(word) <= 3
    alike = sound_alike(word) if len(word) >= 4 else None
    near = [(w, d) for w, d in _near(word, 1 if short else max_distance(word), extra) if w != word]
    if noun_slot:  # a noun is meant, and a find-query names things: no person ("the hoodie" is no foodie)
        near = [(w, d) for w, d in near if w not in C.FUNCTION_WORDS and not _names_person(w)]
    if wordnet_counts() is None:  # no dictionary: an unknown word may be English ("taper", "tome")
        near = [(w, d) for w, d in near if not short and d == 1 and (len(word) >= 8 or sorted(w) == sorted(word))]
    _, tier = _choices(extra)
    if alike is not None and not any(tier[w] == 0 for w, _ in near):  # no object word as near by its letters
        return alike
    if not near:
        return None
    swapped = [w for w, _ in near if sorted(w) == sorted(word) and w in C.FUNCTION_WORDS]
    if short and len(swapped) == 1:  # "teh" -> the: two neighbours of a closed-class word swapped
        return swapped[0]
    if short:  # one candidate at distance 1 among the best-ranked tier present
        first = min(tier[w] for w, _ in near)
        best = [w for w, _ in near if tier[w] == first]
        return best[0] if len(best) == 1 else None
    nearest = min(d for _, d in near)
    rank = {w: _rank(w, tier[w], d == nearest) for w, d in near}
    ranked = sorted(near, key=lambda wd: (wd[1], rank[wd[0]], -_commonness(wd[0]), len(wd[0]), wd[0]))
    top = ranked[0]
    for second in ranked[1:]:
        if rank[top[0]] == 0 and (second[1], rank[second[0]]) == (top[1], 0):
            if V.singular(second[0]) != V.singular(top[0]):  # "phoe": phone or shoe
                return None  # two object words as near: the parser keeps both readings (``nearest_objects``)
        if (second[1], rank[second[0]], _commonness(second[0])) != (top[1], rank[top[0]], _commonness(top[0])):
            break
        if V.singular(second[0]) != V.singular(top[0]):  # "mugg": mug or mugs is one reading
            return None  # equally near, equally common, different words: no way to choose
    if noun_slot and rank[top[0]] >= RARE_TIER:  # "the dyson" is no "hyson" (a tea no corpus uses)
        return None  # a name said, more likely than a word nobody writes: looked for as said
    return top[0]


RARE_TIER = 3  # WordNet lemmas unseen in its tagged corpus that name no object or made thing


def _rank(word: str, tier: int, nearest: bool) -> float:
    """A candidate's rank (``_choices``); among the nearest, a WordNet lemma that names an object
    (``_object_reading``: "crate", a kind of box) ranks before WordNet's other words ("create"),
    and one whose first sense is a made thing (``_names_artifact``: "credenza", not "credenda")
    next: a find-query names things."""
    if tier < 2 or not nearest:
        return tier
    if _object_reading(word) is not None:
        return 1.5
    return 1.75 if _names_artifact(word) else tier


ARTIFACT_LEXFILE = 6  # noun.artifact: things people make


PERSON_LEXFILE = 18  # noun.person


def _names_person(word: str) -> bool:
    """Whether WordNet reads ``word`` as a person only (every noun sense of it), and no category names it."""
    from finder.language.wordnet import get_wordnet

    wn = get_wordnet()
    offsets = wn.senses(word).offsets if wn is not None else ()
    return (
        bool(offsets)
        and wn is not None
        and not V.canonical(word)
        and all(wn.synset(o).lexfile == PERSON_LEXFILE for o in offsets)
    )


def _names_artifact(word: str) -> bool:
    """Whether WordNet's first noun sense of ``word`` is an artifact."""
    from finder.language.wordnet import get_wordnet

    wn = get_wordnet()
    offsets = wn.senses(word).offsets if wn is not None else ()
    return bool(offsets) and wn is not None and wn.synset(offsets[0]).lexfile == ARTIFACT_LEXFILE


@cache
def _correct(word: str, extra: frozenset[str], noun_slot: bool = False) -> str | None:
    best = _best(word, extra, noun_slot)
    if best is None and word.endswith("s") and len(word) > 4:  # "lapms" -> "lamp" + "s"
        stem = _best(word[:-1], extra, noun_slot)
        best = V.plural(stem) if stem is not None else None
    return best


def correct(word: str, extra: frozenset[str] = frozenset(), noun_slot: bool = False) -> str | None:
    """The correction of ``word`` (lower case), or None: it is known, holds a digit, is not a plain
    word, or no single known word is near enough (module docstring). ``noun_slot``: the word
    follows a determiner or an adjective, so a noun is meant (no closed-class word is a correction).
    A name of several words written as one is that name ("trashcan" -> trash can, ``split_name``)."""
    if not word.isalpha() or not word.isascii() or len(word) > MAX_CORRECTED_LETTERS or is_known(word, extra):
        return None
    return split_name(word) or _correct(word, extra, noun_slot)


@cache
def _spaced_names() -> dict[str, str]:
    """The vocabulary's names of several words, and the first two words of the relation phrases
    ("in front", "next to": "infront of the desk"), keyed by their letters run together."""
    names = [*V.ALIASES, *V.CATEGORIES]
    out = {n.replace(" ", ""): n for n in sorted(names) if " " in n and n.replace(" ", "").isalpha()}
    pairs = {" ".join(k.split()[:2]) for k in R.WORDS if len(k.split()) > 1 and "the" not in k.split()[:2]}
    out.update({p.replace(" ", ""): p for p in sorted(pairs) if not is_known(p.replace(" ", ""))})
    return out


@cache
def _relation_words() -> frozenset[str]:
    """The words of the relation phrases ("behind", "under", "next", "front")."""
    return frozenset(w for k in R.WORDS for w in k.split() if w.isalpha() and len(w) > 2)


def relation_word(word: str) -> str | None:
    """The one relation word nearest ``word`` (one edit; two for words of 6 letters or more:
    "behing" -> behind), where a relation is expected (before a determiner, after a noun: the
    caller knows); None when none or several are as near."""
    limit = 2 if len(word) >= 6 else 1
    near = [(_distance(word, w), w) for w in _relation_words() if abs(len(w) - len(word)) <= limit]
    near = sorted((d, w) for d, w in near if d <= limit)
    if not near or (len(near) > 1 and near[1][0] == near[0][0]):
        return None
    return near[0][1]


def split_name(word: str) -> str | None:
    """The vocabulary name of several words that ``word`` writes as one ("trashcan" -> trash can,
    "coffeetable" -> coffee table, a plural too: "tvstands"); None for any other word."""
    names = _spaced_names()
    if V.canonical(word) is not None:  # "bookshelf": a name as said
        return None
    if word in names:
        return names[word]
    stem = word[:-1] if word.endswith("s") else ""
    return V.plural(names[stem]) if stem in names else None


# ---------------------------------------------------------------- real-word typos
# A typo that is itself a word ("bali" for ball, "dinning room" for dining room) is no unknown
# word, so ``correct`` leaves it. Two readers take it up where the context says a name was meant:
# ``nearest_objects`` for a noun-phrase head that names no object (the parser asks), and
# ``complete_name`` for a word beside a name's other words (the pre-pass asks).
OBJECT_TYPO_DISTANCE = 1  # one insertion, deletion, substitution or swap of two neighbours
MIN_TYPO_LETTERS = 3  # shorter words ("it", "tv") are never read as another word
MAX_OBJECT_READINGS = 3  # equally near object words kept as readings, most common first


# WordNet readings that make a lemma a word for the category itself: one of its names, or a kind of it
_NAMING_SOURCES = ("alias", "wordnet synonym", "wordnet hypernym", "wordnet hyponym")
NAMING_DEPTH = 1


def _object_reading(word: str) -> str | None:
    """The category a word names: the vocabulary's, else WordNet's as one of the category's
    names or direct kinds (``_NAMING_SOURCES``, at most ``NAMING_DEPTH`` levels below it: "kali"
    is a plant four levels down; no tentative reading, no reading through the head noun alone, and
    no text similarity: MiniLM's nearest category of a misspelling is a guess)."""
    cat = V.canonical(word)
    if cat is not None:
        return cat
    res = L.resolve_noun(word) if wordnet_counts() is not None else None
    if res is None or res.tentative or res.head or res.source not in _NAMING_SOURCES or res.depth > NAMING_DEPTH:
        return None
    return res.category


@cache
def nearest_objects(word: str) -> tuple[tuple[str, str], ...]:
    """(word, category) for the words within ``OBJECT_TYPO_DISTANCE`` edits of ``word`` that name
    an object: the vocabulary's object words (``object_words``, rooms left out), or where none
    is that near, WordNet's lemmas that name a category (``_object_reading``: "tme" -> tome ->
    book; "bali" is ball, not also the plant "kali"), by commonness (WordNet's tagged counts);
    one word per category, at most ``MAX_OBJECT_READINGS``. Empty for
    a word of fewer than ``MIN_TYPO_LETTERS`` letters or one that is not a plain word."""
    if len(word) < MIN_TYPO_LETTERS or not word.isalpha() or not word.isascii() or len(word) > MAX_CORRECTED_LETTERS:
        return ()
    _, tier = _choices(frozenset())
    near = [w for w, _ in _near(word, OBJECT_TYPO_DISTANCE, frozenset()) if w != word and len(w) >= MIN_TYPO_LETTERS]
    ranked = sorted(near, key=lambda w: (tier[w] != 0, -_commonness(w), w))
    out: dict[str, str] = {}
    for w in ranked:
        if V.room_type(w) or w in L.STRUCTURES:
            continue
        cat = V.canonical(w) if tier[w] == 0 else (_object_reading(w) if tier[w] >= 2 else None)
        if out and tier[w] != 0:
            break  # the vocabulary's words are that near: WordNet's rarer names are not tried
        if cat is not None and cat not in out.values():
            out[w] = cat
    return tuple(out.items())[:MAX_OBJECT_READINGS]


COMMON_NOUN_COUNT = 10  # a noun WordNet's tagged corpus saw this often is meant as itself ("time", "shirt")


@cache
def _noun_counts() -> dict[str, int]:
    """WordNet lemma -> the summed tagged count of its noun senses (empty without the data)."""
    folder = data_dir()
    counts: dict[str, int] = {}
    if folder is None or not (folder / "index.sense").is_file():
        return counts
    with (folder / "index.sense").open(encoding="utf-8") as f:
        for line in f:
            key, _, rest = line.partition("%")
            fields = rest.split()
            if rest[:1] == "1" and key.isalpha() and len(fields) >= 3:
                counts[key] = counts.get(key, 0) + int(fields[-1])
    return counts


def common_noun(word: str) -> bool:
    """Whether ``word`` (or its singular) is a noun WordNet's tagged corpus saw at least
    ``COMMON_NOUN_COUNT`` times: a word people say as a noun, not a likely typo of another."""
    counts = _noun_counts()
    return max(counts.get(word, 0), counts.get(V.singular(word), 0)) >= COMMON_NOUN_COUNT


@cache
def _names_by_context() -> dict[tuple[tuple[str, ...], int], tuple[str, ...]]:
    """For each name of two or three words (categories, aliases, phrases, rooms): (the name with
    one word left out, its place) -> the words that fill it ("dining room": (("room",), 0) -> dining)."""
    names = {*V.ALIASES, *V.CATEGORIES, *V.room_aliases(), *V.ROOM_TYPES}
    for c in V.CATEGORIES.values():
        names |= {*c.phrases, *c.alternatives, *c.aliases}
    table: dict[tuple[tuple[str, ...], int], set[str]] = {}
    for name in names:
        words = V.normalize(name).split()
        if 2 <= len(words) <= 3:
            for k, w in enumerate(words):
                table.setdefault((tuple(words[:k] + words[k + 1 :]), k), set()).add(w)
    return {key: tuple(sorted(ws)) for key, ws in table.items()}


def _is_name(phrase: str) -> bool:
    """Whether a phrase is a name the reader knows: a category or a room, or a compound WordNet
    knows as one noun that reads as a category ("book rack")."""
    if V.canonical(phrase) or V.room_type(phrase) or phrase in V.room_aliases():
        return True
    return len(phrase.split()) > 1 and _object_reading(phrase) is not None


def _windows(words: list[str], i: int) -> list[tuple[tuple[str, ...], int, int]]:
    """(the other words, the place of word ``i``, the window's start) of the two- and three-word
    windows holding word ``i``."""
    out = []
    for n in (2, 3):
        for start in range(max(0, i - n + 1), min(i, len(words) - n) + 1):
            window = words[start : start + n]
            out.append((tuple(window[: i - start] + window[i - start + 1 :]), i - start, start))
    return out


def complete_name(
    words: list[str], i: int, extra: frozenset[str] = frozenset(), names_only: bool = False
) -> str | None:
    """The word that, in place of ``words[i]``, makes it and its neighbours a name the reader
    knows ("teash can" -> trash can, "dinning room" -> dining room, "book rak" -> book rack),
    where they are none as said: within ``max_distance`` edits (one for a word of three letters
    or fewer), the nearest, then the more common; None when no near word completes a name, or
    when ``words[i]`` is a word of the reader's own (tier 0: a colour, a category, a relation
    word...) or shorter than ``MIN_TYPO_LETTERS``. ``names_only``: the vocabulary's names only,
    not WordNet's compounds (for a word that is itself a word: "dinning")."""
    word = words[i]
    if not MIN_TYPO_LETTERS <= len(word) <= MAX_CORRECTED_LETTERS or not word.isalpha() or word in vocabulary_words():
        return None
    if word in extra:
        return None
    limit = 1 if len(word) <= 3 else max_distance(word)
    table, found = _names_by_context(), []
    for others, place, start in _windows(words, i):
        said = " ".join(words[start : start + len(others) + 1])
        fills = [w for w in table.get((others, place), ()) if w != word]
        if not fills or _is_name(said):
            continue
        for w in fills:
            if abs(len(w) - len(word)) <= limit and (d := _distance(word, w)) <= limit:
                found.append((d, -_commonness(w), w))
    for others, place, start in [] if names_only else _windows(words, i)[:2]:  # WordNet's compounds, two words
        said = " ".join(words[start : start + 2])
        if len(others) != 1 or others[0] in C.FUNCTION_WORDS or _is_name(said) or _compound_known(said):
            continue
        for w, d in _near(word, limit, extra):
            pair = [*others[:place], w, *others[place:]]
            if w != word and _compound_known(" ".join(pair)) and _object_reading(" ".join(pair)):
                found.append((d, -_commonness(w), w))
    return min(found)[2] if found else None


def joined_name(first: str, second: str) -> str | None:
    """The object word two words make written as one ("back pack" -> backpack, "tooth brush" ->
    toothbrush), where the two words are no name as said; else None. Two closed-class words
    are never one ("to me" is no tome)."""
    joined = first + second
    if first in C.FUNCTION_WORDS and second in C.FUNCTION_WORDS:
        return None
    if not joined.isalpha() or joined not in object_words() or V.room_type(joined):
        return None
    return None if V.canonical(f"{first} {second}") or V.room_type(f"{first} {second}") else joined


def _distance(a: str, b: str) -> int:
    return int(_rf_osa.distance(a, b)) if _rapidfuzz else osa_distance(a, b)


def _compound_known(phrase: str) -> bool:
    """Whether WordNet knows ``phrase`` as one noun (spaced, joined or hyphenated)."""
    from finder.language.wordnet import get_wordnet

    wn = get_wordnet()
    return wn is not None and wn.is_noun(phrase)
