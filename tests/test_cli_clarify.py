"""``finder find --ask`` (issue 31) through the installed ``finder``: the question on a real
terminal (tmux), answered with keys; exit 4 for a question left open (no terminal answer, --json,
or config ask "auto" without --ask); a query that is not ambiguous is found as before."""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from finder.find_cli import demo_scene_path

FINDER = str(Path(sys.executable).with_name("finder"))
DEMO = str(demo_scene_path())
ENV = {**os.environ, "COLUMNS": "200", "FINDER_TEXT_SIMILARITY": "lexical"}
ENV.pop("FINDER_DEBUG", None)
TMUX = shutil.which("tmux")

if not Path(FINDER).exists():
    pytest.skip(f"no installed `finder` script beside {sys.executable}: pip install -e .", allow_module_level=True)


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [FINDER, *args], capture_output=True, text=True, timeout=timeout, env=ENV, stdin=subprocess.DEVNULL
    )


def test_ask_without_a_terminal_answer_exits_4_with_the_question():
    cp = run("find", "--scene", DEMO, "-q", "the pillow", "--ask")
    assert cp.returncode == 4, (cp.stdout, cp.stderr)
    assert "question: Do you mean" in cp.stdout and "1. " in cp.stdout and "2. " in cp.stdout
    assert "Traceback" not in cp.stderr


def test_json_stays_one_document_and_exits_4(tmp_path):
    cp = run("find", "--scene", DEMO, "-q", "the pillow", "--ask", "--json")
    assert cp.returncode == 4, cp.stderr
    res = json.loads(cp.stdout)
    assert res["status"] == "needs_clarification" and res["question"].endswith("?")
    assert [o["number"] for o in res["options"]] == [1, 2]
    cfg = tmp_path / "ask.json"
    cfg.write_text('{"ask": "auto"}')  # the config asks; no --ask: the question, exit 4
    cp = run("find", "--scene", DEMO, "-q", "the pillow", "--config", str(cfg))
    assert cp.returncode == 4 and "question:" in cp.stdout


def test_without_ask_the_tie_is_accepted_as_before():
    cp = run("find", "--scene", DEMO, "-q", "the pillow")
    assert cp.returncode == 0 and "query ambiguity" in cp.stdout and "question" not in cp.stdout


def _tmux(sock: str, *args: str) -> str:
    return subprocess.run([TMUX, "-L", sock, *args], capture_output=True, text=True, timeout=20, env=ENV).stdout


def _wait_for(sock: str, text: str, timeout: float = 90) -> str:
    end, screen = time.monotonic() + timeout, ""
    while time.monotonic() < end:
        screen = _tmux(sock, "capture-pane", "-p", "-J", "-t", "ask", "-S", "-200")
        if text in screen:
            return screen
        time.sleep(0.2)
    raise AssertionError(f"{text!r} never showed; the screen:\n{screen}")


@pytest.mark.skipif(TMUX is None, reason="tmux is not installed: the terminal test needs a real terminal")
def test_the_question_is_answered_on_a_terminal(tmp_path):
    sock, rc = f"finder-ask-{uuid.uuid4().hex[:8]}", tmp_path / "rc"
    cmd = " ".join(map(shlex.quote, [FINDER, "find", "--scene", DEMO, "-q", "the pillow", "--ask"]))
    _tmux(sock, "new-session", "-d", "-s", "ask", "-x", "200", "-y", "50", f"{cmd}; echo $? > {rc}; sleep 30")
    try:
        screen = _wait_for(sock, "answer (1-2")
        assert "question: Do you mean" in screen
        first = next(ln for ln in screen.splitlines() if ln.strip().startswith("1. "))
        _tmux(sock, "send-keys", "-t", "ask", "1", "Enter")
        end = time.monotonic() + 60
        while not rc.exists() and time.monotonic() < end:
            time.sleep(0.2)
        screen = _tmux(sock, "capture-pane", "-p", "-J", "-t", "ask", "-S", "-200")
        assert rc.read_text().strip() == "0", screen
        found = next(ln for ln in screen.splitlines() if ln.startswith("found "))
        assert "found pillow at (" in found
        x = first.split(" at (")[1].split(",")[0]  # the chosen option's position is where it was found
        assert f"({x}," in found, (first, found)
    finally:
        _tmux(sock, "kill-server")
