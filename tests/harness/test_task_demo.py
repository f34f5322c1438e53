"""``finder demo --tasks`` on the shipped day recording (demo-day): the chain's steps and two
questions, with what the harness injected and whether each answer matches the ground truth."""

from __future__ import annotations

from finder.cli import main
from finder.find_cli import demo_scene_path
from finder.scene import load_scene


def test_demo_day_is_a_small_recording_of_three_visits():
    root = demo_scene_path("demo-day")
    size = sum(p.stat().st_size for p in root.rglob("*") if p.is_file())
    assert size < 5 * 2**20  # the demo stays a few MB
    sc = load_scene(root)
    day = sc.metadata["day"]
    assert len(day["visits"]) == 3 and any(c["moved"] for c in day["changes"][1:])
    ts = [f.timestamp for f in sc.frames]
    assert all(t is not None for t in ts) and ts == sorted(ts)


def test_demo_tasks_runs_a_chain_and_questions_through_the_harness(capsys):
    assert main(["demo", "--tasks"]) == 0
    out = capsys.readouterr().out
    assert "task chain" in out and "step 1" in out and "injected step_label" in out
    assert "resolved" in out  # a back-reference resolved through the session's history
    assert out.count("question:") == 2 and "time window [" in out
    verdicts = out.count("-> correct") + out.count("-> wrong")
    assert verdicts >= 4 and out.count("-> correct") >= verdicts // 2
