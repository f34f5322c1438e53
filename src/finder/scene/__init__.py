"""RGB-D scenes: the model, loaders for several formats, validation."""

from __future__ import annotations

from pathlib import Path

from finder.errors import SceneError
from finder.registry import available, lookup, register_builtin_modules
from finder.scene.model import Frame, GTObject, ImageCache, Intrinsics, Room, Scene, SkippedFrame

register_builtin_modules("scene_format", ["finder.scene.native", "finder.scene.formats"])

__all__ = ["Frame", "GTObject", "ImageCache", "Intrinsics", "Room", "Scene", "SkippedFrame",
           "load_scene", "detect_format"]


def detect_format(path: Path) -> str:
    """Name of the scene format found at ``path`` (see ``finder.registry.available('scene_format')``)."""
    path = Path(path)
    if not path.exists():
        raise SceneError(f"scene path {path} does not exist", "pass a scene folder")
    for name in available("scene_format"):
        if lookup("scene_format", name).detect(path):
            return name
    raise SceneError(
        f"no known scene layout at {path}",
        "expected one of: native (scene.json + frames.jsonl), scannet (color/ depth/ pose/ intrinsic/), "
        "posed_images (NNNNN.jpg/png/txt + intrinsic.txt), replica (results/ + traj.txt), "
        "tum (rgb.txt depth.txt groundtruth.txt)",
    )


def load_scene(path: Path | str, fmt: str = "auto", *, validate: bool = True) -> Scene:
    """Load a scene, auto-detecting its format; unusable frames are moved to ``scene.skipped``."""
    path = Path(path)
    name = detect_format(path) if fmt == "auto" else fmt
    scene = lookup("scene_format", name).load_raw(path)
    if validate:
        from finder.scene.validate import validate_index

        validate_index(scene)
    if not scene.frames:
        raise SceneError(f"scene at {path} has no usable frames", "run `finder scene check` for the reasons")
    return scene
