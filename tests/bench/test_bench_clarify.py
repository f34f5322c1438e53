"""``finder bench clarify`` (issue 31) on a suite over the shipped demo flat: ambiguous cases are
worded without attributes over two or more instances, the simulated person ends at the meant
instance, the reports hold the figures and a few questions, and the command runs end to end."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from finder.api import Finder
from finder.bench.clarify import ambiguous_cases, run_case, summary, unambiguous_cases, write_report
from finder.config import preset
from finder.find_cli import demo_scene_path
from finder.scene import load_scene

FINDER = str(Path(sys.executable).with_name("finder"))


def test_ambiguous_cases_fit_two_or_more_instances_and_name_no_attribute():
    scene = load_scene(demo_scene_path())
    cases = ambiguous_cases(scene, seed=0)
    assert cases and all(c.kind == "ambiguous" for c in cases)
    for c in cases:
        cats = {scene.object(i).category for i in c.valid_ids}
        assert len(c.valid_ids) >= 2 and len(cats) == 1 and c.target_id in c.valid_ids
        words = c.query.split()
        assert words[0] == "the" and not any(w in ("red", "blue", "small", "large", "near", "on") for w in words)
    assert ambiguous_cases(scene, seed=0) == cases  # seeded
    assert len(ambiguous_cases(scene, seed=0, limit=2)) == 2


def test_a_simulated_answer_ends_at_the_meant_instance(demo_suite):
    scene = load_scene(demo_scene_path())
    finder = Finder(preset("adaptive").with_(ask="auto"))
    pillow = next(c for c in ambiguous_cases(scene, seed=0) if c.query == "the pillow")
    out = run_case(finder, scene, pillow)
    assert out.status == "needs_clarification" and out.target_option is not None
    assert out.by_number is True and all(out.self_selected)
    unamb = unambiguous_cases(demo_suite.scenes[0].queries, limit=2)
    assert [len(c.valid_ids) for c in unamb] == [1, 1]
    plain = [run_case(finder, scene, c) for c in unamb]
    s = summary([out, *plain])
    assert s["asks_on_ambiguous"] == {"share": 1.0, "n": 1}
    assert s["resolved_by_number"]["share"] == 1.0 and s["asks_on_unambiguous"]["n"] == 2


def test_the_command_writes_the_report_with_questions(demo_suite_folder, tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "FINDER_TEXT_SIMILARITY": "lexical", "COLUMNS": "200"}
    cp = subprocess.run(
        [FINDER, "bench", "clarify", "--suite", str(demo_suite_folder), "--limit", "2", "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert cp.returncode == 0, cp.stderr
    report = (out / "report.md").read_text()
    assert "asks_on_ambiguous" in report and "## Questions asked" in report and "Do you mean" in report
    s = json.loads((out / "summary.json").read_text())
    assert s["asks_on_ambiguous"]["n"] == 2 and len((out / "outcomes.jsonl").read_text().splitlines()) == 4
    bad = subprocess.run(
        [FINDER, "bench", "clarify", "--suite", str(tmp_path / "none")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "error:" in bad.stderr


def test_write_report_without_results(tmp_path):
    text = write_report([], tmp_path)
    assert "| asks_on_ambiguous | - | 0 |" in text
