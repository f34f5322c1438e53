"""RGB-D scenes: the model, loaders for several formats, validation.

A scene's frames are a ``FrameTable`` (columns, a ``Frame`` made on access), so the index of a
day-long recording of 100,000 frames costs arrays, not objects (``finder.scene.frames``). A scene
grows while queries run (``Scene.new_live``, ``Scene.append_frame``: ``finder.scene.live``).
"""

from __future__ import annotations

from pathlib import Path

from finder.errors import SceneError
from finder.registry import available
from finder.scene.frames import FrameTable
from finder.scene.model import Frame, FrameReadError, GTObject, ImageCache, Intrinsics, Room, Scene, SkippedFrame
from finder.scene.scene_format import KIND, SceneFormat, format_named, register_format

__all__ = [
    "Frame",
    "FrameReadError",
    "FrameTable",
    "GTObject",
    "ImageCache",
    "Intrinsics",
    "Room",
    "Scene",
    "SceneFormat",
    "SkippedFrame",
    "load_scene",
    "open_scene",
    "detect_format",
    "register_format",
]


def detect_format(path: Path) -> str:
    """Name of the first ``SceneFormat`` (by name) whose ``detect`` accepts ``path``
    (see ``finder.registry.available('scene_format')``)."""
    path = Path(path)
    if not _exists(path):
        raise SceneError(f"scene path {path} does not exist", "pass a scene folder")
    try:
        for name in available(KIND):
            if format_named(name).detect(path):
                return name
    except OSError as e:  # a folder without permission: not "no such file", so stat raises
        raise _unreadable(path, e) from None
    raise SceneError(
        f"no known scene layout at {path}",
        "expected one of: native (scene.json + frames.jsonl), scannet (color/ depth/ pose/ intrinsic/), "
        "posed_images (NNNNN.jpg/png/txt + intrinsic.txt), replica (results/ + traj.txt), "
        "tum (rgb.txt depth.txt groundtruth.txt)",
    )


def open_scene(path: Path | str, fmt: str = "auto", *, allow_outside_paths: bool = False) -> Scene:
    """Load a scene's index and run the cheap checks of ``finder.scene.validate.validate_index``
    (no image is read). Scene-level problems raise SceneError; frames failing the checks move to
    ``scene.skipped``, which may leave none (``finder scene check`` reports that itself)."""
    from finder.scene.formats._common import check_frame_count, guess_up_axis
    from finder.scene.validate import validate_index

    path = Path(path)
    if not _exists(path):
        raise SceneError(f"scene path {path} does not exist", "pass a scene folder")
    known = available(KIND)
    if fmt != "auto" and fmt not in known:
        raise SceneError(f"unknown scene format {fmt!r}", f"use auto or one of: {', '.join(known)}")
    name = detect_format(path) if fmt == "auto" else fmt
    try:
        scene = format_named(name).load(path)
    except PermissionError as e:
        raise _unreadable(path, e) from e
    except OSError as e:  # a loader hit a missing or unreadable file it did not expect
        raise SceneError(
            f"cannot load {path} as {name}: {e.strerror or e}: {e.filename}",
            f"check the folder layout (auto-detection says: {_guess(path)})",
        ) from e
    check_frame_count(len(scene.frames) + len(scene.skipped), f"scene {path}")  # a plugin format too
    scene.allow_outside_paths = allow_outside_paths
    validate_index(scene)
    if scene.up_axis is None:  # native scenes promise z-up: the guess checks that promise
        guess_up_axis(scene)
    return scene


def _exists(path: Path) -> bool:
    """``path.exists()``, raising SceneError where a folder on the way cannot be searched."""
    try:
        return path.exists()
    except OSError as e:
        raise _unreadable(path, e) from None


def _unreadable(path: Path, e: OSError) -> SceneError:
    fix = (
        f"let the user running finder read the scene folder: chmod -R a+rX {path}"
        if isinstance(e, PermissionError)
        else "pass a scene folder"
    )
    return SceneError(f"cannot read scene {path}: {e.strerror or e}: {e.filename or path}", fix)


def _guess(path: Path) -> str:
    try:
        return detect_format(path)
    except SceneError:
        return "no known layout"


def load_scene(
    path: Path | str, fmt: str = "auto", *, validate: bool = True, allow_outside_paths: bool = False
) -> Scene:
    """Load a scene to search (format auto-detected): ``open_scene``, then the deep check of frames
    in order until one passes, so a scene without a usable frame fails here, as ``finder scene
    check`` says. Frames failing the deep check later, when first read, are skipped
    (``Scene.check_frame``). ``validate=False`` only parses the index."""
    from finder.scene.validate import no_usable_frames

    if not validate:
        return format_named(detect_format(Path(path)) if fmt == "auto" else fmt).load(Path(path))
    scene = open_scene(path, fmt, allow_outside_paths=allow_outside_paths)
    for f in scene.frames:
        try:
            scene.check_frame(f.index)
            return scene
        except FrameReadError:
            continue
    raise no_usable_frames(
        Path(path), [*scene.skipped, *scene.unreadable.values()], "run `finder scene check` for the reasons"
    )
