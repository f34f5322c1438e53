"""A benchmark run folder belongs to one configuration: reruns with other settings are refused,
errors are retried on resume and reported, method options and limits are checked before any
query runs."""

import json
import re

import pytest

import finder
from finder.bench.metrics import Outcome
from finder.bench.report import main_rows, type_rows
from finder.bench.runner import read_outcomes, run_retrieval, subset
from finder.cli import main
from finder.errors import ConfigError
from finder.world.suites import Suite


def test_rerun_with_other_settings_is_refused_and_same_settings_resume(demo_suite, tmp_path, monkeypatch):
    out = tmp_path / "run"
    run_retrieval(demo_suite, ["adaptive"], out, limit=2)
    log, record = (out / "adaptive.jsonl").read_text(), (out / "run.json").read_text()
    assert json.loads(record)["methods"]["adaptive"]["config"]["detector"] == {"name": "annotation"}
    with pytest.raises(ConfigError, match=r"method 'adaptive'.*miss_rate") as err:
        run_retrieval(demo_suite, ["adaptive"], out, limit=2, perception={"miss_rate": 0.3})
    assert f"delete {out}" in str(err.value)
    other = Suite("other-suite", 1, demo_suite.root, demo_suite.scenes)
    with pytest.raises(ConfigError, match="suite"):
        run_retrieval(other, ["adaptive"], out, limit=2)
    monkeypatch.setattr(finder, "__version__", "9.9.9")
    with pytest.raises(ConfigError, match="finder_version '.*' -> '9.9.9'"):
        run_retrieval(demo_suite, ["adaptive"], out, limit=2)
    monkeypatch.undo()
    assert (out / "adaptive.jsonl").read_text() == log and (out / "run.json").read_text() == record
    lines = []
    again = run_retrieval(demo_suite, ["adaptive", "single-shot"], out, limit=2, progress=lines.append)
    assert "[adaptive] 2 queries already logged, 0 to run" in lines
    assert len(again["single-shot"]) == 2 and set(json.loads((out / "run.json").read_text())["methods"]) == {
        "adaptive",
        "single-shot",
    }


def test_a_log_without_a_recorded_configuration_is_refused(demo_suite, tmp_path):
    run_retrieval(demo_suite, ["adaptive"], tmp_path, limit=2)
    (tmp_path / "run.json").unlink()  # a folder written by an older finder
    with pytest.raises(ConfigError, match="no recorded configuration"):
        run_retrieval(demo_suite, ["adaptive"], tmp_path, limit=2)


def test_errors_are_retried_on_resume_and_replaced(demo_suite, tmp_path):
    log = tmp_path / "adaptive.jsonl"
    first = run_retrieval(demo_suite, ["adaptive"], tmp_path, limit=2)["adaptive"]
    broken = first[0].model_copy(update={"status": "error", "reason": "model server down"})
    log.write_text("".join(o.model_dump_json() + "\n" for o in [broken, first[1]]))
    kept = run_retrieval(demo_suite, ["adaptive"], tmp_path, limit=2, retry_errors=False)["adaptive"]
    assert [o.status for o in kept] == ["error", first[1].status]
    again = run_retrieval(demo_suite, ["adaptive"], tmp_path, limit=2)["adaptive"]
    assert [o.query_id for o in again] == [o.query_id for o in first]
    assert again[0].status == first[0].status and again[0].reason == first[0].reason
    logged = read_outcomes(log)
    assert sorted(o.query_id for o in logged) == [o.query_id for o in first]  # one line per query: the new one
    assert all(o.status != "error" for o in logged)


def test_reports_count_errors_per_method_and_type():
    def o(qid, status):
        return Outcome(
            query_id=qid, scene="s", method="m", split="hard", category="mug", object_type="soft", status=status
        )

    rows = main_rows({"m": [o("a", "error"), o("b", "found"), o("c", "error")]})
    assert rows[0][-1] == "Errors" and rows[1][-1] == "2"
    types = type_rows([o("a", "error"), o("b", "not_found")])
    assert types[0][-1] == "Errors" and types[1] == ["soft", "2", "0.00", "0.00", "0.00", "0.000", "1"]


@pytest.mark.parametrize(
    "method, says",
    [
        ("adaptive+miss_rate=2", "miss_rate must be in [0, 1]"),
        ("static-map+false_positive_rate=-0.1", "false_positive_rate must be in [0, 1]"),
        ("adaptive+score_noise=-1", "score_noise must be a number >= 0"),
        ("adaptive+bogus=1", "bogus"),
    ],
)
def test_bad_method_options_are_refused_before_any_query(demo_suite, tmp_path, method, says):
    with pytest.raises(ConfigError, match=f"method '.*': .*{re.escape(says)}"):
        run_retrieval(demo_suite, ["adaptive", method], tmp_path / "run")
    assert not (tmp_path / "run").exists()  # not even the good method ran


def test_limit_must_be_at_least_one(demo_suite, tmp_path):
    with pytest.raises(ConfigError, match="limit must be at least 1"):
        subset(demo_suite.queries, 0)
    with pytest.raises(ConfigError, match="limit must be at least 1"):
        run_retrieval(demo_suite, ["adaptive"], tmp_path / "run", limit=0)
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    "args, says",
    [
        (["--method", "adaptive+miss_rate=2"], "miss_rate must be in [0, 1]"),
        (["--limit", "0"], "limit must be at least 1"),
    ],
)
def test_cli_refuses_bad_options_with_exit_2_and_no_log(demo_suite_folder, tmp_path, capsys, args, says):
    folder, out = demo_suite_folder, tmp_path / "out"
    assert main(["bench", "retrieval", "--suite", str(folder), "--out", str(out), *args]) == 2
    assert says in capsys.readouterr().err.replace("\n", " ")
    assert not list(tmp_path.rglob("*.jsonl"))


def test_cli_refuses_a_rerun_with_other_perception(demo_suite_folder, tmp_path, capsys):
    folder, out = demo_suite_folder, tmp_path / "out"
    args = ["bench", "retrieval", "--suite", str(folder), "--out", str(out), "--method", "adaptive", "--limit", "2"]
    assert main(args) == 0
    capsys.readouterr()
    assert main([*args, "--miss-rate", "0.3"]) == 2
    err = capsys.readouterr().err.replace("\n", " ")
    assert "run with other settings" in err and f"delete {out}" in err
