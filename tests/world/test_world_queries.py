"""Queries from a hand-built scene graph: relations, valid sets, QC drops, JSONL."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from finder.world.queries.basic import (
    Query,
    TaskChain,
    generate_query_set,
    generate_tasks,
    read_queries,
    read_tasks,
    write_jsonl,
)
from finder.world.queries.qc import (
    Clause,
    Predicate,
    QCConfig,
    Ref,
    SceneGraph,
    _rect_segment_distance,
    check_query,
    ground,
    instance_pixel_counts,
    visibility_stats,
)
from support.toy_world import INVISIBLE, toy_scene


@pytest.fixture()
def scene(tmp_path):
    return toy_scene(tmp_path / "toy")


def test_visibility_counts_pixels_once_and_caches(scene):
    counts = instance_pixel_counts(scene)
    assert counts[2] == [(0, 36), (1, 36), (2, 36)] and 11 not in counts
    assert (Path(scene.root) / "visibility.json").is_file()
    vis = visibility_stats(scene)
    assert vis[2].n_views == 3 and vis[2].max_pixels == 36
    strict = visibility_stats(scene, QCConfig(min_pixels=100_000))  # threshold above any mask
    assert strict[2].n_views == 0


def test_valid_set_is_everything_the_wording_describes(scene):
    g = SceneGraph(scene)
    blue_on_desk = Predicate(
        target=Ref(category="mug", attributes={"color": "blue"}),
        clauses=[Clause(relation="on", anchors=[Ref(category="desk")])],
    )
    assert ground(blue_on_desk, g) == [2, 3]
    assert ground(Predicate(target=Ref(category="mug", attributes={"color": "red"})), g) == [9]
    assert ground(Predicate(target=Ref(category="mug")), g) == [2, 3, 9]
    assert ground(Predicate(target=Ref(category="mug"), room="kitchen"), g) == [9]
    under = Predicate(
        target=Ref(category="book"), clauses=[Clause(relation="under", anchors=[Ref(category="coffee table")])]
    )
    assert ground(under, g) == [7]
    wall = Predicate(target=Ref(category="chair"), clauses=[Clause(relation="against_wall")])
    assert ground(wall, g) == [10]  # chair 5 stands in the middle of the office
    next_to = Predicate(
        target=Ref(category="mug"), clauses=[Clause(relation="next_to", anchors=[Ref(category="laptop")])]
    )
    assert ground(next_to, g) == [2]  # mug 3 is 0.3 m+ away from the laptop


def test_qc_drops_invisible_ungroundable_and_ambiguous(scene):
    g = SceneGraph(scene)
    vis = visibility_stats(scene)
    towel = Predicate(target=Ref(category="towel"), room="kitchen")
    assert check_query(towel, 11, "simple", g, vis)[0] == "target_not_visible"
    wrong = Predicate(target=Ref(category="mug"), clauses=[Clause(relation="on", anchors=[Ref(category="counter")])])
    assert check_query(wrong, 2, "hard", g, vis)[0] == "ungroundable"  # mug 2 is on the desk
    assert check_query(Predicate(target=Ref(category="mug")), 2, "hard", g, vis)[0] == "ambiguous"
    reason, valid, support = check_query(
        Predicate(target=Ref(category="chair", attributes={"color": "black"})), 5, "hard", g, vis
    )
    assert reason == "ambiguous_across_rooms" and valid == [5, 10]
    ok = Predicate(
        target=Ref(category="mug", attributes={"color": "blue"}),
        clauses=[Clause(relation="on", anchors=[Ref(category="desk")])],
    )
    assert check_query(ok, 3, "hard", g, vis) == (None, [2, 3], [1])


def _holds(q: Query, g: SceneGraph) -> bool:
    t = g.objects[q.target_id]
    for rel in q.relations:
        if rel in ("on", "inside", "under") and not (t.support in q.support_ids and t.support_relation == rel):
            return False
        if rel in ("near", "beside", "next_to") and not any(a in g.adj[rel].get(t.id, ()) for a in q.support_ids):
            return False
        if rel == "against_wall" and not g.against_wall(t.id):
            return False
        if rel == "room" and q.room is not None and t.room != q.room:
            return False
        if rel == "attribute" and not all(t.attributes.get(k) == v for k, v in q.predicate.target.attributes.items()):
            return False
    return True


def test_generated_queries_are_grounded_and_hard_ones_hide_the_room(scene):
    qs = generate_query_set(scene, seed=3, n_simple=8, n_hard=8, n_tasks=3)
    g = SceneGraph(scene)
    assert qs.queries, qs.drops
    hard = [q for q in qs.queries if q.split == "hard"]
    simple = [q for q in qs.queries if q.split == "simple"]
    assert hard and simple
    for q in qs.queries:
        assert q.target_id in q.valid_ids and q.target_id not in INVISIBLE
        assert ground(q.predicate, g) == q.valid_ids
        assert q.category == g.objects[q.target_id].category
        assert _holds(q, g), q
    for q in hard:
        assert q.room is None and "room" not in q.relations
        assert not any(w in q.query.lower() for w in ("kitchen", "office")), q.query
        assert len(q.valid_ids) <= 2 and len({g.objects[i].room for i in q.valid_ids}) == 1
    for q in simple:
        assert q.room is not None and ("kitchen" in q.query or "office" in q.query)
    assert qs.drops["visibility"] == {"target_not_visible": 1}
    assert len({q.id for q in qs.queries}) == len(qs.queries)
    # same seed, same queries; the type profile follows the paper's Table 8
    again = generate_query_set(scene, seed=3, n_simple=8, n_hard=8, n_tasks=3)
    assert [q.model_dump() for q in again.queries] == [q.model_dump() for q in qs.queries]
    types = {q.category: q.object_type for q in qs.queries}
    assert types.get("desk", "large_fixed") == "large_fixed" and types.get("mug", "small_clutter") == "small_clutter"
    assert types.get("pillow", "soft") == "soft" and types.get("book", "thin_flat") == "thin_flat"


def test_task_chains_ground_every_step(scene):
    tasks = generate_tasks(scene, seed=1, n_tasks=4)
    assert tasks
    g = SceneGraph(scene)
    for t in tasks:
        assert [s.step for s in t.steps] == list(range(1, len(t.steps) + 1))
        assert len({s.target_id for s in t.steps}) == len(t.steps)
        for s in t.steps:
            assert s.target_id in s.valid_ids and s.target_id in g.objects and s.query in s.instruction


def test_jsonl_round_trip(scene, tmp_path):
    qs = generate_query_set(scene, seed=0, n_simple=4, n_hard=4, n_tasks=2)
    write_jsonl(tmp_path / "q.jsonl", qs.queries)
    write_jsonl(tmp_path / "t.jsonl", qs.tasks)
    assert read_queries(tmp_path / "q.jsonl") == qs.queries
    assert read_tasks(tmp_path / "t.jsonl") == qs.tasks
    assert all(isinstance(t, TaskChain) for t in read_tasks(tmp_path / "t.jsonl"))


coord = st.floats(-3, 3, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(coord, coord, st.floats(0.01, 2), st.floats(0.01, 2), coord, coord, coord, coord)
def test_rect_segment_distance_matches_dense_sampling(x, y, w, h, ax, ay, bx, by):
    lo, hi = np.array([x, y]), np.array([x + w, y + h])
    a, b = np.array([ax, ay]), np.array([bx, by])
    d = _rect_segment_distance(lo, hi, a, b)
    s = a + np.linspace(0, 1, 4001)[:, None] * (b - a)
    sampled = np.linalg.norm(np.maximum(0, np.maximum(lo - s, s - hi)), axis=1).min()
    assert d <= sampled + 1e-9 and sampled - d <= np.linalg.norm(b - a) / 4000 + 1e-9
