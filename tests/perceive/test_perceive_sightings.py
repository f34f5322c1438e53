"""Sightings (issue 27, finder.perceive.sightings): the searched views that show a candidate's place
agree with where the object is really visible (the demo scene's instance masks), occlusion included."""

import numpy as np
import pytest

from finder import geometry as geo
from finder.find_cli import demo_scene_path
from finder.perceive.sightings import _sample, agreement, shows, sightings
from finder.scene import load_scene


@pytest.fixture(scope="module")
def demo():
    return load_scene(demo_scene_path())


def _points(scene, iid):
    """The instance's points, back-projected from the view where it is largest."""
    areas = {fi: int((scene.instance(fi) == iid).sum()) for fi in scene.frame_indices}
    fi = max(areas, key=areas.get)
    mask = geo.resample_mask(scene.instance(fi) == iid, scene.color_intrinsics, scene.depth_intrinsics)
    return geo.backproject(scene.depth(fi), scene.depth_intrinsics, scene.frame(fi).pose, mask=mask), areas


@pytest.mark.parametrize("label", ["sofa", "cabinet", "coffee table"])
def test_views_that_show_the_place_are_those_that_see_the_object(demo, label):
    iid = next(i for i, lab in demo.instance_labels.items() if lab == label)
    pts, areas = _points(demo, iid)
    sample = _sample(pts)
    seen = {fi for fi, a in areas.items() if a >= 25}
    shown = {fi for fi in demo.frame_indices if shows(demo, fi, sample, 8.0, 25)}
    assert len(shown & seen) >= 0.8 * len(seen)  # most views that see it show its place
    assert len(shown - seen) <= 0.1 * len(shown)  # and a view that does not see it rarely does
    # the count: views that detected it always count, the others when they show its place
    n = sightings(demo, pts, demo.frame_indices, detected=[], depth_max=8.0, min_pixels=25)
    assert n == len(shown)
    assert sightings(demo, pts, [], detected=[1, 2], depth_max=8.0, min_pixels=25) == 2


def test_a_place_behind_a_surface_is_not_shown(demo):
    iid = next(i for i, lab in demo.instance_labels.items() if lab == "sofa")
    pts, areas = _points(demo, iid)
    fi = max(areas, key=areas.get)
    cam = demo.frame(fi).pose[:3, 3]
    # the same points pushed 1.5 m further along the view rays: behind the sofa's own surface
    rays = pts - cam
    hidden = pts + 1.5 * rays / np.linalg.norm(rays, axis=1, keepdims=True)
    assert shows(demo, fi, _sample(pts), 8.0, 25) and not shows(demo, fi, _sample(hidden), 8.0, 25)


def test_agreement_is_the_share_of_showing_views_that_detected_it():
    assert agreement(3, 9) == pytest.approx(1 / 3) and agreement(2, 0) is None and agreement(5, 4) == 1.0
    assert sightings(None, None, [1], [1], 8.0, 25) == 0  # no points: not measured
