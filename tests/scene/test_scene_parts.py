"""The SceneFormat interface and the typed metadata parts of a scene (finder.scene.scene_format, .parts)."""

from __future__ import annotations

import pytest

from finder.errors import SceneError
from finder.registry import _REGISTRY, available
from finder.scene import SceneFormat, detect_format, load_scene
from finder.scene.parts import DayInfo, Wall, join_metadata, split_metadata
from finder.scene.scene_format import format_named

DAY_META = {
    "generator": {"seed": 3, "version": 1},
    "walls": [{"a": [0.0, 0.0], "b": [4.0, 0.0], "floor": 0, "z0": 0.0, "z1": 2.6}],
    "floors": {"0": 0.0},
    "day": {
        "start_clock": "07:00",
        "visits": [{"visit": 0, "clock": "07:00", "start": 0.0, "end": 9.5, "frames": [0, 9]}],
        "changes": [{"visit": 0, "moved": [], "removed": [], "added": []}],
        "end": 9.5,
    },
    "object_timeline": {
        "7": [
            {
                "start": 0.0,
                "end": 9.5,
                "visit": 0,
                "room": "kitchen",
                "support": 2,
                "centroid": [1.0, 2.0, 0.8],
                "bbox_min": [0.9, 1.9, 0.7],
                "bbox_max": [1.1, 2.1, 0.9],
            }
        ]
    },
    "up_axis": "+z",
    "custom": {"kept": True},
}


def test_every_built_in_format_is_a_scene_format():
    for name in available("scene_format"):
        fmt = format_named(name)
        assert issubclass(fmt, SceneFormat) and fmt.name == name


def test_a_duck_typed_plugin_format_still_detects_and_loads(tmp_path):
    from support.scenes import tiny_native_scene

    root = tiny_native_scene(tmp_path / "s")
    native = format_named("native")

    class Old:  # a plugin from before SceneFormat: static detect and load_raw
        @staticmethod
        def detect(path):
            return (path / "OLD").is_file()

        @staticmethod
        def load_raw(path):
            return native.load(path)

    _REGISTRY["scene_format"]["aaa_old"] = Old  # tried first (formats are tried by name)
    try:
        (root / "OLD").write_text("")
        assert detect_format(root) == "aaa_old"
        assert len(load_scene(root).frames) == len(load_scene(root, "native").frames)
    finally:
        del _REGISTRY["scene_format"]["aaa_old"]


def test_metadata_parts_round_trip():
    parts = split_metadata(DAY_META)
    assert parts["walls"] == [Wall(a=[0.0, 0.0], b=[4.0, 0.0], floor=0, z0=0.0, z1=2.6)]
    assert isinstance(parts["day"], DayInfo) and parts["day"].visits[0].frames == [0, 9]
    assert parts["timeline"][7][0].room == "kitchen"
    assert parts["extra"] == {"generator": {"seed": 3, "version": 1}, "floors": {"0": 0.0}, "custom": {"kept": True}}
    assert join_metadata(**parts) == DAY_META


def test_empty_parts_are_no_parts_and_a_bad_wall_is_ignored():
    parts = split_metadata({"walls": [], "day": {}, "object_timeline": {}})
    assert "walls" not in parts and "day" not in parts and "timeline" not in parts
    assert join_metadata(**parts) == {"walls": [], "day": {}, "object_timeline": {}}
    walls = split_metadata({"walls": [{"a": [0, 0], "b": [1, 0]}, {"a": "x"}]})["walls"]
    assert [w.b for w in walls] == [[1.0, 0.0]] and walls[0].floor is None


def test_a_malformed_day_is_a_scene_error_naming_it():
    with pytest.raises(SceneError, match=r"scene.json: metadata.day.visits"):
        split_metadata({"day": {"visits": "noon"}})
