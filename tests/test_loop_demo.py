"""The loop end to end on the shipped demo scene, with the default (model-free) stages."""

import json
import shutil

import numpy as np
import pytest

from finder.api import Finder
from finder.bench.runner import request_for, score
from finder.cli import main
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path
from finder.scene import load_scene
from finder.state import FinderRequest, FinderResult
from finder.world.queries.basic import read_queries


@pytest.fixture(scope="module")
def demo():
    return load_scene(demo_scene_path())


@pytest.fixture(scope="module")
def finder():
    return Finder()


def test_demo_queries_mostly_found_and_traces_round_trip(demo, finder):
    queries = read_queries(demo_scene_path() / "queries.jsonl")
    assert len(queries) >= 8
    hits = 0
    for q in queries:
        res = finder.find(demo, request_for(q))
        assert FinderResult.from_json(res.to_json()) == res
        assert 1 <= res.loops_used <= 3 and len(res.trace) == res.loops_used
        assert all(s.decision is not None for s in res.trace)
        assert [s.decision.action for s in res.trace[:-1]] == ["continue"] * (len(res.trace) - 1)
        o = score(demo, q, "adaptive", res.status, res.label, res.centroid, 0.0)
        hits += bool(o.category_correct and o.distance is not None and o.distance < 1.0)
        if res.status == "found":
            assert res.views and res.evidence is not None and res.evidence.candidate_key == res.candidate_key
            assert all(len(s.routed_frames) <= 200 for s in res.trace)
    assert hits >= 0.75 * len(queries)


def test_relation_separates_same_category_instances(demo, finder):
    """Two mugs/books/...: the query's support relation picks the one on the named support."""
    objs = {o.id: o for o in demo.objects}
    for q in read_queries(demo_scene_path() / "queries.jsonl"):
        same = [o for o in demo.objects if o.category == q.category]
        if q.split == "hard" and len(same) > len(q.valid_ids) and q.support_ids:
            res = finder.find(demo, q.query)
            assert res.status == "found"
            d_valid = min(np.linalg.norm(np.subtract(objs[i].centroid, res.centroid)) for i in q.valid_ids)
            assert d_valid < 1.0, q.query
            return
    pytest.skip("demo scene has no hard relational query with a same-category distractor")


def test_target_never_detected_aborts_with_reason(demo, finder):
    res = finder.find(demo, "the saxophone on the sofa")
    assert res.status == "not_found" and res.loops_used == 3
    assert "saxophone" in res.reason and res.trace[-1].decision.action == "abort"


def test_unknown_room_is_reported(demo, finder):
    res = finder.find(demo, FinderRequest(query="the towel", room="garage"))
    assert res.status == "error" and res.error_kind == "input" and "garage" in res.reason
    assert res.fix is not None and "bathroom" in res.fix  # the fix names the rooms the scene has


def test_annotation_detector_without_masks_names_working_detectors(demo, tmp_path):
    root = demo_scene_path()
    shutil.copy(root / "scene.json", tmp_path / "scene.json")
    with open(root / "frames.jsonl") as src, open(tmp_path / "frames.jsonl", "w") as dst:
        for line in src:
            rec = json.loads(line)
            rec.pop("instance", None)
            rec["color"], rec["depth"] = str(root / rec["color"]), str(root / rec["depth"])
            dst.write(json.dumps(rec) + "\n")
    res = Finder(FinderConfig()).find(load_scene(tmp_path, allow_outside_paths=True), "the toilet")
    assert res.status == "error" and "instance masks" in res.reason
    assert res.error_kind == "input"  # a detector that does not fit the scene: exit 2, not 3
    assert res.fix is not None and "sam3" in res.fix and "owlv2" in res.fix


def test_cli_find_prints_loops_and_writes_trace(tmp_path, capsys):
    trace = tmp_path / "trace.json"
    rc = main(
        ["find", "--scene", str(demo_scene_path()), "--query", "the toilet in the bathroom", "--trace", str(trace)]
    )
    out = capsys.readouterr().out
    assert rc == 0 and "loop 1" in out and "judge: accept" in out and "found toilet" in out
    assert FinderResult.model_validate_json(trace.read_text()).status == "found"


def test_cli_demo_runs(capsys):
    assert main(["demo", "--limit", "3"]) == 0
    assert "demo: " in capsys.readouterr().out


def test_cli_bad_preset_is_one_clear_error(capsys):
    rc = main(["find", "--scene", str(demo_scene_path()), "--query", "mug", "--preset", "fastest"])
    err = capsys.readouterr().err
    assert rc == 2 and "unknown preset 'fastest'" in err and "Traceback" not in err
