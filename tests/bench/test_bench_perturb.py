"""The perturbed query set in the retrieval benchmark: the "S@1 by perturbation" table (kind,
n, S@1, clean S@1 over the same clean queries, delta), its CSV and summary, and whole-group
subsets; checked on a small hand-made outcome list."""

from __future__ import annotations

import csv
import io
import json
from types import SimpleNamespace

import pytest

from finder.bench.metrics import Outcome, OutcomeExtra
from finder.bench.report import ALL_PERTURBED, perturbation_rows, summaries_json, write_reports
from finder.bench.runner import subset


def _o(clean: str, kind: str, hit: bool | None, method: str = "m") -> Outcome:
    """An outcome of variant ``kind`` of clean query ``clean``: a hit (0.2 m), a miss (2 m) or
    nothing predicted (None)."""
    dist = None if hit is None else (0.2 if hit else 2.0)
    return Outcome(
        query_id=f"{clean}-{kind}",
        scene="s",
        method=method,
        split="hard",
        form="superlative",
        category="mug",
        status="found" if dist is not None else "not_found",
        distance=dist,
        category_correct=dist is not None,
        extra=OutcomeExtra(perturbation=kind, clean_id=clean),
    )


# clean: a hit, b hit, c miss, d hit; typo: a miss, b hit, c hit; synonym only of a (a hit);
# chatter of e, whose clean query has no outcome (left out: nothing to compare it with)
OUTS = [
    _o("a", "none", True),
    _o("b", "none", True),
    _o("c", "none", False),
    _o("d", "none", True),
    _o("a", "typo", False),
    _o("b", "typo", True),
    _o("c", "typo", True),
    _o("a", "synonym", True),
    _o("e", "chatter", None),
]


def test_the_perturbation_table_is_hand_computed():
    rows = perturbation_rows({"m": OUTS})
    assert rows is not None
    assert rows[0] == ["Perturbation", "Num", "m S@1", "m clean S@1", "m delta"]
    by = {r[0]: r[1:] for r in rows[1:]}
    assert [r[0] for r in rows[1:]] == ["none", "typo", "synonym", "chatter", ALL_PERTURBED]  # report order
    assert by["none"] == ["4", "75.00", "75.00", "+0.00"]
    # typo on a, b, c: 2 of 3 hit; their clean queries: a, b hit, c missed -> 2 of 3
    assert by["typo"] == ["3", "66.67", "66.67", "+0.00"]
    assert by["synonym"] == ["1", "100.00", "100.00", "+0.00"]
    assert by["chatter"] == ["0", "--", "--", "--"]  # no clean outcome to pair with
    # pooled: a-typo miss, b-typo hit, c-typo hit, a-synonym hit -> 75 %; clean a, b, c, a -> 75 %
    assert by[ALL_PERTURBED] == ["4", "75.00", "75.00", "+0.00"]


def test_a_delta_is_perturbed_minus_clean_in_points():
    outs = [_o("a", "none", True), _o("b", "none", True), _o("a", "opener", False), _o("b", "opener", True)]
    rows = perturbation_rows({"x": outs, "y": [_o("a", "none", False), _o("a", "opener", True)]})
    assert rows is not None
    opener = next(r for r in rows if r[0] == "opener")
    assert opener == ["opener", "2", "50.00", "100.00", "-50.00", "100.00", "0.00", "+100.00"]


def test_reports_carry_the_table_only_for_perturbed_outcomes(tmp_path):
    (tmp_path / "p").mkdir()
    (tmp_path / "q").mkdir()
    md = write_reports({"m": OUTS}, tmp_path / "p")
    assert "## S@1 by perturbation" in md and "| typo | 3 | 66.67 | 66.67 | +0.00 |" in md
    table = list(csv.reader(io.StringIO((tmp_path / "p" / "perturbations.csv").read_text())))
    assert table[0][0] == "Perturbation" and table[2] == ["typo", "3", "66.67", "66.67", "+0.00"]
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())["m"]["perturbations"]
    assert summary["typo"]["n"] == 3 and summary["typo"]["S@1"] == pytest.approx(200 / 3)
    assert summary["typo"]["delta"] == pytest.approx(0.0) and summary["chatter"]["delta"] is None
    plain = [o.model_copy(update={"extra": OutcomeExtra()}) for o in OUTS]
    md = write_reports({"m": plain}, tmp_path / "q")
    assert "perturbation" not in md and not (tmp_path / "q" / "perturbations.csv").exists()
    assert perturbation_rows({"m": plain}) is None and "perturbations" not in summaries_json({"m": plain})["m"]


def test_outcome_lines_without_a_perturbation_are_unchanged():
    line = json.loads(_o("a", "none", True).model_copy(update={"extra": OutcomeExtra()}).model_dump_json())
    assert line["extra"] == {}
    tagged = json.loads(_o("a", "typo", True).model_dump_json())
    assert tagged["extra"] == {"perturbation": "typo", "clean_id": "a"}


def _pq(clean: str, kind: str, form: str) -> SimpleNamespace:
    return SimpleNamespace(id=f"{clean}-{kind}", clean_id=clean, perturbation=kind, form=form, split="hard")


def test_a_perturbed_subset_takes_whole_groups_in_turn_over_forms():
    qs = [_pq(c, k, f) for c, f in (("a", "x"), ("b", "x"), ("c", "y")) for k in ("none", "typo", "opener")]
    take = subset(qs, 7)
    assert [q.id for q in take] == sorted(q.id for q in qs if q.clean_id in {"a", "c"})  # a (x), c (y); b won't fit
    assert len(subset(qs, 2)) == 2  # below one group: part of the first
    assert subset(qs, None) == qs
