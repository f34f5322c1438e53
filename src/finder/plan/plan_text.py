"""The rule planner's notes and specs from the parse: relation and ranking texts, the ranking and
group specs, the parse's notes (readings, details no stage checks, purposes, choices), phrase and
budget helpers."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from finder.language import chat as C
from finder.language import lexicon as L
from finder.language import vocab as V
from finder.language.kinds import general_kinds
from finder.language.wordnet import get_wordnet, missing_reason
from finder.plan import grammar as G
from finder.plan.parse import ParsedQuery, ParsedRanking, ParsedTarget
from finder.state import (
    GroupSpec,
    RankingSpec,
    RelationSpec,
)

if TYPE_CHECKING:
    pass


# the target's details no stage measures (``TargetAttributes.other``: parts, texture, "made of oak")
UNVERIFIABLE = "no stage checks them: unknown evidence, never a contradiction, asked of a VLM verifier"


def _relation_text(rel: RelationSpec, name: str) -> str:
    """ "near table", "not on shelf", "near chair (count 2)": a relation as the goals state it."""
    return f"{'not ' if rel.negated else ''}{rel.type} {name}" + (f" (count {rel.count})" if rel.count else "")


def _ranking_text(r: RankingSpec) -> str:
    """ "tallest (height max)", "second from (distance min to door, index 2)"."""
    extra = [f"to {r.reference}"] if r.reference else []
    extra += [f"index {r.index}"] if r.index > 1 else []
    extra += [f"of {r.group}"] if r.group else []
    return f"{r.word} ({r.quantity} {r.order}{''.join(' ' + e for e in extra)})"


def _ranking_spec(r: ParsedRanking | None) -> RankingSpec | None:
    if r is None:
        return None
    ref = r.reference.name if r.reference is not None else None
    order: Literal["max", "min"] = "max" if r.order == "max" else "min"
    return RankingSpec(
        form=r.form, quantity=r.quantity, order=order, reference=ref, index=r.index, group=r.group, word=r.word
    )


def _group_spec(parsed: ParsedQuery) -> GroupSpec | None:
    """The membership the group words say ("one of the twin lamps": a pair; ``G.cut_group``)."""
    g = parsed.group
    if g is None or g.kind not in ("pair", "group", "only"):
        return None
    kind: Literal["pair", "group", "only"] = g.kind  # type: ignore[assignment]
    return GroupSpec(kind=kind, size=g.size if kind != "only" else None, strict=g.strict, word=g.word)


def _group_notes(parsed: ParsedQuery) -> list[str]:
    """How the group words were read, and a group ranking that another ranking displaced."""
    g = parsed.group
    if g is None:
        return []
    notes = []
    if g.rank is not None and parsed.ranking is not None and parsed.ranking.word != g.rank.word:
        notes.append(f"group word {g.rank.word!r} not applied: ranked {parsed.ranking.word!r}")
    if g.kind is None and g.rank is None:
        notes.append(f"read {g.word!r}: any of them answers")
    elif g.kind in ("pair", "group"):
        size = f"{g.size}" if g.size else "two or more"
        hint = "" if g.strict else " (a hint: never a contradiction)"
        notes.append(f"read {g.word!r}: one of a group of {size} of its kind, any member answers{hint}")
    elif g.kind == "only":
        notes.append(f"read {g.word!r}: the one that fits (a second one that fits is an ambiguity)")
    return notes


def _parse_notes(parsed: ParsedQuery) -> list[str]:
    """What the parser decided that a reader of the plan should know: synonym readings, spelling
    corrections and chat words ignored, the sentences it could not apply, a missing WordNet when a
    head noun stayed unknown, the kinds a general noun names."""
    notes = [res.describe() for res in parsed.resolutions if res.source != "alias"]
    if parsed.corrections:  # the reader's pre-pass (``language.normalize``): spelling, text-speak
        notes.append("read " + ", ".join(f"{a} -> {b}" for a, b in parsed.corrections))
    if parsed.dropped:
        notes.append("ignored " + " ".join(repr(w) for w in parsed.dropped) + " (chat, not the description)")
    notes += parsed.notes
    notes += _group_notes(parsed)
    said = parsed.primary.name if parsed.primary is not None else ""
    kinds = sorted(general_kinds(said)) if said else []
    if kinds:  # "the appliance next to the fridge": any appliance answers
        notes.append(f"{said!r} names a kind: any of {', '.join(kinds)} answers (WordNet)")
    if parsed.primary is not None and parsed.primary.attributes.other:  # "it has a glass top", "with drawers"
        notes.append(f"unverifiable: {', '.join(parsed.primary.attributes.other)} ({UNVERIFIABLE})")
    unknown = [t.name for t in [parsed.primary, *parsed.supports] if t is not None and t.name and not t.known]
    reason = missing_reason() if unknown else None
    if reason:
        notes.append(f"{reason} (unknown: {', '.join(unknown)})")
    return notes


def _purpose_text(np_: ParsedTarget) -> str:
    """The purpose phrase the primary was read from ("something to sit on"), else ""."""
    res = np_.resolution
    return res.word if res is not None and res.source.startswith("purpose") else ""


def _purpose(np_: ParsedTarget) -> list[str]:
    """The further categories a purpose reading found ("a place to lie down": bed, then sofa):
    they serve as well as the first, so they are searched with it (``TargetSpec.any_of``), not
    in turn as the other readings of a word are."""
    res = np_.resolution
    return list(res.others) if res is not None and res.source.startswith("purpose") else []


def said_word(np_: ParsedTarget, name: str) -> str:
    """The query's own word for ``np_`` where the reader read it as another category than the
    name searched ("rack" as shelf, "crate" as box: ``TargetSpec.said``); "" for a word that is the
    name itself, a phrase of the name's own set, a typo corrected ("lapm"), a purpose phrase, or
    a word looked for as itself first (a tentative reading: its name is the word)."""
    res = np_.resolution
    if res is not None and res.source.startswith("purpose"):
        return ""
    if res is None or res.tentative or res.source.startswith(L.TYPO_SOURCE):
        return compound_said(np_, name)
    wn = get_wordnet()
    lemmas = wn.spellings(res.word) if wn is not None else []  # "bookshelves" -> bookshelf
    word = lemmas[0].replace("_", " ") if lemmas else V.singular_phrase(res.word)
    if not word or V.canonical(word) is not None or word == V.singular_phrase(name):
        return compound_said(np_, name)
    return "" if _own_phrase(word, name) else word


def _own_phrase(word: str, name: str) -> bool:
    return word == V.singular_phrase(name) or word in {V.singular_phrase(p) for p in L.phrases_for(name)}


def compound_said(np_: ParsedTarget, name: str) -> str:
    """The words the query named the object by where the name searched is another word or its head
    alone ("bin" for trash can, "kitchen cabinet" for cabinet, "computer tower" for tower, "toilet
    paper holder"): the head as said and the nouns right before it (no colour, size, state, side or
    ranking word); "" where that is the name or one of its own phrases."""
    words, want = V.normalize(np_.text).split(), V.canonical(name) or name
    spans = [(i, n) for i in range(len(words)) for n in (3, 2, 1) if V.canonical(" ".join(words[i : i + n])) == want]
    spans += [(i, 1) for i, w in enumerate(words) if w == name.split()[-1] or V.singular_phrase(w) == name.split()[-1]]
    wn = get_wordnet()
    if not spans or wn is None:
        return ""
    at, n = max(spans, key=lambda s: (s[0] + s[1], s[1]))  # the head said last ("the trash bin")
    k = at
    while k > 0 and _modifier_noun(wn, words[k - 1]) and _named_part(wn, words, k - 1):
        k -= 1
    phrase = V.singular_phrase(" ".join(words[k : at + n]))
    return "" if _own_phrase(phrase, name) else phrase


_NOT_MODIFIERS = frozenset({*L.COLORS, *L.COLOR_MODIFIERS, *L.SIZES, *L.STATES, *G.SIDES, *G.SUPERLATIVES, *G.ORDINALS})


def _modifier_noun(wn, word: str) -> bool:
    """Whether ``word`` before a head is a noun of its compound ("kitchen", "computer", "paper")."""
    if not word.isalpha() or word in _NOT_MODIFIERS or word in C.FUNCTION_WORDS or word in L.DETERMINERS:
        return False
    senses = wn.senses(word).offsets
    if not senses or wn.is_adjective(word) or wn.synset(senses[0]).lexfile in _OWNERS:
        return False  # "sarah's mug", "the cat's bowl": an owner, no part of the name
    return True


def _named_part(wn, words: list[str], k: int) -> bool:
    """Whether ``words[k]`` belongs to the name: any noun but a material, which only as part of a
    compound WordNet knows ("toilet paper", "paper towel"; "the leather couch" is a couch)."""
    w = words[k]
    if w not in L.MATERIALS:
        return True
    return wn.is_noun(f"{w} {words[k + 1]}") or (k > 0 and wn.is_noun(f"{words[k - 1]} {w}"))


_OWNERS = frozenset({5, 18})  # WordNet's noun.animal and noun.person


def _choice_names(parsed: ParsedQuery, primary: str) -> list[str]:
    """The categories of the other objects a choice question offers (``ParsedQuery.choices``),
    each read as the primary is (an unknown head through its WordNet resolution), without the
    primary's own category."""
    out: list[str] = []
    for c in parsed.choices:
        name = c.resolution.category if c.resolution is not None else c.name
        if name and name != primary and V.canonical(name) != V.canonical(primary) and name not in out:
            out.append(name)
    return out


def _distinct(phrases: list[str]) -> list[str]:
    out: list[str] = []
    for p in phrases:
        p = " ".join(p.split())
        if p and p.lower() not in {o.lower() for o in out}:
            out.append(p)
    return out


def _split(total: int, weights: list[float]) -> list[int]:
    """Integer shares of ``total`` proportional to ``weights`` (largest remainder, deterministic)."""
    if not weights:
        return []
    w = np.asarray(weights, dtype=float)
    w = np.ones_like(w) if w.sum() <= 0 else w
    raw = total * w / w.sum()
    base = np.floor(raw).astype(int)
    for i in np.argsort(-(raw - base), kind="stable")[: total - base.sum()]:
        base[i] += 1
    return base.tolist()
