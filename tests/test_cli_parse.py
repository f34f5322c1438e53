"""``finder parse``: the rule planner's SearchPlan for a query, through the installed command."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from finder.find_cli import demo_scene_path

FINDER = str(Path(sys.executable).with_name("finder"))
ENV = {**os.environ, "COLUMNS": "200", "FINDER_TEXT_SIMILARITY": "lexical"}
ENV.pop("FINDER_DEBUG", None)

if not Path(FINDER).exists():
    pytest.skip(f"no installed `finder` script beside {sys.executable}: pip install -e .", allow_module_level=True)


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [FINDER, "parse", *args], capture_output=True, text=True, timeout=120, env=ENV, stdin=subprocess.DEVNULL
    )


def test_summary_shows_target_landmarks_ranking_and_rooms():
    cp = run("There is a brown chair. The chair is not at the table. It is the one farthest from the door.")
    assert cp.returncode == 0, cp.stderr
    out = cp.stdout
    assert "target: chair (color brown)" in out
    assert "landmark: table - not near" in out
    assert "landmark: door - ranking reference" in out
    assert "ranking: superlative distance max to door" in out
    assert "rooms:" in out and cp.stderr == ""


def test_json_is_the_search_plan():
    cp = run("the table with two chairs in the kitchen", "--json")
    assert cp.returncode == 0, cp.stderr
    plan = json.loads(cp.stdout)
    assert plan["primary"]["name"] == "table"
    chair = plan["supports"][0]
    assert chair["name"] == "chair" and chair["relation"]["count"] == 2 and chair["relation"]["type"] == "near"
    assert [s["name"] for s in plan["scope_plan"]["hard_scopes"]] == ["kitchen"]


def test_synonyms_and_verbose_show_the_resolution_and_wordnet():
    cp = run("the settee next to the window", "--verbose")
    assert cp.returncode == 0, cp.stderr
    assert "target: sofa" in cp.stdout and "'settee' read as sofa" in cp.stdout
    assert "wordnet:" in cp.stdout and "goal: relation: next_to window" in cp.stdout


def test_scene_resolves_rooms():
    cp = run("the towel in the bathroom", "--scene", str(demo_scene_path()), "--json")
    assert cp.returncode == 0, cp.stderr
    assert json.loads(cp.stdout)["scope_plan"]["hard_scopes"][0]["kind"] == "room"
    bad = run("the towel in the garage", "--scene", str(demo_scene_path()))
    assert bad.returncode == 2 and "garage" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.parametrize("query", ["", "   ", "it", "the the"])
def test_empty_or_unusable_query_exits_2(query):
    cp = run(query)
    assert cp.returncode == 2 and cp.stdout == ""
    assert cp.stderr.startswith("error:") and "Traceback" not in cp.stderr
