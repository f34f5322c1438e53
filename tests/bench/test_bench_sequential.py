"""finder bench sequential on one small scene: harness vs isolated episodes vs the static map."""

from __future__ import annotations

import json

import pytest

from finder.bench.sequential import bench_scenes, run_sequential, summarize_chains, write_sequential_report
from finder.find_cli import demo_scene_path


def test_bench_sequential_demo_scene(tmp_path):

    label, scenes = bench_scenes(None, demo_scene_path(), "chains", limit=3)
    assert label == "demo" and len(scenes[0].items) == 3
    out = tmp_path / "seq"
    res = run_sequential(label, scenes, ["harness", "isolated", "static-map"], out)
    s = {m: summarize_chains(o) for m, o in res.items()}
    assert s["harness"]["chains"] == 3 and s["harness"]["steps"] == sum(len(c.steps) for c in scenes[0].items)
    # back-references ("it", "where it was") resolve only through the history
    assert s["harness"]["s_acc_by_kind"].get("where_it_was", 0) > s["isolated"]["s_acc_by_kind"].get("where_it_was", 0)
    assert s["harness"]["t_acc"] >= s["isolated"]["t_acc"]
    text = write_sequential_report(res, out)
    assert "t-acc" in text and json.loads((out / "summary.json").read_text())["harness"]["chains"] == 3
    # a rerun resumes (nothing to run) and returns the same outcomes
    again = run_sequential(label, scenes, ["harness"], out)
    assert [o.model_dump() for o in again["harness"]] == [o.model_dump() for o in res["harness"]]


def test_bench_sequential_refuses_unknown_method(tmp_path):
    from finder.errors import ConfigError

    with pytest.raises(ConfigError):
        run_sequential("x", [], ["oracle"], tmp_path)


def test_chain_with_it_resolves_through_history():
    from finder.api import Finder
    from finder.harness.sequential import inside_box, run_chain
    from finder.scene import load_scene

    sc = load_scene(demo_scene_path())
    pillow = next(o for o in sc.objects if o.id == 50)  # the black pillow in the living room
    steps = ["pick up the black pillow in the living room", "put it on the brown coffee table", "pick it up again"]
    res = run_chain(Finder(), sc, steps)
    assert res[2].reference == "pronoun" and "pillow" in res[2].notes[0]
    assert res[2].status == "found" and inside_box(res[2].position, pillow.bbox_min, pillow.bbox_max)
    assert res[2].injected["resolved_objects"][-1].startswith("pillow")
    iso = run_chain(Finder(), sc, steps, inject=False)
    assert iso[2].status == "error"  # "it" alone names nothing
