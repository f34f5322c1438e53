"""Candidate formation on small ray-cast scenes written in the native format."""

from __future__ import annotations

import random
from types import SimpleNamespace

import numpy as np
import pytest

from finder import geometry as g
from finder.config import FinderConfig
from finder.perceive.candidates import GeometricCandidateBuilder
from finder.registry import create
from finder.scene import FrameReadError, load_scene
from finder.scene.model import Intrinsics
from finder.state import Detection, MaskRLE
from support.scenes import View, write_native_scene

COLOR_K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
DEPTH_K = COLOR_K.scaled(160, 120)  # colour and depth differ in resolution, as in ScanNet
STRUCTURE = [  # (lo, hi, instance id, rgb): floor and a wall, id 0 = background
    ((-10, -10, -0.1), (10, 10, 0.0), 0, (120, 120, 120)),
    ((4.0, -10, 0.0), (4.1, 10, 3.0), 0, (230, 230, 220)),
]


def render(boxes, K: Intrinsics, pose: np.ndarray):
    """Ray-cast axis boxes: depth (H, W) metres, instance ids (H, W), rgb (H, W, 3)."""
    xr = (np.arange(K.width) - K.cx) / K.fx
    yr = (np.arange(K.height) - K.cy) / K.fy
    cam = np.stack(np.broadcast_arrays(xr[None, :], yr[:, None], 1.0), axis=-1).reshape(-1, 3)
    d = cam @ pose[:3, :3].T  # world ray per pixel, scaled so that t is camera depth
    o = pose[:3, 3]
    depth = np.full(len(d), np.inf)
    ids = np.zeros(len(d), np.int32)
    rgb = np.zeros((len(d), 3), np.uint8)
    with np.errstate(divide="ignore", invalid="ignore"):
        for lo, hi, inst, col in boxes:
            t0 = (np.asarray(lo) - o) / d
            t1 = (np.asarray(hi) - o) / d
            tmin = np.nanmax(np.minimum(t0, t1), axis=1)
            tmax = np.nanmin(np.maximum(t0, t1), axis=1)
            hit = (tmax >= tmin) & (tmin > 0) & (tmin < depth)
            depth[hit], ids[hit], rgb[hit] = tmin[hit], inst, col
    depth[~np.isfinite(depth)] = 0
    return depth.reshape(K.height, K.width), ids.reshape(K.height, K.width), rgb.reshape(K.height, K.width, 3)


def write_test_scene(root, objects, eyes, target=(2.0, 0.0, 0.3), labels=None, blank_depth=()):
    """A native scene: ``objects`` [(lo, hi, id, rgb)] on the floor before a wall, one frame per eye."""
    boxes = STRUCTURE + list(objects)
    views = []
    for i, eye in enumerate(eyes):
        pose = g.camera_pose_look_at(eye, target)
        depth, _, _ = render(boxes, DEPTH_K, pose)
        _, ids, rgb = render(boxes, COLOR_K, pose)
        if i in blank_depth:
            depth[:] = 0
        views.append(View(pose, color=rgb, depth=depth, instance=ids))
    write_native_scene(
        root,
        views,
        color_intrinsics=COLOR_K,
        name="test",
        depth_intrinsics=DEPTH_K,
        instance_labels=labels or {o[2]: "mug" for o in objects},
    )
    return load_scene(root)


def detections_from_instances(scene, target="mug", score=0.9):
    """Annotation-style detections: one per visible instance per frame."""
    out = []
    for f in scene.frame_indices:
        try:
            ids = scene.instance(f)
        except FrameReadError:  # a frame failing the deep check (e.g. no depth at all) is skipped
            continue
        for inst in np.unique(ids[ids > 0]):
            m = ids == inst
            rows, cols = np.nonzero(m)
            out.append(
                Detection(
                    frame_index=f,
                    target=target,
                    role="primary",
                    phrase=target,
                    label=scene.instance_labels.get(int(inst), target),
                    score=score,
                    box=(int(cols.min()), int(rows.min()), int(cols.max()) + 1, int(rows.max()) + 1),
                    mask=MaskRLE.encode(m),
                    instance_id=int(inst),
                )
            )
    return out


EYES = [(0.0, 0.0, 1.2), (0.3, -1.2, 1.2), (0.3, 1.2, 1.2)]
CFG = FinderConfig()


def _box(center, size, inst, rgb=(200, 30, 30)):
    c, s = np.asarray(center, float), np.asarray(size, float) / 2
    return (tuple(c - s), tuple(c + s), inst, rgb)


def test_one_object_three_views_merges(tmp_path):
    mug = _box((2.0, 0.0, 0.1), (0.2, 0.2, 0.2), 1)
    scene = write_test_scene(tmp_path, [mug], EYES)
    dets = detections_from_instances(scene)
    assert len(dets) == 3
    b = GeometricCandidateBuilder()
    cands = b.build(scene, dets, CFG, loop_index=0)
    assert len(cands) == 1
    c = cands[0]
    assert c.key == "L0-mug-0" and c.n_views == 3 and c.frame_indices == [0, 1, 2]
    assert np.linalg.norm(np.subtract(c.centroid, (2.0, 0.0, 0.1))) < 0.04
    np.testing.assert_allclose(c.extent, (0.2, 0.2, 0.2), atol=0.05)
    assert c.label == "mug" and c.score == pytest.approx(0.9) and len(c.provenance) == 3
    assert set(c.representative_views) == {0, 1, 2}
    pts = b.points[c.key]
    assert pts.shape == (c.n_points, 3)
    assert np.all(pts >= np.subtract(c.bbox_min, 0.03)) and np.all(pts <= np.add(c.bbox_max, 0.03))


def test_two_same_category_objects_stay_apart(tmp_path):
    a = _box((2.0, -1.0, 0.1), (0.2, 0.2, 0.2), 1)
    b = _box((2.0, 1.0, 0.1), (0.2, 0.2, 0.2), 2)
    scene = write_test_scene(tmp_path, [a, b], EYES)
    dets = detections_from_instances(scene)
    cands = GeometricCandidateBuilder().build(scene, dets, CFG, loop_index=1)
    assert len(cands) == 2
    assert sorted(c.key for c in cands) == ["L1-mug-0", "L1-mug-1"]
    cy = sorted(c.centroid[1] for c in cands)
    assert cy[0] == pytest.approx(-1.0, abs=0.05) and cy[1] == pytest.approx(1.0, abs=0.05)
    for c in cands:  # each candidate holds one instance only
        assert len({r.instance_id for r in c.provenance}) == 1


def test_keys_deterministic_and_input_order_free(tmp_path):
    objs = [_box((2.0, -1.0, 0.1), (0.2, 0.2, 0.2), 1), _box((2.0, 1.0, 0.1), (0.3, 0.3, 0.3), 2)]
    scene = write_test_scene(tmp_path, objs, EYES)
    dets = detections_from_instances(scene)
    # detection scores differ: the more confident object gets index 0
    dets = [d.model_copy(update={"score": 0.95 if d.instance_id == 2 else 0.6}) for d in dets]
    ref = GeometricCandidateBuilder().build(scene, dets, CFG, 0)
    shuffled = dets[:]
    random.Random(3).shuffle(shuffled)
    again = GeometricCandidateBuilder().build(scene, shuffled, CFG, 0)
    assert [c.model_dump() for c in ref] == [c.model_dump() for c in again]
    assert ref[0].provenance[0].instance_id == 2 and ref[0].score == pytest.approx(0.95)


def test_bad_detections_are_skipped(tmp_path):
    mug = _box((2.0, 0.0, 0.1), (0.2, 0.2, 0.2), 1)
    scene = write_test_scene(tmp_path, [mug], EYES, blank_depth=(2,))
    good = detections_from_instances(scene)
    empty = good[0].model_copy(update={"mask": MaskRLE.encode(np.zeros((240, 320), bool))})
    tiny = np.zeros((240, 320), bool)
    tiny[10:12, 10:12] = True
    small = good[0].model_copy(update={"mask": MaskRLE.encode(tiny)})
    broken = good[0].model_copy(update={"mask": MaskRLE(size=(240, 320), counts=[5, 5])})
    b = GeometricCandidateBuilder()
    elsewhere = good[0].model_copy(update={"frame_index": 99})  # not a frame of this scene
    cands = b.build(scene, [empty, small, broken, elsewhere, *good], CFG, 0)
    assert len(cands) == 1 and cands[0].n_views == 2  # frame 2 has no depth at all
    reasons = " ".join(r for _, _, r in b.skipped)
    assert "min_mask_pixels" in reasons and "does not decode" in reasons
    assert "no depth" in reasons  # the unknown frame
    blank = good[0].model_copy(update={"frame_index": 2})  # frame 2 fails the deep check when read
    b.build(scene, [blank], CFG, 0)
    assert "frame 2 skipped: empty depth" in b.skipped[0][2]
    b.build(scene, [good[0]], CFG.model_copy(update={"depth_max": 0.01}), 0)
    assert "no valid depth" in b.skipped[0][2]
    assert b.build(scene, [], CFG, 0) == []


def test_mask_at_depth_resolution_and_box_only(tmp_path):
    mug = _box((2.0, 0.0, 0.1), (0.3, 0.3, 0.3), 1)
    scene = write_test_scene(tmp_path, [mug], EYES[:1])
    det = detections_from_instances(scene)[0]
    ids = scene.instance(0)
    half = ids[::2, ::2] == 1  # a detector that ran on a half-size image
    d_half = det.model_copy(update={"mask": MaskRLE.encode(half)})
    d_box = det.model_copy(update={"mask": None})
    for d in (d_half, d_box):
        cands = GeometricCandidateBuilder().build(scene, [d], CFG, 0)
        assert len(cands) == 1
        assert np.linalg.norm(np.subtract(cands[0].centroid, (2.0, 0.0, 0.15))) < 0.12


def test_registry_and_rekey(tmp_path):
    b = create("candidates", "geometric", max_views=2)
    assert isinstance(b, GeometricCandidateBuilder) and b.max_views == 2
    with pytest.raises(TypeError):
        create("candidates", "geometric", no_such_option=1)
    mug = _box((2.0, 0.0, 0.1), (0.2, 0.2, 0.2), 1)
    scene = write_test_scene(tmp_path, [mug], EYES)
    cands = b.build(scene, detections_from_instances(scene, target="coffee mug"), CFG, 2)
    assert cands[0].key == "L2-coffee_mug-0" and len(cands[0].representative_views) == 2
    b.rekey("L2-coffee_mug-0", "L0-coffee_mug-3")
    assert "L0-coffee_mug-3" in b.points and "L2-coffee_mug-0" not in b.points


def _reference_lift(scene, det, cfg):
    """The plain full-resolution recipe: decode, resample the whole mask, backproject, denoise."""
    mask = det.mask.decode()
    depth = scene.depth(det.frame_index)
    dmask = mask if mask.shape == depth.shape else g.resample_mask(mask, scene.color_intrinsics, DEPTH_K)
    pts = g.backproject(depth, DEPTH_K, scene.frame(det.frame_index).pose, mask=dmask, depth_max=cfg.depth_max)
    return g.largest_cluster(g.voxel_downsample(pts, cfg.voxel_size), cfg.cluster_eps, cfg.cluster_min_points)


def test_lift_on_mask_windows_is_the_full_resolution_recipe(tmp_path):
    objs = [_box((2.0, -0.6, 0.2), (0.6, 0.5, 0.4), 1), _box((2.5, 0.7, 0.5), (1.2, 0.6, 1.0), 2)]
    scene = write_test_scene(tmp_path, objs, EYES)
    b = GeometricCandidateBuilder()
    dets = detections_from_instances(scene)
    assert {d.mask.size for d in dets} == {(240, 320)}  # colour masks over a 160x120 depth grid
    for det in dets:
        prop = b.lift(scene, det, CFG)
        assert prop is not None
        ref = _reference_lift(scene, det, CFG)
        assert np.array_equal(prop.points, ref)  # the same points, to the bit
        m = det.mask.decode()
        assert prop.mask_area == int(m.sum())
        assert prop.touches_border == bool(m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())


def _counting(builder):
    """``builder`` with its ``lift`` calls counted (``calls[0]``)."""
    calls = [0]
    lift = builder.lift

    def counted(*args, **kwargs):
        calls[0] += 1
        return lift(*args, **kwargs)

    builder.lift = counted
    return calls


def test_lifted_proposals_are_reused_across_episodes_on_one_scene(tmp_path):
    objs = [_box((2.0, -0.6, 0.2), (0.6, 0.5, 0.4), 1), _box((2.5, 0.7, 0.5), (1.2, 0.6, 1.0), 2)]
    scene = write_test_scene(tmp_path / "a", objs, EYES)
    dets = detections_from_instances(scene)
    tiny = np.zeros(dets[0].mask.size, bool)
    tiny[10:12, 10:12] = True
    small = dets[0].model_copy(update={"mask": MaskRLE.encode(tiny)})
    b = GeometricCandidateBuilder()
    calls = _counting(b)
    first = b.build(scene, [small, *dets], CFG, 0)
    assert calls[0] == len(dets) + 1 and [r for _, _, r in b.skipped] == ["mask of 4 px < min_mask_pixels"]
    # the same masks under another target, then a new episode: nothing lifted again but the skip
    other = [d.model_copy(update={"target": "cup"}) for d in dets]
    assert [c.n_points for c in b.build(scene, other, CFG, 0)] == [c.n_points for c in first]
    b.reset()
    again = b.build(scene, [small, *dets], CFG, 0)
    assert [c.model_dump() for c in again] == [c.model_dump() for c in first]
    assert calls[0] == len(dets) + 2 and len(b.skipped) == 1  # a skip is kept for one episode only
    b.build(scene, [small], CFG, 0)  # within the episode the skip is remembered, its reason recorded again
    assert calls[0] == len(dets) + 2 and b.skipped == [(small.frame_index, "mug", "mask of 4 px < min_mask_pixels")]
    # other lift settings, or another scene (even one loaded from the same folder), lift anew
    b.build(scene, dets, CFG.model_copy(update={"voxel_size": 0.05}), 0)
    assert calls[0] == 2 * len(dets) + 2
    b.build(load_scene(tmp_path / "a"), dets, CFG, 0)
    assert calls[0] == 3 * len(dets) + 2


def test_lift_cache_keeps_a_bounded_number_of_points():
    from finder.perceive.candidates import Proposal
    from finder.perceive.lift_cache import LiftCache

    def prop(n):
        pts = np.zeros((n, 3))
        return Proposal(None, pts, n, False, pts[0], pts[0], pts[0])  # type: ignore[arg-type]

    c = LiftCache(max_points=100)
    for k in range(5):
        c.put((k,), prop(30), "")
    c.put(("skip",), None, "no dense cluster")
    assert len(c) == 4 and c.get((0,)) is None and c.get((1,)) is None  # the least recently used went
    assert c.get((2,)) is not None and c.get(("skip",)) == (None, "no dense cluster")
    c.put((9,), prop(30), "")  # (3,) is now the least recently used
    assert c.get((3,)) is None and c.get((2,)) is not None
    c.forget_skips()
    assert c.get(("skip",)) is None and len(c) == 3


def test_build_times_lifting_and_merging(tmp_path):
    from finder.timing import collect

    scene = write_test_scene(tmp_path, [_box((2.0, 0.0, 0.1), (0.2, 0.2, 0.2), 1)], EYES)
    timings: dict[str, float] = {}
    with collect(timings):
        GeometricCandidateBuilder().build(scene, detections_from_instances(scene), CFG, 0)
    assert timings.keys() == {"candidates.lift", "candidates.merge"}
    assert all(v > 0 for v in timings.values())


def _brute_close_pairs(lo, hi, tol):
    gap = g.box_gap(lo[:, None], hi[:, None], lo[None], hi[None])
    ii, jj = np.nonzero(np.triu(np.all(gap <= tol, axis=-1), k=1))
    return set(zip(ii.tolist(), jj.tolist()))


@pytest.mark.parametrize("block", [1, 7, 500, 2_000_000])
def test_close_box_pairs_is_the_full_pairwise_test(block):
    """The sweep finds exactly the pairs of the N x N gap test, each once, whatever the block size;
    boxes on a 0.1 m grid put many exactly on the tolerance's edge."""
    rng = np.random.default_rng(block)
    for trial in range(8):
        n = int(rng.integers(2, 250))
        lo = rng.uniform(0, 5, (n, 3))
        hi = lo + rng.uniform(0, 1, (n, 3))
        if trial % 2:
            lo, hi = np.round(lo, 1), np.round(hi, 1)
        got: list[tuple[int, int]] = []
        for a, b in g.close_box_pairs(lo, hi, 0.02, block=block):
            got += [(min(x, y), max(x, y)) for x, y in zip(a.tolist(), b.tolist())]
        assert len(got) == len(set(got))
        assert set(got) == _brute_close_pairs(lo, hi, 0.02)


def test_merging_many_proposals_groups_as_the_pairwise_rule():
    """Merged sets are the connected components of near-or-overlapping close pairs: 600 proposals
    of 30 objects, in shuffled order, give the 30 objects (memory no longer N x N x 3)."""
    from finder.perceive.candidates import Proposal

    rng = np.random.default_rng(3)
    props = []
    for k in range(600):
        obj = k % 30
        centre = np.array([obj * 0.8, (obj % 5) * 0.9, 0.5]) + rng.normal(0, 0.02, 3)
        pts = centre + rng.uniform(-0.1, 0.1, (40, 3))
        det = Detection(
            frame_index=k, target="mug", role="primary", phrase="mug", label="mug", score=0.9, box=(0, 0, 10, 10)
        )
        props.append(Proposal(det, pts, 400, False, pts.min(0), pts.max(0), pts.mean(0)))
    rng.shuffle(props)
    cameras = SimpleNamespace(frame=lambda f: SimpleNamespace(position=np.array([f * 0.5, 0.0, 1.5])))
    cands = GeometricCandidateBuilder()._merge(cameras, props, FinderConfig())
    assert len(cands) == 30
    assert sorted(c.n_views for c, _ in cands) == [20] * 30
