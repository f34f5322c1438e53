"""Precision and recall of ``finder.language.purpose`` on the labelled purpose phrases
(tests/support/purpose_cases.py): the threshold and margin are swept on the calibration half,
the figures reported on the held-out half.

    .venv/bin/python benchmarks/bench_purpose.py                  # lexical, then MiniLM if installed
    .venv/bin/python benchmarks/bench_purpose.py --sweep          # and the calibration sweep
    .venv/bin/python benchmarks/bench_purpose.py --misses         # and each held-out reading
    .venv/bin/python benchmarks/bench_purpose.py --clean '/tmp/fc/suites/*/*/queries*.jsonl'
                                            # only: parses of suite queries with and without the hook

precision = serving categories given that the case accepts / serving categories given;
recall = cases with at least one acceptable category among those given / cases;
coverage = acceptable categories given / acceptable categories listed (a case lists every
category that may serve, so at most ``MAX_SERVING`` of them can be given).
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.support.purpose_cases import CALIBRATION, HELD_OUT, Case  # noqa: E402

from finder.language import purpose as P  # noqa: E402
from finder.language.textsim import minilm_available  # noqa: E402
from finder.plan import parse as PP  # noqa: E402
from finder.plan.parse import tokenize  # noqa: E402


def _text(query: str) -> str:
    span = P.find_purpose(tokenize(query))
    return span.text if span is not None else ""


def score(cases: list[Case], backend: str, thr: float, mar: float, misses: list[str] | None = None) -> dict:
    given = correct = hit = listed = 0
    for query, want in cases:
        text = _text(query)
        got = [c for _, c in P.serving(text, backend, thr, mar)[1]] if text else []
        given += len(got)
        correct += len(set(got) & want)
        hit += bool(set(got) & want)
        listed += len(want)
        if misses is not None:
            mark = "ok " if set(got) & want and set(got) <= want else ("~  " if set(got) & want else "XX ")
            misses.append(f"  {mark}{query!r}: got {got or '-'}; want {sorted(want)}")
    return {
        "precision": correct / given if given else 0.0,
        "recall": hit / len(cases),
        "coverage": correct / listed,
        "given": given,
    }


def _f1(m: dict, beta: float = 1.0) -> float:
    """F-beta of precision and recall (F1: the calibration half is too small to weigh either)."""
    p, r = m["precision"], m["recall"]
    return (1 + beta**2) * p * r / (beta**2 * p + r) if p + r else 0.0


def calibrate(backend: str, show: bool) -> tuple[float, float]:
    grid_t = [x / 100 for x in range(20, 81, 2)]
    grid_m = [0.0, 0.02, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2]
    best = max(
        ((_f1(score(CALIBRATION, backend, t, m)), -t, m) for t in grid_t for m in grid_m),
        key=lambda x: (round(x[0], 4), -x[1], -x[2]),  # ties: the higher threshold, the smaller margin
    )
    if show:
        for t in grid_t:
            row = [f"{_f1(score(CALIBRATION, backend, t, m)):.2f}" for m in grid_m]
            print(f"  thr {t:.2f}: F1 by margin {grid_m}: {' '.join(row)}")
    return -best[1], best[2]


def clean(pattern: str) -> None:
    """How many suite queries parse differently with the purpose hook than without it."""
    files = sorted(glob.glob(pattern))
    queries = [json.loads(line)["query"] for f in files for line in open(f) if line.strip()]
    real = PP.read_purpose
    with_hook = [repr(PP.parse_query(q)) for q in queries]
    PP.read_purpose = lambda tok: None
    without = [repr(PP.parse_query(q)) for q in queries]
    PP.read_purpose = real
    changed = [q for q, a, b in zip(queries, with_hook, without) if a != b]
    found = [q for q in queries if any(P.find_purpose(s) for s in PP.G.split_sentences(tokenize(q)))]
    print(
        f"{len(files)} files, {len(queries)} queries: purpose phrases found {len(found)}, parses changed {len(changed)}"
    )
    for q in changed:
        print(f"  changed: {q!r}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sweep", action="store_true")
    ap.add_argument("--misses", action="store_true")
    ap.add_argument("--clean", metavar="GLOB", help="queries*.jsonl files to compare parses of, with and without")
    args = ap.parse_args()
    if args.clean:
        return clean(args.clean)
    undetected = [q for q, _ in CALIBRATION + HELD_OUT if not _text(q)]
    print(f"{len(CALIBRATION)} calibration + {len(HELD_OUT)} held-out phrases; not detected: {undetected or 'none'}")
    for backend in ["lexical"] + (["minilm"] if minilm_available() else []):
        thr, mar = calibrate(backend, args.sweep)
        cal = score(CALIBRATION, backend, thr, mar)
        misses: list[str] = []
        held = score(HELD_OUT, backend, thr, mar, misses)
        at = score(HELD_OUT, backend, P.THRESHOLDS[backend], P.MARGINS[backend])
        print(f"{backend}: calibrated threshold {thr:.2f}, margin {mar:.2f}")
        for name, m in (("calibration", cal), ("held-out", held), ("held-out at module constants", at)):
            print(
                f"  {name}: precision {m['precision']:.2f}, recall {m['recall']:.2f}, "
                f"coverage {m['coverage']:.2f} ({m['given']} categories given)"
            )
        if args.misses:
            print("\n".join(misses))


if __name__ == "__main__":
    main()
