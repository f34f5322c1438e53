"""One noun phrase: its head category (known, read through WordNet, or a likely typo), attributes,
count, modifier rooms and the details no stage measures."""

from __future__ import annotations

from contextvars import ContextVar

from finder.language import chat as C
from finder.language import lexicon as L
from finder.language import spelling as S
from finder.language import vocab as V
from finder.language.wordnet import get_wordnet
from finder.plan import grammar as G
from finder.plan import objecthood as O
from finder.plan.parse.model import ParsedTarget
from finder.plan.parse.scopes import _match_room
from finder.plan.parse.words import (
    _ATTRIBUTE_WORDS,
    _AUXILIARIES,
    _DEGREE,
    _MODIFIERS,
    CLAUSE_SUBJECTS,
    DETERMINERS,
    FILLERS,
    LEAD,
    LIGHT_NOUNS,
    NEGATORS,
    NOUN_TERMINATORS,
    NUMBER_WORDS,
    OTHER,
    PART_NOUNS,
    PRONOUNS,
    QUANTITY,
    READER_WORDS,
    RELATIVES,
    SAME,
)
from finder.state import TargetAttributes


def _split_np(tokens: list[str]) -> list[list[str]]:
    parts: list[list[str]] = []
    cur: list[str] = []
    for t in tokens:
        if t in {"and", "or", ",", "but", "nor"}:
            if cur:
                parts.append(cur)
            cur = []
        else:
            cur.append(t)
    if cur:
        parts.append(cur)
    return parts


def _split_of(tok: list[str]) -> tuple[list[str], list[str]]:
    """ "cup of coffee" -> head side ["cup"], rest ["of coffee"]; "pair of shoes" -> ["shoes"];
    "end of the table" -> ["table"] (a part noun names where, not what), as any noun of "it" does
    ("the arm of it": no category, a part of it); "box of tissues" ->
    ["tissue", "box"] where that compound is a category; "bar of soap" -> ["soap"] where the
    first noun is no known object and the second is (a measure word before a known object).

    An alias that contains "of" ("chest of drawers") stays whole.
    """
    if "of" not in tok:
        return tok, []
    k = tok.index("of")
    if 0 < k < len(tok) - 1 and V.canonical(" ".join(tok[k - 1 : k + 2])):
        return tok, []
    left, right = tok[:k], tok[k + 1 :]
    if not left or all(t in QUANTITY | PART_NOUNS | PRONOUNS for t in left):
        return right, []
    if right in (["it"], ["them"]) and not V.canonical(left[-1]) and _a_thing(left[-1]):  # "the arm of it": where
        return right, []
    if right:
        compound = f"{V.singular_phrase(' '.join(right))} {left[-1]}"
        if V.canonical(compound):  # "a box of tissues" is a tissue box
            return [*left[:-1], *compound.split()], []
        if V.canonical(left[-1]) is None and V.canonical(" ".join(right)):
            return [*left[:-1], *right], []  # "a bar of soap": an unknown measure word, a known object
    return left, (["of " + " ".join(right)] if right else [])


def _made_of(tok: list[str], attrs: TargetAttributes) -> list[str]:
    """Read "made of wood" / "made out of metal" / "made from glass" as the material ("made of oak", no material
    the lexicon knows, as a detail); return the other tokens."""
    for k in range(len(tok) - 1):
        if tok[k] in ("of", "from") and k and tok[k - 1] in {"made", "out"}:
            start = k - 1 - (k >= 2 and tok[k - 1] == "out" and tok[k - 2] == "made")
            if tok[k + 1] in L.MATERIALS:
                attrs.material = L.MATERIALS[tok[k + 1]]
            else:  # "made of oak": a detail no stage checks (noted as unverifiable)
                attrs.other.append(f"made of {tok[k + 1]}")
            return tok[:start] + tok[k + 2 :]
    return tok


def _until_terminator(tokens: list[str]) -> list[str]:
    """The noun phrase ends at a word that opens a clause of another kind ("the cup for me")."""
    for k, t in enumerate(tokens):
        if t in NOUN_TERMINATORS and k:
            return tokens[:k]
    return tokens


def _head_span(tok: list[str]) -> tuple[int, int, str] | None:
    """(start, length, category) of the category span ending last (English noun phrases are
    head-final), longest on ties."""
    best = None
    for i in range(len(tok)):
        for n in range(min(L.MAX_ALIAS_WORDS, len(tok) - i), 0, -1):
            c = V.canonical(" ".join(tok[i : i + n]))
            if c and (best is None or (i + n, n) > (best[0] + best[1], best[1])):
                best = (i, n, c)
    while best and best[1] > 1 and tok[best[0]] in _ATTRIBUTE_WORDS:  # "wooden chair": wood + chair
        start, n, c = best
        if V.canonical(" ".join(tok[start + 1 : start + n])) != c:
            break
        best = (start + 1, n - 1, c)
    return best


def _read_as_object(word: str) -> bool:
    """Whether WordNet reads ``word`` (no category's name) as a name of a category, a lemma of one
    of its senses: after a category it is the head ("the desk light": a light, a lamp)."""
    if word not in L.COLOR_MODIFIERS and (word in _ATTRIBUTE_WORDS or word in _MODIFIERS) or not word.isalpha():
        return False  # "light" after a noun is no shade ("the desk light")
    res = L.resolve_noun(word)  # a name of the category itself, not a kind above ("flat": a box)
    return res is not None and not res.tentative and not res.head and res.source == "wordnet synonym"


def _is_head_noun(word: str) -> bool:
    """Whether an unknown word after a category can be the phrase's head ("towel rack"):
    not a modifier, and a noun where WordNet can tell."""
    if word in _MODIFIERS or word in G.SUPERLATIVES or word in G.COMPARATIVES:
        return False
    wn = get_wordnet()
    return wn is None or wn.is_noun(word)


def _compound_lemma(words: list[str]) -> bool:
    """Whether WordNet knows ``words`` as one noun ("toilet paper", "tissue paper")."""
    wn = get_wordnet()
    return wn is not None and len(words) > 1 and wn.is_noun(" ".join(words))


def _object_compound(words: list[str]) -> bool:
    """Whether ``words`` are a compound WordNet knows as one noun that reads as a category, not
    tentatively ("wax light": candle, "back pack": backpack), so its words are no modifiers or fillers."""
    if not _compound_lemma(words):
        return False
    res = L.resolve_noun(" ".join(words))
    return res is not None and not res.tentative and not res.head


def _compound_fillers(tokens: list[str]) -> set[int]:
    """Indices of filler words that open such a compound with the next word ("two back packs")."""
    return {
        k
        for k in range(len(tokens) - 1)
        if tokens[k] in FILLERS and tokens[k + 1] not in FILLERS and _object_compound(tokens[k : k + 2])
    }


def _read_attributes(tok: list[str], used: list[bool], attrs: TargetAttributes) -> list[int]:
    """Fill colour, size, material and state from unused tokens; return the indices left over.
    A negator before a colour makes it the colour the target is not ("not white", "non-white":
    ``not_color``); before a size or a material, a detail ("not big")."""
    rest: list[int] = []
    for k, t in enumerate(tok):
        if used[k]:
            continue
        nxt = tok[k + 1] if k + 1 < len(tok) else ""
        prev = tok[k - 1] if k else ""
        if t in L.COLORS and nxt in {"it", "them"}:  # "don't light it": a verb, no colour
            rest.append(k)
        elif prev in NEGATORS | {"non"} and t in _ATTRIBUTE_WORDS:  # "the mug that is not white"
            if t in L.COLORS and not attrs.not_color:
                attrs.not_color = "gray" if t == "grey" else t
            else:
                attrs.other.append(f"not {t}")
        elif t in L.COLOR_MODIFIERS and nxt in L.COLORS and not used[k + 1]:
            attrs.color = f"{t} {nxt}"
            used[k + 1] = True
        elif t in L.COLORS and k + 2 == len(tok) and not used[k + 1] and O.colour_compound(t, nxt):
            rest.append(k)  # "light switch", "white board": a name WordNet knows, no colour
        elif t == "light" and k + 1 == len(tok) and k and prev not in _ATTRIBUTE_WORDS and _a_thing(prev):
            rest.append(k)  # "the ceiling light", "the desk light": the head noun, no shade
        elif t in L.COLORS and not attrs.color:
            attrs.color = "gray" if t == "grey" else t
        elif t in L.SIZES and not attrs.size:
            attrs.size = t
        elif t in L.MATERIALS and not attrs.material:
            attrs.material = L.MATERIALS[t]
        elif t in L.STATES:
            attrs.other.append(t)
        elif t not in PRONOUNS | NEGATORS and not (t == "non" and nxt in _ATTRIBUTE_WORDS):
            rest.append(k)
        used[k] = True
    return rest


CLAUSE_OPENERS = CLAUSE_SUBJECTS | {"the", "a", "an", "my", "your", "his", "her", "our", "their"}

CLAUSE_OPENERS |= {"someone", "somebody", "everyone", "everybody", "nobody", "anyone", "anybody"}


def _relative_clause(tokens: list[str]) -> int | None:
    """Where a reduced relative clause opens: a word of ``CLAUSE_OPENERS`` or a bare person noun
    (``_person``) right after a category
    (not after a comma: "the mug, the blue one" is an apposition), with a word WordNet knows as a
    verb among the next three that is no category and no attribute ("hung", "sleeps", "left");
    None when there is none. The clause describes the object; it never names its head."""
    wn = get_wordnet()
    if wn is None:
        return None
    for i in range(1, len(tokens) - 1):
        opener = tokens[i] in CLAUSE_OPENERS or _person(wn, tokens[i])  # "the mug mum hung"
        if not opener or tokens[i - 1] == ",":
            continue
        if not _after_category(tokens, i) and not (tokens[i] in CLAUSE_SUBJECTS and _a_thing(tokens[i - 1])):
            continue  # "the keys I left behind": a thing WordNet knows, then a subject pronoun
        if any(t not in _MODIFIERS and not V.canonical(t) and wn.verb_bases(t) for t in tokens[i + 1 : i + 4]):
            return i
    return None


def _person(wn, word: str) -> bool:
    """A bare noun naming a person or an animal first ("mum", "dad", "cat"), no category: the
    subject of a reduced relative clause ("the picture dad painted")."""
    if V.canonical(word) or not word.isalpha():
        return False
    files = O.lexfiles(wn, word)
    # "mum": a flower first, a person second; "computer": a machine first, never a subject here
    return bool(files) and files[0] != 6 and (O.PERSON in files[:2] or files[0] == 5)


def _a_thing(word: str) -> bool:
    """A noun WordNet reads as a concrete thing ("keys", "charger"), no closed-class word."""
    return word.isalpha() and word not in C.FUNCTION_WORDS and bool(O.concrete(V.singular_phrase(word)))


def _unknown_noun(word: str) -> bool:
    """A word WordNet does not know at all, no closed-class word: in noun position, a noun ("the
    whiteboard that ...")."""
    wn = get_wordnet()
    if not word.isalpha() or word in C.FUNCTION_WORDS or wn is None or wn.is_noun(word) or wn.verb_bases(word):
        return False
    return not wn.is_adjective(word)


def _after_category(tokens: list[str], i: int) -> bool:
    """Whether the words right before ``tokens[i]`` end with a category's name."""
    return any(V.canonical(" ".join(tokens[j:i])) for j in range(max(0, i - L.MAX_ALIAS_WORDS), i))


MAX_BEFORE_NOUN = 3  # words between a determiner and its noun ("the big steel appliance that ...")


def _after_object(tokens: list[str], i: int) -> bool:
    """Whether the words right before ``tokens[i]`` end with a noun phrase that names an object:
    a category's name, or a determiner and then, at most ``MAX_BEFORE_NOUN`` words on, a noun WordNet reads as a
    concrete thing ("the drawer where", "a rack that": "drawer" is no category, but an object), or
    that noun first (the sentence's wrapper and article already cut: "rack that holds")."""
    if _after_category(tokens, i):
        return True
    if i < 1 or not (_a_thing(tokens[i - 1]) or _unknown_noun(tokens[i - 1])):
        return False
    if i == 1:
        return True
    start = next((k for k in range(i - 2, max(-1, i - 2 - MAX_BEFORE_NOUN), -1) if tokens[k] in DETERMINERS), None)
    return start is not None and not any(t in RELATIVES or t in PRONOUNS for t in tokens[start + 1 : i])


def _cut_relative_clause(tokens: list[str]) -> tuple[list[str], list[str]]:
    """(the noun phrase without its reduced relative clause, [the clause's words] or []); a
    clause a relative pronoun opens after a category is cut too ("the book that fell": "fell" is
    no head, WordNet's animal skin aside), its words kept but for auxiliaries, fillers and other
    closed-class words ("the mug that is", "... that is the highest of them all": nothing to note)."""
    at = _relative_clause(tokens)
    if at is not None:
        return tokens[:at], [" ".join(tokens[at:])]
    for i in range(1, len(tokens)):
        if (tokens[i] in RELATIVES or tokens[i] == "where") and _after_object(tokens, i):  # "where we keep"
            clause = [t for t in tokens[i + 1 :] if t not in _AUXILIARIES | FILLERS | _DEGREE]
            if clause[-1:] == ["one"]:  # "that is not the white one": the colour it is not
                clause = [t for t in clause[:-1] if t not in DETERMINERS]
            if clause and set(clause) <= _ATTRIBUTE_WORDS | NEGATORS and set(clause) & _ATTRIBUTE_WORDS:
                return tokens[:i] + clause, []  # "the mug that is (not) white": the target's colour
            said = [t for t in tokens[i + 1 :] if t not in _AUXILIARIES | FILLERS | RELATIVES | DETERMINERS]
            said = [t for t in said if t != "," and t not in PRONOUNS and (t not in C.FUNCTION_WORDS or t in NEGATORS)]
            said = [] if all(t in NEGATORS for t in said) else said  # "the mug that is not": nothing said
            return tokens[:i], [" ".join(said)] if said else []  # "the chair that's not broken": "not broken"
    return tokens, []


def parse_np(tokens: list[str]) -> ParsedTarget | None:
    """Head category, attributes, count and modifier rooms of one noun phrase; None for a bare pronoun."""
    same, other = any(t in SAME for t in tokens), any(t in OTHER for t in tokens)
    tokens = _until_terminator(tokens)
    tokens, detail = _cut_relative_clause(tokens)  # "my mum hung": noted, not searched
    at = next((k for k, t in enumerate(tokens) if _count(tokens, k) is not None), None)
    count = _count(tokens, at) if at is not None else None
    negated = "no" in tokens or count == 0  # "with 0 books" is "with no books"
    count = count or None
    attrs = TargetAttributes()
    keep = {_noun_filler(tokens), *_compound_fillers(tokens)}
    tok = [
        t
        for k, t in enumerate(tokens)
        if k in keep or (t not in DETERMINERS | FILLERS | SAME | OTHER and t != "," and k != at)
    ]
    tok, of_rest = _split_of(_made_of(tok, attrs))
    if not tok or all(t in PRONOUNS | NEGATORS for t in tok):
        has_any = same or other or tok or attrs.material
        return ParsedTarget(name="", known=False, attributes=attrs, same=same, other=other) if has_any else None
    used = [False] * len(tok)
    best = _head_span(tok)
    rooms = _modifier_rooms(tok, best, used)
    after = [t for k, t in enumerate(tok) if k >= best[0] + best[1] and not used[k]] if best else []
    # a personal pronoun opens a reduced relative clause ("the chair I sat on", "the mug you gave me"):
    # nothing from it on is part of the noun phrase's head
    after = after[: next((i for i, t in enumerate(after) if t in CLAUSE_SUBJECTS), len(after))]
    if any((_is_head_noun(t) and O.concrete(t) and not O.abstract(t)) or _read_as_object(t) for t in after):
        best = None  # "towel rack": a noun of a thing follows the category, so it is the head
    best, lemma = _lemma_span(tok, best, used)
    if best:
        used[best[0] : best[0] + best[1]] = [True] * best[1]
    rest = _read_attributes(tok, used, attrs)
    resolution = None
    if best:
        name, known = best[2], True
        compound = _known_head_compound(tok, best, rest)
        if compound is not None:  # "wing chair": an armchair; "night table": a nightstand
            name, resolution = compound.category, compound
            if not compound.head:  # the compound is one name: its modifier is no attribute
                rest = [k for k in rest if k != best[0] - 1]
        said = [tok[k] for k in rest if tok[k] not in QUANTITY and not _same_name(tok[k], name)]
        attrs.other = attrs.other + said + of_rest + detail
    else:
        words = [tok[k] for k in rest] + lemma
        # "a red thing", "the small item": the light noun names nothing, "red" or "small" neither
        pronoun = any(t in PRONOUNS | LIGHT_NOUNS for t in tokens)
        if not words and not pronoun:  # "the light": the only noun was read as a modifier
            words = [tok[-1]]
            for f in ("color", "size", "material"):
                if getattr(attrs, f) in (tok[-1], L.MATERIALS.get(tok[-1])):
                    setattr(attrs, f, None)
            attrs.other = [o for o in attrs.other if o != tok[-1]]
        if not words:  # a pronoun or a light noun with its description ("the red one", "a small item")
            text = " ".join(tokens)
            return ParsedTarget(name="", known=False, attributes=attrs, same=same, other=other, rooms=rooms, text=text)
        words = _head_words(words, attrs)
        while len(words) > 1 and O.participle(words[-1]) and O.concrete(V.singular_phrase(words[-2])):
            detail = [words.pop(), *detail]  # "the guitar propped against the wall": a participle
        placed = any(t in NOUN_POSITION or t.isdigit() for t in tokens)  # "the counted": a noun's place
        name, known, resolution = _unknown_head(words[-2:], placed)
        # words before the head stay attributes ("cooking" range), unless the compound is one name
        kept = words[:-1] if resolution is not None and resolution.head else words[:-2]
        if resolution is not None and resolution.word == words[-1]:  # only the last word was read
            kept = words[:-1]
        kept = [w for w in kept if w not in QUANTITY and not _same_name(w, name)]  # "fridge-freezer"
        attrs.other = attrs.other + kept + of_rest + detail
    return ParsedTarget(
        name=name,
        known=known,
        attributes=attrs,
        rooms=rooms,
        same=same,
        other=other,
        text=" ".join(tokens),
        negated=negated,
        count=count,
        resolution=resolution,
    )


def _lemma_span(
    tok: list[str], best: tuple[int, int, str] | None, used: list[bool]
) -> tuple[tuple[int, int, str] | None, list[str]]:
    """(the head span left, the compound said as one lemma): "toilet paper" (a material word ending
    a compound WordNet knows: no head category), "wax light" (a colour word ending a compound that
    names an object: a candle); its tokens are marked in ``used``."""
    if best and best[0] + best[1] == len(tok) - 1 and _compound_lemma(tok[best[0] :]):
        used[best[0] :] = [True] * (len(tok) - best[0])
        return None, tok[best[0] :]
    if not best and len(tok) > 1 and tok[-1] in _MODIFIERS and _object_compound(tok[-2:]):
        used[-2:] = [True, True]
        return best, tok[-2:]
    return best, []


def _modifier_rooms(tok: list[str], best: tuple[int, int, str] | None, used: list[bool]) -> list[str]:
    """Room words of ``tok`` read as modifiers ("the kitchen sink" names the kitchen), unless they
    are the head span ``best`` itself; marks their tokens in ``used``."""
    rooms: list[str] = []
    i = 0
    while i < len(tok):
        n = _match_room(tok, i)
        if n and not (best and best[0] <= i < best[0] + best[1]):
            rooms.append(" ".join(tok[i : i + n]))
            used[i : i + n] = [True] * n
            i += n
        else:
            i += 1
    return rooms


def _count(tokens: list[str], k: int) -> int | None:
    """The count ``tokens[k]`` says ("two", "3", "100000"; "zero" / "0" is 0), None for another
    word or for the number of a room ("bedroom 2"). Any number is read: a count no scene can
    hold is refused by the planner (``finder.limits.MAX_COUNT``), never dropped."""
    t = tokens[k]
    if t in NUMBER_WORDS:
        return NUMBER_WORDS[t]
    if t in {"zero", "0"} or (t.isdigit() and t != "1" and not (k and V.room_type(tokens[k - 1]))):
        return int(t)
    return None


# filler verbs that are also the head noun of a compound ("tv stand", "hat stand", "chess set")
NOUN_FILLERS = {"stand", "stands", "set", "sets", "rest", "rests"}


def _noun_filler(tokens: list[str]) -> int | None:
    """Index of a last word that reads as a filler verb but is the compound's head noun ("the tv
    stand", "the hat stand", "the bedside stand pushed": the compound names a category, and filler
    words may follow it) or a thing's noun after a determiner ("the stand"), else None ("where
    does it stand")."""
    end = len(tokens)
    while end > 2 and tokens[end - 1] in FILLERS - NOUN_FILLERS:
        end -= 1
    tokens = tokens[:end]
    if not tokens or tokens[-1] not in NOUN_FILLERS:
        return None
    prev = tokens[-2] if len(tokens) > 1 else "the"  # the sentence's article already cut ("the stand")
    if prev in DETERMINERS and _a_thing(tokens[-1]):  # "the stand where the tv is": a noun after "the"
        return len(tokens) - 1
    if prev in DETERMINERS | FILLERS | PRONOUNS | NEGATORS or prev in L.RELATIONS:
        return None
    compound = f"{prev} {tokens[-1]}"
    if V.canonical(compound) or _compound_lemma([prev, tokens[-1]]):  # "the music stand": WordNet's noun
        return len(tokens) - 1
    res, prev_cat = L.resolve_noun(compound), V.canonical(prev)
    if res is None or (prev_cat and prev_cat not in res.category):  # "where does the lamp stand"
        return None
    return len(tokens) - 1


def _known_head_compound(tok: list[str], best: tuple[int, int, str], rest: list[int]) -> L.Resolution | None:
    """The reading of a known category with the unknown noun right before it, where that
    compound names another category ("wing chair" -> armchair, "night table" -> nightstand,
    "swivel chair" -> office chair); None when it is just the head's category."""
    k = best[0] - 1
    if k < 0 or k not in rest or tok[k] in QUANTITY or not _is_head_noun(tok[k]):
        return None
    res = L.resolve_noun(" ".join(tok[k : best[0] + best[1]]))
    return res if res is not None and res.category != best[2] else None


def _head_words(words: list[str], attrs: TargetAttributes) -> list[str]:
    """The words an unknown head is read from: no quantity word first ("pair of slippers"), no
    adjective said after a known object (``_describes_after``: "the book (lying) flat" keeps
    "flat" as an attribute)."""
    if words[0] in QUANTITY and len(words) > 1:
        words = words[1:]
    after: list[str] = []
    while _describes_after(words):  # "my soup real quick": both adjectives said after the soup
        after.insert(0, words.pop())
    attrs.other.extend(after)
    return words


def _describes_after(words: list[str]) -> bool:
    """Whether the last of a noun phrase's words is an adjective said after an object ("the book
    flat on the table", "the door ajar", "my soup real quick"), not the head of a compound: WordNet
    knows it as an adjective, it names no category itself and no thing (its first noun sense, if
    any, is none: "quick"), the word before it (or the one before an adjective run) is a category or
    a thing, and neither the vocabulary nor WordNet knows the two words as one name ("tv remote",
    "book light" stay whole)."""
    if len(words) < 2 or V.canonical(words[-1]) or _read_as_object(words[-1]):
        return False  # "the desk light": a light, read as an object itself
    wn, pair = get_wordnet(), " ".join(words[-2:])
    if wn is None or not wn.is_adjective(words[-1]) or wn.is_noun(pair) or V.canonical(pair):
        return False
    k = len(words) - 2
    while k > 0 and wn.is_adjective(words[k]) and not O.concrete(words[k]):  # "soup real quick"
        k -= 1
    if words[k] in C.FUNCTION_WORDS | O.PERSONAL or not (V.canonical(words[k]) or O.concrete(words[k])):
        return False  # "i looking": no object before the adjective
    return V.canonical(words[-2]) is not None or not O.concrete(words[-1])


def _said_singular(words: list[str]) -> str:
    """The phrase in the singular, unless WordNet's lemma of its last word is the plural itself and
    its singular no noun ("sunglasses", "scissors", "tongs": no "sunglasse" is looked for; "steps"
    are steps)."""
    wn = get_wordnet()
    last = words[-1] if words else ""
    if wn is not None and last.endswith("s") and wn.base_forms(last)[:1] == [last] and not wn.is_noun(V.singular(last)):
        return " ".join(V.singular(w) for w in words[:-1]) + (" " if len(words) > 1 else "") + words[-1]
    return V.singular_phrase(" ".join(words))


def _unknown_head(words: list[str], placed: bool = True) -> tuple[str, bool, L.Resolution | None]:
    """Name of a head the alias table does not know: a WordNet/similarity reading of the compound
    ("tea towel") or of its last word ("settee") unless the other words chose one of its senses
    (``lexicon.modifiers_choose_sense``), else the words themselves. A tentative reading (a
    coordinate term: "sideboard" may be a cabinet) keeps the words as the name. ``placed``: the
    phrase has a determiner or a number, so its head stands where a noun does (``_typo_reading``)."""
    phrase = _said_singular(words)
    if all(w in C.FUNCTION_WORDS for w in words):  # "to me" names nothing (WordNet's "tome" aside)
        return phrase, False, None
    if O.PERSONAL & set(words):  # "can you find the one": a clause's words, no noun to look up
        return phrase, False, None
    alone = [] if L.modifiers_choose_sense(words) else words[-1:]  # "display screen": not any screen
    wn = get_wordnet()
    if len(words) > 1 and wn is not None and wn.is_noun(" ".join(words)):
        alone = []  # "vacuum cleaner": a thing WordNet knows by the whole name, not any cleaner
    for cand in [" ".join(words), *alone] if len(words) > 1 else [words[0]]:
        res = L.resolve_noun(cand)
        if res is not None and res.tentative:  # the word first, the coordinate term in a later loop
            return V.singular_phrase(res.word), False, res
        if res is not None:
            return res.category, True, res
    if len(words) > 1 and wn is not None and wn.is_noun(" ".join(words)):
        return phrase, False, None  # "toilet roll": a thing WordNet knows by the whole name, no typo
    typo = _typo_reading(words[-1], placed)
    if typo is not None and typo.tentative:  # "cpus": a thing, looked for as itself first
        return V.singular_phrase(words[-1]), False, typo
    if typo is not None:  # "bali", "boo": a word, but no object
        return typo.category, True, typo
    return phrase, False, None


# the words the query said as names (``normalize.Normalized.names``), while it is parsed
_NAMES: ContextVar[frozenset[str]] = ContextVar("finder_said_names", default=frozenset())


def _typo_reading(word: str, placed: bool = True) -> L.Resolution | None:
    """A head noun that names no object the reader can read, as the object words one edit away
    (``spelling.nearest_objects``: "bali" -> ball, "plat" -> plant or plate, most common first):
    a likely typo that is itself a word, or one the pre-pass could not choose for. Never the
    reader's own words (``spelling.vocabulary_words``: closed-class, colour, relation, room and
    category words), a place, a word WordNet knows only as a verb or an adjective said where no
    determiner makes it a noun (``placed``: "might have slipped under", "it is woven"; "the counted
    in the kitchen" is a counter), or a word of fewer than ``spelling.MIN_TYPO_LETTERS`` letters. Where
    WordNet's first sense of the word is a thing ("cpus", "bow"), the reading is tentative: the
    word itself is looked for first (an object outside the vocabulary may be meant); so it is where
    any sense is a thing ("roll": a bread roll)."""
    if word in S.vocabulary_words() or word in READER_WORDS or word in L.GENERAL_WORDS or S.common_noun(word):
        return None  # the reader's own words, "stuff", and nouns people say as themselves ("time", "shirt")
    if word in _NAMES.get():  # "the Xbox", "my iPad": a name, looked for as said
        return None
    if O.place_word(word) or O.dwelling(word):
        return None
    if not placed and (O.verb_only(word) or O.adjective_only(word)):  # "slipped", "woven": no noun mistyped
        return None
    near = S.nearest_objects(word)
    if not near:
        return None
    wn = get_wordnet()
    files = O.lexfiles(wn, word) if wn is not None else []
    thing = any(f in O.THINGS for f in files)  # "roll": a bread roll, a roll of paper too
    why = "a word, but no object" if S.is_known(word) else "no word the reader knows"
    cats = [c for _, c in near]
    return L.Resolution(word, cats[0], f"{L.TYPO_SOURCE}: {why}", others=tuple(cats[1:]), tentative=thing)


def strip_lead(tok: list[str]) -> list[str]:
    """Drop the polite or indirect wrapper ("could you find", "where did I leave", "this is"); a
    sentence opening with "at" opens with a place ("at the back of the room, the cabinet")."""
    if tok[:1] == ["at"]:
        return tok
    while tok and (tok[0] in LEAD or (tok[0] == "left" and len(tok) > 1 and tok[1] in DETERMINERS | {"it", "them"})):
        tok = tok[1:]
    return tok


def _negated(attrs: TargetAttributes) -> TargetAttributes:
    """Attributes said after "not" ("not the white one", "not the big mug"): the colour becomes
    the one the target is not; a size or material a detail ("not big")."""
    other = [*attrs.other, *(f"not {v}" for v in (attrs.size, attrs.material) if v)]
    return TargetAttributes(not_color=attrs.color or attrs.not_color, other=other)


NOUN_POSITION = DETERMINERS | {"which", "what", "whichever"}  # a noun follows: "which flora is the tallest"


def _same_name(word: str, name: str) -> bool:
    """Whether a modifier names the target's own category ("the fridge-freezer", "the
    wardrobe/closet"): said twice, no detail of it."""
    return V.canonical(word) is not None and V.canonical(word) == V.canonical(name)


def _not_an_object(np_: ParsedTarget) -> str | None:
    """Why the phrase ``np_`` names no object (``objecthood.not_an_object``), None when it does
    or when it is a pronoun (the context resolves it)."""
    if not np_.name:
        return None
    after = _after_determiner(np_)
    return O.not_an_object(np_.name, known=np_.known, resolved=np_.resolution is not None, after_determiner=after)


def _after_determiner(np_: ParsedTarget) -> bool:
    """Whether the phrase was said in noun position: a determiner (or "which") at most three
    words before its head ("the big blue phne"; not "show me the one": no determiner before "me")."""
    words, head = np_.text.split(), np_.name.split()[-1:]
    at = max((i for i, w in enumerate(words) if [V.singular_phrase(w)] == head or [w] == head), default=None)
    return at is not None and any(t in NOUN_POSITION for t in words[max(0, at - 3) : at])


def _merge_attributes(into: TargetAttributes, extra: TargetAttributes) -> None:
    for f in ("color", "not_color", "size", "material"):
        if getattr(into, f) is None and getattr(extra, f) is not None:
            setattr(into, f, getattr(extra, f))
    into.other.extend(o for o in extra.other if o not in into.other)
