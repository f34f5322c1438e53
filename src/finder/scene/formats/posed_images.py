"""ScanNet frames as mmdetection3d's ``extract_posed_images.py`` writes them.

Layout::

    posed_images/scene0000_00/
        intrinsic.txt      4x4 COLOUR intrinsics (there is no depth intrinsics file)
        00000.jpg          RGB, typically 1296x968
        00000.png          uint16 millimetres (depth_scale 1000), typically 640x480
        00000.txt          4x4 camera-to-world, OpenCV axes (``-inf`` when tracking was lost)

The depth intrinsics are the colour ones scaled to the depth image size (read from the first
depth image's header), which is what the 640x480 ScanNet depth stream corresponds to.
Pass either the scene folder or ``posed_images/`` when it holds exactly one scene.
"""

from __future__ import annotations

import os
from pathlib import Path

from finder.errors import SceneError
from finder.scene.formats._common import (
    check_frame_count,
    guess_up_axis,
    has_numbered_file,
    header_size_or_default,
    load_poses,
    make_intrinsics,
    numbered_files,
    principal_point_warning,
    read_matrix_file,
)
from finder.scene.model import Frame, Scene, SkippedFrame
from finder.scene.scene_format import SceneFormat, register_format

DEPTH_SCALE = 1000.0
DEFAULT_COLOR_SIZE = (1296, 968)
DEFAULT_DEPTH_SIZE = (640, 480)
_COLOR_RX = r"(\d+)\.jpg"


def _is_scene_folder(p: Path) -> bool:
    return (p / "intrinsic.txt").is_file() and has_numbered_file(p, _COLOR_RX)


def _scene_folders(parent: Path) -> list[Path]:
    try:
        with os.scandir(parent) as it:
            subs = [Path(e.path) for e in it if e.is_dir()]
    except OSError:
        return []
    return sorted(p for p in subs if _is_scene_folder(p))


@register_format
class PosedImagesFormat(SceneFormat):
    """mmdetection3d ``posed_images`` (see module docstring)."""

    name = "posed_images"

    @staticmethod
    def detect(path: Path) -> bool:
        p = Path(path)
        if not p.is_dir():
            return False
        return _is_scene_folder(p) or bool(_scene_folders(p))

    @staticmethod
    def load(path: Path) -> Scene:
        """Build the frame index from one listing of the scene folder and the pose text files."""
        root = Path(path).resolve()
        if not _is_scene_folder(root):
            scenes = _scene_folders(root)
            if len(scenes) != 1:
                names = ", ".join(p.name for p in scenes[:5]) + (" ..." if len(scenes) > 5 else "")
                raise SceneError(
                    f"{root} is not a posed_images scene (intrinsic.txt + NNNNN.jpg/png/txt)"
                    + (f" and holds {len(scenes)} scenes: {names}" if scenes else ""),
                    "pass one scene folder, e.g. posed_images/scene0000_00",
                )
            root = scenes[0]
        colors = numbered_files(root, _COLOR_RX)
        check_frame_count(len(colors), f"posed_images scene {root}")
        depths = numbered_files(root, r"(\d+)\.png")
        warnings: list[str] = []
        cw, ch = header_size_or_default((root / name for _, name in colors), "color", DEFAULT_COLOR_SIZE, warnings)
        dw, dh = header_size_or_default((root / name for _, name in depths), "depth", DEFAULT_DEPTH_SIZE, warnings)
        k_file = root / "intrinsic.txt"
        color_k = make_intrinsics(read_matrix_file(k_file, "colour intrinsics"), cw, ch, str(k_file))
        w = principal_point_warning(color_k, str(k_file))
        if w:
            warnings.append(w)
        # mmdet3d ships only the colour camera's K; the depth stream covers the same view at 640x480.
        depth_k = color_k.scaled(dw, dh)

        # File names keep their zero padding (00012.jpg); derive the siblings from the colour name.
        stems = {n: name[: -len(".jpg")] for n, name in colors}
        poses, problems = load_poses([(n, root / f"{stems[n]}.txt") for n, _ in colors])
        frames = [
            Frame(index=n, color_path=root / name, depth_path=root / f"{stems[n]}.png", pose=poses[n])
            for n, name in colors
            if n in poses
        ]
        scene = Scene(
            name=root.name,
            root=root,
            frames=frames,
            color_intrinsics=color_k,
            depth_intrinsics=depth_k,
            depth_scale=DEPTH_SCALE,
            source_format="posed_images",
            skipped=[SkippedFrame(n, r, d) for n, r, d in problems],
            warnings=warnings,
        )
        guess_up_axis(scene)
        return scene
