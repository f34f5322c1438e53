"""Suites: stable spec hashes, build/skip/load with a stand-in generator, stats, CLI, real smoke suite."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

from finder.scene import load_scene
from finder.world import suites
from finder.world.queries.stats import collect_stats, stats_markdown
from finder.world.suites import SuiteScene, SuiteSpec, build_suite, get_suite_spec, load_suite
from support.toy_world import OBJECTS, outputs_under_hash_seeds, stand_in_generator


def test_default_suites_have_the_promised_shape():
    hh = get_suite_spec("household-v1")
    assert len(hh.scenes) >= 9 and len({e.seed for e in hh.scenes}) == len(hh.scenes)
    total = sum(hh.resolved(e)["n_simple"] + hh.resolved(e)["n_hard"] for e in hh.scenes)
    assert 1400 <= total <= 1700
    assert len(get_suite_spec("smoke-v1").scenes) == 2


def test_spec_hash_is_stable_and_sensitive():
    a, b = get_suite_spec("smoke-v1"), get_suite_spec("smoke-v1")
    assert a.spec_hash() == b.spec_hash()
    # the same spec with dict keys in another order hashes the same
    c = SuiteSpec.model_validate(json.loads(json.dumps(a.model_dump(mode="json"))[::1]))
    c.world = dict(reversed(list(c.world.items())))
    assert c.spec_hash() == a.spec_hash()
    d = a.model_copy(update={"n_hard": a.n_hard + 1})
    assert d.spec_hash() != a.spec_hash()
    assert d.scene_hash(d.scenes[0]) != a.scene_hash(a.scenes[0])
    # and is independent of the interpreter's string-hash randomisation
    code = "from finder.world.suites import get_suite_spec as g; print(g('smoke-v1').spec_hash())"
    outs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": s},
        ).stdout.strip()
        for s in ("1", "2")
    }
    assert outs == {a.spec_hash()}


def test_build_skip_load_and_stats_with_a_stand_in_generator(tmp_path, monkeypatch):
    spec = SuiteSpec(
        name="toy",
        version=3,
        world={"frames": 3},
        n_simple=5,
        n_hard=5,
        n_tasks=2,
        scenes=[SuiteScene(seed=7), SuiteScene(seed=8, world={"frames": 4}, n_hard=3)],
    )
    monkeypatch.setitem(suites.SUITES, "toy", lambda: spec)
    calls: list[int] = []
    monkeypatch.setattr(suites, "_load_generator", stand_in_generator(calls))
    root = build_suite("toy", tmp_path / "cache", progress=None)
    assert calls == [7, 8] and (root / "suite.json").is_file()
    assert not list(root.glob("*.partial"))
    suite = load_suite(root)
    assert suite.name == "toy" and len(suite) == 2
    for path, queries in suite:
        sc = load_scene(path)
        assert queries and all(q.scene == sc.name for q in queries)
        assert {q.target_id for q in queries} <= {o.id for o in sc.objects}
    assert sum(q.split == "hard" for q in suite.scenes[1].queries) <= 3
    # a second build finds everything up to date; a changed scene entry is rebuilt alone
    build_suite("toy", tmp_path / "cache", progress=None)
    assert calls == [7, 8]
    spec.scenes[1] = SuiteScene(seed=8, world={"frames": 5})
    build_suite("toy", tmp_path / "cache", progress=None)
    assert calls == [7, 8, 8]
    # new query counts rewrite the queries but keep the rendered scene
    spec.n_simple = 3
    build_suite("toy", tmp_path / "cache", progress=None)
    assert calls == [7, 8, 8]
    assert all(sum(q.split == "simple" for q in qs) == 3 for _, qs in load_suite(root))
    suite = load_suite(root)
    st = collect_stats(root)
    assert st["scenes"] == 2 and st["rooms"] == 4 and st["views"] == 3 + 5
    assert st["targets"] == 2 * (len(OBJECTS) - 1)  # the unseen towel is not retrievable
    assert st["single"] == st["simple"] + st["hard"] == len(suite.queries)
    assert st["categories"] == len({q.category for q in suite.queries})
    md = stats_markdown(st)
    assert "| Number of scenes | 2 |" in md and "Sequential tasks" in md


def test_cli_queries_and_stats(tmp_path):
    from typer.testing import CliRunner

    from finder.world.cli import app

    stand_in_generator([])()[0](0, tmp_path / "s", {"frames": 3})
    runner = CliRunner()
    r = runner.invoke(app, ["queries", "--scene", str(tmp_path / "s"), "--simple", "4", "--hard", "4", "--tasks", "1"])
    assert r.exit_code == 0, r.output
    assert "simple" in r.output and "dropped (visibility): target_not_visible 1" in r.output
    assert (tmp_path / "s" / "queries.jsonl").is_file() and (tmp_path / "s" / "tasks.jsonl").is_file()
    r = runner.invoke(app, ["stats", str(tmp_path / "s"), "--json"])
    assert r.exit_code == 0, r.output
    st = json.loads(r.output)
    assert st["scenes"] == 1 and st["simple"] == 4 and st["targets"] == len(OBJECTS) - 1


def test_unknown_suite_is_a_clear_error(tmp_path):
    from finder.errors import FinderError

    with pytest.raises(FinderError, match="unknown suite"):
        get_suite_spec("nope-v9")
    with pytest.raises(FinderError, match="no built suite"):
        load_suite(tmp_path / "empty")


def test_a_suite_is_found_from_the_spec_file_it_was_built_from(tmp_path, monkeypatch):
    from finder.world.suites import _suite_root, default_cache_dir

    spec = tmp_path / "mine.json"
    spec.write_text(json.dumps({"name": "mine", "version": 2, "scenes": [{"seed": 5}]}))
    monkeypatch.setenv("FINDER_CACHE", str(tmp_path / "cache"))
    built = default_cache_dir(get_suite_spec(str(spec)))
    assert built == tmp_path / "cache" / "suites" / "mine-v2"
    built.mkdir(parents=True)
    (built / "suite.json").write_text("{}")
    assert _suite_root(spec) == built


def test_smoke_suite_builds_with_the_real_generator(tmp_path):
    pytest.importorskip("finder.world.scenes.generate")
    pytest.importorskip("embreex")
    root = build_suite("smoke-v1", tmp_path / "smoke", progress=None)
    suite = load_suite(root)
    assert len(suite) == 2
    for path, queries in suite:
        sc = load_scene(path)
        ids = {o.id for o in sc.objects}
        assert queries and all(q.target_id in ids and set(q.valid_ids) <= ids for q in queries)
        assert any(q.split == "hard" for q in queries) and any(q.split == "simple" for q in queries)
        room_words = {r.name.replace("_", " ") for r in sc.rooms} | {r.category for r in sc.rooms if r.category}
        for q in queries:
            if q.split == "hard":
                assert not any(re.search(rf"\b{w}\b", q.query) for w in room_words), q.query
            else:
                assert q.room is None or q.room in {r.name for r in sc.rooms}
    assert collect_stats(root)["views"] == sum(len(load_scene(p)) for p, _ in suite)


def test_queries_do_not_depend_on_string_hash_randomisation(tmp_path):
    stand_in_generator([])()[0](0, tmp_path / "s", {"frames": 3})
    code = (
        "import sys; from finder.scene import load_scene; from finder.world.queries.basic import generate_query_set; "
        "print(generate_query_set(load_scene(sys.argv[1]), 5, 6, 6, 2).model_dump_json())"
    )
    outs = outputs_under_hash_seeds(code, str(tmp_path / "s"))
    assert len(outs) == 1 and json.loads(outs.pop())["queries"]
