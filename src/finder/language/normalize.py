"""The query reader's pre-pass: chat-style, misspelt input made readable, nothing else changed.

``normalize(query)`` returns a ``Normalized``: the text the parser reads, the corrections made
(``(from, to)`` pairs, shown in the plan's notes as "lapm -> lamp") and the words dropped. In
order, word by word over the original text (punctuation and spacing kept):

1. openers at the start are dropped, repeatedly ("ok so", "one sec,", "right,", "erm", "hey",
   "quick question:");
   sign-offs at the end likewise ("cheers", "thanks a lot", "if you can"); hesitations anywhere
   ("um", "uh"). The tables are ``finder.language.chat``'s. Beyond the tables, a short first
   piece before a comma or last piece after one that is chat only ("nice one", "appreciate it":
   no description word, no noun, some adjective, verb or adverb; WordNet's parts of speech) is
   dropped too. A query that would lose every word keeps them all;
2. text-speak and apostrophe-less contractions become their words ("ur" -> "your", "gonna" ->
   "going to", "isnt" -> "is not"); contractions with an apostrophe are left to the parser's
   tokenizer (``plan.grammar.expand_contractions``);
3. every other unknown word is corrected against the known words (``finder.language.spelling``:
   vocabulary, lexicon, relation and closed-class words, the caller's ``known`` words, WordNet's
   lemmas weighted by commonness). Known words, numbers, words with a digit and capitalised
   words inside a sentence or words with a capital inside (names: "Sarah's", "the Xbox", "iPad")
   are never changed, and the parser reads no name as a typo (``Normalized.names``); the part
   before an apostrophe is what is corrected ("lapm's" -> "lamp's").

At most ``finder.limits.MAX_CORRECTED_WORDS`` unknown words are looked up (``MAX_CORRECTED_LETTERS``
letters each). A query with nothing to change comes back as the same string, so clean queries parse as before.
Distances use rapidfuzz; without it a pure-Python distance is used (``spelling``), same results.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

from finder.language import chat as C
from finder.language import lexicon as L
from finder.language import relations as R
from finder.language import spelling as S
from finder.language import vocab as V
from finder.limits import MAX_CORRECTED_WORDS

# a word, with an apostrophe ending kept on it ("lamp's", "isn't"); digits are words too
_TOKEN = re.compile(r"[A-Za-z0-9]+(?:['’][A-Za-z]+)?")
_SENTENCE_END = re.compile(r"[.?!;:]\s*$")


@dataclass
class Normalized:
    """The text to parse, the corrections ``(from, to)`` and the dropped words, in query order."""

    text: str
    corrections: list[tuple[str, str]] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)
    names: frozenset[str] = frozenset()  # words said as names (``_is_name``), lower case: no typos


@dataclass
class _Tok:
    start: int
    end: int
    word: str  # lower case
    drop: bool = False
    repl: str | None = None


def _match_at(words: list[str], i: int, phrases: Iterable[tuple[str, ...]]) -> int:
    """Length of the longest phrase of ``phrases`` at ``words[i:]`` (0 when none)."""
    best = 0
    for p in phrases:
        if len(p) > best and tuple(words[i : i + len(p)]) == p:
            best = len(p)
    return best


def _followed_by_comma(text: str, toks: list[_Tok], k: int, marks: str = ",") -> bool:
    """Whether one of ``marks`` stands between ``toks[k]`` and the next word."""
    nxt = toks[k + 1].start if k + 1 < len(toks) else len(text)
    return any(m in text[toks[k].end : nxt] for m in marks)


def _mark_openers(text: str, toks: list[_Tok]) -> None:
    """Drop the openers at the start: ``OPENER_PHRASES`` and ``OPENER_WORDS`` repeatedly, and a
    ``COMMA_OPENERS`` word when a comma follows it."""
    words = [C.TEXT_SPEAK.get(t.word, t.word) for t in toks]  # "sry, the vase": "sorry,"
    i = _colon_lead(text, toks)
    for t in toks[:i]:
        t.drop = True
    while i < len(toks) - 1:
        n = _match_at(words, i, C.OPENER_PHRASES)
        if not n and (
            words[i] in C.OPENER_WORDS or (words[i] in C.COMMA_OPENERS and _followed_by_comma(text, toks, i))
        ):
            n = 1
        if not n or i + n >= len(toks):
            return
        if n == 1 and words[i] in C.GREETINGS:
            n += _addressee(text, toks, i + 1)
        for t in toks[i : i + n]:
            t.drop = True
        i += n


def _addressee(text: str, toks: list[_Tok], i: int) -> int:
    """How many words from ``toks[i]`` name whom a greeting greets ("hey robot, grab the mug"): at
    most ``ADDRESS_WORDS`` words closed by a comma (or "!", "."), or one word before a request or a
    hesitation (``REQUEST_OPENERS``: "hey robot um where's ..."), none a determiner or a word naming
    a category or room ("hey, lamp on the left" keeps its lamp); 0 when there is none."""
    for n in range(1, C.ADDRESS_WORDS + 1):
        said = toks[i : i + n]
        if len(said) < n or i + n >= len(toks) or any(t.word in S.object_words() | L.DETERMINERS for t in said):
            return 0
        if _followed_by_comma(text, toks, i + n - 1, marks=",!."):  # "hello robot!! bring the mug"
            return n
        if n == 1 and toks[i + 1].word in REQUEST_OPENERS and not _followed_by_comma(text, toks, i - 1, marks=",!."):
            return n  # "hey robot um where'd i leave my fone" (not "hey, please find ...": no one named)
    return 0


# words that open a request or a hesitation right after whom a greeting greets, with no comma
REQUEST_OPENERS = C.HESITATIONS | frozenset(
    "where what which can could would will please find bring get show fetch grab locate".split()
)


CHOICE_LEADS = frozenset({"which", "whichever"})


def _colon_lead(text: str, toks: list[_Tok]) -> int:
    """How many words a lead-in closed by a colon has ("quick question: the lamp"), 0 when there is
    none: at most ``COLON_LEAD_WORDS`` words, none of them naming a category or room or comparing
    (a graded adjective, ``spelling.graded``), and not a question opening a choice ("which is
    taller: the lamp or the plant")."""
    colon = text.find(":")
    n = sum(1 for t in toks if t.end <= colon)
    if colon < 0 or not 0 < n <= C.COLON_LEAD_WORDS or n == len(toks):
        return 0
    if toks[0].word in CHOICE_LEADS or any(S.graded(t.word) for t in toks[:n]):
        return 0  # "which is further from the door: the bed or the wardrobe", "the taller one: ..."
    return 0 if any(t.word in S.object_words() for t in toks[:n]) else n


def _mark_chatter(toks: list[_Tok]) -> None:
    """Drop the sign-offs at the end (``CHATTER_PHRASES`` / ``CHATTER_WORDS``), repeatedly."""
    words = [t.word for t in toks]
    j = len(toks)
    while j > 1:
        n = max((len(p) for p in C.CHATTER_PHRASES if len(p) < j and tuple(words[j - len(p) : j]) == p), default=0)
        if not n and words[j - 1] in C.CHATTER_WORDS:
            n = 1
        if not n or toks[j - n - 1].drop:
            return
        for t in toks[j - n : j]:
            t.drop = True
        j -= n


def _relation_of(toks: list[_Tok], tok: _Tok, word: str = "of", least: int = 3) -> bool:
    """Whether "off" stands for the "of" of a relation phrase ("on top off the fridge", "in front
    off the tv"): the words before it and "of" end one (of ``least`` words or more), and a
    determiner follows; so "2" for the "to" of one ("next 2 the bed": ``word`` "to", 2 words)."""
    kept = [t for t in toks if not t.drop]
    k = kept.index(tok)
    after = NOUN_SLOT_WORDS | {"my", "your", "his", "her", "their"}
    if k < 1 or k + 1 >= len(kept) or not (kept[k + 1].word in after or (word == "to" and kept[k + 1].word.isalpha())):
        return False  # "2" for "to" also before a bare noun ("cup nxt 2 sink")
    before = " ".join(t.repl or t.word for t in kept[max(0, k - 4) : k])  # "nxt" read "next" already
    return any(
        f"{before} {word}".endswith(key) and key.endswith(f" {word}") and len(key.split()) >= least for key in R.WORDS
    )


def _mark_clause_chatter(text: str, toks: list[_Tok]) -> None:
    """Drop a chatter word that ends a clause before a comma ("need my charger asap, prob next to
    the bed"), after a word that is kept."""
    for k in range(1, len(toks)):
        t = toks[k]
        if t.word in C.CHATTER_WORDS and text[t.end :].lstrip().startswith(",") and not toks[k - 1].drop:
            t.drop = True


HEDGE_SUBJECTS = frozenset({"i", "we"})  # a piece opened by one is a hedge clause ("I guess", "we think")


def _chat_only(words: list[str], content: frozenset[str]) -> bool:
    """Whether a short comma-separated piece is chat, not description ("nice one", "appreciate it",
    "much obliged"): no word of it is a description word (``spelling.description_words``, the
    caller's ``content``), a WordNet noun (a thing may be named) or unknown, and at least one is a
    chat word or a WordNet adjective, verb or adverb; the rest closed-class words. In a piece of at
    most three words opened by "I" / "we" the second word is read as the verb ("I guess", "we
    reckon"; "guess" is a noun too)."""
    chat = False
    hedge = len(words) <= 3 and words[0] in HEDGE_SUBJECTS  # "I guess", "we reckon": a clause, no object
    for k, w in enumerate(words):
        if k == 1 and hedge and w not in content and w not in S.description_words():
            chat = True  # the word after the subject pronoun is its verb, whatever else WordNet knows it as
        elif w in C.CHATTER_WORDS or w in C.OPENER_WORDS:
            chat = True
        elif w in content or w in S.description_words() or S.graded(w) or _hue(w):  # "which is softer, ..."
            return False
        elif w in C.FUNCTION_WORDS:
            continue
        else:
            pos = S.parts_of_speech(w.split("'")[0])
            if not pos or "1" in pos:
                return False
            chat = True
    return chat


def _mark_chat_pieces(text: str, toks: list[_Tok], content: frozenset[str]) -> None:
    """Drop a first piece before a comma (at most ``COLON_LEAD_WORDS`` words) and the last piece of
    each sentence, after a comma or sentence mark (at most ``CHAT_PIECE_WORDS``), that are chat only
    (``_chat_only``: "..., I think. It is ceramic.");
    only with WordNet, which says what is no noun."""
    kept = [t for t in toks if not t.drop]
    if S.parts_of_speech("one") is None or len(kept) < 4:
        return
    ends = [k for k in range(len(kept) - 1) if re.search(r"[,.!?;]", text[kept[k].end : kept[k + 1].start])]
    if ends and ends[0] < C.COLON_LEAD_WORDS and "," in text[kept[ends[0]].end : kept[ends[0] + 1].start]:
        if _chat_only([t.word for t in kept[: ends[0] + 1]], content):
            for t in kept[: ends[0] + 1]:
                t.drop = True
    # the last piece of every sentence, not only of the text ("It's beside the remote, I think. It's
    # ceramic."): a sentence ends at a sentence mark or at the end of the text
    stops = [k for k in ends if re.search(r"[.!?;]", text[kept[k].end : kept[k + 1].start])] + [len(kept) - 1]
    for e in stops:
        b = max((k for k in ends if k < e), default=-1)
        if b >= 1 and e - b <= C.CHAT_PIECE_WORDS and _chat_only([t.word for t in kept[b + 1 : e + 1]], content):
            for t in kept[b + 1 : e + 1]:
                t.drop = True


def _is_name(text: str, tok: _Tok) -> bool:
    """A capitalised word that does not open a sentence ("Sarah's mug", "the Xbox"), or one with a
    capital inside ("iPad", "AirPods"): a name, never corrected."""
    said = text[tok.start : tok.end]
    if any(c.isupper() for c in said[1:]) and any(c.islower() for c in said):
        return True
    if not text[tok.start].isupper() or tok.start == 0:
        return False
    return not _SENTENCE_END.search(text[: tok.start])


# words after which a noun phrase goes on: a noun (or another adjective) is meant next
NOUN_SLOT_WORDS = frozenset({"the", "a", "an", *L.COLORS, *L.SIZES}) - {"long", "short"}
# words that open the noun phrase after a relation word: an unknown word before one, after a
# noun, is a misspelt relation word ("the lamp behing the sofa")
RELATION_SLOT_NEXT = frozenset({"the", "a", "an", "my", "your", "his", "her", "their", "our", "this", "that"})
# personal pronouns: never a noun phrase's head, so after "the" or a colour one is a typo ("the she")
HEAD_PRONOUNS = frozenset({"she", "he", "him", "they", "them", "we", "us", "you", "it"})


def _kept_around(toks: list[_Tok], tok: _Tok) -> tuple[str, str]:
    """The kept words right before and after ``tok`` ("" at either end)."""
    kept = [t for t in toks if not t.drop]
    k = kept.index(tok)
    return (kept[k - 1].word if k else "", kept[k + 1].word if k + 1 < len(kept) else "")


def _noun_slot(toks: list[_Tok], tok: _Tok) -> bool:
    """Whether the kept word before ``tok`` is an article, a colour or a size word."""
    return _kept_around(toks, tok)[0] in NOUN_SLOT_WORDS


def _rewrite(text: str, toks: list[_Tok], tok: _Tok, known: frozenset[str]) -> str | None:
    """The spelling correction of one kept word (the part before an apostrophe), or None; after
    an article or an adjective a noun is meant (``spelling.correct``'s ``noun_slot``)."""
    m = re.fullmatch(r"([a-z]+)((?:['’][a-z]+)?)", tok.word)
    if m is None or len(m.group(1)) < 2 or _is_name(text, tok) or re.fullmatch(r"n['’]t", tok.word[-3:]):
        return None  # "doesn't", "isn't": the tokenizer's contractions
    fixed = S.correct(m.group(1), known, noun_slot=_noun_slot(toks, tok))
    before, noun = _kept_around(toks, tok)  # an object word after it ("shelf" after "ikea"): a modifier
    if fixed is not None and " " not in fixed and before not in NOUN_SLOT_WORDS and noun in RELATION_SLOT_NEXT:
        fixed = S.relation_word(m.group(1)) or fixed  # "the lamp behing the sofa": a place is said
    elif fixed is None and before not in NOUN_SLOT_WORDS and noun in RELATION_SLOT_NEXT:
        fixed = S.relation_word(m.group(1))
    if fixed is not None and noun in S.object_words() and not _describes(fixed, known, noun):
        return None  # "the ikea shelf": a name before the object, no "idea" (a word that says nothing of it)
    return None if fixed is None else fixed + m.group(2)


def _describes(word: str, known: frozenset[str], noun: str) -> bool:
    """Whether a correction before an object word can describe it: a word of the reader's own (a
    colour, a material, a superlative: ``spelling.vocabulary_words`` and the caller's ``known``),
    the first word of a name with the noun, an adjective, or a noun WordNet first reads as a thing
    ("clothes", "club"); not an abstraction ("idea" for "ikea", "task", "deal")."""
    if word in S.vocabulary_words() or word in known or V.canonical(f"{word} {noun}") is not None:
        return True
    from finder.language.wordnet import abstract_noun, get_wordnet

    wn = get_wordnet()
    if wn is None:
        return True
    return wn.is_adjective(word) or (wn.is_noun(word) and not abstract_noun(word))


def _head_pronoun(text: str, toks: list[_Tok], tok: _Tok) -> str | None:
    """A personal pronoun in a noun slot ("the she in bedroom 2") read as the one object word an
    edit away ("shoe"), or None when none or several are."""
    if tok.word not in HEAD_PRONOUNS or _is_name(text, tok) or not _noun_slot(toks, tok):
        return None
    near = S.nearest_objects(tok.word)
    return near[0][0] if len(near) == 1 else None


def _join_names(text: str, toks: list[_Tok], out: Normalized) -> None:
    """Two kept neighbours that are one object word written apart ("back pack" -> backpack,
    ``spelling.joined_name``) are read as that word; the correction is recorded in ``out``."""
    kept = [t for t in toks if not t.drop]
    for a, b in zip(kept, kept[1:]):
        if a.repl is None and b.repl is None and not text[a.end : b.start].strip():
            joined = S.joined_name(a.word, b.word) if a.word.isalpha() and b.word.isalpha() else None
            if joined is not None:
                a.repl, b.repl = joined, ""
                out.corrections.append((text[a.start : b.end], joined))


def _phrase(text: str, toks: list[_Tok], tok: _Tok) -> tuple[list[str], int]:
    """The kept words around ``tok`` up to a punctuation mark either side, and its place there."""
    kept = [t for t in toks if not t.drop]
    k = kept.index(tok)
    start, end = k, k + 1
    while start > 0 and not re.search(r"[,.?!;:]", text[kept[start - 1].end : kept[start].start]):
        start -= 1
    while end < len(kept) and not re.search(r"[,.?!;:]", text[kept[end - 1].end : kept[end].start]):
        end += 1
    return [t.word for t in kept[start:end]], k - start


def _in_name(text: str, toks: list[_Tok], tok: _Tok, known: frozenset[str], names_only: bool = False) -> str | None:
    """The correction of ``tok`` that makes it and its neighbours a name (``spelling.complete_name``:
    "teash can" -> trash can, "dinning room" -> dining room), or None."""
    if not tok.word.isalpha() or _is_name(text, tok):
        return None
    words, k = _phrase(text, toks, tok)
    return S.complete_name(words, k, known, names_only=names_only)


def _rebuild(text: str, toks: list[_Tok]) -> str:
    """The text with dropped words removed and replacements put in; stray punctuation tidied."""
    out, pos = [], 0
    for t in toks:
        out.append(text[pos : t.start])
        if not t.drop:
            out.append(t.repl if t.repl is not None else text[t.start : t.end])
        pos = t.end
    out.append(text[pos:])
    s = re.sub(r"\s+([,.?!;:])", r"\1", "".join(out))
    s = re.sub(r"([,;:])(?:\s*[,;:])+", r"\1", s)
    s = re.sub(r"[,;:]+\s*([.?!])", r"\1", s)
    s = re.sub(r"^[\s,;:.!?-]+", "", s)
    s = re.sub(r"[\s,;:-]+$", "", s)
    return re.sub(r"\s{2,}", " ", s).strip()


def _hue(word: str) -> str | None:
    """The colour a word in -ish says ("blueish", "bluish" -> blue, "reddish" -> red), or None."""
    if not word.endswith("ish") or len(word) < 6:
        return None
    stem = word[:-3]
    for base in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else ""):
        if base in L.COLORS:
            return base
    return None


def _after_description(toks: list[_Tok], tok: _Tok) -> bool:
    """Whether the kept word before ``tok`` is a colour, size or "other" ("the tall 1")."""
    return _kept_around(toks, tok)[0] in {*L.COLORS, *L.SIZES, "other", "last", "first"}


def normalize(query: str, known: Iterable[str] = (), content: Iterable[str] = ()) -> Normalized:
    """Read ``query`` as described in the module docstring; ``known`` adds words never to change
    (and to correct to): the caller's grammar words; ``content`` the words among them that
    describe (superlatives, sides, negation), so a piece holding one is never chat."""
    extra = frozenset(w.lower() for w in known)
    toks = [_Tok(m.start(), m.end(), m.group().lower()) for m in _TOKEN.finditer(query)]
    if not toks:
        return Normalized(query)
    _mark_openers(query, toks)
    _mark_chatter(toks)
    _mark_clause_chatter(query, toks)
    _mark_chat_pieces(query, toks, frozenset(w.lower() for w in content))
    for t in toks:
        t.drop = t.drop or t.word in C.HESITATIONS
    if all(t.drop for t in toks):
        for t in toks:
            t.drop = False
    out = Normalized(query)
    _join_names(query, toks, out)
    budget = MAX_CORRECTED_WORDS  # look-ups of unknown words (``finder.limits``)
    for t in toks:
        if t.drop:
            out.dropped.append(query[t.start : t.end])
            continue
        if t.repl is not None:  # joined with its neighbour ("back pack")
            continue
        if (hue := _hue(t.word)) is not None:  # "blueish", "reddish": the colour, said loosely
            t.repl = hue
        elif t.word == "1" and _after_description(toks, t):  # "the tall 1": the pronoun "one"
            t.repl = "one"
        elif t.word == "off" and _relation_of(toks, t):  # "on top off the fridge": "of"
            t.repl = "of"
        elif t.word == "2" and _relation_of(toks, t, "to", 2):  # "next 2 the bed": "to"
            t.repl = "to"
        elif any(ch.isdigit() for ch in t.word) or t.word in C.TEXT_SPEAK:
            t.repl = C.TEXT_SPEAK.get(t.word)  # "b4", "ur"; any other word with a digit is kept
        elif budget > 0 and not S.is_known(t.word.split("'")[0].split("’")[0], extra):
            budget -= 1
            t.repl = _in_name(query, toks, t, extra) or _rewrite(query, toks, t, extra)
        elif budget > 0 and (pronoun := _head_pronoun(query, toks, t)) is not None:
            budget -= 1
            t.repl = pronoun
        elif budget > 0 and t.word.isalpha() and t.word not in extra and not _is_name(query, t):
            t.repl = _in_name(query, toks, t, extra, names_only=True)  # "dinning room": a word, but no name
            budget -= t.repl is not None
        if t.repl is not None:
            out.corrections.append((query[t.start : t.end], t.repl))
    if out.dropped or out.corrections:
        out.text = _rebuild(query, toks)
    out.names = frozenset(t.word.split("'")[0] for t in toks if not t.drop and _is_name(query, t))
    return out
