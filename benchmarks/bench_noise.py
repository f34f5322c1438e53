"""Benchmark: does the query reader survive noise? Parse level only (no scene, a few seconds).

Run::

    FINDER_CACHE=/tmp/fc python benchmarks/bench_noise.py
    FINDER_CACHE=/tmp/fc python benchmarks/bench_noise.py --suite household-v1-v1 --clean heldout-v1 --seed 1

Two figures:

1. *clean queries unchanged*: for every query of the ``--suite`` and ``--clean`` suites (basic
   ``queries.jsonl`` and ``spatial_queries.jsonl``), whether the reader's pre-pass
   (``finder.language.normalize``) changed the text, and whether the parse changed (compared
   with the parse of the raw text, the pre-pass switched off); the target is 0 parses changed;
2. *agreement under noise*: for the spatial queries of ``--suite``, each perturbation below is
   made mechanically and the perturbed query's parse is compared with the clean query's: the
   target category and its relations (landmark, relation, negation), and "full" (also
   attributes, rooms, floors, ranking, primary relation). Printed with the reader on and off.

The perturbations are generated here, independently of the reader's tables
(``finder.language.chat``): the opener, sign-off and text-speak lists below are this file's own,
written apart from the reader's, and the typos are random character edits from a seeded RNG:

- ``typo``: one random edit (insert, delete, substitute, swap two neighbours) of a letter of the
  target's head noun as the query says it (the last word of the clean parse's target phrase);
- ``opener``: a chat opener from ``OPENERS`` before the query;
- ``signoff``: a sign-off from ``SIGNOFFS`` after it;
- ``textspeak``: this file's contraction and texting rewrites (``REWRITES``) where one applies,
  else a texting request from ``REQUESTS`` before the query;
- ``question``: the query as a question from ``QUESTIONS`` (only queries that are a bare noun
  phrase: starting with "the" / "a");
- ``opener_b`` / ``signoff_b``: the same with ``OPENERS_B`` / ``SIGNOFFS_B``, lists written after
  the reader's tables were last changed (out of sample; ``OPENERS`` / ``SIGNOFFS`` were looked at
  while the reader was built);
- ``all``: typo, text-speak, opener and sign-off together.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import string
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault(
    "FINDER_TEXT_SIMILARITY", "lexical"
)  # WordNet readings without MiniLM: fast, the same on both sides

import finder.plan.parse as P  # noqa: E402
from finder.language.normalize import Normalized  # noqa: E402

OPENERS = [
    "hey there,",
    "okay, um,",
    "so, uh,",
    "right then,",
    "hmm, ok,",
    "alright so",
    "quick one:",
    "oh and",
    "well then,",
    "so like,",
    "ok listen,",
    "hi again!",
    "erm, sorry,",
    "yo,",
]
SIGNOFFS = [
    "cheers",
    "thanks!",
    "ta",
    "cheers mate",
    "thank you so much",
    "thx",
    "if you don't mind",
    "ty",
    "thanks in advance",
    "much appreciated",
    "lol",
    "please and thank you",
]
# a second pair of lists, written after the reader's tables were last changed and never used to
# change them: ``opener_b`` / ``signoff_b`` are the out-of-sample figures (``OPENERS`` and
# ``SIGNOFFS`` above were the lists the reader's tables were checked against while it was built)
OPENERS_B = [
    "umm okay,",
    "hiya, so",
    "oh hey,",
    "alrighty then,",
    "ok cool,",
    "sorry to bother you, but",
    "er, hang on,",
    "good afternoon!",
    "look,",
    "righto,",
]
SIGNOFFS_B = [
    "ta very much",
    "cheers!",
    "thanks heaps",
    "thank u",
    "nice one",
    "you're a star",
    "thanks love",
    "ty!",
    "appreciate it",
    "thx mate",
]
REWRITES = [
    (r"\bwhere is\b", "where's"),
    (r"\bwhat is\b", "whats"),
    (r"\bthat is\b", "thats"),
    (r"\bit is\b", "it's"),
    (r"\bis not\b", "isnt"),
    (r"\bdo not\b", "dont"),
    (r"\bI am\b", "im"),
    (r"\byour\b", "ur"),
    (r"\byou\b", "u"),
    (r"\bplease\b", "pls"),
    (r"\bwant to\b", "wanna"),
    (r"\bgoing to\b", "gonna"),
    (r"\b([a-z]+) is\b", r"\1's"),
]
REQUESTS = ["can u find", "where's", "i wanna find", "pls find", "could u show me", "need u to find"]
QUESTIONS = [
    "where'd {} go?",
    "do we have {}?",
    "which one is {}?",
    "is there {}?",
    "have you seen {}?",
    "where has {} got to?",
    "any idea where {} is?",
]


def load(cache: Path, suite: str, names: tuple[str, ...]) -> list[dict]:
    rows = []
    for f in sorted((cache / "suites" / suite).glob("*/*.jsonl")):
        if f.name in names:
            rows += [json.loads(line) for line in f.read_text().splitlines() if line.strip()]
    return rows


def raw_parse(query: str) -> P.ParsedQuery:
    """The parse with the reader's pre-pass switched off."""
    real = P.normalize
    P.normalize = lambda q, *_: Normalized(q)
    try:
        return P.parse_query(query)
    finally:
        P.normalize = real


def signature(p: P.ParsedQuery, full: bool) -> tuple:
    t = p.primary
    rels = sorted((s.name, s.relation or "", s.negated) for s in p.supports)
    sig: tuple = (t.name if t else None, tuple(rels))
    if full:
        a = t.attributes if t else None
        r = p.ranking
        rank = (r.quantity, r.order, r.index, r.reference.name if r.reference else None) if r else None
        attrs = (a.color, a.size, a.material) if a else None
        sig += (attrs, tuple(p.hard_rooms), tuple(map(str, p.floors)), rank, str(p.primary_relation))
    return sig


def typo(word: str, rng: random.Random) -> str:
    """One random edit of a letter of ``word``."""
    letters = string.ascii_lowercase
    i = rng.randrange(len(word))
    kind = rng.choice(["insert", "delete", "substitute", "swap"] if len(word) > 1 else ["insert", "substitute"])
    if kind == "insert":
        return word[:i] + rng.choice(letters) + word[i:]
    if kind == "delete":
        return word[:i] + word[i + 1 :]
    if kind == "substitute":
        return word[:i] + rng.choice([c for c in letters if c != word[i]]) + word[i + 1 :]
    i = min(i, len(word) - 2)
    return word[:i] + word[i + 1] + word[i] + word[i + 2 :]


def typo_target(query: str, clean: P.ParsedQuery, rng: random.Random) -> str | None:
    """The query with one typo in the last word of the target's phrase (None: no such word)."""
    words = [w for w in (clean.primary.text.split() if clean.primary else []) if w not in P.READER_WORDS]
    if not words:
        return None
    head = words[-1]  # the head noun: the phrase's last word that is not one of the grammar's
    spans = [m for m in re.finditer(r"[A-Za-z]+", query) if m.group().lower() == head]
    if not spans:
        return None
    m = spans[-1]
    return query[: m.start()] + typo(m.group(), rng) + query[m.end() :]


def textspeak(query: str, rng: random.Random) -> str | None:
    """``REWRITES`` where one applies; else a ``REQUESTS`` lead-in before a bare noun phrase (None:
    neither, as a request before "I'm looking for ..." would be two requests)."""
    out = query
    for pattern, repl in REWRITES:
        out = re.sub(pattern, repl, out, flags=re.IGNORECASE)
    if out != query:
        return out
    return f"{rng.choice(REQUESTS)} {query[:1].lower()}{query[1:]}" if re.match(r"(?i)(the|a|an) ", query) else None


def question(query: str, rng: random.Random) -> str | None:
    q = query.strip().rstrip(".!?")
    if not re.match(r"(?i)(the|a|an) ", q):
        return None
    return rng.choice(QUESTIONS).format(q[:1].lower() + q[1:])


def perturbations() -> dict[str, Callable[[str, P.ParsedQuery, random.Random], str | None]]:
    def everything(q: str, c: P.ParsedQuery, r: random.Random) -> str | None:
        t = typo_target(q, c, r)
        t = textspeak(t, r) or t if t is not None else None
        return None if t is None else f"{r.choice(OPENERS)} {t[:1].lower()}{t[1:].rstrip('.!?')}, {r.choice(SIGNOFFS)}"

    return {
        "typo": typo_target,
        "opener": lambda q, c, r: f"{r.choice(OPENERS)} {q[:1].lower()}{q[1:]}",
        "signoff": lambda q, c, r: f"{q.rstrip('.!?')}, {r.choice(SIGNOFFS)}",
        "opener_b": lambda q, c, r: f"{r.choice(OPENERS_B)} {q[:1].lower()}{q[1:]}",
        "signoff_b": lambda q, c, r: f"{q.rstrip('.!?')}, {r.choice(SIGNOFFS_B)}",
        "textspeak": lambda q, c, r: textspeak(q, r),
        "question": lambda q, c, r: question(q, r),
        "all": everything,
    }


def clean_check(rows: list[dict]) -> None:
    """Figure 1: clean queries whose text / parse the reader changed."""
    text_changed, parse_changed = [], []
    for row in rows:
        q = row["query"]
        read = P.normalize(q, P.READER_WORDS)
        if read.text == q:
            continue
        text_changed.append(q)
        if signature(P.parse_query(q), True) != signature(raw_parse(q), True):
            parse_changed.append((q, read.text))
    print(
        f"clean queries: {len(rows)}; text changed by the reader: {len(text_changed)}; parse changed: {len(parse_changed)}"
    )
    for q, t in parse_changed[:20]:
        print(f"  PARSE CHANGED {q!r} -> {t!r}")
    for q in text_changed[:10]:
        print(f"  text changed (same parse) {q!r} -> {P.normalize(q, P.READER_WORDS).text!r}")


def agreement(rows: list[dict], seed: int, show: int) -> None:
    """Figure 2: agreement of perturbed parses with the clean ones, reader on and off."""
    print(f"\nagreement with the clean parse ({len(rows)} spatial queries, seed {seed}):")
    print(f"  {'perturbation':12} {'n':>5}  {'target+rel':>10} {'full':>6}   {'no reader':>9} {'full':>6}")
    for name, make in perturbations().items():
        rng = random.Random(f"{seed}:{name}")
        n = agree = agree_full = raw = raw_full = 0
        misses: list[str] = []
        for row in rows:
            q = row["query"]
            clean = P.parse_query(q)
            noisy = make(q, clean, rng)
            if noisy is None:
                continue
            n += 1
            got, off = P.parse_query(noisy), raw_parse(noisy)
            ok = signature(got, False) == signature(clean, False)
            agree += ok
            agree_full += signature(got, True) == signature(clean, True)
            raw += signature(off, False) == signature(clean, False)
            raw_full += signature(off, True) == signature(clean, True)
            if not ok and len(misses) < show:
                misses.append(f"    {noisy!r}: {signature(got, False)} vs {signature(clean, False)}")
        cells = [f"{100 * k / n:5.1f}%" if n else "  -  " for k in (agree, agree_full, raw, raw_full)]
        print(f"  {name:12} {n:5}  {cells[0]:>10} {cells[1]:>6}   {cells[2]:>9} {cells[3]:>6}")
        for line in misses:
            print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cache", default=os.environ.get("FINDER_CACHE", "/tmp/fc"))
    ap.add_argument("--suite", default="household-v1-v1", help="suite whose spatial queries are perturbed")
    ap.add_argument("--clean", nargs="*", default=["heldout-v1"], help="more suites for the clean check")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--show", type=int, default=0, help="print this many disagreements per perturbation")
    args = ap.parse_args()
    cache = Path(args.cache)
    both = ("queries.jsonl", "spatial_queries.jsonl")
    clean_check([r for s in [args.suite, *args.clean] for r in load(cache, s, both)])
    agreement(load(cache, args.suite, ("spatial_queries.jsonl",)), args.seed, args.show)


if __name__ == "__main__":
    main()
