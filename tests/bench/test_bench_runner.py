"""The retrieval benchmark runner on the demo scene: resumable logs, worker-independent results,
the static-map baseline, method strings and reports."""

import json

import pytest

from finder.bench.methods import parse_method
from finder.bench.report import write_reports
from finder.bench.runner import read_outcomes, run_retrieval, subset
from finder.errors import ConfigError


def _strip(outs):
    return [o.model_dump(exclude={"time_s", "extra"}) for o in outs]


@pytest.mark.slow
def test_results_identical_whatever_the_worker_count(demo_suite, tmp_path):
    methods = ["static-map", "single-shot", "adaptive+miss_rate=0.2"]
    one = run_retrieval(demo_suite, methods, tmp_path / "w1", workers=1)
    two = run_retrieval(demo_suite, methods, tmp_path / "w2", workers=2)
    for m in methods:
        assert len(one[m]) == len(demo_suite.queries)
        assert _strip(one[m]) == _strip(two[m])


def test_interrupted_run_resumes_without_rerunning(demo_suite, tmp_path):
    out = tmp_path / "run"
    first = run_retrieval(demo_suite, ["adaptive"], out, limit=4)["adaptive"]
    assert len(first) == 4
    log = out / "adaptive.jsonl"
    with open(log, "a") as fh:  # a query killed mid-write leaves a torn line
        fh.write('{"query_id": "demo-q00')
    lines_before = len(read_outcomes(log))
    full = run_retrieval(demo_suite, ["adaptive"], out)["adaptive"]
    assert len(full) == len(demo_suite.queries)
    assert len(read_outcomes(log)) == lines_before + len(demo_suite.queries) - 4  # only the missing ones ran
    assert _strip([o for o in full if o.query_id in {f.query_id for f in first}]) == _strip(first)


def test_reports_have_the_paper_layouts(demo_suite, tmp_path):
    res = run_retrieval(demo_suite, ["static-map", "adaptive"], tmp_path)
    md = write_reports(res, tmp_path)
    assert "| Method | S@0.5 simple |" in md and "| static-map |" in md and "| adaptive |" in md
    assert "Query Weighted" in md and "## Object types: adaptive" in md
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == {"static-map", "adaptive"}
    assert (tmp_path / "plot.svg").read_text().startswith("<svg")
    assert (tmp_path / "maps").is_dir() and list((tmp_path / "maps").glob("*.json"))


def test_method_strings():
    m = parse_method("adaptive+miss_rate=0.3,false_positive_rate=0.1")
    assert m.kind == "finder" and m.detector_options == {"miss_rate": 0.3, "false_positive_rate": 0.1}
    assert m.config().detector.miss_rate == 0.3
    assert parse_method("static-map").kind == "static-map"
    with pytest.raises(ConfigError, match="unknown method 'best'"):
        parse_method("best")
    with pytest.raises(ConfigError, match="key=value"):
        parse_method("adaptive+fast")


def test_subset_balances_splits(demo_suite):
    sub = subset(demo_suite.queries, 4)
    assert len(sub) == 4 and {q.split for q in sub} == {"simple", "hard"}
    assert subset(demo_suite.queries, None) == demo_suite.queries


def test_model_usage_rows_sum_per_query():
    from finder.bench.metrics import Outcome
    from finder.bench.report import model_rows

    def o(qid, calls, hits, fb):
        tot = {
            "calls": calls,
            "cache_hits": hits,
            "prompt_tokens": 100 * calls,
            "completion_tokens": 10 * calls,
            "latency_s": 0.5 * (calls - hits),
        }
        return Outcome(
            query_id=qid,
            scene="s",
            method="llm",
            split="hard",
            category="mug",
            status="found",
            extra={"models": {"total": tot}, "fallbacks": ["x"] * fb},
        )

    rows = model_rows(
        {
            "llm": [o("a", 2, 0, 1), o("b", 2, 2, 0)],
            "adaptive": [
                Outcome(query_id="a", scene="s", method="adaptive", split="hard", category="mug", status="found")
            ],
        }
    )
    assert rows[0][0] == "Method" and len(rows) == 2  # the rule-only method has no row
    assert rows[1] == ["llm", "2", "2.00", "220", "0.500", "50.0", "0.50"]
