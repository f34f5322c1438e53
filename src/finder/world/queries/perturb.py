"""The perturbed query set ("perturbed"): every spatial query with CheckList-style variants.

Robustness measured, not hoped for (after CheckList's invariance tests, Ribeiro et al. 2020):
each query of the spatial set (:mod:`finder.world.queries.spatial`) is kept as it is
(perturbation ``none``) and gets one variant per perturbation kind below, each a
meaning-preserving rewording with the same ground truth (target, valid ids, scope, form):

- ``typo``: one character edit (swap two neighbours, drop, double, or replace with a
  keyboard neighbour; never the first letter) in a content word of >= 4 letters, the
  target noun where it has one that long;
- ``opener``: a chat opener or filler in front ("ok so", "hey,", "um,", "quick one:" ...);
- ``question``: the request as a question ("where is ...?", "can you find ...?", "do you
  see ...?"; a description in sentences gets "Where is it?" after it);
- ``synonym``: the target noun swapped for a WordNet synonym (the first household sense of
  the word: furniture, container, device ...) that finder.language.vocab does not know as a
  name of any category; skipped when WordNet has none;
- ``reorder``: the room scope moved ("the mug on the table in the kitchen" -> "In the
  kitchen, the mug on the table" and back), else the two landmarks of "between the A and the
  B" swapped, else "of the X, the one ..." turned round; skipped when none applies;
- ``contraction``: "it is" -> "it's", "where is" -> "where's", "do not" -> "don't" ... (or,
  where nothing contracts, the contractions expanded); skipped when none applies;
- ``chatter``: a trailing "thanks", "cheers", "please" ...

Variant ids are ``<clean id>-<kind>`` (the clean query too: ``-none``); each variant is a
:class:`PerturbedQuery` carrying ``perturbation`` and ``clean_id``. Every choice is drawn from
a RNG seeded by the clean id and the kind, so the same spatial set always gives the same
perturbed set. The set is derived from a scene's ``spatial_queries.jsonl`` without rendering
(:func:`ensure_perturbed` writes ``perturbed_queries.jsonl`` beside it when missing or stale).

The word lists here are the generator's own: they are written apart from the reader's rules
(finder.plan, finder.language) so that the benchmark measures the reader honestly.
"""

from __future__ import annotations

import random
import re
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path

from finder.world.queries.basic import Query, read_jsonl, read_queries, write_derived
from finder.world.queries.spatial_wording import SYNONYM_WORDS, article, plural, unknown_to_vocab

PERTURBED_SET = "perturbed"
PERTURB_VERSION = 1  # bump when the same spatial set gives other variants
PERTURBATIONS = ("none", "typo", "opener", "question", "synonym", "reorder", "contraction", "chatter")
PERTURBED_FILE = "perturbed_queries.jsonl"


class PerturbedQuery(Query):
    """A spatial query, clean (``perturbation="none"``) or perturbed, with its clean query's id."""

    perturbation: str
    clean_id: str


# ---------------------------------------------------------------- word lists (the generator's own)

OPENERS = (
    "ok so",
    "hey,",
    "um,",
    "quick one:",
    "so,",
    "hi,",
    "right, so",
    "hmm,",
    "alright,",
    "hey there,",
    "okay,",
    "uh,",
    "oh and",
    "one more thing:",
)
CHATTER = ("thanks", "thank you", "cheers", "please", "thx", "ta", "if you can", "when you get a chance", "thanks!")
QUESTIONS = ("where is {}?", "can you find {}?", "do you see {}?", "have you seen {}?", "could you show me {}?")
AFTER_SENTENCES = ("Where is it?", "Can you find it?", "Do you see it?", "Where would that be?")
# request openings of the spatial wording, stripped before a nominal phrase becomes a question
_REQUESTS = (
    "please find ",
    "find ",
    "show me ",
    "i'm looking for ",
    "i am looking for ",
    "i need ",
    "help me find ",
    "where is ",
    "could you locate ",
    "can you point me to ",
    "where can i find ",
)
CONTRACTIONS = (
    ("it is", "it's"),
    ("where is", "where's"),
    ("do not", "don't"),
    ("does not", "doesn't"),
    ("is not", "isn't"),
    ("are not", "aren't"),
    ("that is", "that's"),
    ("there is", "there's"),
    ("what is", "what's"),
    ("i am", "i'm"),
    ("you are", "you're"),
    ("cannot", "can't"),
    ("let us", "let's"),
)
_KEYBOARD_ROWS = ("qwertyuiop", "asdfghjkl", "zxcvbnm")
# words a typo is not put in when the target noun is too short (they carry no content)
_FUNCTION = {
    "that",
    "this",
    "with",
    "from",
    "there",
    "where",
    "which",
    "find",
    "show",
    "need",
    "please",
    "help",
    "could",
    "locate",
    "point",
    "them",
    "than",
    "into",
    "have",
    "thinking",
    "looking",
    "what",
    "your",
    "look",
}
# WordNet senses a household object may be (their ancestors), and senses it is not
_HOUSEHOLD = {
    "furniture",
    "furnishing",
    "container",
    "vessel",
    "utensil",
    "tableware",
    "crockery",
    "home appliance",
    "appliance",
    "source of illumination",
    "plumbing fixture",
    "edible fruit",
    "organism",
    "toiletry",
    "fabric",
    "bedclothes",
    "footwear",
    "padding",
    "electronic equipment",
    "computer",
    "electro-acoustic transducer",
    "timepiece",
    "plaything",
    "game equipment",
}
_NOT_HOUSEHOLD = {
    "sports equipment",
    "musical instrument",
    "room",
    "building complex",
    "person",
    "weaponry",
    "ammunition",
}


def _keyboard() -> dict[str, str]:
    """Letter -> its neighbours on a QWERTY keyboard (same row and the rows above and below)."""
    out: dict[str, str] = {}
    for r, row in enumerate(_KEYBOARD_ROWS):
        for i, ch in enumerate(row):
            near = {row[j] for j in (i - 1, i + 1) if 0 <= j < len(row)}
            for other in (r - 1, r + 1):
                if 0 <= other < len(_KEYBOARD_ROWS):
                    near |= {_KEYBOARD_ROWS[other][j] for j in (i - 1, i) if 0 <= j < len(_KEYBOARD_ROWS[other])}
            out[ch] = "".join(sorted(near))
    return out


KEYBOARD = _keyboard()


# ---------------------------------------------------------------- helpers
def _lower_first(text: str) -> str:
    if re.match(r"I\b|I'", text):
        return text
    return text[:1].lower() + text[1:]


def _upper_first(text: str) -> str:
    return text[:1].upper() + text[1:]


def _room_words(q: Query) -> str | None:
    room = q.room or q.predicate.room
    return room.replace("_", " ").lower() if room else None


def _surfaces(q: Query) -> list[str]:
    """Names the wording may give the target (singular, lower case), most specific first."""
    from finder.language.vocab import category
    from finder.world.queries.phrasing import SYNONYMS

    cat = q.category.lower()
    names = [str(q.form_detail["word"])] if isinstance(q.form_detail.get("word"), str) else []
    names.append(cat)
    c = category(cat)
    if c is not None:
        names += [*c.phrases, *c.alternatives, *c.aliases]
    names += SYNONYMS.get(cat, [])
    names += [w for w, cats in SYNONYM_WORDS.items() if cat in cats]
    if " " in cat:
        names.append(cat.split()[-1])  # "counter" of "kitchen counter"
    return list(dict.fromkeys(n.lower() for n in names if n))


@cache
def _object_names() -> tuple[str, ...]:
    """Every object name the wording may use (categories, their phrases, synonym words)."""
    from finder.language.vocab import CATEGORIES
    from finder.world.queries.phrasing import SYNONYMS

    names = {n for c in CATEGORIES.values() for n in (c.name, *c.phrases, *c.alternatives, *c.aliases)}
    return tuple(sorted({n.lower() for n in names | set(SYNONYMS) | set(SYNONYM_WORDS) if n}))


def mentions(text: str, name: str) -> list[tuple[int, int, bool]]:
    """The mentions of ``name`` (or its plural) in ``text``: (start, end, plural?), leaving out
    those inside a longer object name ("plant" in "potted plant", "shoe" in "shoe rack")."""
    longer = [n for n in _object_names() if n != name and re.search(rf"\b{re.escape(name)}\b", n)]
    covered = [
        m.span()
        for n in longer
        for form in (plural(n), n)
        for m in re.finditer(rf"\b{re.escape(form)}\b", text, re.IGNORECASE)
    ]
    out = []
    pattern = rf"\b(?:({re.escape(plural(name))})|{re.escape(name)})\b"
    for m in re.finditer(pattern, text, re.IGNORECASE):
        if not any(s <= m.start() and m.end() <= e for s, e in covered):
            out.append((m.start(), m.end(), m.group(1) is not None))
    return out


def target_span(q: Query) -> tuple[int, int, str, bool] | None:
    """Where the target noun is in ``q.query``: (start, end, singular name, plural?), the
    earliest (then longest) mention of one of its names; None when the wording names none."""
    best: tuple[int, int, str, bool] | None = None
    for name in _surfaces(q):
        found = mentions(q.query, name)
        if found:
            start, end, is_plural = found[0]
            if best is None or (start, -end) < (best[0], -best[1]):
                best = (start, end, name, is_plural)
    return best


# ---------------------------------------------------------------- perturbations
def _edit(word: str, rng: random.Random) -> str:
    """One typing slip in ``word`` (its first letter kept)."""
    op = rng.choice(("swap", "drop", "double", "neighbour"))
    i = rng.randrange(1, len(word) - 1) if op == "swap" else rng.randrange(1, len(word))
    if op == "swap":
        return word[:i] + word[i + 1] + word[i] + word[i + 2 :]
    if op == "drop":
        return word[:i] + word[i + 1 :]
    if op == "double":
        return word[:i] + word[i] + word[i:]
    near = KEYBOARD.get(word[i].lower(), "")
    return word[:i] + rng.choice(near) + word[i + 1 :] if near else word


def typo(q: Query, rng: random.Random) -> str | None:
    text = q.query
    words = [m.span() for m in re.finditer(r"[A-Za-z]{4,}", text)]
    span = target_span(q)
    pool = [w for w in words if span and span[0] <= w[0] < span[1]]
    pool = pool or [w for w in words if text[w[0] : w[1]].lower() not in _FUNCTION]
    if not pool:
        return None
    s, e = rng.choice(pool)
    for _ in range(20):
        new = _edit(text[s:e], rng)
        if new.lower() != text[s:e].lower():
            return text[:s] + new + text[e:]
    return None


def opener(q: Query, rng: random.Random) -> str | None:
    return f"{rng.choice(OPENERS)} {_lower_first(q.query)}"


def chatter(q: Query, rng: random.Random) -> str | None:
    text = q.query.rstrip()
    pool = [c for c in CHATTER if c not in text.lower()]
    word = rng.choice(pool)
    return f"{text} {word}" if text.endswith(("?", ".", "!")) else f"{text}, {word}"


def _split_request(text: str) -> tuple[str, str]:
    """(scope opening "In the kitchen, " or "", the rest without a request opening, "please" or "?")."""
    scope = ""
    m = re.match(r"(In (?:the )?[a-z]+(?: [a-z0-9]+)?, )(.*)$", text)
    if m:
        scope, text = m.group(1), m.group(2)
    text = re.sub(r",? please[.!]?$", "", text.strip())
    for r in _REQUESTS:
        if text.lower().startswith(r):
            text = text[len(r) :]
            break
    return scope, text.rstrip("?").strip()


def question(q: Query, rng: random.Random) -> str | None:
    scope, core = _split_request(q.query)
    if not core:
        return None
    if re.search(r"[.:]\s", core) or core.endswith(".") or core.lower().startswith(("there ", "this ", "i'm ")):
        text = q.query.rstrip()
        return f"{text}{'' if text.endswith(('.', '?', '!')) else '.'} {rng.choice(AFTER_SENTENCES)}"
    if core.lower().startswith(("which ", "what ")):
        out = f"{scope}can you tell me {_lower_first(core)}?"
        return out if scope else _upper_first(out)
    m = re.match(r"(of (?:all )?the [^,]+, )(.+)$", core)
    if m:  # "of the two mugs, the red one" -> "of the two mugs, where is the red one?"
        scope, core = _upper_first(scope + m.group(1)) if scope else m.group(1), m.group(2)
    templates = list(QUESTIONS)
    rng.shuffle(templates)
    for t in templates:
        out = scope + t.format(core)
        if out.lower() != q.query.lower():
            return out
    return None


@cache
def _household_sense(word: str, names: tuple[str, ...] = ()) -> int | None:
    """The WordNet sense of ``word`` a household object is: the first that shares a lemma with
    ``names`` (the vocabulary's names of the target category), else the first below a household
    kind (furniture, container, appliance ...); None when there is none."""
    from finder.language.wordnet import get_wordnet

    wn = get_wordnet()
    if wn is None:
        return None
    senses = [o for o in wn.senses(word).offsets if wn.synset(o).lexfile in (3, 6, 13, 20)]  # Tops, artifact ...
    others = set(names) - {word}
    for offset in senses:
        if others & set(wn.synset(offset).lemmas):
            return offset
    for offset in senses:
        above = {lemma for a in wn.ancestors(offset, 14) for lemma in wn.synset(a).lemmas}
        if above & _HOUSEHOLD and not above & _NOT_HOUSEHOLD:
            return offset
    return None


@cache
def wordnet_synonyms(word: str, names: tuple[str, ...] = ()) -> tuple[str, ...]:
    """WordNet synonyms of ``word`` in its household sense that finder.language.vocab does not
    know (as the name of any category), each meaning that sense first; sorted."""
    from finder.language.wordnet import get_wordnet

    wn, offset = get_wordnet(), _household_sense(word, names)
    if wn is None or offset is None:
        return ()
    own = {b.replace("_", " ") for b in wn.spellings(word)} | {word.lower()}
    out = [
        lemma
        for lemma in wn.synset(offset).lemmas
        if lemma not in own
        and re.fullmatch(r"[a-z]+(?:[ -][a-z]+){0,2}", lemma)
        and len(lemma) >= 4
        and unknown_to_vocab(lemma)
        and lemma not in SYNONYM_WORDS
        and _household_sense(lemma, names) == offset
    ]
    return tuple(sorted(out))


def synonym(q: Query, rng: random.Random) -> str | None:
    span = target_span(q)
    if span is None:
        return None
    name, names = span[2], tuple(_surfaces(q))
    pool = wordnet_synonyms(name, names) or (wordnet_synonyms(q.category, names) if name != q.category else ())
    if not pool:
        return None
    new = rng.choice(pool)
    text = q.query
    for start, end, is_plural in reversed(mentions(text, name)):  # every mention of the target's name
        rep = plural(new) if is_plural else new
        text = text[:start] + (_upper_first(rep) if text[start].isupper() else rep) + text[end:]
    # "a jar" -> "an urn": fix the article before each swapped word
    text = re.sub(
        rf"\b([Aa]n?) ((?:[a-z]+ )?{re.escape(new)})\b",
        lambda m: f"{_match_case(m.group(1), article(m.group(2)))} {m.group(2)}",
        text,
    )
    return text


def _match_case(like: str, word: str) -> str:
    return _upper_first(word) if like[:1].isupper() else word


def _move_scope_back(rest: str, scope: str) -> str:
    """ "the mug on the table" (after "In the kitchen, ") -> "the mug on the table in the kitchen"."""
    m = re.search(r"(?<=[a-z])(\. |: )", rest)  # a description or "there are two X: find ..."
    if m:
        return _upper_first(rest[: m.start()] + f" {scope}" + rest[m.start() :])
    tail = re.search(r"(,\s*please)?([?.!]?)$", rest)
    assert tail is not None  # the pattern matches the empty end
    return _upper_first(rest[: tail.start()] + f" {scope}" + rest[tail.start() :])


def reorder(q: Query, rng: random.Random) -> str | None:
    text = q.query
    room = _room_words(q)
    if room:
        where = rf"in (?:the )?{re.escape(room)}\b"
        m = re.match(rf"({where}), ", text, flags=re.IGNORECASE)
        if m:
            return _move_scope_back(text[m.end() :], m.group(1).lower())
        m = re.search(rf" ({where})", text)
        if m:
            return f"{_upper_first(m.group(1))}, {_lower_first(text[: m.start()] + text[m.end() :])}"
    m = re.search(r"\bbetween (the [a-z ]+?) and (the [a-z ]+?)(?= in | that | which | not |[,.?!]|$)", text)
    if m:
        return text[: m.start()] + f"between {m.group(2)} and {m.group(1)}" + text[m.end() :]
    m = re.fullmatch(r"(of the [^,]+), (the one [^?.!]+)([?.!]?)", text, flags=re.IGNORECASE)
    if m:
        return f"{m.group(2)}, {_lower_first(m.group(1))}{m.group(3)}"
    return None


def _replace_all(text: str, pairs: Sequence[tuple[str, str]]) -> str:
    for old, new in pairs:

        def rep(m: re.Match[str], new: str = new) -> str:
            out = _upper_first(new) if m.group(0)[0].isupper() else new
            return re.sub(r"^i\b", "I", out)

        text = re.sub(rf"\b{re.escape(old)}\b", rep, text, flags=re.IGNORECASE)
    return text


def contraction(q: Query, rng: random.Random) -> str | None:
    contracted = _replace_all(q.query, CONTRACTIONS)
    if contracted != q.query:
        return contracted
    expanded = _replace_all(q.query, [(b, a) for a, b in CONTRACTIONS])
    return expanded if expanded != q.query else None


PERTURB: dict[str, Callable[[Query, random.Random], str | None]] = {
    "typo": typo,
    "opener": opener,
    "question": question,
    "synonym": synonym,
    "reorder": reorder,
    "contraction": contraction,
    "chatter": chatter,
}


# ---------------------------------------------------------------- the set
def variant(q: Query, kind: str, text: str) -> PerturbedQuery:
    """``q`` as perturbation ``kind`` worded ``text`` (its ground truth kept)."""
    return PerturbedQuery(**{**q.model_dump(), "id": f"{q.id}-{kind}", "query": text}, perturbation=kind, clean_id=q.id)


def perturb_query(q: Query) -> list[PerturbedQuery]:
    """The clean query and its variants (kinds that do not apply are skipped), in
    :data:`PERTURBATIONS` order; each kind's choices seeded by the clean id."""
    out = [variant(q, "none", q.query)]
    for kind, fn in PERTURB.items():
        text = fn(q, random.Random(f"perturb:{PERTURB_VERSION}:{q.id}:{kind}"))
        if text and " ".join(text.split()).lower() != " ".join(q.query.split()).lower():
            out.append(variant(q, kind, " ".join(text.split())))
    return out


def perturb_queries(queries: Sequence[Query]) -> list[PerturbedQuery]:
    """Every query of ``queries`` (a spatial set) with its variants."""
    return [v for q in queries for v in perturb_query(q)]


def read_perturbed(path: Path | str) -> list[PerturbedQuery]:
    return read_jsonl(path, PerturbedQuery)


def load_perturbed(scene_dir: Path | str) -> list[PerturbedQuery] | None:
    """The perturbed set of a scene, derived from its spatial set (no rendering), and written
    as ``perturbed_queries.jsonl`` beside it where that file is missing or differs (skipped
    where the folder cannot be written); None when the scene has no spatial set."""
    from finder.world.queries.basic import query_file
    from finder.world.queries.spatial import SPATIAL_SET

    d = Path(scene_dir)
    src = d / query_file(SPATIAL_SET)
    if not src.is_file():
        return None
    queries = perturb_queries(read_queries(src))
    write_derived(d / PERTURBED_FILE, queries)
    return queries
