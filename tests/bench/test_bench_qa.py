"""finder bench qa on a tiny day suite: typed answers, the three methods, resume and CLI."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("embreex")


@pytest.mark.slow
def test_bench_qa_and_sequential_on_tiny_day_suite(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from finder.bench.cli import app
    from finder.bench.qa import summarize_qa
    from finder.bench.sequential import read_log
    from finder.world.suites import build_suite

    monkeypatch.setenv("FINDER_CACHE", str(tmp_path / "cache"))
    root = build_suite("day-smoke-v1")
    d = root / "day-smoke-v1-s005"
    assert (d / "questions.jsonl").is_file() and (d / "chains.jsonl").is_file()
    runner = CliRunner()
    out = tmp_path / "qa"
    r = runner.invoke(app, ["qa", "--suite", str(root), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    summ = json.loads((out / "summary.json").read_text())
    assert set(summ) == {"harness", "isolated", "static-map"}
    from finder.bench.qa import QAOutcome

    outs = read_log(out / "harness.jsonl", QAOutcome)
    assert outs and summarize_qa(outs)["questions"] == summ["harness"]["questions"]
    # a rerun resumes; other settings are refused
    r = runner.invoke(app, ["qa", "--suite", str(root), "--out", str(out), "-q", "--method", "harness"])
    assert r.exit_code == 0
    r = runner.invoke(app, ["qa", "--suite", str(root), "--out", str(out), "-q", "--preset", "single-shot"])
    assert r.exit_code != 0 and "other settings" in str(r.exception)
    r = runner.invoke(app, ["sequential", "--suite", str(root), "--out", str(tmp_path / "seq"), "-q"])
    assert r.exit_code == 0, r.output
    assert "t-acc" in r.output


def test_answers_are_typed_and_scored():
    from finder.harness.answers import Answer, correct, temp_error_min
    from finder.world.days.questions import Question

    q = Question(
        id="q",
        scene="s",
        question="when did I last see the mug?",
        kind="when_last_seen",
        answer_type="time",
        answer=600.0,
        time=600.0,
    )
    assert correct(Answer(type="time", time=650.0), q) and not correct(Answer(type="time", time=900.0), q)
    assert temp_error_min(Answer(type="time", time=660.0), q) == pytest.approx(1.0)
    c = Question(
        id="c", scene="s", question="how many mugs are in the kitchen?", kind="count", answer_type="count", answer=2
    )
    assert correct(Answer(type="count", value=2), c) and not correct(Answer(type="count", value=1), c)
    room = Question(
        id="r",
        scene="s",
        question="which room is the mug in?",
        kind="which_room",
        answer_type="attribute",
        answer="living_room",
    )
    assert correct(Answer(type="attribute", value="living room"), room)


def test_parse_question_kinds():
    from finder.harness.qa import parse_question

    p = parse_question("Where was the red mug before I last went to the bedroom?")
    assert (p.kind, p.object, p.event_room) == ("where_before", "the red mug", "bedroom")
    p = parse_question("where was the kettle at 12:34?")
    assert (p.kind, p.clock) == ("where_at_time", "12:34")
    p = parse_question("how many mugs are in the kitchen?")
    assert (p.kind, p.object, p.room) == ("count", "mug", "kitchen")
    assert parse_question("is there a towel in the bathroom?").kind == "is_there"
    assert parse_question("how long was the bottle in the living room?").room == "living room"


@pytest.mark.parametrize(
    "question, kind, obj, room, clock, event",
    [
        ("what time did I last see the remote?", "when_last_seen", "the remote", None, None, None),
        ("when was the last time I saw the umbrella?", "when_last_seen", "the umbrella", None, None, None),
        ("how many cups did you see in the kitchen", "count", "cup", "kitchen", None, None),
        ("Is the lamp still in the living room?", "is_there", "the lamp", "living room", None, None),
        ("are there any towels in the bathroom", "is_there", "towels", "bathroom", None, None),
        ("In which room is the backpack now?", "which_room", "the backpack", None, None, None),
        ("where was the red mug around 7 pm", "where_at_time", "the red mug", None, "19:00", None),
        ("where was the kettle before we went into the kitchen", "where_before", "the kettle", None, None, "kitchen"),
        ("how long has the laptop been in the office?", "how_long", "the laptop", "office", None, None),
        ("what is lying on the bed?", "what_on", "the bed", None, None, None),
        ("Have you seen my phone anywhere?", "where_now", "my phone", None, None, None),
    ],
)
def test_parse_question_other_wordings(question, kind, obj, room, clock, event):
    from finder.harness.qa import parse_question

    p = parse_question(question)
    assert (p.kind, p.object, p.room, p.clock, p.event_room) == (kind, obj, room, clock, event)
