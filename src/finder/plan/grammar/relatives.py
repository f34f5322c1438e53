"""Relative clauses opened by a preposition and "which" ("the table on which the lamp sits", "the
drawer in which the spoons are", "the shelf on top of which is a plant"): said again in the
stranded form the reader measures ("the table the lamp sits on"), where the target bears the
inverse relation to the clause's object (the table holds the lamp; ``parse.clauses._object_relative``)."""

from __future__ import annotations

from finder.language import relations as R
from finder.language.purpose import COPULAS
from finder.plan.grammar.words import _DETS

RELATIVES = frozenset({"which", "whom"})
CLAUSE_ENDS = frozenset({",", "and", "but", "."})
LONGEST = max(len(w.split()) for w in R.WORDS)


def _phrase_before(tok: list[str], i: int) -> int | None:
    """Where the longest relation phrase ending just before ``tok[i]`` starts, else None."""
    for n in range(min(LONGEST, i), 0, -1):
        if " ".join(tok[i - n : i]) in R.WORDS and R.inverse(R.WORDS[" ".join(tok[i - n : i])]) is not None:
            return i - n
    return None


def pied_piped(tok: list[str]) -> list[str]:
    """The tokens with a "<relation> which <clause>" after a noun said as "<clause> <relation>"
    ("there is / are" dropped: "the table on which there are two cups" -> "the table the two cups
    are on"; "the shelf on top of which is a plant" -> "the shelf a plant is on top of"); others left."""
    for i, t in enumerate(tok):
        start = _phrase_before(tok, i) if t in RELATIVES and i > 1 else None
        if start is None or start < 1 or tok[start - 1] in _DETS:
            continue
        end = next((k for k in range(i + 1, len(tok)) if tok[k] in CLAUSE_ENDS), len(tok))
        clause = tok[i + 1 : end]
        if clause[:1] == ["there"] and clause[1:2] and clause[1] in COPULAS:
            clause = [*clause[2:], clause[1]]  # "there are two cups" -> "two cups are"
        elif clause[:1] and clause[0] in COPULAS:
            clause = [*clause[1:], clause[0]]  # "is a plant" -> "a plant is"
        if len(clause) < 2:
            continue
        if clause[0] not in _DETS:
            clause = ["the", *clause]  # "two cups are": a determiner opens the clause's object
        return [*tok[:start], *clause, *tok[start:i], *tok[end:]]
    return tok
