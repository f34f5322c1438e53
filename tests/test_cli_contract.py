"""The command line's contract, through real subprocesses of the installed ``finder``:
usage errors get typer's usage message and exit 2; 0 found, 1 not found, 2 bad input,
3 a stage error, 130 Ctrl-C; errors on stderr, never a traceback; ``--json`` stdout is
valid JSON in every case; output paths are checked before the run; ``finder bench`` with
2 workers stops within 5 s of Ctrl-C, leaves its JSONL whole and resumes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from finder.bench.runner import read_outcomes
from finder.find_cli import demo_scene_path
from support.fake_openai import closed_port
from support.signals import interruptible

FINDER = str(Path(sys.executable).with_name("finder"))
DEMO = str(demo_scene_path())
ENV = {**os.environ, "COLUMNS": "200"}
ENV.pop("FINDER_DEBUG", None)

if not Path(FINDER).exists():
    pytest.skip(f"no installed `finder` script beside {sys.executable}: pip install -e .", allow_module_level=True)


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [FINDER, *args], capture_output=True, text=True, timeout=timeout, env=ENV, stdin=subprocess.DEVNULL
    )


def no_traceback(cp: subprocess.CompletedProcess) -> None:
    assert "Traceback" not in cp.stderr + cp.stdout, cp.stderr


@pytest.mark.parametrize(
    "args, says",
    [
        ((), "Usage"),
        (("find",), "Missing option"),
        (("find", "--scene", DEMO), "Missing option '--query'"),
        (("find", "--scene", DEMO, "--query", "x", "--bogus"), "No such option: --bogus"),
        (("world", "generate", "--seed", "abc", "--out", "/tmp/x"), "Invalid value for '--seed'"),
        (("bench", "retrieval", "--workers", "two"), "Invalid value for '--workers'"),
        (("nonsense",), "No such command"),
    ],
)
def test_usage_errors_exit_2_with_typers_usage_message(args, says):
    cp = run(*args)
    assert cp.returncode == 2, (cp.stdout, cp.stderr)
    no_traceback(cp)
    assert says in cp.stderr + cp.stdout
    if args:  # a usage error is an error: stderr, nothing on stdout
        assert says in cp.stderr and cp.stdout == ""


def test_found_exits_0_and_not_found_exits_1():
    found = run("find", "--scene", DEMO, "--query", "the towel in the bathroom")
    assert found.returncode == 0 and "found towel" in found.stdout and found.stderr == ""
    missing = run("find", "--scene", DEMO, "--query", "the piano", "--max-loops", "1", "--json")
    assert missing.returncode == 1
    assert json.loads(missing.stdout)["status"] == "not_found"


def test_bad_input_exits_2_on_stderr_and_json_stays_valid(tmp_path):
    room = run("find", "--scene", DEMO, "--query", "the towel", "--room", "garage")
    assert room.returncode == 2 and room.stdout == ""
    assert "room 'garage' is not in scene 'demo'" in room.stderr.replace("\n", " ")
    as_json = run("find", "--scene", DEMO, "--query", "the towel", "--room", "garage", "--json")
    assert as_json.returncode == 2
    res = json.loads(as_json.stdout)
    assert res["status"] == "error" and res["error_kind"] == "input" and "garage" in as_json.stderr
    for args in (
        ("--scene", str(tmp_path / "nowhere"), "--query", "x"),
        ("--scene", DEMO, "--query", "   "),
        ("--scene", DEMO, "--query", "x", "--preset", "nope"),
        ("--scene", DEMO, "--query", "x", "--config", str(tmp_path / "missing.json")),
    ):
        cp = run("find", *args, "--json")
        no_traceback(cp)
        assert cp.returncode == 2 and cp.stderr.startswith("error: ") and "fix: " in cp.stderr, (args, cp.stderr)
        err = json.loads(cp.stdout)
        assert err["status"] == "error" and err["error"]["exit_code"] == 2 and err["error"]["message"]


def test_output_paths_are_checked_before_the_run(tmp_path):
    t0 = time.monotonic()
    cp = run(
        "find",
        "--scene",
        DEMO,
        "--query",
        "the towel in the bathroom",
        "--trace",
        str(tmp_path / "no" / "such" / "folder" / "t.json"),
    )
    assert cp.returncode == 2 and "does not exist" in cp.stderr and "mkdir -p" in cp.stderr
    no_traceback(cp)
    assert "loop 1" not in cp.stdout and time.monotonic() - t0 < 30  # refused before any loop ran
    cp = run("find", "--scene", DEMO, "--query", "x", "--trace", str(tmp_path))
    assert cp.returncode == 2 and "is a folder" in cp.stderr
    ok = tmp_path / "t.json"
    cp = run("find", "--scene", DEMO, "--query", "the towel in the bathroom", "--trace", str(ok))
    assert cp.returncode == 0 and json.loads(ok.read_text())["status"] == "found"


def test_a_stage_error_exits_3(tmp_path):
    """The LLM planner with no rule fallback and its server down: a stage error, not bad input."""
    cfg = tmp_path / "cfg.json"
    cfg.write_text(
        json.dumps(
            {
                "planner": "llm",
                "planner_options": {
                    "fallback": None,
                    "model": "openai",
                    "model_options": {"base_url": f"http://127.0.0.1:{closed_port()}/v1", "max_retries": 0},
                },
            }
        )
    )
    cp = run("find", "--scene", DEMO, "--query", "the towel", "--config", str(cfg), "--json")
    assert cp.returncode == 3, cp.stderr
    res = json.loads(cp.stdout)
    assert res["status"] == "error" and res["error_kind"] == "stage" and "Connection refused" in res["reason"]
    assert "error:" in cp.stderr
    no_traceback(cp)


def _wait_for(pred, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.1)


def test_ctrl_c_exits_130_without_a_traceback(demo_suite_folder, tmp_path):
    """A one-process benchmark (the query runs in the CLI's own process) interrupted mid-run."""
    suite, out = demo_suite_folder, tmp_path / "out"
    log = out / "adaptive.jsonl"
    p = subprocess.Popen(
        [FINDER, "bench", "retrieval", "--suite", str(suite), "--method", "adaptive", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        stdin=subprocess.DEVNULL,
        preexec_fn=interruptible,
    )
    try:
        _wait_for(
            lambda: log.exists() and log.read_text().count("\n") >= 1 or p.poll() is not None, 120, "a logged query"
        )
        assert p.poll() is None, "the benchmark finished before it could be interrupted"
        p.send_signal(signal.SIGINT)
        out_text, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, (out_text[-500:], err[-2000:])
    assert "Traceback" not in err and "interrupted" in err
    assert log.read_text().endswith("\n") and read_outcomes(log)


@pytest.mark.slow
def test_bench_with_two_workers_stops_within_5_s_of_ctrl_c_and_resumes(demo_suite_folder, tmp_path):
    suite, out = demo_suite_folder, tmp_path / "out"
    log = out / "adaptive.jsonl"
    args = [
        FINDER,
        "bench",
        "retrieval",
        "--suite",
        str(suite),
        "--method",
        "adaptive",
        "--workers",
        "2",
        "--out",
        str(out),
    ]
    p = subprocess.Popen(
        args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=interruptible,
    )
    try:
        _wait_for(
            lambda: log.exists() and log.read_text().count("\n") >= 2 or p.poll() is not None, 120, "two logged queries"
        )
        assert p.poll() is None, "the benchmark finished before it could be interrupted"
        t0 = time.monotonic()
        os.killpg(p.pid, signal.SIGINT)  # as a terminal's Ctrl-C does: the whole process group
        out_text, err = p.communicate(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130 and stopped < 5.0, (stopped, err[-1500:])
    assert "Traceback" not in err and "rerun the same command to resume" in out_text + err
    text = log.read_text()
    assert text.endswith("\n")  # whole lines only
    logged = read_outcomes(log)
    assert len(logged) == text.count("\n") and len(logged) < 12
    again = subprocess.run(args, capture_output=True, text=True, timeout=300, env=ENV, stdin=subprocess.DEVNULL)
    assert again.returncode == 0, again.stderr[-1500:]
    assert f"{len(logged)} queries already logged" in again.stdout
    final = read_outcomes(log)
    assert len(final) == len({o.query_id for o in final}) == 12  # every query once: nothing rerun
