"""The forms query set (issue 26): each form's valid set recomputed from the GT boxes of a
constructed household and of the shipped (generated) demo scene, absent queries with no valid
instance, determinism, derivation when a suite is read, and the bench's scoring of absent queries."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from finder.bench.measures import success
from finder.bench.runner import score
from finder.scene.model import Room, Scene
from finder.scene.parts import split_metadata
from finder.world.queries.forms import FORM_NAMES, FORMS_FILE, generate_forms_set, load_forms
from finder.world.queries.forms_absent import absent_categories
from finder.world.queries.forms_geometry import GroupConfig
from finder.world.queries.qc import QCConfig, visibility_stats
from finder.world.queries.spatial import measure
from support.toy_world import K, _obj, toy_frames

GC = GroupConfig()
ROOMS = [
    Room(name="living_room", category="living room", box=(0, 0, 6, 5)),
    Room(name="kitchen", category="kitchen", box=(6, 0, 10, 5)),
]


def o(i, cat, lo, hi, room="living_room", kind="furniture", support=None, rel=None, **attrs):
    return _obj(i, cat, lo, hi, room, kind, support, rel, **attrs)


# A sofa with a table near it and a table far from it, a mug on each; two stools together and
# one apart; a floor lamp in a corner and one against the south wall; in the kitchen a fridge,
# a sink, a stove and three chairs in a row; a cup beside the far mug.
HOUSE = [
    o(1, "sofa", (0.1, 4.1, 0.0), (2.1, 4.9, 0.9), color="red"),
    o(2, "table", (1.0, 3.0, 0.0), (2.0, 3.6, 0.45), color="brown"),
    o(3, "table", (4.5, 0.9, 0.0), (5.0, 1.4, 0.6), color="brown"),
    o(4, "mug", (1.4, 3.2, 0.45), (1.5, 3.3, 0.55), kind="object", support=2, rel="on", color="blue"),
    o(5, "mug", (4.7, 1.1, 0.6), (4.8, 1.2, 0.7), kind="object", support=3, rel="on", color="white"),
    o(6, "stool", (2.5, 1.0, 0.0), (2.9, 1.4, 0.6), color="black"),
    o(7, "stool", (3.1, 1.0, 0.0), (3.5, 1.4, 0.6), color="black"),
    o(8, "stool", (5.3, 3.5, 0.0), (5.7, 3.9, 0.6), color="black"),
    o(9, "chair", (6.5, 2.0, 0.0), (6.9, 2.4, 0.9), room="kitchen", color="white"),
    o(10, "chair", (7.5, 2.0, 0.0), (7.9, 2.4, 0.9), room="kitchen", color="white"),
    o(11, "chair", (8.5, 2.0, 0.0), (8.9, 2.4, 0.9), room="kitchen", color="white"),
    o(12, "floor lamp", (0.1, 0.1, 0.0), (0.4, 0.4, 1.6), color="gray"),
    o(13, "floor lamp", (3.0, 0.05, 0.0), (3.3, 0.35, 1.6), color="gray"),
    o(14, "fridge", (9.2, 4.2, 0.0), (9.9, 4.9, 1.8), room="kitchen", color="white"),
    o(15, "sink", (6.1, 4.4, 0.0), (7.0, 4.95, 0.9), room="kitchen", color="gray"),
    o(16, "stove", (7.5, 4.4, 0.0), (8.2, 4.95, 0.9), room="kitchen", color="black"),
    o(17, "cup", (4.85, 1.25, 0.6), (4.95, 1.35, 0.7), kind="object", support=3, rel="on", color="green"),
]


@pytest.fixture(scope="module")
def house(tmp_path_factory) -> Scene:
    root = tmp_path_factory.mktemp("forms_house")
    return Scene(
        name="house",
        root=root,
        frames=toy_frames(root, HOUSE, invisible=set()),
        color_intrinsics=K,
        depth_intrinsics=K,
        depth_scale=1000.0,
        rooms=ROOMS,
        objects=list(HOUSE),
        **split_metadata({}),
    )


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """A copy of the shipped demo scene (a generated apartment): reading the set writes beside it."""
    from finder.find_cli import demo_scene_path
    from finder.scene import load_scene

    root = tmp_path_factory.mktemp("forms_demo") / "demo"
    shutil.copytree(demo_scene_path(), root)
    return load_scene(root)


def gap(a, b) -> float:
    lo_a, hi_a, lo_b, hi_b = (np.asarray(x, float) for x in (a.bbox_min, a.bbox_max, b.bbox_min, b.bbox_max))
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(lo_a - hi_b, lo_b - hi_a))))


def by_form(fs, form, kind=None):
    return [q for q in fs.queries if q.form == form and (kind is None or q.form_detail.get("kind") == kind)]


def test_every_form_on_the_constructed_house(house):
    fs = generate_forms_set(house, seed=3)
    assert {q.form for q in fs.queries} == set(FORM_NAMES)
    # group: the stool apart from the other two, the pair of stools, the middle chair of the row
    assert [q.valid_ids for q in by_form(fs, "group", "lone")] == [[8]]
    assert [q.valid_ids for q in by_form(fs, "group", "pair")] == [[6, 7]]
    assert [q.valid_ids for q in by_form(fs, "group", "middle")] == [[10]]
    # two hops: the mug on the table that is near the sofa (the one-hop reading has both mugs)
    (hop,) = by_form(fs, "two_hop")
    assert hop.valid_ids == [4] and hop.form_detail["one_hop"] == [4, 5]
    assert hop.form_detail["kind"] == "second_hop_decides"
    assert "sofa" in hop.query and "table" in hop.query and "mug" in hop.query
    # the room: only the lamp in the corner (both stand against the south wall: no wall wording)
    rr = by_form(fs, "room_relative")
    assert [q.valid_ids for q in rr if q.form_detail["kind"] == "corner"] == [[12]]
    assert not [q for q in rr if q.form_detail["kind"] == "wall" and q.category == "floor lamp"]


def test_a_group_with_a_member_in_no_frame_is_not_asked(tmp_path):
    # stool 7 is in no frame: the recording shows stool 6 alone, so neither "the stool apart from
    # the others" (8) nor "one of the pair" (6, 7) can be told from it; the chairs' row still can
    scene = Scene(
        name="house",
        root=tmp_path,
        frames=toy_frames(tmp_path, HOUSE, invisible={7}),
        color_intrinsics=K,
        depth_intrinsics=K,
        depth_scale=1000.0,
        rooms=ROOMS,
        objects=list(HOUSE),
        **split_metadata({}),
    )
    fs = generate_forms_set(scene, seed=3)
    assert not [q for q in by_form(fs, "group") if q.category == "stool"]
    assert [q.valid_ids for q in by_form(fs, "group", "middle")] == [[10]]
    assert fs.drops["group"].get("member_not_visible", 0) >= 1


def test_choice_winner_is_recomputed_from_the_boxes(house):
    objs = {x.id: x for x in HOUSE}
    qs = by_form(generate_forms_set(house, seed=3), "choice")
    assert qs
    for q in qs:
        a, b = q.form_detail["pair"]
        assert objs[a].category != objs[b].category and objs[a].room == objs[b].room
        kind, order = q.form_detail["kind"].split(":")
        if kind in ("near", "far"):
            y = objs[q.form_detail["landmark_id"]]
            va, vb = gap(objs[a], y), gap(objs[b], y)
            assert abs(va - vb) >= 0.4
            win = a if (va < vb) == (kind == "near") else b
        else:
            va, vb = measure(objs[a], kind), measure(objs[b], kind)
            assert abs(va - vb) / max(va, vb) >= 0.25
            win = a if (va > vb) == (order == "max") else b
        assert q.valid_ids == [win] == [q.target_id]


def test_purpose_valid_set_is_every_serving_instance_in_scope(house):
    for q in by_form(generate_forms_set(house, seed=3), "purpose"):
        cats = set(q.form_detail["categories"])
        scope = [x.id for x in HOUSE if x.category in cats and (q.room is None or x.room == q.room)]
        assert sorted(scope) == q.valid_ids and len(q.valid_ids) <= GC.max_purpose_valid


def test_absent_queries_have_no_valid_instance(house):
    objs = {x.id: x for x in HOUSE}
    cats = {x.category for x in HOUSE}
    qs = by_form(generate_forms_set(house, seed=3), "absent")
    assert {q.form_detail["kind"] for q in qs} >= {"category", "on", "next_to", "room"}
    for q in qs:
        assert q.valid_ids == [] and q.target_id == -1 and q.split == "hard"
        d = q.form_detail
        xs = [x for x in HOUSE if x.category == d["x"] and (d.get("room") is None or x.room == d["room"])]
        ys = [x for x in HOUSE if x.category == d.get("y") and (d.get("room") is None or x.room == d["room"])]
        if d["kind"] == "category":
            assert d["x"] not in cats and not xs
        elif d["kind"] == "room":
            assert not xs and any(x.category == d["x"] for x in HOUSE)
        elif d["kind"] == "on":
            assert not any(x.support in {y.id for y in ys} or gap(x, y) < 0.5 for x in xs for y in ys)
        else:
            assert all(gap(x, y) >= 1.5 for x in xs for y in ys)
    assert "table" not in absent_categories({"coffee table"}) and "piano" in absent_categories({"sofa"})
    assert not {"door", "window"} & set(absent_categories(cats))
    assert all(objs[i] for q in qs for i in q.support_ids)


def test_demo_scene_forms_valid_sets_visible_and_recomputed(demo):
    fs = generate_forms_set(demo, seed=0)
    forms = {q.form for q in fs.queries}
    # no group: its one group of phones has a phone in no frame (member_not_visible); the
    # constructed house covers groups
    assert forms >= {"purpose", "choice", "two_hop", "long_description", "absent"}
    assert fs.drops["group"].get("member_not_visible") == 1
    vis, qc = visibility_stats(demo, QCConfig()), QCConfig()
    objs = {x.id: x for x in demo.objects}
    for q in fs.queries:
        assert all(vis[i].n_views >= qc.min_views for i in q.valid_ids), q
        assert (q.valid_ids == []) == (q.form == "absent")
        if q.form == "group" and q.form_detail["kind"] == "lone":
            (x,) = q.valid_ids
            others = [i for i in q.form_detail["instances"] if i != x]
            assert all(gap(objs[x], objs[j]) >= GC.lone_gap for j in others)
        if q.form == "two_hop":
            for i in q.valid_ids:
                assert objs[i].support_relation == "on"
            assert len(q.valid_ids) < len(q.form_detail["one_hop"]) or not q.form_detail["direct_near"]
        if q.form == "long_description":
            assert q.query.count(".") + q.query.count("?") >= 3
    assert sum(n for d in fs.drops.values() for n in d.values()) > 0  # drops are counted by reason


def test_same_scene_and_seed_give_the_same_set(house):
    a, b = generate_forms_set(house, seed=5), generate_forms_set(house, seed=5)
    assert a.model_dump() == b.model_dump()
    ids = [q.id for q in a.queries]
    assert len(set(ids)) == len(ids) and all(i.startswith("house-fm") for i in ids)


def test_forms_set_is_derived_when_a_suite_is_read(tmp_path):
    import json

    from finder.find_cli import demo_scene_path
    from finder.world.suites import load_suite

    root = tmp_path / "suite"
    shutil.copytree(demo_scene_path(), root / "demo")
    (root / "suite.json").write_text(json.dumps({"name": "demo-suite", "version": 1, "scenes": [{"name": "demo"}]}))
    suite = load_suite(root, "forms")
    assert suite.queries and {q.form for q in suite.queries} >= {"purpose", "absent"}
    written = (root / "demo" / FORMS_FILE).read_text()
    assert load_forms(root / "demo") == suite.queries and (root / "demo" / FORMS_FILE).read_text() == written


def test_bench_counts_an_absent_query_only_when_nothing_is_found(house):
    fs = generate_forms_set(house, seed=3)
    absent = by_form(fs, "absent")[0]
    miss = score(house, absent, "m", "not_found", None, None, 0.1)
    assert miss.extra.absent and success(miss, 0.5) and success(miss, 1.0)
    found = score(house, absent, "m", "found", "mug", (1.45, 3.25, 0.5), 0.1)
    assert not success(found, 1.0) and not success(found, 3.0)
    assert not success(score(house, absent, "m", "error", None, None, 0.1), 1.0)
    # other queries are scored as before, and their logs carry no "absent" key
    q = by_form(fs, "two_hop")[0]
    hit = score(house, q, "m", "found", "mug", (1.45, 3.25, 0.5), 0.1)
    assert success(hit, 1.0) and hit.extra.absent is None and "absent" not in hit.model_dump_json()
    assert not success(score(house, q, "m", "not_found", None, None, 0.1), 1.0)


def test_a_purpose_answer_of_any_serving_category_is_category_correct(house):
    q = next(q for q in by_form(generate_forms_set(house, seed=3), "purpose") if len(q.form_detail["categories"]) > 1)
    other = next(i for i in q.valid_ids if house.object(i).category != q.category)
    out = score(house, q, "m", "found", house.object(other).category, house.object(other).centroid, 0.1)
    assert out.category_correct and success(out, 0.5)


def test_report_lists_the_new_forms_in_order_with_absent_scored(house):
    from finder.bench.report import form_rows

    fs = generate_forms_set(house, seed=3)
    absent, purpose = by_form(fs, "absent")[0], by_form(fs, "purpose")[0]
    hit = house.object(purpose.valid_ids[0])
    outs = [
        score(house, absent, "m", "not_found", None, None, 0.1),
        score(house, absent.model_copy(update={"id": "x2"}), "m", "found", "mug", (1.0, 1.0, 0.5), 0.1),
        score(house, purpose, "m", "found", hit.category, hit.centroid, 0.1),
    ]
    header, *rows = form_rows({"m": outs})
    assert [r[0] for r in rows] == ["purpose", "absent", "overall"]
    assert (
        rows[1][1] == "2" and rows[1][header.index("m S@1")] == "50.00"
    )  # S@1 of the absent queries: one of two found nothing
