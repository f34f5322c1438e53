"""Language forms in the retrieval benchmark: per-form tables and summary, the query set in a
run's identity, form-balanced subsets, and the spatial set end to end (demo scene; smoke suite)."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import shutil
from pathlib import Path

import pytest

from finder.bench.metrics import Outcome, form_table
from finder.bench.report import form_rows, summaries_json, write_reports
from finder.bench.runner import run_retrieval, subset
from finder.bench.runs import suite_identity
from finder.cli import main
from finder.errors import ConfigError
from finder.world.queries.spatial import SPATIAL_SET_VERSION
from finder.world.suites import Suite, SuiteSceneData


def _o(qid: str, form: str, dist: float | None, method: str = "m") -> Outcome:
    return Outcome(
        query_id=qid,
        scene="s",
        method=method,
        split="hard",
        form=form,
        category="mug",
        status="found" if dist is not None else "not_found",
        distance=dist,
        category_correct=dist is not None,
    )


def test_form_table_and_report_rows_are_hand_computed(tmp_path):
    outs = [_o("a", "superlative", 0.2), _o("b", "superlative", 0.8), _o("c", "negation", None), _o("d", "basic", 0.1)]
    t = form_table(outs)
    assert list(t) == ["superlative", "negation", "basic"]
    assert t["superlative"].n == 2 and t["superlative"].s["S@0.5"] == 50.0 and t["superlative"].s["S@1"] == 100.0
    assert t["superlative"].loc_err == pytest.approx(0.5) and t["negation"].s["S@1"] == 0.0
    rows = form_rows({"m": outs})
    assert rows[0][:3] == ["Form", "Num", "m S@0.5"]
    assert [r[0] for r in rows[1:]] == ["basic", "superlative", "negation", "overall"]  # report order
    assert rows[2] == ["superlative", "2", "50.00", "100.00", "0.500", "0"]
    assert rows[-1][1] == "4"
    assert set(summaries_json({"m": outs})["m"]["forms"]) == {"superlative", "negation", "basic"}
    md = write_reports({"m": outs}, tmp_path)
    assert "## Language forms" in md and "| superlative | 2 |" in md
    assert next(csv.reader(io.StringIO((tmp_path / "forms.csv").read_text())))[0] == "Form"


def test_outcome_lines_without_a_form_load_as_basic():
    line = _o("a", "basic", 0.1).model_dump(mode="json")
    line.pop("form")
    assert Outcome.model_validate_json(json.dumps(line)).form == "basic"


def _spatial_suite(n_per_form: int = 2) -> Suite:
    """The demo scene with a spatial query set, in memory."""
    from finder.find_cli import demo_scene_path
    from finder.scene import load_scene
    from finder.world.queries.spatial import generate_spatial_set

    root = demo_scene_path()
    qs = generate_spatial_set(load_scene(root), 0, n_per_form).queries
    return Suite("demo-suite", 1, root, [SuiteSceneData("demo", root, qs, [])], query_set="spatial")


def test_basic_identity_is_unchanged_and_query_sets_differ(demo_suite):
    def h(obj):
        return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]

    old = [
        {k: v for k, v in q.model_dump(mode="json").items() if k not in ("form", "form_detail")}
        for q in demo_suite.queries
    ]
    basic = suite_identity(demo_suite)
    assert basic == {"name": "demo-suite", "version": 1, "hash": h({"manifest": None, "queries": old})}
    spatial = suite_identity(_spatial_suite())
    assert spatial["query_set"] == "spatial" and spatial["hash"] != basic["hash"]


def test_subset_takes_forms_in_turn():
    suite = _spatial_suite(3)
    qs = suite.queries
    forms = list(dict.fromkeys(q.form for q in qs))
    take = subset(qs, len(forms))
    assert sorted(q.form for q in take) == sorted(forms)  # one of each
    assert subset(qs, 2 * len(forms)) == sorted(subset(qs, 2 * len(forms)), key=lambda q: q.id)


def test_spatial_set_end_to_end_on_the_demo_scene(demo_suite, tmp_path):
    suite = _spatial_suite()
    res = run_retrieval(suite, ["single-shot"], tmp_path / "sp", limit=8)
    outs = res["single-shot"]
    assert len(outs) == 8 and len({o.form for o in outs}) == 8
    md = write_reports(res, tmp_path / "sp")
    assert "## Language forms" in md and "| under_overlap |" in md
    summary = json.loads((tmp_path / "sp" / "summary.json").read_text())
    assert {o.form for o in outs} == set(summary["single-shot"]["forms"])
    # a run folder of one query set refuses the other
    run_retrieval(demo_suite, ["single-shot"], tmp_path / "basic", limit=1)
    with pytest.raises(ConfigError, match="run with other settings"):
        run_retrieval(suite, ["single-shot"], tmp_path / "basic", limit=1)


def _demo_copy(root: Path) -> Path:
    """A one-scene suite folder holding a copy of the demo scene (its queries may be written)."""
    from finder.find_cli import demo_scene_path

    shutil.copytree(demo_scene_path(), root / "demo")
    (root / "suite.json").write_text(json.dumps({"name": "demo-suite", "version": 1, "scenes": [{"name": "demo"}]}))
    return root


def test_cli_writes_and_runs_the_spatial_set(tmp_path, capsys):
    folder = _demo_copy(tmp_path / "suite")
    assert main(["world", "queries", str(folder / "demo"), "--set", "spatial", "--per-form", "2"]) == 0
    assert "spatial queries" in capsys.readouterr().out and (folder / "demo" / "spatial_queries.jsonl").is_file()
    out = tmp_path / "run"
    args = ["bench", "retrieval", "--suite", str(folder), "--out", str(out), "--method", "single-shot", "--limit", "4"]
    assert main([*args, "--query-set", "spatial"]) == 0
    text = (out / "report.md").read_text()
    assert "## Language forms" in text and "query set: spatial" in text and (out / "forms.csv").is_file()
    assert json.loads((out / "run.json").read_text())["methods"]["single-shot"]["suite"]["query_set"] == "spatial"
    assert main([*args, "--query-set", "nope", "--out", str(tmp_path / "x")]) == 2
    assert "unknown query set" in capsys.readouterr().err


def test_smoke_suite_spatial_set_and_bench(tmp_path, capsys):
    pytest.importorskip("finder.world.scenes.generate")
    pytest.importorskip("embreex")
    from finder.world.suites import build_suite, load_suite

    root = build_suite("smoke-v1", tmp_path / "smoke", progress=None)
    suite = load_suite(root, "spatial")
    forms = {q.form for q in suite.queries}
    assert {"superlative", "comparative", "nearest_farthest", "negation", "multi_sentence", "synonym"} <= forms
    manifest = json.loads((root / "suite.json").read_text())
    assert manifest["query_sets"]["spatial"]["version"] == SPATIAL_SET_VERSION
    assert all(s["spatial"]["queries"] == len(d.queries) for s, d in zip(manifest["scenes"], suite.scenes))
    out = tmp_path / "run"
    args = ["bench", "retrieval", "--suite", str(root), "--query-set", "spatial", "--out", str(out)]
    assert main([*args, "--method", "static-map", "--method", "adaptive", "--limit", "8", "-q"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["adaptive"]["forms"]) <= forms and len(summary["adaptive"]["forms"]) >= 6
