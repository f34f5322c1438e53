"""Metric code against hand-computed cases (paper Table 1, Appendix C.1)."""

import math

import pytest

from finder.bench.metrics import Outcome, nearest_valid_distance, split_table, success, summarize


def _o(qid, dist, correct=True, split="hard", t=1.0):
    return Outcome(
        query_id=qid,
        scene="s",
        method="m",
        split=split,
        category="mug",
        status="found",
        distance=dist,
        category_correct=correct,
        time_s=t,
    )


def test_prediction_near_any_valid_instance_succeeds():
    valid = [(0, 0, 0), (5, 0, 0)]
    assert nearest_valid_distance((4.7, 0.4, 0), valid) == pytest.approx(0.5)
    assert nearest_valid_distance(None, valid) is None


def test_success_needs_category_and_radius():
    assert success(_o("a", 0.3), 0.5)
    assert not success(_o("a", 0.5), 0.5)  # strictly below the radius
    assert not success(_o("a", 0.1, correct=False), 1.0)
    assert not success(_o("a", None), 1.0)


def test_summary_hand_computed():
    outs = [_o("a", 0.2), _o("b", 0.8), _o("c", 2.5), _o("d", None), _o("e", 0.4, correct=False)]
    s = summarize(outs)
    assert s.n == 5
    assert s.s["S@0.5"] == pytest.approx(20.0)  # a
    assert s.s["S@1"] == pytest.approx(40.0)  # a, b
    assert s.s["S@3"] == pytest.approx(60.0)  # a, b, c
    # LocErr over S@1 successes only: (0.2 + 0.8) / 2, not including c or the wrong-category e
    assert s.loc_err == pytest.approx(0.5)


def test_loc_err_undefined_without_successes_and_splits_weighted():
    assert summarize([_o("a", 3.0)]).loc_err is None
    outs = [_o("a", 0.1, split="simple"), _o("b", 5.0, split="hard"), _o("c", 0.3, split="hard")]
    t = split_table(outs)
    assert t["simple"].s["S@1"] == 100.0 and t["hard"].s["S@1"] == 50.0
    assert t["overall"].s["S@1"] == pytest.approx(200 / 3)  # query-weighted, not the mean of splits (75)
    assert math.isnan(summarize([]).s["S@1"])
