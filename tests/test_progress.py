"""Progress of long commands (finder.progress): live bars on a terminal with M/N and an extra field,
plain lines elsewhere, nothing with ``--quiet``; through the installed ``finder`` for bench and world."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from finder.progress import Reporter, as_reporter, progress_reporter

FINDER = str(Path(sys.executable).with_name("finder"))
ENV = {**os.environ, "COLUMNS": "200"}
ENV.pop("FINDER_DEBUG", None)
TERMINAL = {**ENV, "TTY_COMPATIBLE": "1", "TTY_INTERACTIVE": "1"}  # rich draws its bars into the pipe
BAR = "━"


def console(terminal: bool) -> tuple[Console, io.StringIO]:
    buf = io.StringIO()
    return Console(file=buf, force_terminal=terminal, width=120, highlight=False), buf


def finder(*args: str, env: dict) -> subprocess.CompletedProcess:
    cp = subprocess.run([FINDER, *args], capture_output=True, text=True, timeout=300, env=env, stdin=subprocess.DEVNULL)
    assert cp.returncode == 0, cp.stderr[-1500:]
    return cp


def test_live_bar_shows_done_of_total_and_the_extra_field():
    con, buf = console(terminal=True)
    with progress_reporter(con) as rep:
        task = rep.task("[adaptive]", 4, "queries", every=1)
        task.advance(info="S@1 50.0")
        rep.note("a line above the bar")
    out = buf.getvalue()
    assert BAR in out and "1/4" in out and "queries" in out and "S@1 50.0" in out
    assert "a line above the bar" in out
    assert "[adaptive] 1/4 queries" not in out  # the bar replaces the counter lines


def test_plain_lines_off_a_terminal_and_nothing_when_quiet():
    con, buf = console(terminal=False)
    with progress_reporter(con) as rep:
        task = rep.task("[adaptive]", 4, "queries", every=2)
        for _ in range(4):
            task.advance(info="S@1 50.0")
        rep.note("done")
    assert BAR not in buf.getvalue()
    assert buf.getvalue().splitlines() == [
        "[adaptive] 2/4 queries, 0s, S@1 50.0",
        "[adaptive] 4/4 queries, 0s, S@1 50.0",
        "done",
    ]
    for terminal in (True, False):
        con, buf = console(terminal)
        with progress_reporter(con, quiet=True) as rep:
            rep.task("[adaptive]", 4, "queries", every=1).advance(info="S@1 50.0")
            rep.note("done")
        assert buf.getvalue() == ""


def test_library_functions_take_a_line_callable_or_none():
    lines: list[str] = []
    as_reporter(lines.append).task("[m]", 1, "queries", every=1).advance()
    assert lines == ["[m] 1/1 queries, 0s"]
    silent = as_reporter(None)
    assert isinstance(silent, Reporter) and silent.write is None and silent.bar is None


def test_bench_retrieval_shows_a_bar_on_a_terminal_and_only_the_report_with_quiet(demo_suite_folder, tmp_path):
    suite, out = demo_suite_folder, tmp_path / "out"
    args = ("bench", "retrieval", "--suite", str(suite), "--method", "adaptive", "--limit", "2", "--out", str(out))
    live = finder(*args, env=TERMINAL).stdout
    assert BAR in live and "2/2" in live and "S@1" in live
    quiet = finder(*args, "--quiet", env=TERMINAL).stdout  # resumes: same report, no progress at all
    report = (out / "report.md").read_text()
    assert quiet.startswith(report) and BAR not in quiet and "already logged" not in quiet
    assert quiet[len(report) :].strip().startswith("reports in")


def test_world_generate_shows_rendering_progress_unless_quiet(tmp_path):
    pytest.importorskip("embreex")
    args = (
        "world",
        "generate",
        "--seed",
        "3",
        "--rooms",
        "2",
        "--frames",
        "12",
        "--width",
        "32",
        "--height",
        "24",
        "--workers",
        "1",
    )
    live = finder(*args, "--out", str(tmp_path / "a"), env=TERMINAL).stdout
    assert "rendering frames" in live and BAR in live and "12/12" in live
    quiet = finder(*args, "--out", str(tmp_path / "b"), "--quiet", env=TERMINAL).stdout
    assert quiet.startswith("wrote 12 frames") and len(quiet.splitlines()) == 1
