"""``finder bench budget`` and ``--scene``: the sweep's settings and method strings, its table and
SVG, suites made of scene folders, the frames/hint summary, and the nine ablation variants."""

import json

import pytest
from typer.testing import CliRunner

from finder.bench.budget import feedback_rows, scenes_suite, sweep_methods, write_budget_report
from finder.bench.cli import ABLATIONS, ablation_methods, app
from finder.bench.methods import parse_method
from finder.bench.runner import run_retrieval
from finder.config import PRESETS
from finder.errors import ConfigError
from finder.find_cli import demo_scene_path


def test_config_overrides_in_method_strings():
    m = parse_method("adaptive@frame_cap=50,primary_phrases=1+miss_rate=0.3")
    cfg = m.config()
    assert (cfg.frame_cap, cfg.primary_phrases, cfg.detector.miss_rate) == (50, 1, 0.3)
    with pytest.raises(ConfigError, match="not FinderConfig"):
        parse_method("adaptive@frame_kap=50")
    with pytest.raises(ConfigError, match="Finder presets only"):
        parse_method("static-map@frame_cap=50")


def test_sweep_settings_are_two_axes_through_the_defaults():
    s = sweep_methods(caps=(25, 200), phrases=(1, 2, 3))
    assert [(c, p) for c, p, _ in s] == [(25, 2), (200, 2), (200, 1), (200, 3)]
    assert len(sweep_methods(caps=(25, 200), phrases=(1, 2), grid=True)) == 4
    assert all(parse_method(m).config().frame_cap == c for c, _, m in s)


def test_nine_ablation_variants_all_build(monkeypatch):
    monkeypatch.delenv("FINDER_LLM_BASE_URL", raising=False)
    ms = ablation_methods()
    assert len(ms) == len(ABLATIONS) == 9
    assert "llm-selection-planner-local" in ms and all(m in PRESETS for m in ms)
    assert PRESETS["no-feedback"] == {"feedback": False}
    monkeypatch.setenv("FINDER_LLM_BASE_URL", "http://127.0.0.1:9/v1")
    assert "llm-selection-planner" in ablation_methods()


def test_scene_folders_as_a_suite_and_budget_report(tmp_path):
    suite = scenes_suite([demo_scene_path()])
    assert suite.name == "scenes" and len(suite.scenes) == 1 and suite.queries
    settings = sweep_methods(caps=(10, 40), phrases=(1, 2), default_cap=40)
    res = run_retrieval(suite, [m for _, _, m in settings], tmp_path, limit=2)
    text = write_budget_report(settings, res, tmp_path, "t")
    assert "| 10 | 2 |" in text and "never exceed the cap" in text
    rows = json.loads((tmp_path / "budget.json").read_text())
    assert all(r["max_frames"] <= r["frame_cap"] for r in rows)
    svg = (tmp_path / "budget.svg").read_text()
    assert svg.startswith("<svg") and "Perception budget" in svg and "Phrase budget" in svg
    table = feedback_rows({settings[0][2]: res[settings[0][2]]}, {settings[0][2]: 10})
    assert "max frames/loop" in table and "| 10 |" in table


def test_scene_option_must_hold_queries(tmp_path):
    with pytest.raises(Exception, match="queries.jsonl"):
        scenes_suite([tmp_path])


def test_budget_and_retrieval_commands_with_scene(tmp_path):
    runner = CliRunner()
    demo = str(demo_scene_path())
    r = runner.invoke(
        app,
        [
            "budget",
            "--scene",
            demo,
            "--caps",
            "10,40",
            "--phrases",
            "1",
            "--limit",
            "2",
            "--out",
            str(tmp_path / "b"),
            "-q",
        ],
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "b" / "budget.svg").is_file() and "frame cap" in r.output
    r = runner.invoke(
        app, ["retrieval", "--scene", demo, "--method", "adaptive", "--limit", "2", "--out", str(tmp_path / "r"), "-q"]
    )
    assert r.exit_code == 0, r.output
    assert "max frames/loop" in (tmp_path / "r" / "report.md").read_text()
