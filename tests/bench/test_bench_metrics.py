"""Metric code against hand-computed cases (paper Table 1, Appendix C.1)."""

import math

import pytest

from finder.bench.metrics import Outcome, OutcomeExtra, nearest_valid_distance, split_table, success, summarize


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


def _timed(qid, timings, t=0.0, method="adaptive"):
    o = _o(qid, 0.2, t=t)
    return o.model_copy(update={"method": method, "extra": OutcomeExtra(timings=timings)})


def test_time_table_per_stage_and_part_hand_computed(tmp_path):
    from finder.bench.report import time_rows, write_reports

    outs = [  # three queries; the third never reached the judge's model
        _timed(
            "a", {"plan": 1.0, "detect": 4.0, "detect.forward": 3.0, "judge": 1.0, "judge.model": 1.0, "total": 6.0}
        ),
        _timed(
            "b", {"plan": 1.0, "detect": 2.0, "detect.forward": 1.0, "judge": 2.0, "judge.model": 1.0, "total": 6.0}
        ),
        _timed("c", {"plan": 4.0, "detect": 6.0, "detect.forward": 5.0, "judge": 2.0, "total": 12.0}),
    ]
    old = [_timed("a", {"plan": 0.5, "detect": 1.5}, t=3.0, method="old")]  # a log from before parts and totals
    baseline = [_o("a", 0.2).model_copy(update={"method": "static-map"})]  # no timings at all
    rows = time_rows({"adaptive": outs, "old": old, "static-map": baseline})
    assert rows[0] == ["Method", "Stage", "Part", "Median s/q", "Mean s/q", "Share %"]
    got = {(r[0], r[1], r[2]): r[3:] for r in rows[1:]}
    a = [k[1:] for k in got if k[0] == "adaptive"]
    assert a == [
        ("plan", ""),
        ("detect", ""),
        ("detect", "forward"),
        ("detect", "other"),
        ("judge", ""),
        ("judge", "model"),
        ("judge", "other"),
        ("model calls", ""),
        ("outside stages", ""),
        ("total", ""),
    ]
    assert got[("adaptive", "plan", "")] == ["1.000", "2.000", "25.0"]  # median 1, mean 2 of a mean T_q of 8
    assert got[("adaptive", "detect", "forward")] == ["3.000", "3.000", "37.5"]
    assert got[("adaptive", "judge", "model")] == ["1.000", "0.667", "8.3"]  # 0 s where it did not run
    assert got[("adaptive", "model calls", "")] == ["1.000", "0.667", "8.3"]
    assert got[("adaptive", "total", "")] == ["6.000", "8.000", "100.0"]
    # the old log: stages only, its total from the outcome's time_s
    assert [k[1:] for k in got if k[0] == "old"] == [
        ("plan", ""),
        ("detect", ""),
        ("outside stages", ""),
        ("total", ""),
    ]
    assert got[("old", "detect", "")] == ["1.500", "1.500", "50.0"]
    assert not any(k[0] == "static-map" for k in got)
    assert time_rows({"static-map": baseline}) is None
    md = write_reports({"adaptive": outs, "static-map": baseline}, tmp_path)
    assert "## Where the time goes" in md and "| adaptive | detect | forward | 3.000 | 3.000 | 37.5 |" in md
    assert (tmp_path / "timings.csv").read_text().splitlines()[0] == "Method,Stage,Part,Median s/q,Mean s/q,Share %"
