"""Mask windows read from run-length counts, and instance images split into runs, against the
full-size masks they stand for."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from finder import geometry as g
from finder.perceive.annotation import mask_box
from finder.perceive.instance_runs import InstanceRunCache, InstanceRuns
from finder.perceive.masks import MaskRuns, MaskWindow
from finder.scene.model import Intrinsics
from finder.state import MaskRLE

DEPTH_K = Intrinsics(fx=577.87, fy=577.87, cx=319.5, cy=239.5, width=640, height=480)
COLOR_K = Intrinsics(fx=1170.19, fy=1170.19, cx=647.75, cy=483.75, width=1296, height=968)


def _masks(rng, h, w):
    """Edge cases (empty, full, corners, rows that wrap into the next) and random blobs."""
    yield np.zeros((h, w), bool)
    yield np.ones((h, w), bool)
    m = np.zeros((h, w), bool)
    m[0, 0] = m[-1, -1] = True
    yield m
    m = np.zeros((h, w), bool)
    m[3:7, :] = True  # full rows: one run spanning several rows
    yield m
    m = np.zeros((h, w), bool)
    m.ravel()[w - 3 : w + 2] = True  # a run wrapping from the end of row 0 into row 1
    yield m
    for _ in range(20):
        m = np.zeros((h, w), bool)
        y0, x0 = rng.integers(0, h), rng.integers(0, w)
        m[y0 : y0 + rng.integers(1, h + 1), x0 : x0 + rng.integers(1, w + 1)] = True
        m &= rng.random((h, w)) < rng.uniform(0.3, 1.0)
        yield m


def test_window_from_rle_is_the_decoded_mask():
    rng = np.random.default_rng(0)
    for h, w in ((24, 32), (1, 7), (9, 1)):
        for m in _masks(rng, h, w):
            rle = MaskRLE.encode(m)
            win = MaskWindow.from_rle(rle.size, rle.counts)
            ref = MaskWindow.from_mask(m)
            assert np.array_equal(win.full(), m) and np.array_equal(win.crop, ref.crop)
            assert (win.top, win.left, win.area) == (ref.top, ref.left, int(m.sum()))
            border = bool(m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())
            assert win.touches_border == ref.touches_border == border
            if m.any():
                y0, x0 = win.top, win.left
                assert mask_box(m) == (x0, y0, x0 + win.crop.shape[1], y0 + win.crop.shape[0])


def test_window_from_bad_rle_raises():
    with pytest.raises(ValueError, match="sum"):
        MaskWindow.from_rle((4, 4), [3, 2])
    with pytest.raises(ValueError, match="negative"):
        MaskWindow.from_rle((4, 4), [20, -4])


def test_window_on_grid_is_resample_mask():
    rng = np.random.default_rng(1)
    for m in list(_masks(rng, COLOR_K.height, COLOR_K.width))[::3]:
        rle = MaskRLE.encode(m)
        on = MaskWindow.from_rle(rle.size, rle.counts).on_grid(COLOR_K, DEPTH_K)
        assert on.shape == (DEPTH_K.height, DEPTH_K.width)
        assert np.array_equal(on.full(), g.resample_mask(m, COLOR_K, DEPTH_K))


def test_runs_read_area_border_and_pixels_without_decoding():
    rng = np.random.default_rng(2)
    for h, w in ((24, 32), (1, 7), (9, 1)):
        for m in _masks(rng, h, w):
            rle = MaskRLE.encode(m)
            runs, win = MaskRuns.from_rle(rle.size, rle.counts), MaskWindow.from_mask(m)
            assert (runs.area, runs.touches_border) == (win.area, win.touches_border)
            for got in (runs.pixels(), win.pixels()):
                assert all(np.array_equal(a, b) for a, b in zip(got, np.nonzero(m), strict=True))


@pytest.mark.parametrize("grids", ["down", "up", "shifted"])
def test_runs_pixels_on_another_grid_are_the_resampled_mask_pixels(grids):
    """Down- and upsampling (destination rows that sample one source row twice) and a grid whose
    rays leave the source image; the pixels are row-major, as ``np.nonzero`` gives them."""
    small = Intrinsics(fx=40.0, fy=36.0, cx=15.5, cy=11.5, width=32, height=24)
    src, dst = {
        "down": (small, small.scaled(20, 15)),
        "up": (small, small.scaled(71, 53)),
        "shifted": (small, Intrinsics(fx=30.0, fy=50.0, cx=4.0, cy=20.0, width=40, height=30)),
    }[grids]
    rng = np.random.default_rng(3)
    for m in _masks(rng, src.height, src.width):
        rle = MaskRLE.encode(m)
        want = np.nonzero(g.resample_mask(m, src, dst))
        for got in (
            MaskRuns.from_rle(rle.size, rle.counts).pixels_on(src, dst),
            MaskWindow.from_mask(m).pixels_on(src, dst),
        ):
            assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))


def _instance_image(rng, h=48, w=64):
    ids = np.zeros((h, w), np.int32)
    for iid in rng.permutation(np.arange(1, 9)):
        y0, x0 = rng.integers(0, h), rng.integers(0, w)
        ids[y0 : y0 + rng.integers(1, h), x0 : x0 + rng.integers(1, w)] = iid
    ids[rng.random((h, w)) < 0.05] = 7  # scattered pixels: many runs of one id
    ids[:, -1] = 3  # an id touching the last column in every row
    return ids


@pytest.mark.parametrize("seed", range(5))
def test_instance_runs_give_each_instance_mask_exactly(seed):
    ids = _instance_image(np.random.default_rng(seed))
    runs = InstanceRuns.of(ids)
    present, counts = np.unique(ids[ids > 0], return_counts=True)
    assert runs.visible() == dict(zip(present.tolist(), counts.tolist()))
    for iid in present.tolist():
        m = ids == iid
        got = runs.mask(iid)
        assert got.counts == MaskRLE.encode(m).counts
        assert got.pixels == int(m.sum()) and got.box == mask_box(m)
        assert got.touches_border == bool(m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())
    with pytest.raises(KeyError):
        runs.mask(99)


class _SceneStandIn:  # any weak-referenceable object: the cache only needs identity
    pass


def test_instance_run_cache_bounds_bytes_and_forgets_dead_scenes():
    rng = np.random.default_rng(0)
    runs = [InstanceRuns.of(_instance_image(rng)) for _ in range(4)]
    cache = InstanceRunCache(max_bytes=runs[0].nbytes + runs[1].nbytes + 1)
    scene = _SceneStandIn()
    for i, r in enumerate(runs):
        cache.put(scene, i, r)  # type: ignore[arg-type]
    assert len(cache) <= 2 and cache.get(scene, 3) is runs[3] and cache.get(scene, 0) is None  # type: ignore[arg-type]
    other = _SceneStandIn()
    assert cache.get(other, 3) is None  # type: ignore[arg-type]  # entries belong to one scene object
    del scene
    gc.collect()
    assert len(cache) == 0


@pytest.mark.parametrize("seed", range(5))
def test_instance_runs_rebuild_the_image_and_boxes(seed):
    """The faults that reshape masks read the instance image rebuilt from the runs, not the
    scene's image cache: it must be the image (ids <= 0 as none), in a small dtype."""
    ids = _instance_image(np.random.default_rng(seed))
    ids[0, :5] = -4  # a negative id reads as none, as the runs keep ids > 0 only
    runs = InstanceRuns.of(ids)
    img = runs.image()
    assert img.dtype == np.uint8 and img.shape == ids.shape
    assert np.array_equal(img, np.where(ids > 0, ids, 0))
    for iid in runs.ids.tolist():
        assert runs.box(iid) == mask_box(ids == iid) and runs.mask_pixels(iid) == int((ids == iid).sum())
    assert runs.mask_pixels(99) == 0
    big = ids.astype(np.int32)
    big[big == 7] = 70000
    assert InstanceRuns.of(big).image().dtype == np.uint32
    assert np.array_equal(InstanceRuns.of(np.zeros((4, 5), np.int32)).image(), np.zeros((4, 5)))


@pytest.mark.parametrize("grow", [-3, -1, 1, 2, 6])
def test_grow_mask_in_a_window_is_the_full_size_morphology(grow):
    from scipy import ndimage

    from finder.perceive.annotation import grow_mask

    rng = np.random.default_rng(abs(grow))
    for m in _masks(rng, 40, 56):
        full = ndimage.binary_dilation(m, iterations=grow) if grow > 0 else ndimage.binary_erosion(m, iterations=-grow)
        assert np.array_equal(grow_mask(m, grow), full)
        if m.any():
            assert np.array_equal(grow_mask(m, grow, mask_box(m)), full)
