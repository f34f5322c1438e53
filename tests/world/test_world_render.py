"""The synthetic world: its ground truth checked against its own renderings.

Scenes here are small (3 rooms, 20 frames at 160x120) so the whole module runs in seconds.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("trimesh")
pytest.importorskip("embreex")

from finder.geometry import backproject, point_in_polygon  # noqa: E402
from finder.scene import load_scene  # noqa: E402
from finder.world.scenes.catalog import FURNITURE, OBJECTS, PALETTE  # noqa: E402
from finder.world.scenes.generate import WorldSpec, build_world, generate_scene  # noqa: E402

SMALL = WorldSpec(rooms=3, frames=20, width=160, height=120, objects_per_room=8)


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory) -> Path:
    return generate_scene(11, tmp_path_factory.mktemp("w") / "scene", SMALL, workers=2)


@pytest.fixture(scope="module")
def scene(scene_dir):
    return load_scene(scene_dir)


def _digest(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


# ---------------------------------------------------------------- catalog
def test_catalog_has_enough_categories_and_every_shape_builds():
    from finder.world.scenes.meshes import build_furniture
    from finder.world.scenes.shapes import build_object

    assert len(FURNITURE) >= 25 and len(OBJECTS) >= 30
    rng = np.random.default_rng(0)
    for cat, spec in FURNITURE.items():
        parts, _ = build_furniture(cat, spec.w[0], spec.d[0], spec.h[0], (100, 100, 100), 0, rng)
        assert parts and all(len(p.mesh.faces) for p in parts), cat
    for cat, spec in OBJECTS.items():
        parts, _ = build_object(cat, *spec.dims, (100, 100, 100), rng)
        lo = np.concatenate([p.mesh.vertices for p in parts]).min(0)
        assert lo[2] > -1e-6, f"{cat} pokes below its resting plane"
        assert set(spec.colors) <= set(PALETTE), cat


# ---------------------------------------------------------------- format and scene graph
def test_load_scene_reads_generated_scene(scene):
    assert len(scene.frames) == 20 and not scene.skipped
    assert scene.has_instances and scene.depth_scale == 1000.0
    K = scene.color_intrinsics
    assert (K.width, K.height) == (160, 120) and abs(K.hfov_deg - 80.0) < 1e-6
    f = scene.frames[0]
    assert scene.color(f.index).shape == (120, 160, 3)
    assert scene.depth(f.index).shape == (120, 160) and scene.instance(f.index).shape == (120, 160)
    names = {r.name for r in scene.rooms}
    assert all(fr.room in names and fr.floor == 0 for fr in scene.frames)
    counts = Counter(fr.room for fr in scene.frames)
    assert set(counts) == names and min(counts.values()) >= len(scene.frames) / (3 * len(names))  # spread out


def test_camera_walks_in_free_space_at_eye_height(scene):
    for f in scene.frames:
        x, y, z = f.pose[:3, 3]
        x0, y0 = scene.room(f.room).footprint().min(0)
        x1, y1 = scene.room(f.room).footprint().max(0)
        assert x0 - 1e-6 <= x <= x1 + 1e-6 and y0 - 1e-6 <= y <= y1 + 1e-6  # the frame's room holds it
        assert 1.2 <= z <= 1.6
        assert f.pose[2, 2] < -0.25  # looking slightly down (camera z axis is the view direction)
        for o in scene.objects:
            assert not np.all((f.pose[:3, 3] > o.bbox_min) & (f.pose[:3, 3] < o.bbox_max)), o.category
        d = scene.depth(f.index)
        assert np.mean((d > 0) & (d < 0.3)) < 0.05  # never pressed against a surface


def test_category_alone_rarely_identifies_an_object(scene):
    by_cat: dict[str, list] = {}
    for o in scene.objects:
        if o.kind == "object":
            by_cat.setdefault(o.category, []).append(o.attributes["color"])
    two_colours = [c for c, cols in by_cat.items() if len(set(cols)) >= 2]
    same_colour = [c for c, cols in by_cat.items() if max(Counter(cols).values()) >= 2]
    assert len(two_colours) >= 3 and len(same_colour) >= 2


def test_scene_graph_contract(scene):
    ids = [o.id for o in scene.objects]
    assert len(set(ids)) == len(ids) and min(ids) >= 1
    assert scene.instance_labels == {o.id: o.category for o in scene.objects}
    by_id = {o.id: o for o in scene.objects}
    rooms = {r.name: r for r in scene.rooms}
    for o in scene.objects:
        assert o.kind in ("furniture", "object") and o.category == o.category.lower()
        assert o.attributes["color"] in PALETTE and o.room in rooms
        assert o.support_relation in ("on", "inside", "under", "against_wall", None)
        if o.support is not None:
            assert o.support in by_id and o.support_relation in ("on", "inside", "under")
            assert by_id[o.support].room == o.room
        if o.support_relation == "on":  # resting on top of its support
            s = by_id[o.support]
            assert o.bbox_min[2] >= s.bbox_min[2] - 1e-3
    kinds = {o.kind for o in scene.objects}
    assert kinds == {"furniture", "object"}
    cats = [o.category for o in scene.objects if o.kind == "object"]
    assert len(set(cats)) < len(cats)  # some category occurs more than once
    meta = scene.metadata
    assert meta["generator"]["seed"] == 11 and meta["generator"]["version"] == 1
    assert meta["floors"] == {"0": 0.0} and meta["walls"]
    assert all(set(w) == {"a", "b", "floor", "z0", "z1"} for w in meta["walls"])


def test_every_object_lies_in_its_room(scene):
    rooms = {r.name: r for r in scene.rooms}
    for o in scene.objects:
        r = rooms[o.room]
        lo, hi = np.array(o.bbox_min), np.array(o.bbox_max)
        corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
        assert point_in_polygon(corners, r.footprint()).all(), (o.category, o.room)
        assert r.z_range[0] - 1e-6 <= lo[2] and hi[2] <= r.z_range[1], o.category


# ---------------------------------------------------------------- rendering vs ground truth
def test_backprojected_instance_pixels_land_on_their_object(scene):
    checked = 0
    for f in scene.frames:
        depth, inst = scene.depth(f.index), scene.instance(f.index)
        assert np.all(depth[inst > 0] > 0)  # every instance pixel has a depth reading
        for i in np.unique(inst[inst > 0]):
            mask = inst == i
            if mask.sum() < 12:
                continue
            o = scene.object(int(i))
            pts = backproject(depth, scene.depth_intrinsics, f.pose, mask=mask)
            lo, hi = np.array(o.bbox_min) - 0.01, np.array(o.bbox_max) + 0.01
            assert np.all((pts >= lo) & (pts <= hi)), (f.index, o.category)
            size = np.linalg.norm(np.array(o.bbox_max) - np.array(o.bbox_min))
            assert np.linalg.norm(pts.mean(0) - np.array(o.centroid)) <= 0.5 * size + 0.02
            checked += 1
    assert checked >= 30


def _moller_trumbore(o, d, V, F):
    """Reference ray casting (numpy, no Embree): nearest t along d and the face index per ray."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1, e2 = b - a, c - a
    ts, faces = [], []
    for oi, di in zip(o, d):
        p = np.cross(di, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = oi - a
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = (q @ di) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        good = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6)
        t = np.where(good, t, np.inf)
        k = int(np.argmin(t))
        ts.append(t[k])
        faces.append(k if np.isfinite(t[k]) else -1)
    return np.array(ts), np.array(faces)


def test_depth_and_instances_match_an_independent_ray_cast(scene):
    """Depth is z-depth of the first hit and the mask its instance: checked without Embree."""
    world = build_world(11, SMALL)
    V, F, face_id = world.mesh.vertices, world.mesh.faces, world.mesh.face_id
    K = scene.color_intrinsics
    rng = np.random.default_rng(0)
    for f in scene.frames[::7]:
        depth, inst = scene.depth(f.index), scene.instance(f.index)
        uv = np.stack([rng.integers(0, K.width, 40), rng.integers(0, K.height, 40)], 1)
        cam = np.stack([(uv[:, 0] - K.cx) / K.fx, (uv[:, 1] - K.cy) / K.fy, np.ones(len(uv))], 1)
        t, face = _moller_trumbore(np.repeat(f.pose[None, :3, 3], len(uv), 0), cam @ f.pose[:3, :3].T, V, F)
        got_d = depth[uv[:, 1], uv[:, 0]]
        got_i = inst[uv[:, 1], uv[:, 0]]
        # near-ties at shared edges may pick another triangle; the depth still agrees
        assert np.mean(np.abs(got_d - t) < 2e-3) >= 0.97
        assert np.mean(got_i == face_id[face]) >= 0.95


def test_depth_is_z_depth_not_range():
    import trimesh

    from finder.scene.model import Intrinsics
    from finder.world.scenes.meshes import Part
    from finder.world.scenes.render import Renderer, build_scene_mesh

    wall = trimesh.creation.box((20, 20, 0.1))
    wall.apply_translation((0, 0, 3.05))  # a plane 3 m in front of a camera looking along +z
    r = Renderer(build_scene_mesh([([Part(wall, (200, 200, 200))], 5, -1)], []))
    K = Intrinsics.from_fov(64, 48, 80.0)
    rgb, depth, inst, _ = r.render(np.eye(4), K)
    assert np.allclose(depth, 3.0, atol=1e-4) and np.all(inst == 5) and rgb.mean() > 20


# ---------------------------------------------------------------- determinism and knobs
def test_same_seed_is_byte_identical_and_other_seed_differs(scene_dir, tmp_path):
    again = generate_scene(11, tmp_path / "again", SMALL, workers=1)  # worker count must not matter
    assert _digest(again) == _digest(scene_dir)
    other = _digest(generate_scene(12, tmp_path / "other", SMALL, workers=1))
    assert other["scene.json"] != _digest(scene_dir)["scene.json"]
    assert sum(other[k] != v for k, v in _digest(scene_dir).items() if k.startswith("color")) >= 10


def test_realism_knobs_change_what_they_should(tmp_path):
    base = WorldSpec(rooms=2, frames=4, width=80, height=60)
    clean = load_scene(generate_scene(5, tmp_path / "clean", base, workers=1))
    noisy = load_scene(
        generate_scene(
            5,
            tmp_path / "noisy",
            base.model_copy(update={"depth_noise": True, "pose_jitter": True, "motion_blur": True}),
            workers=1,
        )
    )
    assert clean.objects == noisy.objects  # the world itself is unchanged
    for a, b in zip(clean.frames, noisy.frames):
        da, db = clean.depth(a.index), noisy.depth(b.index)
        both = (da > 0) & (db > 0)
        assert (db == 0).sum() > (da == 0).sum()  # holes
        assert np.median(np.abs(da[both] - db[both])) < 0.02 and np.any(da[both] != db[both])
        dt = np.linalg.norm(a.pose[:3, 3] - b.pose[:3, 3])
        ang = np.degrees(np.arccos(np.clip((np.trace(a.pose[:3, :3].T @ b.pose[:3, :3]) - 1) / 2, -1, 1)))
        assert 0 < dt < 0.06 and 0 < ang < 3.0
        assert np.array_equal(clean.instance(a.index), noisy.instance(b.index))  # rendered from the true pose


def test_two_floors_and_cli(tmp_path):
    from finder.cli import main

    out = tmp_path / "two"
    assert (
        main(
            [
                "world",
                "generate",
                "--seed",
                "2",
                "--out",
                str(out),
                "--rooms",
                "4",
                "--floors",
                "2",
                "--frames",
                "8",
                "--width",
                "64",
                "--height",
                "48",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    s = load_scene(out)
    assert s.metadata["floors"] == {"0": 0.0, "1": 3.0}
    assert {r.floor for r in s.rooms} == {0, 1} and {f.floor for f in s.frames} == {0, 1}
    for f in s.frames:
        r = s.room(f.room)
        assert r.floor == f.floor and r.z_range[0] < f.pose[2, 3] < r.z_range[1]
    assert main(["world", "generate", "--seed", "2", "--out", str(out), "--floors", "3"]) == 2


def test_a_long_day_splits_frames_over_visits():
    from finder.errors import ConfigError
    from finder.world.days.long_day import long_day
    from finder.world.scenes.generate import MAX_FRAMES, WorldSpec

    assert long_day(1000) == (1000, ("07:30",))
    per, clocks = long_day(100_000)
    assert per * len(clocks) == 100_000 and per <= 4000 and len(clocks) == 25
    assert clocks[0] == "07:30" and clocks[-1] == "21:00" and list(clocks) == sorted(clocks)
    assert long_day(10_000)[0] * len(long_day(10_000)[1]) == 10_000
    assert long_day(30, visits=4) == (7, ("07:30", "12:00", "16:30", "21:00"))  # the remainder is dropped
    with pytest.raises(ConfigError, match="does not fit"):
        long_day(10_000, visits=500)
    with pytest.raises(ConfigError, match="cannot fill"):
        long_day(3, visits=4)
    assert WorldSpec(frames=MAX_FRAMES).frames == 100_000 * 2


def test_long_cli_records_a_day_of_visits(tmp_path, capsys):
    from finder.cli import main

    out = tmp_path / "day"
    args = ["world", "generate", "--seed", "3", "--out", str(out), "--rooms", "2", "--frames", "12"]
    args += ["--width", "16", "--height", "16", "--workers", "1", "--quiet", "--long", "--visits", "3"]
    assert main(args) == 0
    assert "wrote 12 frames over 3 visits (07:30, 14:15, 21:00)" in capsys.readouterr().out
    s = load_scene(out)
    visits = s.metadata["day"]["visits"]
    assert len(s) == 12 and [v["frames"] for v in visits] == [[0, 3], [4, 7], [8, 11]]
    assert [v["clock"] for v in visits] == ["07:30", "14:15", "21:00"]
    assert s.frame(4).timestamp > s.frame(3).timestamp + 3600  # hours between two visits
    assert main(["world", "generate", "--seed", "3", "--out", str(out), "--visits", "3"]) == 2  # needs --long
