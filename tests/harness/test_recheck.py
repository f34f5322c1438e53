"""A session's earlier answers re-checked in frames appended later (finder.harness.recheck)."""

from __future__ import annotations

import numpy as np
import pytest

from finder import geometry as geo
from finder.api import Finder
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path
from finder.harness.recheck import frames_showing, recheck_session
from finder.harness.session import Session
from finder.scene import Scene, load_scene
from finder.scene.live import new_live_scene
from finder.scene.views import in_view

FIRST = 100  # frames 0..99 arrive first; the mug is seen in 0-2 and 15-16, again in 117-119, 131-143


@pytest.fixture(scope="module")
def demo() -> Scene:
    return load_scene(demo_scene_path())


def live_of(demo: Scene, rows: range, erase: int | None = None, into: Scene | None = None) -> Scene:
    """A live scene (or ``into``) grown by the demo's frames ``rows``; ``erase``: an instance id
    taken out of the masks (the object is gone, as a detector would see it)."""
    live = into or new_live_scene(
        demo.name,
        demo.color_intrinsics,
        rooms=demo.rooms,
        objects=demo.objects,
        instance_labels=demo.instance_labels,
        up_axis=demo.up_axis,
        up_vector=demo.up_vector,
    )
    for r in rows:
        f = demo.table[r]
        inst = demo.instance(f.index)
        if erase is not None and inst is not None:
            inst = np.where(inst == erase, 0, inst)
        live.append_frame(
            demo.color(f.index),
            demo.depth(f.index),
            f.pose,
            depth_scale=1.0,
            timestamp=f.timestamp,
            instance=inst,
            room=f.room,
            floor=f.floor,
        )
    return live


def _session(live: Scene, *queries: str) -> Session:
    finder = Finder(FinderConfig(detection_cache=False))
    session = Session(scene=live.name)
    for q in queries:
        r = finder.find(live, q)
        assert r.status == "found", (q, r.reason)
        assert r.seen_until is not None and r.seen_until.frames == FIRST
        session.record(r, q)
    return session


def test_an_answer_whose_place_new_frames_show_is_confirmed_others_left_alone(demo):
    live = live_of(demo, range(FIRST))
    session = _session(live, "the red mug", "the towel in the bathroom")
    mug, towel = session.history
    before = session.model_dump()
    assert recheck_session(session, live, []) == [] and session.model_dump() == before
    live_of(demo, range(FIRST, len(demo)), into=live)
    new = list(range(FIRST, len(demo)))
    found = recheck_session(session, live, new)
    assert [(c.entry, c.name, c.status) for c in found] == [(0, "mug", "confirmed")]
    assert set(found[0].frames) <= set(new) and found[0].confirming
    assert mug.recheck == "confirmed" and mug.recheck_frame == max(found[0].frames)
    assert towel.recheck is None  # no new frame shows the bathroom
    assert Session.model_validate_json(session.model_dump_json()) == session  # the marks persist


def test_an_answer_whose_place_is_seen_empty_is_marked_moved(demo):
    live = live_of(demo, range(FIRST))
    session = _session(live, "the red mug")
    mug = session.history[0]
    # the mug's instance id: what the mask holds where its position projects in a later view
    f = demo.frame(131)
    uv, _ = geo.project(np.asarray([mug.position]), demo.color_intrinsics, f.pose)
    col, row = np.rint(uv[0]).astype(int)
    mug_id = int(demo.instance(131)[row, col])
    assert demo.instance_labels[mug_id] == "mug"
    live_of(demo, range(FIRST, len(demo)), erase=mug_id, into=live)
    found = recheck_session(session, live, list(range(FIRST, len(demo))))
    assert [(c.name, c.status, c.confirming) for c in found] == [("mug", "moved", [])]
    assert len(found[0].frames) >= 2 and mug.recheck == "moved"
    assert mug.position is not None  # the answer is kept, as a hint of where it was


def test_an_occluded_or_distant_place_is_not_shown(demo):
    mug = np.asarray([3.9027, 0.1558, 0.9872])  # the demo's red mug
    showing = frames_showing(demo, mug, demo.frame_indices, radius=0.1)
    assert showing and set(showing) <= set(demo.frame_indices)
    assert frames_showing(demo, mug, demo.frame_indices, radius=0.1, max_range=0.5) == []
    under_floor = mug + np.array([0.0, 0.0, -5.0])  # in the field of view of some frames, behind the floor
    ahead = in_view(demo.table.poses, demo.color_intrinsics, under_floor.reshape(1, 3), np.zeros(1), np.full(1, 50.0))
    assert ahead.any()  # the projection alone would count them
    assert frames_showing(demo, under_floor, demo.frame_indices, max_range=50.0) == []  # the depth test does not
