"""The spatial query set: ground truth of each language form on constructed geometry, margin and
borderline drops, the negation set, synonyms unknown to the vocabulary, determinism, JSONL."""

from __future__ import annotations

import json
import math
import re

import pytest

from finder.scene.model import GTObject, Room, Scene
from finder.world.queries import spatial_wording as sw
from finder.world.queries.basic import Query, read_queries, write_jsonl
from finder.world.queries.qc import QCConfig, SceneGraph, ground
from finder.world.queries.spatial import (
    FORMS,
    SpatialConfig,
    between_valid,
    by_distance,
    extreme,
    generate_spatial_set,
    measures_for,
    negation_sets,
    under_state,
    under_valid,
)
from support.toy_world import _obj, outputs_under_hash_seeds, toy_scene

CFG = SpatialConfig()


def box(i, cat, lo, hi, room="office_1", kind="object", support=None, rel=None, **attrs) -> GTObject:
    return _obj(i, cat, lo, hi, room, kind, support, rel, **attrs)


def graph(objects: list[GTObject]) -> SceneGraph:
    """A scene graph over ``objects`` (no frames: geometry only)."""
    from finder.scene.model import Intrinsics
    from support.scenes import fake_scene

    sc = fake_scene([], Intrinsics.from_fov(64, 48, 60), objects=objects, rooms=_ROOMS)
    return SceneGraph(sc, QCConfig())


_ROOMS = [Room(name="office_1", category="office", box=(0, 0, 4, 4)), Room(name="kitchen", box=(4, 0, 8, 4))]

# A household for generation: an office with three mugs (one high on a shelf), a table with a
# chair tucked under it and one far away; a kitchen with a counter, a mug on it and a fridge.
HOUSE = [
    box(1, "desk", (1.0, 0.05, 0.0), (2.2, 0.8, 0.75), kind="furniture", color="white"),
    box(2, "mug", (1.1, 0.2, 0.75), (1.2, 0.3, 0.85), support=1, rel="on", color="blue"),
    box(3, "mug", (1.9, 0.5, 0.75), (2.0, 0.6, 0.85), support=1, rel="on", color="red"),
    box(4, "mug", (3.4, 0.1, 1.5), (3.5, 0.2, 1.6), support=5, rel="on", color="green"),
    box(5, "bookshelf", (3.2, 0.05, 0.0), (3.9, 0.4, 1.8), kind="furniture", color="brown"),
    box(6, "table", (1.5, 2.0, 0.0), (2.7, 2.8, 0.75), kind="furniture", color="brown"),
    box(7, "chair", (1.8, 2.3, 0.0), (2.3, 2.9, 0.9), kind="furniture", color="black"),
    box(8, "chair", (0.3, 3.2, 0.0), (0.8, 3.7, 0.9), kind="furniture", color="black"),
    box(9, "counter", (4.1, 3.3, 0.0), (6.0, 3.95, 0.9), room="kitchen", kind="furniture", color="gray"),
    box(10, "mug", (5.0, 3.5, 0.9), (5.1, 3.6, 1.0), room="kitchen", support=9, rel="on", color="white"),
    box(11, "fridge", (7.2, 3.2, 0.0), (7.9, 3.9, 1.8), room="kitchen", kind="furniture", color="white"),
    box(12, "sofa", (4.5, 0.5, 0.0), (6.0, 1.3, 0.8), room="kitchen", kind="furniture", color="blue"),
    box(13, "rug", (4.6, 0.4, 0.0), (5.6, 1.0, 0.01), room="kitchen", color="red"),
]


@pytest.fixture()
def house(tmp_path) -> Scene:
    return toy_scene(tmp_path / "house", objects=HOUSE, invisible=set())


# ---------------------------------------------------------------- superlative / comparative


def test_superlative_picks_the_extreme_and_drops_a_close_call():
    shelves = [
        box(1, "cabinet", (0, 0, 0), (0.5, 0.5, 0.6), kind="furniture"),
        box(2, "cabinet", (1, 0, 0), (1.5, 0.5, 1.0), kind="furniture"),
        box(3, "cabinet", (2, 0, 0), (2.5, 0.5, 1.6), kind="furniture"),
    ]
    objs = {o.id: o for o in shelves}
    winner, reason, r = extreme(objs, [1, 2, 3], "height", "max", CFG)
    assert (winner, reason) == (3, None) and [i for i, _ in r] == [3, 2, 1]
    assert extreme(objs, [1, 2, 3], "height", "min", CFG)[0] == 1  # 0.6 vs 1.0: 40 % apart
    # 1.0 vs 1.1 m tall: 9 % apart, too close to call
    close = {**objs, 3: box(3, "cabinet", (2, 0, 0), (2.5, 0.5, 1.1), kind="furniture")}
    assert extreme(close, [1, 2, 3], "height", "max", CFG)[:2] == (None, "margin")
    # heights (box top) need 5 cm: 1.0 vs 1.04 fails, 1.0 vs 1.1 passes
    near = {**objs, 3: box(3, "cabinet", (2, 0, 0), (2.5, 0.5, 1.04), kind="furniture")}
    assert extreme(near, [1, 2, 3], "top", "max", CFG)[:2] == (None, "margin")
    assert extreme(close, [1, 2, 3], "top", "max", CFG)[:2] == (3, None)
    assert extreme(objs, [1], "volume", "max", CFG)[1] == "too_few_instances"


def test_small_objects_use_rotation_free_measures_only():
    mugs = [box(1, "mug", (0, 0, 0), (0.1, 0.1, 0.1)), box(2, "mug", (1, 0, 0), (1.3, 0.1, 0.1))]
    assert measures_for(mugs) == ("height", "top", "bottom")
    assert "volume" in measures_for([box(3, "desk", (0, 0, 0), (1, 1, 1), kind="furniture")])


def test_superlatives_need_every_instance_in_scope_visible(tmp_path):
    seen_all = generate_spatial_set(toy_scene(tmp_path / "a", objects=HOUSE, invisible=set()), 3)
    highest = [q for q in seen_all.queries if q.form == "superlative" and q.form_detail["kind"] == "top:max"]
    assert highest and all(q.valid_ids == [4] for q in highest if q.category == "mug")
    hidden = generate_spatial_set(toy_scene(tmp_path / "b", objects=HOUSE, invisible={3}), 3)
    assert not [q for q in hidden.queries if q.form in ("superlative", "nearest_farthest") and q.category == "mug"]
    assert hidden.drops["superlative"]["scope_not_visible"] >= 1


# ---------------------------------------------------------------- nearest / farthest


def test_nearest_and_farthest_rank_by_box_gap_with_a_margin():
    g = graph(HOUSE)
    winner, reason, r = by_distance(g, [7, 8], 6, "near", CFG)
    assert (winner, reason) == (7, None) and r[0][1] == 0.0  # tucked under: the boxes touch
    assert by_distance(g, [7, 8], 6, "far", CFG)[0] == 8
    # two chairs 0.1 m and 0.3 m from the table: too close to call
    objs = HOUSE[:6] + [
        box(7, "chair", (1.5, 2.9, 0.0), (2.0, 3.4, 0.9), kind="furniture"),
        box(8, "chair", (2.0, 3.1, 0.0), (2.5, 3.6, 0.9), kind="furniture"),
    ]
    assert by_distance(graph(objs), [7, 8], 6, "near", CFG)[:2] == (None, "margin")


# ---------------------------------------------------------------- between


def _between_room(*targets: tuple[float, float]) -> SceneGraph:
    objs = [
        box(1, "sofa", (0.0, 1.8, 0.0), (0.4, 2.2, 0.8), kind="furniture"),
        box(2, "lamp", (3.0, 1.8, 0.0), (3.4, 2.2, 1.6), kind="furniture"),
    ]
    for k, (x, y) in enumerate(targets):
        objs.append(box(10 + k, "stool", (x - 0.15, y - 0.15, 0.0), (x + 0.15, y + 0.15, 0.5), kind="furniture"))
    return graph(objs)


def test_between_is_the_corridor_and_unique():
    # sofa centre (0.2, 2), lamp centre (3.2, 2): s = (x - 0.2) / 3, offset = |y - 2|
    g = _between_room((1.7, 2.2), (1.5, 3.5))
    assert between_valid(g, [10, 11], 1, 2, CFG) == ([10], None)
    g = _between_room((1.0, 2.1), (2.2, 1.8))  # both inside
    assert between_valid(g, [10, 11], 1, 2, CFG) == ([], "not_unique")
    g = _between_room((1.7, 2.0), (1.5, 2.65))  # the other one 0.65 m off the line: too close to call
    assert between_valid(g, [10, 11], 1, 2, CFG) == ([], "borderline")
    g = _between_room((0.35, 2.0), (1.5, 3.5))  # s = 0.05: at the sofa, not between
    assert between_valid(g, [10, 11], 1, 2, CFG) == ([], None)


# ---------------------------------------------------------------- negation


def test_negation_valid_set_is_the_instances_without_the_relation():
    g = graph(HOUSE)
    valid, sat, reason = negation_sets(g, [2, 3, 4], "on", "desk", CFG)
    assert (valid, sat, reason) == ([4], [2, 3], None)  # the mug on the shelf is "not on the desk"
    valid, sat, reason = negation_sets(g, [2, 3], "on", "desk", CFG)
    assert reason == "no_valid" and sat == [2, 3]
    assert negation_sets(g, [4], "on", "desk", CFG)[2] == "negation_idle"  # nothing to negate
    # a mug *inside* the desk's drawer is neither clearly on nor clearly not on it
    inside = HOUSE[:3] + [box(4, "mug", (1.5, 0.3, 0.3), (1.6, 0.4, 0.4), support=1, rel="inside")] + HOUSE[4:]
    assert negation_sets(graph(inside), [2, 3, 4], "on", "desk", CFG)[2] == "borderline"


def test_negation_next_to_needs_a_clear_gap():
    sofa = box(1, "sofa", (0.0, 0.0, 0.0), (2.0, 0.8, 0.8), kind="furniture")
    beside = box(2, "side table", (2.1, 0.0, 0.0), (2.5, 0.4, 0.5), kind="furniture")
    far = box(3, "side table", (3.5, 0.0, 0.0), (3.9, 0.4, 0.5), kind="furniture")
    assert negation_sets(graph([sofa, beside, far]), [2, 3], "next_to", "sofa", CFG) == ([3], [2], None)
    half = box(3, "side table", (2.45 + 0.0, 1.0, 0.0), (2.85, 1.4, 0.5), kind="furniture")  # 0.45 m gap
    assert negation_sets(graph([sofa, beside, half]), [2, 3], "next_to", "sofa", CFG)[2] == "borderline"


# ---------------------------------------------------------------- under (tolerant)


def test_under_tolerates_a_little_vertical_overlap():
    table = box(1, "table", (0.0, 0.0, 0.0), (1.2, 0.8, 0.75), kind="furniture")
    tucked = box(2, "chair", (0.3, 0.5, 0.0), (0.8, 1.1, 0.9), kind="furniture")  # backrest above the top
    beside = box(3, "chair", (0.3, 0.65, 0.0), (0.8, 1.25, 0.9), kind="furniture")  # a quarter under
    mug = box(4, "mug", (0.2, 0.2, 0.75), (0.3, 0.3, 0.85), support=1, rel="on")
    tall = box(5, "lamp", (0.5, 0.2, 0.0), (0.7, 0.4, 1.5), kind="furniture")  # half of it above the top
    assert under_state(tucked, table, CFG) == "yes"
    assert under_state(beside, table, CFG) == "borderline"  # 25 % overlap: within the band below 30 %
    assert under_state(mug, table, CFG) == "no" and under_state(tall, table, CFG) == "no"
    far = box(3, "chair", (0.3, 1.0, 0.0), (0.8, 1.6, 0.9), kind="furniture")
    assert under_valid(graph([table, tucked, far]), [2, 3], "table", CFG)[:1] == ([2],)
    assert under_valid(graph([table, tucked, beside]), [2, 3], "table", CFG)[2] == "borderline"


# ---------------------------------------------------------------- generation


def test_every_form_is_generated_grounded_and_tagged(house):
    ss = generate_spatial_set(house, seed=4)
    forms = {q.form for q in ss.queries}
    assert forms <= set(FORMS) and {"superlative", "nearest_farthest", "negation", "multi_sentence"} <= forms
    assert set(ss.available) == set(FORMS)
    g = SceneGraph(house)
    room_words = {"office", "kitchen"}
    for q in ss.queries:
        assert q.target_id in q.valid_ids and q.id.startswith("toy-sp")
        named = any(re.search(rf"\b{w}\b", q.query, re.I) for w in room_words)
        assert named == (q.split == "simple") == (q.room is not None), q.query
        if q.form in ("multi_sentence", "synonym"):
            assert q.valid_ids == ground(q.predicate, g), q.query  # predicate forms ground exactly
    under = [q for q in ss.queries if q.form == "under_overlap"]
    assert any(q.category == "chair" and q.valid_ids == [7] for q in under)
    multi = [q for q in ss.queries if q.form == "multi_sentence"]
    assert all(q.query.count(".") >= 2 and re.search(r"\b(It|it|The \w+)\b", q.query) for q in multi)


def test_synonyms_are_unknown_to_the_vocabulary_and_denote_one_category(house):
    from finder.language.vocab import canonical

    cats = {c for cs in sw.SYNONYM_WORDS.values() for c in cs}
    for cat in sorted(cats):
        assert all(canonical(w) is None for w in sw.usable_synonyms(cat, {cat}))
    assert not sw.unknown_to_vocab("couch") and not sw.unknown_to_vocab("houseplant")
    assert sw.usable_synonyms("dresser", {"dresser"}) and "bureau" in sw.usable_synonyms("dresser", {"dresser"})
    assert "bureau" not in sw.usable_synonyms("dresser", {"dresser", "desk"})  # it could mean the desk
    qs = [q for q in generate_spatial_set(house, seed=1).queries if q.form == "synonym"]
    assert qs
    for q in qs:
        word = q.form_detail["word"]
        assert word in q.query and sw.unknown_to_vocab(word) and q.category in sw.SYNONYM_WORDS[word]


def test_wording_helpers():
    assert [sw.plural(n) for n in ("shelf", "box", "plant", "potted plant", "piece of crockery", "toothbrush")] == [
        "shelves",
        "boxes",
        "plants",
        "potted plants",
        "pieces of crockery",
        "toothbrushes",
    ]
    assert sw.article("armchair") == "an" and sw.article("mug") == "a"
    import random

    texts = {sw.nearest_text("near", "mug", "sink", "in the kitchen", random.Random(k), True) for k in range(60)}
    assert len(texts) >= 8 and all("mug" in t and "sink" in t for t in texts)
    assert all(not t.startswith(("find In", "show me In")) for t in texts)


def test_generation_is_deterministic_and_round_trips(house, tmp_path):
    a, b = generate_spatial_set(house, seed=7), generate_spatial_set(house, seed=7)
    assert a.model_dump() == b.model_dump()
    assert generate_spatial_set(house, seed=8).model_dump() != a.model_dump()
    path = write_jsonl(tmp_path / "spatial_queries.jsonl", a.queries)
    assert read_queries(path) == a.queries
    # a query line written before language forms existed loads as form "basic"
    old = a.queries[0].model_dump(mode="json")
    old.pop("form"), old.pop("form_detail")
    q = Query.model_validate_json(json.dumps(old))
    assert q.form == "basic" and q.form_detail == {}


def test_generation_does_not_depend_on_string_hash_randomisation(tmp_path):
    from support.toy_world import write_toy_scene

    root = write_toy_scene(tmp_path / "house", "toy", objects=HOUSE, rooms=_ROOMS, invisible=set())
    code = (
        "import sys; from finder.scene import load_scene; from finder.world.queries.spatial import generate_spatial_set; "
        "print(generate_spatial_set(load_scene(sys.argv[1]), 5).model_dump_json())"
    )
    outs = outputs_under_hash_seeds(code, str(root))
    assert len(outs) == 1 and json.loads(outs.pop())["queries"]


# ---------------------------------------------------------------- suites: written without re-rendering


def _house_generator(calls: list[int]):
    """A stand-in for finder.world.scenes.generate writing HOUSE (see tests/world/test_world_suite.py)."""
    from support.toy_world import stand_in_generator

    return stand_in_generator(calls, "house", objects=HOUSE, rooms=_ROOMS, invisible=set())


def test_suite_writes_the_spatial_set_and_rewrites_it_alone(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from finder.errors import FinderError
    from finder.world import suites
    from finder.world.cli import app
    from finder.world.suites import SuiteScene, SuiteSpec, build_suite, load_suite, write_query_set

    spec = SuiteSpec(
        name="house", version=1, world={"frames": 3}, n_simple=4, n_hard=4, n_tasks=1, n_spatial=3,
        scenes=[SuiteScene(seed=1), SuiteScene(seed=2)],
    )  # fmt: skip
    monkeypatch.setitem(suites.SUITES, "house", lambda: spec)
    calls: list[int] = []
    monkeypatch.setattr(suites, "_load_generator", _house_generator(calls))
    root = build_suite("house", tmp_path / "cache")
    suite = load_suite(root, "spatial")
    assert suite.query_set == "spatial" and all(s.queries for s in suite.scenes)
    assert all(q.form != "basic" for q in suite.queries)
    assert {q.id for q in suite.queries}.isdisjoint(q.id for q in load_suite(root).queries)
    basic = (root / "house-s001" / "queries.jsonl").read_text()
    info = json.loads((root / "house-s001" / "build.json").read_text())["spatial"]
    assert info["queries"] == sum(info["forms"].values()) and set(info["drops"]) <= set(FORMS)
    # the spatial set missing: loading says how to write it, writing it renders nothing
    for s in suite.scenes:
        (s.path / "spatial_queries.jsonl").unlink()
    with pytest.raises(FinderError, match="--set spatial"):
        load_suite(root, "spatial")
    r = CliRunner().invoke(app, ["queries", str(root), "--set", "spatial"])
    assert r.exit_code == 0, r.output
    assert "spatial queries in" in r.output and calls == [1, 2]
    assert [q.model_dump() for q in load_suite(root, "spatial").queries] == [q.model_dump() for q in suite.queries]
    # another per-form count rewrites the spatial set only
    spec.n_spatial = 1
    write_query_set(root)
    assert calls == [1, 2] and (root / "house-s001" / "queries.jsonl").read_text() == basic
    assert max(sum(q.form == f for q in s.queries) for s in load_suite(root, "spatial").scenes for f in FORMS) == 1
    build_suite("house", tmp_path / "cache")  # up to date: nothing rebuilt
    assert calls == [1, 2]


# ---------------------------------------------------------------- lateral, ordinal, count (spatial_order)


def _views(objs: list[GTObject], cams: list[tuple[float, float, float, float]], hidden=None):
    """Views from upright cameras ``(x, y, z, yaw)`` that see every object (frame k misses
    ``hidden[k]``)."""
    from finder.world.queries.spatial_order import Views
    from support.scenes import upright_pose

    poses = {k: upright_pose(yaw, (x, y, z)) for k, (x, y, z, yaw) in enumerate(cams)}
    hidden = hidden or {}
    seen = {k: frozenset(o.id for o in objs if o.id not in hidden.get(k, ())) for k in poses}
    return Views(poses, seen)


def _stools(*ys: float, x: float = 3.0) -> list[GTObject]:
    return [
        box(20 + k, "stool", (x - 0.15, y - 0.15, 0.0), (x + 0.15, y + 0.15, 0.5), kind="furniture")
        for k, y in enumerate(ys)
    ]


def _camera_x(o: GTObject, pose) -> float:
    from finder.geometry import world_to_camera

    return float(world_to_camera([o.centroid], pose)[0, 0])


def test_lateral_winner_is_leftmost_in_every_view_with_a_margin():
    from finder.world.queries.spatial_order import lateral_position

    stools = _stools(1.0, 0.0, -1.0)  # seen from the west (looking +x), left is +y
    cams = [(0.0, 0.0, 1.2, 0.0), (0.0, 0.5, 1.2, -0.2), (0.5, -0.5, 1.2, 0.25)]
    views = _views(stools, cams)
    cents = {o.id: o.centroid for o in stools}
    ids = [o.id for o in stools]
    winner, reason, detail = lateral_position(cents, ids, views, "min", 1, CFG)
    assert (winner, reason) == (20, None) and detail["views"] == 3
    for pose in views.poses.values():  # the test that can fail: leftmost in every single view
        xs = {o.id: _camera_x(o, pose) for o in stools}
        assert all(xs[winner] + CFG.lateral_margin <= v for i, v in xs.items() if i != winner)
    assert lateral_position(cents, ids, views, "max", 1, CFG)[0] == 22
    assert lateral_position(cents, ids, views, "min", 2, CFG)[0] == 21  # "the second from the left"
    # a camera on the far side sees the row mirrored: the order changes, the wording is dropped
    mirrored = _views(stools, [*cams, (6.0, 0.0, 1.2, math.pi)])
    assert lateral_position(cents, ids, mirrored, "min", 1, CFG)[1] == "order_changes"
    # 0.2 m apart across the view: first everywhere, but too close to call
    close = _stools(0.2, 0.0, -1.0)
    assert lateral_position({o.id: o.centroid for o in close}, ids, _views(close, cams), "min", 1, CFG)[1] == "margin"


def test_lateral_needs_views_showing_the_instances_together():
    from finder.world.queries.spatial_order import lateral_position

    stools = _stools(1.0, -1.0)
    cents, ids = {o.id: o.centroid for o in stools}, [20, 21]
    cams = [(0.0, 0.0, 1.2, 0.0)] * 3
    # no frame shows both: no viewer saw their order
    apart = _views(stools, cams, hidden={0: {21}, 1: {20}, 2: {20}})
    assert lateral_position(cents, ids, apart, "min", 1, CFG)[1] == "no_common_view"
    # one frame shows both: fewer than lateral_together shared views
    once = _views(stools, cams, hidden={1: {20}, 2: {20}})
    assert lateral_position(cents, ids, once, "min", 1, CFG)[1] == "not_seen_together"
    assert lateral_position(cents, ids, _views(stools, cams), "min", 1, CFG)[0] == 20
    # a near stool further left in the image than a far one that is further left in metres
    near_far = [
        box(20, "stool", (4.85, 0.85, 0.0), (5.15, 1.15, 0.5), kind="furniture"),  # 5 m ahead, 1.0 m left
        box(21, "stool", (0.85, 0.45, 0.0), (1.15, 0.75, 0.5), kind="furniture"),  # 1 m ahead, 0.6 m left
    ]
    cents = {o.id: o.centroid for o in near_far}
    assert lateral_position(cents, ids, _views(near_far, cams), "min", 1, CFG)[1] == "view_disagrees"


def test_ordinal_by_distance_needs_a_margin_on_both_sides():
    from finder.world.queries.spatial_order import ordinal_by_distance

    door = box(1, "bookshelf", (0.0, 0.0, 0.0), (0.4, 1.0, 1.8), kind="furniture")
    chairs = [
        box(2 + k, "chair", (0.4 + g, 0.0, 0.0), (0.9 + g, 0.5, 0.9), kind="furniture")
        for k, g in enumerate((0.2, 1.0, 2.0))
    ]
    g = graph([door, *chairs])
    winner, reason, r = ordinal_by_distance(g, [2, 3, 4], 1, 2, CFG)
    assert (winner, reason) == (3, None) and [i for i, _ in r] == [2, 3, 4]
    assert ordinal_by_distance(g, [2, 3], 1, 2, CFG)[1] == "too_few_instances"  # "second of two"
    close = [*chairs[:1], box(3, "chair", (0.9, 0.0, 0.0), (1.4, 0.5, 0.9), kind="furniture"), chairs[2]]  # 0.5 m
    assert ordinal_by_distance(graph([door, *close]), [2, 3, 4], 1, 2, CFG)[1] == "margin"


def _shelves(extra: list[GTObject] = ()) -> SceneGraph:
    shelves = [
        box(1, "bookshelf", (0.0, 0.0, 0.0), (0.8, 0.4, 1.8), kind="furniture"),
        box(2, "bookshelf", (2.0, 0.0, 0.0), (2.8, 0.4, 1.8), kind="furniture"),
    ]
    books = [
        box(3, "book", (0.1, 0.1, 1.0), (0.2, 0.3, 1.25), support=1, rel="on"),
        box(4, "book", (0.4, 0.1, 1.0), (0.5, 0.3, 1.25), support=1, rel="on"),
        box(5, "book", (2.1, 0.1, 1.0), (2.2, 0.3, 1.25), support=2, rel="on"),
    ]
    return graph([*shelves, *books, *extra])


def test_count_is_unique_and_drops_a_borderline_instance():
    from finder.world.queries.spatial_order import count_ranges, count_target

    ranges = count_ranges(_shelves(), [1, 2], "book", "on", CFG)
    assert {i: r[:2] for i, r in ranges.items()} == {1: (2, 0), 2: (1, 0)}
    assert count_target(ranges, 1, CFG) == (2, None)  # "the bookshelf with two books on it"
    assert count_target(ranges, 2, CFG) == (None, None)  # one book: not a count to word
    # a book inside the other shelf: it may hold two as well - too close to call
    inside = box(6, "book", (2.4, 0.1, 0.3), (2.5, 0.3, 0.55), support=2, rel="inside")
    ranges = count_ranges(_shelves([inside]), [1, 2], "book", "on", CFG)
    assert ranges[2][:2] == (1, 1) and count_target(ranges, 1, CFG) == (None, "borderline")
    # a second book on the other shelf: both have two
    on = box(6, "book", (2.4, 0.1, 1.0), (2.5, 0.3, 1.25), support=2, rel="on")
    assert count_target(count_ranges(_shelves([on]), [1, 2], "book", "on", CFG), 1, CFG) == (None, "not_unique")


def test_count_next_to_uses_the_negation_bands():
    from finder.world.queries.spatial_order import count_ranges, count_target

    tables = [
        box(1, "table", (0.0, 0.0, 0.0), (1.2, 0.8, 0.75), kind="furniture"),
        box(2, "table", (4.0, 0.0, 0.0), (5.2, 0.8, 0.75), kind="furniture"),
    ]
    chairs = [
        box(3, "chair", (1.3, 0.1, 0.0), (1.8, 0.6, 0.9), kind="furniture"),  # 0.1 m: next to table 1
        box(4, "chair", (-0.6, 0.1, 0.0), (-0.1, 0.6, 0.9), kind="furniture"),  # 0.1 m: next to table 1
        box(5, "chair", (5.3, 0.1, 0.0), (5.8, 0.6, 0.9), kind="furniture"),  # next to table 2
    ]
    ranges = count_ranges(graph([*tables, *chairs]), [1, 2], "chair", "next_to", CFG)
    assert count_target(ranges, 1, CFG) == (2, None)
    half = box(6, "chair", (3.0, 0.1, 0.0), (3.55, 0.6, 0.9), kind="furniture")  # 0.45 m from table 2
    ranges = count_ranges(graph([*tables, *chairs, half]), [1, 2], "chair", "next_to", CFG)
    assert ranges[2][:2] == (1, 1) and count_target(ranges, 1, CFG) == (None, "borderline")


def test_order_forms_are_generated_on_the_household(house):
    ss = generate_spatial_set(house, seed=4)
    forms = {q.form for q in ss.queries}
    assert {"lateral", "ordinal"} <= forms and {"lateral", "ordinal", "count"} <= set(ss.available)
    g = SceneGraph(house)
    for q in ss.queries:
        if q.form != "lateral":
            continue
        assert q.relation == (["room", "lateral"] if q.room else "lateral")
        scope = [o for o in g.objects.values() if o.category == q.category and (o.room == g.objects[q.target_id].room)]
        xs = {o.id: o.centroid[0] for o in scope}  # identity poses: camera x is world x
        best = min(xs, key=xs.get) if q.form_detail["order"] == "min" else max(xs, key=xs.get)
        assert q.valid_ids == [best], q.query
    ordinal = [q for q in ss.queries if q.form == "ordinal"]
    assert ordinal and all(q.form_detail["index"] >= 2 and q.category == "mug" for q in ordinal)


def test_count_is_generated_for_the_one_shelf_with_two_books(tmp_path):
    objs = [o for o in HOUSE if o.id != 5] + [
        box(5, "bookshelf", (3.2, 0.05, 0.0), (3.9, 0.4, 1.8), kind="furniture"),
        box(14, "bookshelf", (0.1, 3.5, 0.0), (0.8, 3.95, 1.8), kind="furniture"),
        box(15, "book", (3.3, 0.1, 1.0), (3.4, 0.3, 1.25), support=5, rel="on"),
        box(16, "book", (3.6, 0.1, 1.0), (3.7, 0.3, 1.25), support=5, rel="on"),
        box(17, "book", (0.3, 3.6, 1.0), (0.4, 3.8, 1.25), support=14, rel="on"),
    ]
    ss = generate_spatial_set(toy_scene(tmp_path / "shelves", objects=objs, invisible=set()), seed=2)
    counts = [q for q in ss.queries if q.form == "count"]
    assert counts and all(q.valid_ids == [5] and q.support_ids == [15, 16] for q in counts)
    assert all(
        re.search(r"\b(two|2)\b", q.query) and re.search(r"\bbooks|paperbacks|volumes\b", q.query) for q in counts
    )
    assert counts[0].form_detail["counts"] == [[5, 2, 0], [14, 1, 0]]


def test_new_forms_leave_the_earlier_forms_unchanged(house, monkeypatch):
    from finder.world.queries import spatial

    full = generate_spatial_set(house, seed=4)
    assert spatial.FORMS[: len(spatial.SHARED_STREAM)] == spatial.SHARED_STREAM
    monkeypatch.setattr(spatial, "FORMS", spatial.SHARED_STREAM)  # the generator of version 1's forms only
    old = generate_spatial_set(house, seed=4)
    assert [q.model_dump() for q in full.queries[: len(old.queries)]] == [q.model_dump() for q in old.queries]
    assert all(q.form in spatial.SHARED_STREAM for q in old.queries)
    assert all(q.form not in spatial.SHARED_STREAM for q in full.queries[len(old.queries) :])


def test_order_and_count_wordings_vary():
    import random

    lat = {sw.lateral_text("min", "mug", "in the kitchen", random.Random(k)) for k in range(80)}
    assert len(lat) >= 8 and all("mug" in t and ("left" in t) for t in lat)
    assert not any("right" in t for t in lat)
    ords = {sw.ordinal_text(2, "chair", "door", "", random.Random(k)) for k in range(80)}
    assert len(ords) >= 6 and all(re.search(r"\b(second|2nd)\b", t) and "door" in t for t in ords)
    sides = {sw.ordinal_side_text(3, "max", "book", "", random.Random(k)) for k in range(80)}
    assert len(sides) >= 5 and all(re.search(r"\b(third|3rd)\b", t) and "right" in t for t in sides)
    counts = {sw.count_text("on", 3, "shelf", "book", "", random.Random(k)) for k in range(80)}
    assert len(counts) >= 6 and all("books" in t and re.search(r"\b(three|3)\b", t) for t in counts)
