"""``finder ingest`` on real bags: a generated world scene recorded with ``rosbags``' own writers
(ROS 2 sqlite3 and MCAP, ROS 1), ingested, and compared with the source scene.

What is compared, and why: a bag carries what a robot records (images, camera info, TF), not a
scene's ground truth, so the annotation-backed detector the tests use needs the source's instance
masks (carried in the bag as a 16UC1 image topic, ``--instance``) and its object and label table
(``--annotations``, the source's ``scene.json``, or the same text as a ``std_msgs/String`` in the bag,
which is how ``finder find --scene BAG`` gets it). With both, the ingested scene must give the same
answers as the source, query for query; and independently of them the geometry must agree: poses
within 1 mm / 0.1 degree, depth equal to the millimetre, colour equal pixel for pixel (raw colour
written as PNG, JPEG bytes copied as they are)."""

from __future__ import annotations

import io
import json
import os
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

pytest.importorskip("rosbags", reason="the ros extra is not installed: pip install 'finder-grounding[ros]'")
pytest.importorskip("trimesh")
pytest.importorskip("embreex")

from ingest_bags import INSTANCE, LINK_TO_OPTICAL, MOUNT, T, split, write_bag  # noqa: E402

from finder.api import Finder  # noqa: E402
from finder.cli import main  # noqa: E402
from finder.scene import load_scene  # noqa: E402
from finder.state import FinderRequest  # noqa: E402

N_QUERIES = 6


@pytest.fixture(scope="module")
def world(tmp_path_factory) -> Path:
    from finder.world.queries.basic import generate_queries, write_jsonl
    from finder.world.scenes.generate import WorldSpec, generate_scene

    root = generate_scene(
        7, tmp_path_factory.mktemp("w") / "world", WorldSpec(rooms=2, frames=20, width=160, height=120), workers=1
    )
    write_jsonl(root / "queries.jsonl", generate_queries(load_scene(root), seed=0, n_simple=4, n_hard=4))
    return root


def cli(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def ingest(bag: Path, out: Path, *extra: str, world: Path | None = None) -> Path:
    args = ["ingest", bag, "--out", out, *extra]
    if world is not None:
        args += ["--instance", INSTANCE, "--annotations", world / "scene.json"]
    code, stdout, stderr = cli(*args)
    assert code == 0, stderr
    assert "frames" in stdout and "pairing:" in stdout
    return out


def assert_same_geometry(src: Path, got: Path, color_equal: bool = True) -> None:
    a, b = load_scene(src), load_scene(got)
    assert a.frame_indices == b.frame_indices
    pa, pb = a.poses(), b.poses()
    assert np.abs(pa[:, :3, 3] - pb[:, :3, 3]).max() < 1e-3  # 1 mm
    rel = Rotation.from_matrix(np.einsum("nji,njk->nik", pa[:, :3, :3], pb[:, :3, :3]))
    assert np.degrees(rel.magnitude()).max() < 0.1
    assert b.color_intrinsics == a.color_intrinsics and b.depth_intrinsics == a.depth_intrinsics
    for i in a.frame_indices:
        assert np.array_equal(a.depth(i), b.depth(i))
        if color_equal:
            assert np.array_equal(a.color(i), b.color(i))


def answers(path: Path, queries: list[str]) -> list[tuple]:
    sc = load_scene(path)
    finder = Finder("adaptive")
    out = []
    for q in queries:
        r = finder.find(sc, FinderRequest(query=q))
        centroid = None if r.centroid is None else tuple(np.round(r.centroid, 3))
        out.append((r.status, r.label, r.candidate_key, centroid, tuple(r.views)))
    return out


def queries_of(world: Path) -> list[str]:
    lines = (world / "queries.jsonl").read_text().splitlines()
    return [json.loads(line)["query"] for line in lines[:N_QUERIES]]


@pytest.mark.parametrize(
    "storage, color, depth",
    [("sqlite3", "rgb8", "16UC1"), ("mcap", "jpeg", "32FC1"), ("ros1", "bgr8", "16UC1")],
)
def test_a_bag_gives_the_source_scenes_answers_query_for_query(world, tmp_path, storage, color, depth):
    bag = write_bag(world, tmp_path / ("run.bag" if storage == "ros1" else "run"), storage, color=color, depth=depth)
    got = ingest(bag, tmp_path / "scene", "--color-format", "png", world=world)
    assert_same_geometry(world, got)
    code, stdout, stderr = cli("scene", "check", got, "--json")
    assert code == 0, stderr
    report = json.loads(stdout)
    assert report["frames"]["usable"] == report["frames"]["total"] == len(load_scene(world).frames)
    assert report["instance_masks"] and report["up_axis"] == "+z"
    qs = queries_of(world)
    found = answers(world, qs)
    assert any(a[0] == "found" for a in found)  # the comparison means something
    assert answers(got, qs) == found


@pytest.mark.parametrize("explicit", [False, True])
def test_poses_from_odometry_and_the_static_mount(world, tmp_path, explicit):
    """The mount from /tf_static, or given (``--camera-in-base``) where /tf_static lacks it."""
    bag = write_bag(world, tmp_path / "odom", "sqlite3", odom=True, mount=not explicit)
    extra = []
    if explicit:
        t, q = split(T(*MOUNT) @ T(*LINK_TO_OPTICAL))
        extra = ["--camera-in-base", " ".join(f"{v:.12f}" for v in [*t, *q])]
    got = ingest(bag, tmp_path / "scene", "--odom", "/odom", "--color-format", "png", *extra)
    assert_same_geometry(world, got)
    meta = json.loads((got / "scene.json").read_text())["metadata"]["ingest"]
    assert meta["poses"] == "odometry /odom" and meta["world_frame"] == "map"


def test_every_and_max_frames_keep_a_subset_with_the_source_indices(world, tmp_path):
    bag = write_bag(world, tmp_path / "bare", "mcap", color="jpeg", instance=False, depth_info=False)
    got = ingest(bag / "bare.mcap", tmp_path / "scene", "--every", "3", "--max-frames", "4")  # the file alone
    sc, src = load_scene(got), load_scene(world)
    assert sc.frame_indices == [0, 3, 6, 9]
    for i in sc.frame_indices:  # depth intrinsics from the colour camera info (same size here)
        assert np.allclose(sc.frame(i).pose, src.frame(i).pose, atol=1e-6)
        assert np.array_equal(sc.color(i), src.color(i))


def test_list_names_topics_types_and_counts(world, tmp_path):
    bag = write_bag(world, tmp_path / "run", "sqlite3")
    code, stdout, _ = cli("ingest", bag, "--list", "--json")
    assert code == 0
    topics = {t["topic"]: t for t in json.loads(stdout)["topics"]}
    n = len(load_scene(world).frames)
    assert topics["/camera/color/image_raw"] == {
        "topic": "/camera/color/image_raw",
        "type": "sensor_msgs/msg/Image",
        "count": n,
    }
    assert topics["/tf"]["count"] == 2 * n and topics["/tf_static"]["type"] == "tf2_msgs/msg/TFMessage"


def test_find_takes_a_bag_as_its_scene_through_a_cache(world, tmp_path, monkeypatch):
    monkeypatch.setenv("FINDER_CACHE", str(tmp_path / "cache"))
    bag = write_bag(world, tmp_path / "run.bag", "ros1", annotations=True)  # ground truth in the bag
    query = queries_of(world)[0]
    code, stdout, stderr = cli("find", "--scene", bag, "--query", query, "--json")
    assert code in (0, 1), stderr
    assert "ingested" in stderr
    res = json.loads(stdout)
    status, label, _, centroid, views = answers(world, [query])[0]
    assert (res["status"], res["label"], tuple(res["views"])) == (status, label, views)
    assert centroid is None or np.allclose(res["centroid"], centroid, atol=1e-3)
    cached = list((tmp_path / "cache" / "ingested").iterdir())
    assert len(cached) == 1 and (cached[0] / "scene.json").is_file()
    code2, stdout2, stderr2 = cli("find", "--scene", bag, "--query", query, "--json")
    assert code2 == code and "ingested" not in stderr2  # the second run reads the cache
    assert json.loads(stdout2)["label"] == res["label"]


# ---------------------------------------------------------------- bad bags: error + fix, exit 2
def bad(world: Path, tmp_path: Path, storage: str = "sqlite3", *extra: str, **kw) -> str:
    bag = write_bag(world, tmp_path / ("bad.bag" if storage == "ros1" else "bad"), storage, **kw)
    code, _, stderr = cli("ingest", bag, "--out", tmp_path / "out", *extra)
    assert code == 2, stderr
    assert stderr.startswith("error: ") and "\n  fix: " in stderr and "Traceback" not in stderr
    return stderr


def test_find_on_a_bag_the_defaults_do_not_fit_says_how_to_ingest_it(world, tmp_path, monkeypatch):
    monkeypatch.setenv("FINDER_CACHE", str(tmp_path / "cache"))
    bag = write_bag(world, tmp_path / "late", "mcap", depth_offset_ms=40)
    code, _, stderr = cli("find", "--scene", bag, "--query", "the chair")
    assert code == 2 and "never within 20 ms" in stderr and f"finder ingest {bag} --out DIR" in stderr
    assert not [p for p in (tmp_path / "cache" / "ingested").iterdir()]  # no half scene left in the cache


def test_a_bag_without_image_topics(world, tmp_path):
    assert "no colour image topic" in bad(world, tmp_path, images=False)


def test_depth_and_colour_never_within_tolerance(world, tmp_path):
    err = bad(world, tmp_path, depth_offset_ms=40)
    assert "never within 20 ms" in err and "the nearest are 40.0 ms apart" in err and "--tolerance-ms" in err
    assert not (tmp_path / "out").exists()  # refused before anything is written


def test_a_tf_chain_that_never_connects(world, tmp_path):
    err = bad(world, tmp_path, "mcap", mount=False)
    assert "never connects" in err and "camera_color_optical_frame" in err and "'map'" in err


def test_an_unknown_encoding(world, tmp_path):
    err = bad(world, tmp_path, "ros1", color_encoding="yuv422")
    assert "'yuv422' is not supported for colour" in err and "rgb8" in err


@pytest.mark.parametrize("storage", ["sqlite3", "mcap", "ros1"])
def test_a_truncated_bag(world, tmp_path, storage):
    bag = write_bag(world, tmp_path / ("cut.bag" if storage == "ros1" else "cut"), storage)
    f = bag if bag.is_file() else next(p for p in bag.iterdir() if p.suffix in (".db3", ".mcap"))
    os.truncate(f, f.stat().st_size // 2)
    code, _, stderr = cli("ingest", bag, "--out", tmp_path / "out")
    assert code == 2 and "truncated or corrupt" in stderr and "fix: " in stderr and "Traceback" not in stderr


def test_a_missing_rosbags_names_the_extra(monkeypatch):
    import sys

    from finder.errors import ConfigError
    from finder.ingest.bag import require_rosbags

    monkeypatch.setitem(sys.modules, "rosbags", None)
    with pytest.raises(ConfigError) as e:
        require_rosbags()
    assert "finder-grounding[ros]" in (e.value.fix or "")


def test_follow_adds_the_frames_of_a_growing_bag(world, tmp_path):
    """A bare .db3 holding the first 8 frames, then the whole recording: the followed scene ends with
    every frame, and each index the folder showed on the way was whole."""
    import shutil
    import threading
    import time

    from finder.ingest.follow import follow_bag
    from finder.ingest.pipeline import IngestOptions

    live = tmp_path / "live.db3"
    shutil.copy(write_bag(world, tmp_path / "part", "sqlite3", first=8) / "part.db3", live)
    full = write_bag(world, tmp_path / "full", "sqlite3") / "full.db3"
    out, said = tmp_path / "scene", []
    opts = IngestOptions(color_format="png")
    th = threading.Thread(
        target=follow_bag, args=(live, out, opts), kwargs={"poll": 0.05, "idle_exit": 6.0, "say": said.append}
    )
    th.start()
    seen = []
    deadline = time.monotonic() + 60  # a loaded machine is slow: wait on time, not on a count of polls
    while time.monotonic() < deadline:
        if (out / "frames.jsonl").is_file():
            seen.append(len(load_scene(out).frames))
            if len(seen) == 1:
                os.replace(full, live)  # the recording goes on
            if seen[-1] == 20:
                break
        threading.Event().wait(0.02)
    th.join(timeout=30)
    assert not th.is_alive()
    assert seen[0] == 8 and seen[-1] == 20 and seen == sorted(seen)
    assert any(line.startswith("added 12 frames") for line in said)
    assert_same_geometry(world, out)
