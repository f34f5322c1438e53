"""A day with range (issue 29): the ranged planner, its errands and change questions, and the day
suites' definitions (household-day-v1 unchanged, household-day-v2 and the held-out day suite)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

RANGED = dict(moves=3, removals=1, additions=1, within_room=0.5, returns=2, clutter=1, lights_off=1)
CLOCKS = ("08:00", "10:30", "14:00", "19:00")


# ---------------------------------------------------------------- suite definitions (no rendering)
def test_household_day_v1_definition_is_unchanged():
    """The day suite the figures of issue 29 compare against keeps its definition: the hash its
    built cache carries (suite.json), the same day for every scene, no range, version-1 tasks."""
    from finder.world.days.visits import DaySpec
    from finder.world.suites import get_suite_spec

    spec = get_suite_spec("household-day-v1")
    assert spec.spec_hash() == "80ab0c0c01bf0426"  # the hash of the built household-day-v1 suite
    assert spec.tasks_version == 1 and [e.seed for e in spec.scenes] == [300, 301, 302]
    for e in spec.scenes:
        assert e.day is None and spec.day_of(e) == spec.day
        assert "tasks" not in spec.resolved(e)
    assert not DaySpec(**spec.day).ranged
    assert get_suite_spec("day-smoke-v1").spec_hash() == "4cfc58fb3eafe71f"


def test_day_suites_with_range_are_big_enough_and_held_out():
    from finder.world.days.visits import DaySpec
    from finder.world.suites import SUITES, get_suite_spec

    v2 = get_suite_spec("household-day-v2")
    held = get_suite_spec(str(Path(__file__).parents[2] / "benchmarks" / "suites" / "heldout-day-v1.json"))
    for spec in (v2, held):
        assert len(spec.scenes) >= 8 and spec.n_chains * len(spec.scenes) >= 80 and spec.tasks_version == 2
        days = [DaySpec(**spec.day_of(e)) for e in spec.scenes]
        assert all(d.ranged for d in days)
        assert {len(d.visits) for d in days} == {2, 3, 4, 5, 6}
        assert spec.resolved(spec.scenes[0])["tasks"]  # the errand / change-question versions enter the hash
    used = {e.seed for name in SUITES for e in get_suite_spec(name).scenes} | {e.seed for e in v2.scenes}
    heldout_static = json.loads((Path(__file__).parents[2] / "benchmarks" / "suites" / "heldout-v1.json").read_text())
    used |= {s["seed"] for s in heldout_static["scenes"]}
    assert not used & {e.seed for e in held.scenes}, "the held-out day suite shares a seed"
    fresh = get_suite_spec(str(Path(__file__).parents[2] / "benchmarks" / "suites" / "heldout-day-b.json"))
    assert fresh.tasks_version == 2 and not (used | {e.seed for e in held.scenes}) & {e.seed for e in fresh.scenes}


# ---------------------------------------------------------------- the ranged planner (no rendering)
@pytest.fixture(scope="module")
def world():
    pytest.importorskip("trimesh")
    from finder.world.scenes.generate import WorldSpec, build_world

    return build_world(7, WorldSpec(rooms=4, frames=12, width=80, height=60))


@pytest.mark.parametrize("n", [2, 4, 6])
def test_ranged_plan_respects_its_ranges(world, n):
    from finder.world.days.ranged import plan_ranged_day
    from finder.world.days.visits import DaySpec

    clocks = ("07:30", "09:30", "12:00", "14:30", "17:30", "20:30")[:n]
    day = DaySpec(visits=clocks, **RANGED)
    layouts, changes = plan_ranged_day(world, day, 7)
    assert len(layouts) == len(changes) == n
    rooms = {r.name for r in world.apartment.rooms}
    for v, ch in enumerate(changes):
        assert len(ch["moved"]) <= day.moves and len(ch["lights_off"]) == (day.lights_off if v else 0)
        assert set(ch["lights_off"]) <= rooms
        for m in ch["moved"]:  # a move lands on the furniture it names, in its room
            assert layouts[v][m["id"]].support.id == m["onto"] and layouts[v][m["id"]].room == m["to"]
        for oid in ch["added"]:
            assert oid in layouts[v] and (v == 0 or oid not in layouts[v - 1])
        for oid in ch["removed"]:
            assert oid not in layouts[v] and oid in layouts[v - 1]
        for r in ch["returned"]:  # back after being away
            assert r["id"] in layouts[v] and any(r["id"] not in layouts[k] for k in range(v))
    clutter = [oid for ch in changes for oid in ch["clutter"]]
    assert len(clutter) == day.clutter * (n - 1)
    assert all(sum(oid in lay for lay in layouts) == 1 for oid in clutter)  # there for one visit only
    assert sum(len(ch["returned"]) for ch in changes) == (day.returns if n >= 3 else 0)
    assert any(m["from"] == m["to"] for ch in changes for m in ch["moved"]) or n == 2
    assert any(m["from"] != m["to"] for ch in changes for m in ch["moved"])


def test_within_room_moves_stay_in_their_room(world):
    from finder.world.days.ranged import plan_ranged_day
    from finder.world.days.visits import DaySpec

    def share(within: float) -> float:
        changes = plan_ranged_day(world, DaySpec(visits=CLOCKS, moves=3, within_room=within, lights_off=1), 7)[1]
        moves = [m for ch in changes for m in ch["moved"]]
        assert moves
        return sum(m["from"] == m["to"] for m in moves) / len(moves)

    # a move stays in its room unless no surface there has room (then another room, as version 1)
    assert share(1.0) >= 0.6 > share(0.0)


def test_lights_off_turns_off_only_the_named_rooms():
    import numpy as np

    from finder.world.days.ranged import lights_off
    from finder.world.scenes.render import SceneMesh

    f = np.array([0, 1, 2, -1, 1], dtype=np.int16)
    mesh = SceneMesh(*(np.zeros((5, 3)) for _ in range(2)), np.zeros(5), np.zeros((5, 3)), np.zeros(5), f,
                     np.zeros((5, 3)), np.zeros((3, 3)))  # fmt: skip
    assert lights_off(mesh, [1]).face_light.tolist() == [0, -1, 2, -1, -1]
    assert mesh.face_light.tolist() == [0, 1, 2, -1, 1]  # the original is kept


# ---------------------------------------------------------------- a rendered ranged day
@pytest.fixture(scope="module")
def ranged_scene(tmp_path_factory):
    pytest.importorskip("embreex")
    from finder.scene import load_scene
    from finder.world.days.visits import DaySpec, generate_day_scene
    from finder.world.scenes.generate import WorldSpec

    out = tmp_path_factory.mktemp("ranged") / "scene"
    generate_day_scene(7, out, WorldSpec(rooms=4, frames=40, width=160, height=120), DaySpec(visits=CLOCKS, **RANGED))
    return load_scene(out)


def test_ranged_scene_records_its_changes(ranged_scene):
    from finder.world.days.visits import state_at, timeline

    tl, day = timeline(ranged_scene), ranged_scene.day
    assert day is not None and len(day.visits) == 4
    gen = ranged_scene.metadata["generator"]["day"]
    assert gen["returns"] == 2 and gen["lights_off"] == 1
    for ch in day.changes[1:]:
        extra = ch.model_extra or {}
        assert len(extra["lights_off"]) == 1
        t = day.visits[ch.visit].start + 1.0
        for r in extra["returned"]:
            assert state_at(ranged_scene, r["id"], t, tl) is not None
            assert any(state_at(ranged_scene, r["id"], v.start + 1.0, tl) is None for v in day.visits[: ch.visit])


def test_change_questions_agree_with_the_timeline(ranged_scene):
    from finder.world.days.change_questions import generate_change_questions
    from finder.world.days.questions import kind_of
    from finder.world.days.visits import state_at, timeline

    tl, day = timeline(ranged_scene), ranged_scene.day
    assert day is not None
    at = [v.start + 1.0 for v in day.visits]
    qs = generate_change_questions(ranged_scene, 7, 3, first_id=100)
    kinds = {q.kind for q in qs}
    assert kinds >= {"what_moved", "before_move", "room_more", "ever_left"}
    assert len({q.id for q in qs}) == len(qs) and qs[0].id.endswith("qa100")
    for q in qs:
        d = q.detail
        if q.kind == "what_moved":
            a, b = d["from_visit"], d["to_visit"]
            for i in d["ids"]:
                sa, sb = state_at(ranged_scene, i, at[a], tl), state_at(ranged_scene, i, at[b], tl)
                assert sa and sb and math.dist(sa["centroid"], sb["centroid"]) > 0.05
            assert set(q.accept) == {ranged_scene.object(i).category for i in d["ids"]}
        elif q.kind == "new_since":
            assert all(state_at(ranged_scene, i, at[d["since_visit"]], tl) is None for i in d["ids"])
            assert all(state_at(ranged_scene, i, at[-1], tl) is not None for i in d["ids"])
        elif q.kind == "before_move":
            ivs = tl[q.target_id]
            assert q.position == tuple(ivs[0]["centroid"]) and ivs[-1]["centroid"] != ivs[0]["centroid"]
        elif q.kind == "room_more":
            a, b = d["rooms"]
            now = [o for o in ranged_scene.objects if o.kind == "object" and kind_of(o.category, q.category)]
            n = {r: sum((s := state_at(ranged_scene, o.id, day.end, tl)) is not None and s["room"] == r for o in now)
                 for r in (a, b)}  # fmt: skip
            assert [n[a], n[b]] == d["counts"] and n[q.answer] > n[b if q.answer == a else a]
        elif q.kind == "ever_left":
            rooms = {iv["room"] for iv in tl[q.target_id]}
            stay = "stay" in q.question or "all day" in q.question
            left = d["left"]
            assert (q.answer == "yes") == (left != stay)
            assert left or (rooms == {q.room} and tl[q.target_id][-1]["end"] == day.end)


def test_errands_have_range_and_consistent_ground_truth(ranged_scene):
    from finder.world.days.chains import changed_ids
    from finder.world.days.errands import MAX_STEPS, MIN_STEPS, generate_errands

    chains = generate_errands(ranged_scene, 7, 10)
    assert len(chains) >= 6
    changed = changed_ids(ranged_scene)
    for c in chains:
        assert MIN_STEPS <= len(c.steps) <= MAX_STEPS and c.backrefs >= 1
        by_step = {s.step: s for s in c.steps}
        for s in c.steps:
            assert s.target_id not in changed
            o = ranged_scene.object(s.target_id)
            if s.kind == "describe":
                assert s.target_id in s.valid_ids
                continue
            ref = by_step[s.refers_to]
            if s.kind == "other":  # the other object of the category named before
                assert o.category == ranged_scene.object(ref.target_id).category and s.target_id != ref.target_id
            elif s.kind in ("used_earlier", "same", "pronoun", "where_it_was"):
                assert s.target_id == ref.target_id or ranged_scene.object(ref.target_id).id == s.target_id
            if s.kind == "where_it_was":
                assert s.gt_box == (tuple(o.bbox_min), tuple(o.bbox_max))
    assert {c.task for c in chains} >= {"errand", "morning"}


def test_what_on_accepts_every_object_shown_on_the_furniture(ranged_scene):
    """Ground truth of "what is on Y" (``WHAT_ON_VERSION`` 2): any object shown on Y at the end,
    also one whose category repeats in the home; the questions asked stay those of version 1."""
    from finder.world.days.questions import generate_questions, last_seen_frames
    from finder.world.days.visits import state_at, timeline
    from finder.world.queries.qc import QCConfig

    old, new = generate_questions(ranged_scene, 7), generate_questions(ranged_scene, 7, on_accepts_all=True)
    assert [q.question for q in old] == [q.question for q in new]
    tl, seen, end = timeline(ranged_scene), last_seen_frames(ranged_scene, QCConfig()), ranged_scene.day.end
    ons = [(a, b) for a, b in zip(old, new, strict=True) if b.kind == "what_on"]
    assert ons
    for a, b in ons:
        on_y = {
            o.category
            for o in ranged_scene.objects
            if o.kind == "object"
            and len(seen.get(o.id, [])) >= QCConfig().min_views
            and (st := state_at(ranged_scene, o.id, end, tl)) is not None
            and st["support"] == b.target_id
        }
        assert set(b.accept) == on_y and set(a.accept) <= on_y and b.answer == a.answer
