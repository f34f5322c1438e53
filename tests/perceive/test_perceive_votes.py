"""Candidates that vote across views; fragments merged by surface continuity; merged neighbours split
by a 2-cluster test confirmed by views (issue 27, finder.perceive.votes) - on hand-built proposals."""

from dataclasses import replace

import numpy as np

from finder import geometry as geo
from finder.config import FinderConfig
from finder.perceive.candidates import GeometricCandidateBuilder, Proposal
from finder.perceive.votes import continuous, label_votes, split_group
from finder.scene.model import Intrinsics
from finder.state import Detection
from support.scenes import fake_scene, upright_pose

CFG = FinderConfig()
VOXEL = CFG.voxel_size
SCENE = fake_scene([upright_pose(0.3 * i, (0.5 * i, 0.0, 1.5)) for i in range(12)], Intrinsics.from_fov(64, 48, 90))


def _slab(x0: float, x1: float, y=(0.0, 0.3), z=(0.0, 0.3)) -> np.ndarray:
    g = np.mgrid[x0:x1:VOXEL, y[0] : y[1] : VOXEL, z[0] : z[1] : VOXEL].reshape(3, -1).T
    return geo.voxel_downsample(g, VOXEL)


def _prop(frame: int, pts: np.ndarray, label="chair", score=0.8, box=(0, 0, 10, 10)) -> Proposal:
    det = Detection(
        frame_index=frame, target="chair", role="primary", phrase="chair", label=label, score=score, box=box
    )
    lo, hi = geo.aabb(pts)
    return Proposal(det, pts, 100, False, lo, hi, pts.mean(axis=0))


def _dets(pairs):
    return [_prop(f, _slab(0, 0.3), label=lab, score=s).detection for f, lab, s in pairs]


def test_label_is_the_score_weighted_vote_of_views():
    # desk in three views, table in two more confident ones: the vote is desk (2.1 vs 1.9)
    dets = _dets([(0, "desk", 0.7), (1, "desk", 0.7), (2, "desk", 0.7), (3, "table", 0.95), (4, "table", 0.95)])
    label, votes = label_votes(dets)
    assert label == "desk" and votes == {"desk": 2.1, "table": 1.9}
    # one view votes once per label: two phrases in frame 0 count as its best score
    label, votes = label_votes(_dets([(0, "table", 0.9), (0, "table", 0.5), (1, "desk", 0.6)]))
    assert label == "table" and votes == {"table": 0.9, "desk": 0.6}
    # the first view does not decide
    label, _ = label_votes(_dets([(0, "table", 0.9), (1, "desk", 0.8), (2, "desk", 0.8)]))
    assert label == "desk"


def test_candidate_seen_with_two_labels_carries_its_votes():
    pts = _slab(0, 0.3)
    props = [_prop(f, pts, label="desk", score=0.8) for f in range(3)] + [_prop(3, pts, label="table", score=0.9)]
    cands = GeometricCandidateBuilder()._merge(SCENE, props, CFG)
    assert len(cands) == 1
    c = cands[0][0]
    assert c.label == "desk" and c.label_votes == {"desk": 2.4, "table": 0.9} and c.n_views == 4


def test_fragments_of_one_surface_merge_by_continuity():
    # a 1.2 m sofa cut in two in one view: the halves touch along the cut, their centroids 0.6 m apart
    a = _prop(0, _slab(0.0, 0.6), label="sofa", box=(0, 0, 20, 10))
    b = _prop(0, _slab(0.6, 1.2), label="sofa", box=(20, 0, 40, 10))
    assert continuous(a, b, VOXEL)
    gap = _prop(0, _slab(0.8, 1.4), label="sofa", box=(20, 0, 40, 10))  # boxes touch, surfaces 20 cm apart
    assert not continuous(a, gap, VOXEL)
    assert not continuous(a, _prop(1, b.points, label="sofa", box=b.detection.box), VOXEL)  # another view
    assert not continuous(a, _prop(0, b.points, label="chair", box=b.detection.box), VOXEL)  # another label
    on = GeometricCandidateBuilder(fragment_merge="on")._merge(SCENE, [a, b], CFG)
    off = GeometricCandidateBuilder(fragment_merge="off")._merge(SCENE, [a, b], CFG)
    auto = GeometricCandidateBuilder()._merge(SCENE, [a, b], CFG)  # exact masks never split: off
    assert len(on) == 1 and len(off) == 2 and len(auto) == 2
    split_cfg = CFG.with_(detector=CFG.detector.with_(split_rate=0.1))
    assert len(GeometricCandidateBuilder()._merge(SCENE, [a, b], split_cfg)) == 1


def _two_chairs():
    left, right = _slab(0.0, 0.4), _slab(0.45, 0.85)  # 5 cm apart: one dense cluster to the lifting
    both = np.concatenate([left, right])
    return left, right, both


def test_merged_neighbours_split_when_points_form_two_clusters_views_confirm():
    left, right, both = _two_chairs()
    props = [_prop(f, left) for f in (0, 1, 2)] + [_prop(f, right) for f in (3, 4, 5)] + [_prop(6, both)]
    parts = split_group(props, VOXEL)
    assert len(parts) == 2
    xs = sorted(float(np.concatenate([p.points for p in part])[:, 0].max()) for part in parts)
    assert xs[0] < 0.42 and xs[1] > 0.8  # each side keeps its own points, the merged view cut in two
    cands = GeometricCandidateBuilder()._merge(SCENE, props, CFG)  # the overlap rule joins all seven first
    assert len(cands) == 2 and sorted(c.n_views for c, _ in cands) == [3, 4]  # the merged view: one side


def test_no_split_without_confirmation():
    left, right, both = _two_chairs()
    # seen whole in most views (a lamp: shade and base): one object
    whole = [_prop(f, both) for f in range(5)] + [_prop(5, left), _prop(6, left), _prop(7, right), _prop(8, right)]
    assert len(split_group(whole, VOXEL)) == 1
    # never seen as one mask: two objects the overlap rule kept apart or joined, left as they are
    apart = [_prop(f, left) for f in (0, 1, 2)] + [_prop(f, right) for f in (3, 4, 5)]
    assert len(split_group(apart, VOXEL)) == 1
    # one continuous surface: no valley
    solid = _slab(0.0, 0.85)
    assert len(split_group([_prop(f, solid) for f in range(4)], VOXEL)) == 1


def _masked(frame: int, pts: np.ndarray, box: tuple[int, int, int, int]) -> Proposal:
    from finder.state import MaskRLE

    m = np.zeros((48, 64), dtype=bool)
    m[box[1] : box[3], box[0] : box[2]] = True
    p = _prop(frame, pts, label="kitchen counter", box=box)
    return replace(p, detection=p.detection.model_copy(update={"mask": MaskRLE.encode(m)}))


def test_two_masks_of_one_view_stay_two_objects():
    # two 1 m counters side by side; views that cut each off at the image edge lift to their
    # inner ends, 0.2 m apart (within the merge distance); frame 2 shows both, as two masks
    left_end, right_end = _slab(0.8, 1.05), _slab(0.98, 1.25)
    left, right = _slab(0.0, 1.05), _slab(0.98, 2.0)
    props = [
        _prop(0, left_end, label="kitchen counter", box=(40, 0, 64, 20)),
        _prop(1, right_end, label="kitchen counter", box=(0, 0, 24, 20)),
        _masked(2, left, (0, 0, 30, 20)),
        _masked(2, right, (26, 0, 64, 20)),  # boxes overlap in the image, masks hardly
        _masked(2, right, (27, 0, 64, 20)),  # the same mask under a second phrase
        _masked(2, _slab(0.3, 0.6), (10, 5, 20, 15)),  # a part, inside the left's mask
    ]
    cands = GeometricCandidateBuilder()._merge(SCENE, props, CFG)
    assert len(cands) == 2
    xs = sorted(round(float(c.centroid[0]), 1) for c, _ in cands)
    assert xs[0] < 1.0 < xs[1]
    # a detector that splits masks: same-view masks may be fragments of one object, so no exclusion
    split_cfg = CFG.with_(detector=CFG.detector.with_(split_rate=0.1))
    assert len(GeometricCandidateBuilder()._merge(SCENE, props[:2], split_cfg)) == 1
