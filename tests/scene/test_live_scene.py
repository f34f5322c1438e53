"""A live scene (finder.scene.live): frames appended while queries run, answers from what arrived."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from finder.api import Finder
from finder.config import FinderConfig
from finder.find_cli import demo_scene_path
from finder.plan import places
from finder.scene import Intrinsics, Scene, load_scene
from finder.scene.live import FrameRejected, new_live_scene
from finder.scene.validate import check_frames

QUERIES = ("the towel in the bathroom", "the red mug", "the purple elephant")


@pytest.fixture(scope="module")
def demo() -> Scene:
    return load_scene(demo_scene_path())


def empty_like(disk: Scene, **kw) -> Scene:
    return new_live_scene(
        disk.name,
        disk.color_intrinsics,
        depth_intrinsics=disk.depth_intrinsics,
        depth_scale=disk.depth_scale,
        rooms=disk.rooms,
        objects=disk.objects,
        instance_labels=disk.instance_labels,
        up_axis=disk.up_axis,
        up_vector=disk.up_vector,
        **kw,
    )


def append(live: Scene, disk: Scene, rows: range | list[int]) -> None:
    for r in rows:
        f = disk.table[r]
        live.append_frame(
            disk.color(f.index),
            disk.depth(f.index),  # metres already: depth_scale 1 keeps them exactly
            f.pose,
            depth_scale=1.0,
            timestamp=f.timestamp,
            index=f.index,
            instance=disk.instance(f.index),
            room=f.room,
            floor=f.floor,
        )


@pytest.fixture(scope="module")
def grown(demo) -> Scene:
    live = empty_like(demo)
    append(live, demo, range(len(demo)))
    return live


def _answer(r) -> tuple:
    return (r.status, r.label, r.centroid, r.views, r.candidate_key, r.loops_used)


def test_a_grown_scene_answers_as_the_same_frames_loaded_from_disk(demo, grown):
    finder = Finder(FinderConfig(detection_cache=False))
    assert len(grown) == len(demo) and grown.frame_indices == demo.frame_indices
    for q in QUERIES:
        on_disk, live = finder.find(demo, q), finder.find(grown, q)
        assert _answer(live) == _answer(on_disk), q
        assert on_disk.seen_until is None
        last = demo.table[len(demo) - 1]
        assert live.seen_until is not None
        assert (live.seen_until.frame, live.seen_until.timestamp, live.seen_until.frames) == (
            last.index,
            last.timestamp,
            len(demo),
        )
    found = finder.find(grown, QUERIES[0])
    assert found.status == "found"
    assert type(found).model_validate_json(found.model_dump_json()) == found  # seen_until round-trips


def test_a_query_answers_from_the_frames_arrived_so_far(demo):
    live = empty_like(demo)
    finder = Finder(FinderConfig(detection_cache=False))
    empty = finder.find(live, QUERIES[0])
    assert empty.status == "not_found" and "no frames yet" in empty.reason and empty.fix
    append(live, demo, range(40))
    r = finder.find(live, QUERIES[0])
    assert r.seen_until is not None and r.seen_until.frames == 40 and r.seen_until.frame == 39
    assert set(r.views) <= set(range(40))


def test_a_snapshot_is_fixed_and_appends_never_expose_a_half_frame(demo):
    live = empty_like(demo)
    src_poses = demo.table.poses
    stop = threading.Event()
    errors: list[BaseException] = []

    def writer() -> None:
        try:
            append(live, demo, range(len(demo)))
        except BaseException as e:  # noqa: BLE001 - reported by the test
            errors.append(e)
        finally:
            stop.set()

    t = threading.Thread(target=writer)
    t.start()
    snaps = []
    while not stop.is_set() or not snaps:
        s = live.snapshot()
        n = len(s)
        t_ = s.table
        assert len(t_.indices) == len(t_.poses) == len(t_.timestamps) == len(t_.has_time) == n
        assert len(t_.rooms.codes) == len(t_.floors.codes) == n
        assert s.frame_indices == list(range(n))
        assert np.array_equal(t_.poses, src_poses[:n])
        if n:  # every frame the snapshot lists is whole: its images are there
            last = s.frame_indices[-1]
            assert s.color(last).shape == (240, 320, 3) and s.depth(last).shape == (240, 320)
            assert s.instance(last) is not None and s.frame(last).room == demo.frame(last).room
        snaps.append((s, n, np.array(t_.poses)))
    t.join()
    assert not errors, errors
    assert len(snaps) > 1
    for s, n, poses in snaps:  # later appends changed no snapshot
        assert len(s) == n and np.array_equal(s.table.poses, poses)
    assert len(live) == len(demo)


def test_a_query_running_while_frames_arrive_sees_its_snapshot_only(demo):
    live = empty_like(demo)
    append(live, demo, range(20))
    finder = Finder(FinderConfig(detection_cache=False))
    seen: list[int] = []

    class Watch:  # wraps the router: every frame a loop routes is one the query's snapshot has
        def __init__(self, inner):
            self.inner = inner

        def route(self, plan, scene, *a, **kw):
            frames = self.inner.route(plan, scene, *a, **kw)
            seen.append(len(scene))
            append(live, demo, range(len(live), min(len(demo), len(live) + 30)))  # frames arrive meanwhile
            assert set(frames) <= set(scene.frame_indices)
            return frames

        def __getattr__(self, name):
            return getattr(self.inner, name)

    finder.stages.router = Watch(finder.stages.router)
    finder.loop.stages.router = finder.stages.router
    r = finder.find(live, QUERIES[1])
    assert seen and set(seen) == {20}  # every loop of the episode saw the same 20 frames
    assert len(live) > 20 and r.seen_until is not None and r.seen_until.frames == 20
    assert set(r.views) <= set(range(20))


def test_derived_values_extend_by_the_new_rows_only(demo, monkeypatch):
    live = empty_like(demo)
    calls: list[tuple[int, int]] = []
    real = places.frame_places

    def counting(scene, start=0):
        calls.append((start, len(scene)))
        return real(scene, start)

    monkeypatch.setattr(places, "frame_places", counting)
    append(live, demo, range(50))
    a = places.frame_places_of(live.snapshot())
    append(live, demo, range(50, 80))
    b = places.frame_places_of(live.snapshot())
    assert places.frame_places_of(live.snapshot()) is b  # no append since: the same value
    assert calls == [(0, 50), (50, 80)]
    fresh = places.FramePlaces(demo.snapshot())  # built from scratch over the disk scene
    assert b.names == fresh.names[:80] and b.types == fresh.types[:80] and b.floors == fresh.floors[:80]
    assert len(a.codes) == 50 and len(b.codes) == 80
    assert [b.distinct[c] for c in b.codes] == list(zip(fresh.names, fresh.types, fresh.floors))[:80]


def test_appends_are_amortised_constant_and_writes_never_reach_a_snapshot(demo):
    live = new_live_scene("grow", Intrinsics.from_fov(8, 6, 60))
    rgb, depth = np.zeros((6, 8, 3), np.uint8), np.full((6, 8), 1500, np.uint16)
    buffers = set()
    for i in range(3000):
        live.append_frame(rgb, depth, np.eye(4), timestamp=i / 30)
        buffers.add(id(live.table._buffers["poses"]))
    assert len(buffers) <= 8  # 64, 128, ... 4096: doubled, not grown by one
    assert len(live.table._buffers["poses"]) < 2 * len(live) + 64
    snap = live.snapshot()
    moved = np.eye(4)
    moved[0, 3] = 5.0
    live.frame(10).pose = moved  # a write to the live table copies what the snapshot views first
    assert snap.frame(10).pose[0, 3] == 0.0 and live.frame(10).pose[0, 3] == 5.0
    with pytest.raises(ValueError):  # a snapshot is read-only
        snap.frame(3).pose = moved


def _rejected(live: Scene, field: str, words: str, *args, **kw) -> FrameRejected:
    n = len(live)
    with pytest.raises(FrameRejected) as e:
        live.append_frame(*args, **kw)
    assert e.value.field == field, e.value
    assert words in e.value.message, e.value.message
    assert e.value.fix, e.value
    assert len(live) == n  # nothing of a rejected frame is kept
    return e.value


def test_bad_frames_are_rejected_naming_what_is_wrong():
    k = Intrinsics.from_fov(8, 6, 60)
    live = new_live_scene("bad", k)
    rgb, depth, pose = np.zeros((6, 8, 3), np.uint8), np.full((6, 8), 1500, np.uint16), np.eye(4)
    nan = np.eye(4)
    nan[0, 3] = np.nan
    _rejected(live, "pose", "non-finite pose", rgb, depth, nan)
    _rejected(live, "pose", "non-rigid pose", rgb, depth, np.diag([2.0, 1.0, 1.0, 1.0]))
    _rejected(live, "pose", "bad pose shape", rgb, depth, np.eye(3))
    e = _rejected(live, "depth", "wrong depth size", rgb, np.full((5, 8), 1500, np.uint16), pose)
    assert "8x5" in e.message and "8x6" in e.message
    _rejected(live, "color", "wrong color size", np.zeros((6, 9, 3), np.uint8), depth, pose)
    _rejected(live, "color", "float64", np.zeros((6, 8, 3)), depth, pose)
    _rejected(live, "depth", "8-bit", rgb, np.full((6, 8), 15, np.uint8), pose)
    _rejected(live, "depth", "empty depth", rgb, np.zeros((6, 8), np.uint16), pose)
    _rejected(live, "timestamp", "timestamp", rgb, depth, pose, timestamp=float("inf"))
    other = Intrinsics.from_fov(8, 6, 90)
    _rejected(live, "intrinsics", "differ from the scene's", rgb, depth, pose, intrinsics=other)
    assert live.append_frame(rgb, depth, pose, index=5, intrinsics=k) == 5
    _rejected(live, "index", "not after the last frame's (5)", rgb, depth, pose, index=5)
    assert live.append_frame(rgb, depth, pose) == 6


def test_a_scene_loaded_from_disk_grows_too(demo):
    scene = load_scene(demo_scene_path())  # its own copy: the module's demo stays as it is
    assert not scene.live and scene.snapshot() is scene and scene.seen_until() is None
    last = demo.table[len(demo) - 1]
    moved = np.array(last.pose)
    moved[:3, 3] += [0.05, 0.0, 0.0]
    i = scene.append_frame(demo.color(last.index), demo.depth(last.index), moved, depth_scale=1.0, timestamp=99.0)
    assert i == last.index + 1 and scene.live and len(scene) == len(demo) + 1
    assert scene.seen_until() == {"frame": i, "timestamp": 99.0, "frames": len(demo) + 1}
    assert np.array_equal(scene.color(i), demo.color(last.index))  # the new frame, from memory
    assert np.array_equal(scene.color(0), demo.color(0))  # the others, from their files
    assert not scene.has_instances  # the new frame has no mask: not every frame has one now
    assert not scene.frame(i).color_path.exists()  # its images were never files: memory serves them


def test_a_live_scene_with_a_folder_is_a_native_scene_scene_check_passes(demo, tmp_path):
    live = empty_like(demo, folder=tmp_path / "rec")
    for r in range(30):
        f = demo.table[r]
        live.append_frame(
            demo.color(f.index),
            np.round(demo.depth(f.index) * 1000).astype(np.uint16),
            f.pose,
            timestamp=f.timestamp,
            instance=demo.instance(f.index),
            room=f.room,
            floor=f.floor,
        )
    assert live._memory is None  # images are on disk, read through the bounded cache
    loaded = load_scene(tmp_path / "rec")
    report = check_frames(loaded)
    assert report.usable == 30 and not report.skipped
    assert np.array_equal(loaded.depth(7), live.depth(7)) and np.array_equal(loaded.color(7), demo.color(7))
    finder = Finder(FinderConfig(detection_cache=False))
    for q in QUERIES[:2]:
        assert _answer(finder.find(live, q)) == _answer(finder.find(loaded, q)), q
    with pytest.raises(FrameRejected, match="not after"):
        live.append_frame(demo.color(0), np.full((240, 320), 900, np.uint16), np.eye(4), index=3)
