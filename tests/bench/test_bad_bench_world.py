"""Bad input to ``finder bench``, ``finder world``, ``finder report``, ``finder demo`` and ``finder
session clear``: exit 2 with an ``error:`` and a ``fix:`` line, no traceback, refused before any
work starts (no engine, no log, no folder written); one rule for ``--limit`` in every command."""

from __future__ import annotations

import ast
import json
import os
import shutil
from pathlib import Path

import pytest

from finder.cli import main
from finder.find_cli import demo_scene_path

DEMO = str(demo_scene_path())
SRC = Path(__file__).resolve().parents[2] / "src" / "finder"


def refused(capsys, args: list[str], says: str) -> str:
    """``finder ARGS`` exits 2 with ``says`` in an ``error:`` line, a ``fix:`` line and no traceback."""
    code = main(args)
    err = capsys.readouterr().err
    flat = " ".join(err.split())
    assert code == 2, (args, err)
    assert err.startswith("error: ") and "fix: " in err and "Traceback" not in err, err
    assert says in flat, (says, err)
    return flat


@pytest.fixture
def no_engine(monkeypatch):
    """Any benchmark engine start fails the test: the refusal must come before it."""

    def boom(*a, **k):
        raise AssertionError("the engine started before the input was checked")

    import finder.bench.engine
    import finder.bench.runner

    monkeypatch.setattr(finder.bench.runner, "engine_scope", boom)
    monkeypatch.setattr(finder.bench.engine, "engine_scope", boom)


def read_only(monkeypatch, folder: Path) -> None:
    """We run as root (chmod does not bite): ``folder`` reads as not writable to os.access."""
    real = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode, **k: False if Path(p) == folder and mode & os.W_OK else real(p, mode, **k)
    )


# ---------------------------------------------------------------- finder world generate
def test_world_generate_refuses_a_bad_out_or_seed_before_rendering(tmp_path, capsys, monkeypatch):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    gen = ["world", "generate", "--frames", "2", "--rooms", "2", "-q"]
    refused(capsys, [*gen, "--seed", "0", "--out", str(a_file)], "is a file, not a folder")
    refused(capsys, [*gen, "--seed", "0", "--out", str(a_file / "scene")], f"{a_file} is a file")
    refused(capsys, [*gen, "--seed", "-1", "--out", str(tmp_path / "s")], "--seed must be 0 or more (got -1)")
    refused(capsys, [*gen, "--seed", "0", "--out", str(tmp_path / "s"), "--workers", "-2"], "--workers must be 0")
    refused(capsys, [*gen, "--seed", "0", "--out", str(tmp_path / "s"), "--long", "--visits", "-1"], "--visits")
    ro = tmp_path / "ro"
    ro.mkdir()
    read_only(monkeypatch, ro)
    refused(capsys, [*gen, "--seed", "0", "--out", str(ro)], f"--out {ro} is not writable")
    refused(capsys, [*gen, "--seed", "0", "--out", str(ro / "new" / "scene")], f"--out {ro} is not writable")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "ro"] and not list(ro.iterdir())


def test_check_output_folder_accepts_a_folder_it_can_create(tmp_path):
    from finder.errors import check_output_folder

    check_output_folder(tmp_path / "a" / "b")  # missing folders are created by the command
    check_output_folder(tmp_path)
    assert not (tmp_path / "a").exists()  # the check creates nothing


# ---------------------------------------------------------------- finder bench: method strings
@pytest.mark.parametrize(
    "method, says",
    [
        ("adaptive@frame_cap=0", "frame_cap: Input should be greater than or equal to 1 (got 0)"),
        ("adaptive@max_loops=-1", "max_loops: Input should be greater than or equal to 1 (got -1)"),
        ("adaptive@max_loops=many", "max_loops: Input should be a valid integer"),
        ("adaptive@frame_cap", "option 'frame_cap' is not key=value"),
        ("adaptive+=3", "option '=3' is not key=value"),
        ("adaptive@bogus=1", "bogus not FinderConfig field(s)"),
        ("static-map@frame_cap=50", "'@' config overrides apply to Finder presets only"),
        ("adaptive+score_noise=NaN", "score_noise must be a number >= 0, got nan"),
        ("nope", "unknown method 'nope'"),
    ],
)
def test_bench_refuses_bad_method_strings_cleanly(tmp_path, capsys, no_engine, method, says):
    out = tmp_path / "out"
    args = ["bench", "retrieval", "--scene", DEMO, "--limit", "1", "--out", str(out), "--method", method]
    refused(capsys, args, f"{says}")
    assert not out.exists()


def test_a_bad_override_is_a_config_error_from_the_api_too():
    from finder.bench.methods import parse_method
    from finder.errors import ConfigError

    with pytest.raises(ConfigError, match="frame_cap: Input should be greater than or equal to 1") as e:
        parse_method("adaptive@frame_cap=0")
    assert e.value.fix
    assert parse_method("adaptive@frame_cap=50+miss_rate=0.3").config().frame_cap == 50  # good ones still parse


# ---------------------------------------------------------------- finder bench: option values
@pytest.mark.parametrize(
    "args, says",
    [
        (["noise", "--levels", "abc"], "--levels: 'abc' is not a number"),
        (["noise", "--levels", ""], "--levels '' is not a comma-separated list"),
        (["noise", "--levels", "0,,0.2"], "is not a comma-separated list"),
        (["noise", "--levels", "nan"], "--levels: 'nan' is not a finite number"),
        (["noise", "--levels", "0,2"], "--levels 2: detector 'annotation': miss_rate must be in [0, 1]"),
        (["noise", "--per-fault"], "--per-fault needs --preset-noise"),
        (["budget", "--caps", "abc"], "--caps: 'abc' is not an integer"),
        (["budget", "--caps", "0"], "--caps 0: Input should be greater than or equal to 1"),
        (["budget", "--caps", "10000000"], "--caps 10000000: Input should be less than or equal to"),
        (["budget", "--caps", "1.5"], "--caps: '1.5' is not an integer"),
        (["budget", "--phrases", "0"], "--phrases 0: Input should be greater than or equal to 1"),
        (["budget", "--phrases", ""], "--phrases '' is not a comma-separated list"),
        (["budget", "--method", "static-map"], "the budget sweep sweeps a Finder preset"),
        (["budget", "--split", "medium"], "--split must be simple or hard (got 'medium')"),
        (["retrieval", "--query-set", "nope"], "unknown query set 'nope'"),
        (["retrieval", "--score-noise", "nan"], "score_noise must be a number >= 0, got nan"),
        (["qa", "--preset", "nope"], "unknown preset 'nope'"),
        (["sequential", "--method", "nope"], "unknown method(s) nope"),
    ],
)
def test_bench_refuses_bad_option_values_before_the_engine(tmp_path, capsys, no_engine, args, says):
    out = tmp_path / "out"
    scene = ["--scene", DEMO]
    refused(capsys, ["bench", *args, *scene, "--limit", "1", "--out", str(out)], says)
    assert not out.exists()


@pytest.mark.parametrize("command", ["retrieval", "budget", "qa", "sequential"])
def test_bench_refuses_an_out_that_is_a_file_or_read_only(tmp_path, capsys, no_engine, monkeypatch, command):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    base = ["bench", command, "--scene", DEMO, "--limit", "1"]
    refused(capsys, [*base, "--out", str(a_file)], "is a file, not a folder")
    refused(capsys, [*base, "--out", str(a_file / "run")], f"{a_file} is a file")
    ro = tmp_path / "ro"
    ro.mkdir()
    read_only(monkeypatch, ro)
    refused(capsys, [*base, "--out", str(ro / "run")], f"--out {ro} is not writable")
    assert a_file.read_text() == "x" and not list(ro.iterdir())


@pytest.mark.parametrize(
    "record, says",
    [
        ("[]", "is not a run record"),
        ('{"methods": []}', "is not a run record"),
        ('{"methods": {"adaptive": 3}}', "is not a run record"),
        ("{not json", "is not valid JSON"),
        ("[" * 100_000, "levels deep; the limit is 64"),
    ],
)
def test_a_broken_run_json_is_refused_before_the_engine(tmp_path, capsys, no_engine, record, says):
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text(record)
    args = ["bench", "retrieval", "--scene", DEMO, "--limit", "1", "--method", "static-map", "--out", str(out)]
    flat = refused(capsys, args, says)
    assert f"delete {out}" in flat and (out / "run.json").read_text() == record
    assert sorted(p.name for p in out.iterdir()) == ["run.json"]


def test_bench_qa_refuses_a_broken_run_json_too(tmp_path, capsys, no_engine):
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text("[]")
    refused(capsys, ["bench", "qa", "--scene", DEMO, "--limit", "1", "--out", str(out)], "is not a run record")


def _demo_copy(tmp_path: Path) -> Path:
    scene = tmp_path / "demo"
    shutil.copytree(DEMO, scene)
    return scene


def test_bench_refuses_query_files_with_no_queries_or_binary_bytes(tmp_path, capsys, no_engine):
    scene = _demo_copy(tmp_path)
    out = tmp_path / "out"
    (scene / "queries.jsonl").write_text("")
    args = ["bench", "retrieval", "--scene", str(scene), "--method", "static-map", "--out", str(out)]
    refused(capsys, args, "holds no queries")
    (scene / "queries.jsonl").write_bytes(b"\xaf\xfe\x00binary")
    refused(capsys, args, "queries.jsonl is not UTF-8 text")
    (scene / "questions.jsonl").write_bytes(b"\xaf\xfe\x00binary")
    refused(capsys, ["bench", "qa", "--scene", str(scene), "--out", str(out)], "questions.jsonl is not UTF-8 text")
    (scene / "questions.jsonl").write_text("")
    refused(capsys, ["bench", "qa", "--scene", str(scene), "--out", str(out)], "holds no questions to run")
    assert not out.exists()


@pytest.mark.parametrize(
    "manifest, says",
    [
        ("[]", "is not a suite manifest"),
        ('{"name": "x", "version": 1, "scenes": 3}', "is not a suite manifest"),
        ("{bad", "is not valid JSON"),
        ('{"name": "x", "scenes": [{"name": "demo"}]}', "has no integer version (got None)"),
        ('{"name": "x", "version": "v1", "scenes": [{"name": "demo"}]}', "has no integer version (got 'v1')"),
        ('{"name": "x", "version": 1, "scenes": [3]}', "lists a scene without its name"),
    ],
)
@pytest.mark.parametrize(
    "command",
    [
        ["bench", "retrieval"],
        ["bench", "budget"],
        ["bench", "qa"],
        ["bench", "sequential"],
        ["world", "stats"],
        ["world", "queries", "--set", "spatial"],
    ],
)
def test_a_broken_suite_manifest_is_refused(tmp_path, capsys, no_engine, command, manifest, says):
    suite = tmp_path / "suite"
    suite.mkdir()
    (suite / "suite.json").write_text(manifest)
    if command[0] == "bench":
        args = [*command, "--suite", str(suite), "--limit", "1", "--out", str(tmp_path / "o")]
    else:
        args = [*command[:2], str(suite), *command[2:]]
    refused(capsys, args, says)
    assert not (tmp_path / "o").exists()


def test_world_stats_names_what_a_hand_made_manifest_lacks(demo_suite_folder, capsys):
    refused(capsys, ["world", "stats", str(demo_suite_folder)], "lists a scene without its name, rooms, views")


# ---------------------------------------------------------------- one rule for --limit
@pytest.mark.parametrize("value", ["0", "-1"])
@pytest.mark.parametrize(
    "command",
    [
        ["demo"],
        ["demo", "--tasks"],
        ["bench", "retrieval", "--scene", DEMO],
        ["bench", "ablations", "--scene", DEMO],
        ["bench", "noise", "--scene", DEMO],
        ["bench", "budget", "--scene", DEMO],
        ["bench", "qa", "--scene", DEMO],
        ["bench", "sequential", "--scene", DEMO],
    ],
)
def test_limit_is_one_rule_in_every_command(tmp_path, capsys, no_engine, monkeypatch, command, value):
    import finder.api

    monkeypatch.setattr(finder.api.Finder, "find", lambda *a, **k: pytest.fail("a query ran"))
    out = ["--out", str(tmp_path / "out")] if command[0] == "bench" else []
    refused(capsys, [*command, *out, "--limit", value], f"--limit must be at least 1 (got {value})")
    assert not (tmp_path / "out").exists()


def test_limit_rule_holds_in_the_python_api(demo_suite, tmp_path):
    from finder.bench.runner import subset
    from finder.bench.sequential import bench_scenes
    from finder.errors import ConfigError

    for bad in (0, -1):
        with pytest.raises(ConfigError, match="--limit must be at least 1"):
            subset(demo_suite.queries, bad)
        with pytest.raises(ConfigError, match="--limit must be at least 1"):
            bench_scenes(None, Path(DEMO), "questions", bad)
    assert len(subset(demo_suite.queries, 1)) == 1 and subset(demo_suite.queries, None) == demo_suite.queries
    _, scenes = bench_scenes(None, Path(DEMO), "questions", 2)
    assert len(scenes[0].items) == 2


def test_session_clear_keep_must_not_be_negative(tmp_path, capsys):
    path = tmp_path / "s.json"
    assert main(["session", "new", str(path), "--scene", DEMO]) == 0
    doc = json.loads(path.read_text())
    doc["history"] = [
        {"name": "towel", "query": "the towel", "room": "bathroom", "position": [0.0, 0.0, 0.0]},
        {"name": "mug", "query": "the mug", "room": "kitchen", "position": [1.0, 0.0, 0.0]},
    ]
    path.write_text(json.dumps(doc))
    before = path.read_text()
    capsys.readouterr()
    refused(capsys, ["session", "clear", str(path), "--keep", "-1"], "--keep must be 0 or more (got -1)")
    assert path.read_text() == before  # no entry dropped
    assert main(["session", "clear", str(path), "--keep", "1"]) == 0
    assert [e["name"] for e in json.loads(path.read_text())["history"]] == ["towel"]


# ---------------------------------------------------------------- finder report
def test_report_truth_needs_scene(tmp_path, capsys):
    trace, html = tmp_path / "t.json", tmp_path / "r.html"
    assert main(["find", "--scene", DEMO, "--query", "the towel in the bathroom", "--trace", str(trace)]) == 0
    capsys.readouterr()
    refused(capsys, ["report", str(trace), "--out", str(html), "--truth", "3"], "--truth needs --scene")
    assert not html.exists()
    assert main(["report", str(trace), "--out", str(html), "--truth", "3", "--scene", DEMO]) == 0
    assert html.stat().st_size > 0


def test_report_refuses_a_fifo_as_trace_instead_of_blocking(tmp_path, capsys):
    fifo = tmp_path / "trace.json"
    os.mkfifo(fifo)
    refused(capsys, ["report", str(fifo), "--out", str(tmp_path / "r.html")], "is not a regular file")


# ---------------------------------------------------------------- finder world queries / suite
def test_world_queries_refuses_negative_counts_and_names_a_non_scene(tmp_path, capsys):
    scene = _demo_copy(tmp_path)
    before = (scene / "queries.jsonl").read_text()
    for option in ("--simple", "--hard", "--tasks"):
        refused(capsys, ["world", "queries", "--scene", str(scene), option, "-1"], f"{option} must be 0 or more")
    assert (scene / "queries.jsonl").read_text() == before  # nothing rewritten
    empty = tmp_path / "empty"
    empty.mkdir()
    # a folder that is neither a scene nor a suite is named as a bad scene, not as a query-set mix-up
    refused(capsys, ["world", "queries", str(empty)], "no known scene layout")
    refused(capsys, ["world", "queries", str(tmp_path / "nowhere")], "does not exist")


def test_world_suite_refuses_an_out_that_is_a_file(tmp_path, capsys):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    refused(capsys, ["world", "suite", "--name", "smoke-v1", "--out", str(a_file)], "is a file, not a folder")
    refused(capsys, ["world", "suite", "--name", "nope", "--out", str(tmp_path / "s")], "unknown suite 'nope'")
    assert a_file.read_text() == "x" and not (tmp_path / "s").exists()


# ---------------------------------------------------------------- every error has a fix
FILES = [
    *sorted((SRC / "bench").glob("*.py")),
    *(SRC / p for p in ("world/cli.py", "world/suite_cli.py")),
]
FILES.append(SRC / "report" / "cli.py")
ERRORS = {"FinderError", "ConfigError", "SceneError", "StageError", "RequestError", "OutputError", "BadParameter"}


def test_every_error_raised_by_the_bench_world_and_report_commands_has_a_fix():
    missing = []
    for f in FILES:
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Call):
                continue
            fn = node.func
            name = fn.id if isinstance(fn, ast.Name) else fn.attr if isinstance(fn, ast.Attribute) else ""
            if name == "BadParameter" or (name in ERRORS and len(node.args) + len(node.keywords) < 2):
                missing.append(f"{f.relative_to(SRC)}:{node.lineno} {name}")
    assert missing == []


# ---------------------------------------------------------------- worker processes
@pytest.mark.parametrize(
    "command",
    [
        ["bench", "retrieval", "--scene", DEMO, "--limit", "1"],
        ["bench", "budget", "--scene", DEMO, "--limit", "1"],
        ["bench", "qa", "--scene", DEMO, "--limit", "1"],
        ["world", "generate", "--seed", "0", "--frames", "2"],
        ["world", "suite", "--name", "smoke-v1"],
    ],
)
def test_workers_over_the_limit_are_refused_before_any_process_starts(
    tmp_path, capsys, no_engine, monkeypatch, command
):
    import finder.limits as output

    monkeypatch.setattr(output, "usable_cores", lambda: 2)
    out = tmp_path / "out"
    flat = refused(capsys, [*command, "--out", str(out), "--workers", "17"], "--workers 17 is over the limit of 16")
    assert "give --workers 2" in flat and not out.exists()
    assert ("--ray" in flat) == (command[:2] != ["world", "generate"])  # only where the command has --ray


def test_sixteen_workers_on_two_cores_pass_the_check(monkeypatch):
    import finder.limits as output

    monkeypatch.setattr(output, "usable_cores", lambda: 2)
    output.check_workers(16)
    output.check_workers(10_000, ray="ray://head:10001")  # a cluster's workers are the cluster's
    with pytest.raises(output.ConfigError, match="over the limit"):
        output.check_workers(17, ray="local")


def test_a_binary_query_file_in_a_suite_is_bad_input(tmp_path):
    """Suites read their query files through ``read_jsonl``: binary bytes are a FinderError (exit 2)."""
    from finder.errors import FinderError, StageError
    from finder.world.queries.basic import read_queries

    p = tmp_path / "queries.jsonl"
    p.write_bytes(b"\xaf\xfe\x00binary")
    with pytest.raises(FinderError, match="is not UTF-8 text") as e:
        read_queries(p)
    assert e.value.fix and not isinstance(e.value, StageError)
