"""Colour naming under a dim exposure and for objects with a shared part (finder.evidence.exposure, .color)."""

from __future__ import annotations

import numpy as np

from finder import geometry as g
from finder.evidence import exposure
from finder.evidence.color import candidate_color, color_name, describe
from finder.scene import load_scene
from finder.scene.model import Intrinsics, Room
from finder.state import Candidate
from support.scenes import View, write_native_scene

K = Intrinsics(fx=300.0, fy=300.0, cx=159.5, cy=119.5, width=320, height=240)
ROOMS = [Room(name="kitchen_1", category="kitchen", polygon=[(-1, -1), (5, -1), (5, 5), (-1, 5)], z_range=(0, 3))]
POSE = g.camera_pose_look_at([0.0, 2.0, 1.0], [3.0, 2.0, 1.0])


def _scene(root, frames: list[tuple[float, float]], patch=(236, 236, 232)):
    """Frames (timestamp, light): a light wall with a patch of colour ``patch`` in the middle, both
    times the frame's light, 0.5 m in front of the wall."""
    views = []
    for t, light in frames:
        rgb = np.full((240, 320, 3), 220.0)
        mask = np.zeros((240, 320), bool)
        mask[90:150, 130:190] = True
        rgb[mask] = patch
        depth = np.where(mask, 1.5, 2.0)
        views.append(View(POSE, color=np.clip(rgb * light, 0, 255).astype(np.uint8), depth=depth, timestamp=t))
    write_native_scene(root, views, color_intrinsics=K, name="dim", rooms=ROOMS)
    return load_scene(root)


def _patch(label: str = "mug") -> Candidate:
    return Candidate(
        key="L0-x-0",
        target=label,
        role="primary",
        label=label,
        centroid=(1.5, 2.0, 1.0),
        bbox_min=(1.45, 1.8, 0.8),
        bbox_max=(1.55, 2.2, 1.2),
        n_points=100,
        n_views=1,
        score=0.9,
    )


def test_dim_recording_names_a_white_patch_white(tmp_path):
    # the whole recording at 0.6 of a normal light: a white patch reads (142, 142, 139), "gray" as is
    scene = _scene(tmp_path, [(float(t), 0.6) for t in range(4)])
    assert color_name((142, 142, 139)) == "gray"
    assert exposure.view_gain(scene, 0) > 1.4
    name, rgb = candidate_color(scene, _patch(), [0])
    assert name == "white" and rgb is not None and rgb[0] > 190


def test_normal_or_bright_recording_is_left_as_it_is(tmp_path):
    scene = _scene(tmp_path, [(float(t), 1.0) for t in range(3)], patch=(0, 0, 250))
    assert exposure.view_gain(scene, 0) == 1.0  # the wall's 220 is above the target: never darkened
    assert candidate_color(scene, _patch(), [0]) == ("blue", (0, 0, 250))


def test_a_dark_room_in_a_lit_recording_is_brightened_by_its_neighbourhood(tmp_path):
    # visits at t 0-3 s and 100-103 s lit, 200-203 s dark (its light off): the recording's median is lit
    frames = [(float(t), 1.0) for t in (0, 1, 2, 3, 100, 101, 102, 103)] + [(float(t), 0.45) for t in (200, 201, 202)]
    scene = _scene(tmp_path, frames)
    lit, dark = exposure.view_gain(scene, 0), exposure.view_gain(scene, 9)
    assert lit == 1.0 and dark > 1.9
    assert candidate_color(scene, _patch(), [9])[0] == "white"


def test_part_colours_are_set_aside_when_enough_remains():
    leaves, pot = [[52, 132, 58]] * 60, [[36, 82, 200]] * 25
    assert describe(np.array(leaves + pot))[0] == "green"  # the leaves outnumber the pot
    assert describe(np.array(leaves + pot), label="plant")[0] == "blue"  # a plant in a blue pot
    # a green pot: what remains beside the leaves is too little, the plant stays green
    assert describe(np.array(leaves + [[96, 70, 40]] * 5), label="plant")[0] == "green"
    # a category without a shared part keeps all its pixels
    assert describe(np.array(leaves + pot), label="mug")[0] == "green"


def test_a_clock_mostly_face_white_is_a_white_clock():
    face, shaded = [[244, 244, 238]] * 80, [[118, 118, 112]] * 20  # a white body in shade reads gray
    assert describe(np.array(face + shaded), label="clock")[0] == "white"  # more white than a face covers
    rim = [[36, 82, 200]] * 32  # a blue clock: its face covers about 3/4 of what it shows
    assert describe(np.array(face + rim), label="clock")[0] == "blue"
