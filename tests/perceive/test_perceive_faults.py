"""A real detector's faults in the annotation detector and the lifting (issue 27): each fault on a
small native scene, determinism per seed, everything off by default."""

import numpy as np
import pytest

from finder.bench.methods import parse_method
from finder.config import FinderConfig
from finder.errors import ConfigError
from finder.geometry import camera_pose_look_at
from finder.perceive.annotation import AnnotationDetector
from finder.perceive.candidates import GeometricCandidateBuilder
from finder.perceive.faults import REALISTIC, LiftFaults, confusion_table, nearest_first, phrase_miss, split_mask
from finder.scene import load_scene
from finder.scene.model import Intrinsics
from finder.stages import PhraseQuery
from support.scenes import View, write_native_scene

W, H = 64, 48
LABELS = {1: "desk", 2: "chair", 3: "chair", 4: "sofa", 5: "mug"}
# instance id -> (x0, y0, x1, y1); chairs 2 and 3 one pixel apart, chair 3 the larger
LAYOUT = {4: (0, 0, 30, 20), 5: (32, 2, 38, 8), 1: (0, 24, 40, 48), 2: (42, 12, 50, 30), 3: (51, 10, 62, 32)}
N_FRAMES = 12
FRAMES = list(range(N_FRAMES))


def _ids() -> np.ndarray:
    ids = np.zeros((H, W), np.int32)
    for iid, (x0, y0, x1, y1) in LAYOUT.items():
        ids[y0:y1, x0:x1] = iid
    return ids


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    root = tmp_path_factory.mktemp("faults")
    views = []
    for i in range(N_FRAMES):
        pose = camera_pose_look_at((0.1 * i, 0.0, 1.5), (0.1 * i, 1.0, 1.5))
        rgb = np.zeros((H, W, 3), np.uint8)
        views.append(View(pose, color=rgb, depth=np.full((H, W), 2.0), instance=_ids()))
    write_native_scene(
        root, views, color_intrinsics=Intrinsics.from_fov(W, H, 90), name="faults", instance_labels=LABELS
    )
    return load_scene(root)


def _q(phrase: str, target: str | None = None) -> PhraseQuery:
    return PhraseQuery(target=target or phrase, role="primary", phrase=phrase)


def _det(**kw) -> AnnotationDetector:
    return AnnotationDetector(similarity="lexical", **kw)


def _sig(dets):
    return [(d.frame_index, d.phrase, d.instance_id, d.label, round(d.score, 9), d.box, d.mask) for d in dets]


QUERIES = [_q("desk"), _q("table"), _q("chair"), _q("sofa"), _q("couch", "sofa"), _q("mug")]


def test_faults_off_by_default_and_key_unchanged(scene):
    plain = _det()
    zeros = _det(confusion_rate=0, phrase_recall_spread=0, split_rate=0, merge_rate=0, depth_hole_rate=0)
    assert _sig(plain.detect(scene, FRAMES, QUERIES)) == _sig(zeros.detect(scene, FRAMES, QUERIES))
    assert plain.cache_key() == zeros.cache_key() and "conf=" not in plain.cache_key()
    keys = {_det(**{k: 0.1}).cache_key() for k in ("confusion_rate", "split_rate", "merge_rate", "depth_hole_rate")}
    assert len(keys) == 4 and plain.cache_key() not in keys  # a cache never mixes fault settings
    assert not LiftFaults.of(FinderConfig()).active


def test_confusion_table_comes_from_the_vocabulary():
    assert "table" in confusion_table("desk") and "desk" in confusion_table("table")
    assert "bookshelf" in confusion_table("cabinet") and "armchair" in confusion_table("sofa")
    assert "desk" not in confusion_table("desk") and confusion_table("no such thing") == ()


def test_label_confusion_reports_a_confusable_label_on_part_of_the_views(scene):
    always = _det(confusion_rate=1.0).detect(scene, FRAMES, [_q("desk"), _q("table")])
    assert always and all(d.label in confusion_table("desk") for d in always if d.instance_id == 1)
    half = _det(confusion_rate=0.5).detect(scene, FRAMES, [_q("desk"), _q("table")])
    desk = [d for d in half if d.instance_id == 1]
    labels = {d.label for d in desk}
    assert "desk" in labels and labels - {"desk"} <= set(confusion_table("desk"))
    seen = {d.frame_index for d in desk if d.label == "desk"}
    assert 0 < len(seen) < N_FRAMES  # part of the views
    # one reading per view, whatever the phrase: the view's label is the same for both phrases
    per_view = {}
    for d in desk:
        per_view.setdefault(d.frame_index, set()).add(d.label)
    assert all(len(v) == 1 for v in per_view.values())


def test_phrase_dependent_recall_differs_between_synonyms(scene):
    a, b = phrase_miss(0, "sofa", "sofa", 1.0), phrase_miss(0, "sofa", "couch", 1.0)
    assert a != b and a == phrase_miss(0, "sofa", "sofa", 1.0) and phrase_miss(0, "sofa", "sofa", 0) == 0
    dets = _det(phrase_recall_spread=1.0).detect(scene, FRAMES * 1, [_q("sofa"), _q("couch", "sofa")])
    n = {p: sum(d.phrase == p for d in dets) for p in ("sofa", "couch")}
    worse, better = ("sofa", "couch") if a > b else ("couch", "sofa")
    assert n[worse] <= n[better]


def test_split_masks_are_fragments_of_the_instance(scene):
    dets = _det(split_rate=1.0).detect(scene, [0, 1], [_q("desk")])
    full = _ids() == 1
    for fi in (0, 1):
        parts = [d.mask.decode() for d in dets if d.frame_index == fi]
        assert 2 <= len(parts) <= 3
        assert all(not (p & ~full).any() for p in parts)  # inside the instance
        assert sum(int(p.sum()) for p in parts) == int(full.sum())  # a partition of it
        assert all(d.instance_id == 1 and d.label == "desk" for d in dets)
    frags = split_mask(full, np.random.default_rng(0))
    assert 2 <= len(frags) <= 3 and not (frags[0] & frags[1]).any()


def test_merged_masks_of_neighbours(scene):
    dets = _det(merge_rate=1.0).detect(scene, [0, 1], [_q("chair")])
    assert len(dets) == 2  # one per frame: the two chairs as one
    for d in dets:
        m = d.mask.decode()
        assert m[_ids() == 2].all() and m[_ids() == 3].all()
        assert d.instance_id == 3 and d.label == "chair"  # the larger's
    far = _det(merge_rate=1.0, merge_distance_px=0).detect(scene, [0], [_q("sofa")])
    assert [d.instance_id for d in far] == [4]  # nothing of its category near the sofa


def test_faults_are_deterministic_per_seed_and_order_free(scene):
    opts = {**REALISTIC, "miss_rate": 0.3}
    a = _det(**opts).detect(scene, FRAMES, QUERIES)
    b = _det(**opts).detect(scene, FRAMES[::-1], QUERIES[::-1])
    assert sorted(_sig(a), key=str) == sorted(_sig(b), key=str)
    c = _det(**opts, seed=7).detect(scene, FRAMES, QUERIES)
    assert _sig(a) != _sig(c)


def test_depth_holes_and_pose_jitter_in_the_lifting(scene):
    det = _det().detect(scene, [0], [_q("desk")])[0]
    base = FinderConfig(cluster_eps=0.3)  # pixels 6 cm apart at 2 m in this tiny image
    plain = GeometricCandidateBuilder().lift(scene, det, base)
    cfg = base.with_(detector=base.detector.with_(depth_hole_rate=0.5))
    holed = GeometricCandidateBuilder().lift(scene, det, cfg)
    assert plain is not None and holed is not None and len(holed.points) < len(plain.points)
    assert (scene.depth(0) > 0).all()  # the scene keeps its depth
    lf = LiftFaults(pose_jitter_deg=1.0, pose_jitter_m=0.02)
    pose = scene.frame(0).pose
    j = lf.pose(scene, 0, pose)
    assert np.allclose(j, lf.pose(scene, 0, pose)) and not np.allclose(j, pose)
    assert np.allclose(j[:3, :3] @ j[:3, :3].T, np.eye(3), atol=1e-9)
    crop = np.ones((10, 10), bool)
    assert int(LiftFaults(depth_hole_rate=0.3).holes(scene, det, crop).sum()) == 70


def test_lifting_with_faults_is_the_holed_window_recipe(scene):
    """The builder's lift (mask pixels less the hole, backprojected column by column) gives the
    points of the plain recipe on the holed mask window: backproject_window, voxel_downsample."""
    from finder import geometry as g

    base = FinderConfig(cluster_eps=0.3)
    cfg = base.with_(detector=base.detector.with_(depth_hole_rate=0.3, pose_jitter_deg=1.0, pose_jitter_m=0.02))
    lf = LiftFaults.of(cfg)
    assert lf.active and lf.depth_hole_rate == 0.3
    for det in _det().detect(scene, [0], [_q("desk")]):
        crop = det.mask.decode()
        ys, xs = np.nonzero(crop)
        drop = lf.hole(scene, det, ys, xs)
        assert drop is not None and len(drop) == round(0.3 * len(ys))
        holed = lf.holes(scene, det, crop)
        assert int(holed.sum()) == len(ys) - len(drop) and not holed[ys[drop], xs[drop]].any()
        pose = lf.pose(scene, 0, scene.frame(0).pose)
        pts = g.backproject_window(scene.depth(0), scene.depth_intrinsics, pose, holed, 0, 0, cfg.depth_max)
        ref = g.largest_cluster(g.voxel_downsample(pts, cfg.voxel_size), cfg.cluster_eps, cfg.cluster_min_points)
        prop = GeometricCandidateBuilder().lift(scene, det, cfg)
        assert prop is not None and np.array_equal(prop.points, ref)
    assert LiftFaults(depth_hole_rate=0.0).hole(scene, det, ys, xs) is None


def test_realistic_preset_as_a_detector_option():
    cfg = parse_method("adaptive+noise=realistic,merge_rate=0").check()
    lf = LiftFaults.of(cfg)
    assert lf.depth_hole_rate == REALISTIC["depth_hole_rate"] and lf.pose_jitter_m == REALISTIC["pose_jitter_m"]
    d = AnnotationDetector(similarity="lexical", noise="realistic", merge_rate=0)
    assert d.miss_rate == REALISTIC["miss_rate"] and d.faults.merge_rate == 0 and d.faults.split_rate > 0
    with pytest.raises(ConfigError):
        parse_method("adaptive+noise=bogus").check()


def test_the_per_fault_sweep_turns_on_one_kind_of_the_preset_at_a_time():
    from finder.bench.cli import _per_fault
    from finder.bench.methods import parse_method
    from finder.perceive.faults import FAULT_KINDS, REALISTIC, fault_options

    # every option of the preset belongs to exactly one kind
    owned = [k for opts in FAULT_KINDS.values() for k in opts]
    assert sorted(owned) == sorted(REALISTIC) and len(owned) == len(set(owned))
    methods = _per_fault(["single-shot", "adaptive"], "realistic")
    assert len(methods) == 2 * len(FAULT_KINDS)
    for m, kind in zip(methods[::2], FAULT_KINDS):
        opts = parse_method(m).config().detector.options()
        on = {k for k in REALISTIC if opts.get(k)}
        assert on == {k for k, v in fault_options("realistic", kind).items() if v}, m
        assert all(opts[k] == REALISTIC[k] for k in on)


@pytest.mark.parametrize("seed", range(4))
def test_depth_holes_drop_the_pixels_a_stable_sort_would(seed):
    """The hole is the ``n`` pixels nearest its centre, ties to the lower index, as a stable sort
    of the distances picks them (found by a partition: the same pixels, in linear time)."""
    rng = np.random.default_rng(seed)
    for _ in range(30):
        d2 = rng.integers(0, rng.integers(1, 50), size=int(rng.integers(1, 400)))  # many ties
        for n in (1, len(d2) // 3, len(d2) - 1, len(d2), len(d2) + 2):
            if n > 0:
                got = nearest_first(d2, n)
                assert sorted(got.tolist()) == sorted(np.argsort(d2, kind="stable")[:n].tolist())


def test_pose_jitter_is_drawn_once_per_frame_and_as_before(scene):
    """A frame's pose error is the draw of (seed, scene, frame): the same for every mask of the
    frame, whatever the pose given, and the draw written out (axis, angle, shift, in that order)."""
    from finder.perceive.faults import _rotation, stable_rng

    lf = LiftFaults(pose_jitter_deg=0.5, pose_jitter_m=0.01, seed=3)
    pose = camera_pose_look_at((1.0, -2.0, 1.4), (0.0, 0.0, 0.8))
    rng = stable_rng(3, scene.name, 7, "pose-jitter")
    axis = rng.normal(size=3)
    angle = np.deg2rad(float(rng.normal(0.0, 0.5)))
    shift = rng.normal(0.0, 0.01, size=3)
    want = np.array(pose, dtype=float)
    want[:3, :3] = _rotation(axis, angle) @ want[:3, :3]
    want[:3, 3] += shift
    assert np.array_equal(lf.pose(scene, 7, pose), want)
    assert np.array_equal(lf.pose(scene, 7, pose), want)  # the second mask of the frame: the same error
    assert not np.array_equal(lf.pose(scene, 8, pose), want)
