"""Precision and recall of ``lexicon.resolve_noun`` on the synonym list (tests/support/synonym_cases.py).

    .venv/bin/python benchmarks/bench_synonyms.py            # WordNet only, then WordNet + MiniLM
    .venv/bin/python benchmarks/bench_synonyms.py --misses   # and every wrong or missing reading
    .venv/bin/python benchmarks/bench_synonyms.py --sweep    # MiniLM threshold/margin calibration

precision = correct readings / readings given; recall = correct readings / phrases that
should map. A phrase that should map to nothing and is read as a category counts against
precision. MiniLM runs only where it is installed (FINDER_TEXT_SIMILARITY=minilm).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.support.synonym_cases import CASES, Case  # noqa: E402

from finder.language import lexicon as L  # noqa: E402
from finder.language import senses as S  # noqa: E402


def score(cases: list[Case]) -> tuple[dict[str, float], list[str]]:
    given = correct = 0
    positives = sum(1 for _, want in cases if want)
    misses: list[str] = []
    for phrase, want in cases:
        res = L.resolve_noun(phrase)
        got = res.category if res else None
        if got is not None:
            given += 1
            correct += bool(want and got in want)
        if (got is None) != (want is None) or (got is not None and want and got not in want):
            misses.append(f"  {phrase!r}: got {got} ({res.source if res else '-'}), want {want}")
    return {
        "precision": correct / given if given else 1.0,
        "recall": correct / positives if positives else 1.0,
        "given": given,
        "correct": correct,
        "positives": positives,
    }, misses


def run(kind: str, show: bool) -> dict[str, float]:
    os.environ["FINDER_TEXT_SIMILARITY"] = kind
    L.resolve_noun.cache_clear()
    t = time.perf_counter()
    m, misses = score(CASES)
    label = "WordNet only" if kind == "lexical" else "WordNet + MiniLM"
    print(
        f"{label:18s} precision {m['precision']:.3f} ({m['correct']}/{m['given']})  "
        f"recall {m['recall']:.3f} ({m['correct']}/{m['positives']})  [{time.perf_counter() - t:.1f} s]"
    )
    if show:
        print("\n".join(misses))
    return m


def sweep() -> None:
    """The whole pipeline's precision/recall with MiniLM over thresholds and margins (the
    calibration of ``lexicon.SIMILARITY_THRESHOLD`` / ``SIMILARITY_MARGIN``)."""
    os.environ["FINDER_TEXT_SIMILARITY"] = "minilm"
    saved = S.SIMILARITY_THRESHOLD, S.SIMILARITY_MARGIN
    print("threshold margin  precision recall  (correct/given)")
    try:
        for th in (0.70, 0.75, 0.78, 0.80, 0.82, 0.85, 0.90):
            for mg in (0.0, 0.02, 0.04, 0.06, 0.08, 0.10):
                S.SIMILARITY_THRESHOLD, S.SIMILARITY_MARGIN = th, mg
                L.resolve_noun.cache_clear()
                m, _ = score(CASES)
                print(
                    f"  {th:.2f}     {mg:.2f}    {m['precision']:.3f}     {m['recall']:.3f}"
                    f"   ({m['correct']}/{m['given']})"
                )
    finally:
        S.SIMILARITY_THRESHOLD, S.SIMILARITY_MARGIN = saved
        L.resolve_noun.cache_clear()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--misses", action="store_true", help="list wrong and missing readings")
    ap.add_argument("--sweep", action="store_true", help="MiniLM threshold/margin calibration")
    args = ap.parse_args()
    print(f"{len(CASES)} cases, {sum(1 for _, w in CASES if w)} that should map")
    run("lexical", args.misses)
    from finder.language.textsim import minilm_available

    if minilm_available():
        run("minilm", args.misses)
        if args.sweep:
            sweep()
    else:
        print("WordNet + MiniLM   skipped: sentence-transformers is not installed")


if __name__ == "__main__":
    main()
