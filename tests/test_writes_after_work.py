"""Writes that happen after the work never lose its result, and bad session input is exit 2.

``finder find --trace / --report / --rerun`` and the session file of ``finder session step / ask``
are written through a temporary file renamed into place; when that fails after the run (the path
passed the early check, then became a folder, the disk filled up, the rename was refused), the
result is printed as the command would have printed it and the command exits 3 with an ``error:``
line naming the path. Session sub-commands refuse an empty, wordless or over-long text, a bad
session file and an unwritable session path with exit 2 and a ``fix:`` line, before any work. We
run as root, so "read-only" is simulated (os.access, tempfile.mkstemp, os.replace patched).
"""

from __future__ import annotations

import errno
import json
import os
import tempfile
from pathlib import Path

import pytest

from finder.cli import main
from finder.find_cli import demo_scene_path

DEMO = str(demo_scene_path())
DAY = str(demo_scene_path("demo-day"))
TOWEL = ["find", "--scene", DEMO, "--query", "the towel in the bathroom"]


# ---------------------------------------------------------------- sabotage after the work
def _break(path: Path, how: str, monkeypatch) -> None:
    """Make ``path`` unwritable now (after the early check passed): ``folder``: the path becomes
    a folder; ``enospc``: no temporary file can be made; ``replace``: the rename is refused."""
    if how == "folder":
        if path.exists():
            path.unlink()
        path.mkdir()
    elif how == "enospc":

        def full(*a, **k):
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(tempfile, "mkstemp", full)
    else:

        def refused(*a, **k):
            raise PermissionError(errno.EACCES, "Permission denied")

        monkeypatch.setattr(os, "replace", refused)


def _after(monkeypatch, owner, name: str, then) -> None:
    """Run ``owner.name`` for real, then ``then()``: the sabotage lands between work and write."""
    real = getattr(owner, name)

    def wrapped(*a, **k):
        out = real(*a, **k)
        then()
        return out

    monkeypatch.setattr(owner, name, wrapped)


def _no_leftovers(folder: Path, *keep: str) -> None:
    left = sorted(p.name for p in folder.iterdir() if p.name not in keep)
    assert left == [], left  # no temporary file, no half file


# ---------------------------------------------------------------- finder find
@pytest.mark.parametrize("how", ["folder", "enospc", "replace"])
@pytest.mark.parametrize("as_json", [False, True])
def test_find_trace_unwritable_after_the_run_prints_the_result_and_exits_3(tmp_path, capsys, monkeypatch, how, as_json):
    from finder.api import Finder

    trace = tmp_path / "trace.json"
    _after(monkeypatch, Finder, "find", lambda: _break(trace, how, monkeypatch))
    rc = main([*TOWEL, "--trace", str(trace), *(["--json"] if as_json else [])])
    out, err = capsys.readouterr()
    assert rc == 3, (out, err)
    if as_json:  # stdout stays the one result document
        assert json.loads(out)["status"] == "found" and json.loads(out)["label"] == "towel"
    else:
        assert "found towel" in out and "loop 1" in out
    assert f"error: --trace file {trace} could not be written" in err and "fix:" in err
    assert "Traceback" not in err and "internal error" not in err
    _no_leftovers(tmp_path, "trace.json")
    assert not trace.is_file()  # nothing half-written in its place


def test_find_trace_is_written_whole_through_a_temporary_file(tmp_path, capsys):
    trace = tmp_path / "trace.json"
    assert main([*TOWEL, "--trace", str(trace)]) == 0
    assert json.loads(trace.read_text())["label"] == "towel"
    _no_leftovers(tmp_path, "trace.json")


def test_find_report_and_rerun_unwritable_after_the_run_are_each_named_and_the_result_printed(
    tmp_path, capsys, monkeypatch
):
    pytest.importorskip("jinja2")
    pytest.importorskip("rerun")
    from finder.api import Finder

    trace, report, rrd = tmp_path / "t.json", tmp_path / "r.html", tmp_path / "r.rrd"
    # the trace is written first; then the disk is full for the report and the recording
    real = Finder.find

    def run_then_fill(*a, **k):
        res = real(*a, **k)
        import finder.report.cli as rc

        original = rc.write_after_work

        def fill_after_trace(path, text, what="output file"):
            _break(Path(path), "enospc", monkeypatch)
            return original(path, text, what)

        monkeypatch.setattr(rc, "write_after_work", fill_after_trace)
        return res

    monkeypatch.setattr(Finder, "find", run_then_fill)
    rc = main([*TOWEL, "--trace", str(trace), "--report", str(report), "--rerun", str(rrd)])
    out, err = capsys.readouterr()
    assert rc == 3, (out, err)
    assert "found towel" in out
    assert f"--report file {report} could not be written (No space left on device)" in err
    assert f"--rerun file {rrd} could not be written (No space left on device)" in err
    assert err.count("fix:") == 2 and "Traceback" not in err
    assert json.loads(trace.read_text())["label"] == "towel"  # what could be written was
    _no_leftovers(tmp_path, "t.json")


def test_find_report_and_rerun_are_written_through_temporary_files(tmp_path, capsys):
    pytest.importorskip("jinja2")
    pytest.importorskip("rerun")
    report, rrd = tmp_path / "r.html", tmp_path / "r.rrd"
    assert main([*TOWEL, "--report", str(report), "--rerun", str(rrd)]) == 0
    out = capsys.readouterr().out.replace("\n", "")  # rich wraps long lines
    assert f"report: {report}" in out and f"rerun recording: {rrd}" in out
    assert "<html" in report.read_text().lower() and rrd.stat().st_size > 0
    _no_leftovers(tmp_path, "r.html", "r.rrd")


# ---------------------------------------------------------------- finder session: writes after the step
@pytest.fixture
def session(tmp_path, capsys) -> Path:
    path = tmp_path / "s.json"
    assert main(["session", "new", str(path), "--scene", DAY]) == 0
    capsys.readouterr()
    return path


@pytest.mark.parametrize("how", ["folder", "enospc", "replace"])
@pytest.mark.parametrize("as_json", [False, True])
def test_session_step_unwritable_after_the_step_prints_the_step_and_exits_3(session, capsys, monkeypatch, how, as_json):
    import finder.harness.sequential as seq

    before = session.read_text()
    _after(monkeypatch, seq, "run_chain", lambda: _break(session, how, monkeypatch))
    rc = main(["session", "step", str(session), "pick up the towel", *(["--json"] if as_json else [])])
    out, err = capsys.readouterr()
    assert rc == 3, (out, err)
    if as_json:
        step = json.loads(out)
        assert step["status"] == "found" and step["label"] == "towel"
    else:
        assert "found: towel" in out
    assert f"error: session file {session} could not be written" in err and "fix:" in err
    assert "Traceback" not in err and "internal error" not in err
    if how != "folder":  # the old session is intact, not half-written
        assert session.read_text() == before
    _no_leftovers(session.parent, "s.json")


@pytest.mark.parametrize("as_json", [False, True])
def test_session_ask_unwritable_after_the_answer_prints_it_and_exits_3(session, capsys, monkeypatch, as_json):
    import finder.harness.qa as qa

    _after(monkeypatch, qa, "answer_question", lambda: _break(session, "enospc", monkeypatch))
    rc = main(["session", "ask", str(session), "where is the towel?", *(["--json"] if as_json else [])])
    out, err = capsys.readouterr()
    assert rc == 3, (out, err)
    if as_json:
        assert json.loads(out)["type"] == "position"
    else:
        assert out.startswith("position: at (")
    assert f"error: session file {session} could not be written (No space left on device)" in err
    assert "fix:" in err and "Traceback" not in err


def test_session_step_and_ask_write_the_session_whole(session, capsys):
    assert main(["session", "step", str(session), "pick up the towel"]) == 0
    assert main(["session", "ask", str(session), "where is the towel?"]) == 0
    data = json.loads(session.read_text())
    assert data["history"][0]["name"] == "towel" and "towel" in data["mentioned_entities"]
    _no_leftovers(session.parent, "s.json")


# ---------------------------------------------------------------- finder session: bad input, exit 2
def _no_finder(monkeypatch) -> None:
    """Any Finder built (any work started) fails the test."""
    from finder.api import Finder

    def built(*a, **k):
        raise AssertionError("work started before the input was checked")

    monkeypatch.setattr(Finder, "__init__", built)


@pytest.mark.parametrize("command", ["step", "ask"])
@pytest.mark.parametrize(
    "text, says",
    [
        ("", "is empty"),
        ("   ", "is empty"),
        ("?!...", "is only punctuation ('?!...')"),
        ("the towel " * 300, "the limit is 2,000 (finder.limits.MAX_QUERY_CHARS)"),
        ("x" * 200, "(finder.limits.MAX_WORD_CHARS)"),
    ],
)
def test_session_step_and_ask_refuse_wordless_or_over_long_text_before_work(
    session, capsys, monkeypatch, command, text, says
):
    before = session.read_text()
    _no_finder(monkeypatch)
    assert main(["session", command, str(session), text]) == 2
    err = capsys.readouterr().err
    assert says in err and "fix:" in err and "Traceback" not in err, err
    assert session.read_text() == before


def test_session_step_that_does_not_fit_the_session_is_exit_2(session, capsys):
    assert main(["session", "step", str(session), "pick it up again"]) == 2  # nothing resolved yet: "it"?
    out, err = capsys.readouterr()
    assert "cannot find the object to look for" in err and "fix:" in err and "session show" in err
    assert out == ""


@pytest.mark.parametrize("where", ["folder", "read-only folder", "missing folder"])
def test_session_new_refuses_an_unwritable_path_before_work(tmp_path, capsys, monkeypatch, where):
    import finder.scene

    path = tmp_path / "s.json"
    if where == "folder":
        path.mkdir()
    elif where == "read-only folder":
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, mode, **k: Path(p) != tmp_path and real(p, mode, **k))
    else:
        path = tmp_path / "nowhere" / "s.json"

    def loaded(*a, **k):
        raise AssertionError("the scene was loaded before the path was checked")

    monkeypatch.setattr(finder.scene, "load_scene", loaded)
    for force in ([], ["--force"]):
        assert main(["session", "new", str(path), "--scene", DAY, *force]) == 2
        err = capsys.readouterr().err
        says = {"folder": "is a folder", "read-only folder": "is not writable", "missing folder": "does not exist"}
        assert f"session file {path}" in err and says[where] in err and "fix:" in err, err
    assert not path.is_file()


def _bad_sessions(tmp: Path) -> dict[str, tuple[str, str]]:
    """name -> (file content, what the error says)."""
    deep = "[" * 100_000 + "]" * 100_000
    return {
        "not json": ("{not json", "is not valid JSON"),
        "a list": ("[]", "holds a JSON list, not a session object"),
        "nested deep": (deep, "the limit is 64 (finder.limits.MAX_JSON_DEPTH)"),
        "another version": ('{"version": 7}', "is of session version 7; this finder reads version 1"),
        "a wrong type": ('{"history": 5}', "history: Input should be a valid list"),
        "a negative holding": (json.dumps({"scene": DAY, "holding": -1}), "holding: Input should be greater"),
        "a nameless entry": (json.dumps({"scene": DAY, "history": [{"name": " ", "query": ""}]}), "history.0.name"),
        "no scene": ("{}", "names no scene"),
        "a missing scene": (json.dumps({"scene": str(tmp / "gone")}), "cannot be loaded"),
        "not utf-8": (b"\xff\xfe{".decode("latin-1"), "cannot be read"),
    }


@pytest.mark.parametrize(
    "name",
    [
        "not json",
        "a list",
        "nested deep",
        "another version",
        "a wrong type",
        "a negative holding",
        "a nameless entry",
        "no scene",
        "a missing scene",
        "not utf-8",
    ],
)
def test_bad_session_files_are_exit_2_with_a_fix(tmp_path, capsys, monkeypatch, name):
    content, says = _bad_sessions(tmp_path)[name]
    path = tmp_path / "s.json"
    path.write_bytes(content.encode("latin-1") if name == "not utf-8" else content.encode())
    _no_finder(monkeypatch)
    for command, args in [("step", ["pick up the towel"]), ("ask", ["where is the towel?"]), ("show", [])]:
        if command == "show" and name in ("no scene", "a missing scene"):  # show needs no scene
            assert main(["session", "show", str(path)]) == 0
            continue
        assert main(["session", command, str(path), *args]) == 2, command
        err = capsys.readouterr().err
        assert says in err and "fix:" in err and "Traceback" not in err, (command, err)


def test_a_session_file_that_is_a_fifo_or_a_folder_is_refused_without_blocking(tmp_path, capsys):
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    assert main(["session", "show", str(fifo)]) == 2
    assert "is not a regular file" in capsys.readouterr().err
    assert main(["session", "show", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_session_new_refuses_an_over_long_task(tmp_path, capsys):
    path = tmp_path / "s.json"
    assert main(["session", "new", str(path), "--scene", DAY, "--task", "tidy " * 500]) == 2
    err = capsys.readouterr().err
    assert "the task is 2,500 characters long" in err and "fix:" in err and not path.exists()


# ---------------------------------------------------------------- finder serve's token file
def test_a_token_file_that_is_a_fifo_or_too_big_is_refused(tmp_path):
    from finder.errors import ConfigError
    from finder.service.cli import MAX_TOKEN_BYTES, read_token

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ConfigError, match="is not a regular file") as e:
        read_token(fifo)
    assert e.value.fix
    big = tmp_path / "big"
    big.write_text("t" * (MAX_TOKEN_BYTES + 1))
    with pytest.raises(ConfigError, match=f"is over {MAX_TOKEN_BYTES} bytes"):
        read_token(big)
    ok = tmp_path / "ok"
    ok.write_text("secret-token\n")
    assert read_token(ok) == "secret-token"


# ---------------------------------------------------------------- the loop's checkpoints
def test_checkpoints_run_before_every_stage_and_between_chunks_of_frames_and_change_nothing():
    from finder.api import Finder
    from finder.loop import CHECK_FRAMES, checkpoints
    from finder.scene import load_scene

    scene = load_scene(DEMO)

    def run(check=None):
        f = Finder("single-shot")
        inner, calls = f.stages.detector, []

        class Counting:
            def detect(self, scene, frames, queries):
                calls.append(len(frames))
                return inner.detect(scene, frames, queries)

            def __getattr__(self, name):
                return getattr(inner, name)

        f.stages.detector = Counting()
        if check is None:
            return f.find(scene, "the purple elephant"), calls
        with checkpoints(check):
            return f.find(scene, "the purple elephant"), calls

    plain, plain_calls = run()
    seen: list[str] = []
    checked, checked_calls = run(seen.append)
    assert max(plain_calls) > CHECK_FRAMES and len(plain_calls) < len(checked_calls)  # one call, then chunks
    assert max(checked_calls) <= CHECK_FRAMES and sum(checked_calls) == sum(plain_calls)
    stages = ["plan", "route", "detect", "candidates", "evidence", "selection_plan", "select", "judge"]
    assert [w for w in dict.fromkeys(seen)] == stages
    assert seen.count("detect") == len(checked_calls)  # one check before every detector call
    strip = {"timings": True, "trace": {"__all__": {"timings"}}}
    assert checked.model_dump(exclude=strip) == plain.model_dump(exclude=strip)  # same outcome, same trace

    class Late(Exception):
        pass

    def stop_in_detection(where: str) -> None:
        if where == "detect" and seen.count("detect") >= 1:
            raise Late(where)
        seen.append(where)

    seen.clear()
    with pytest.raises(Late):
        run(stop_in_detection)
    assert seen[-1] == "detect" and "candidates" not in seen
