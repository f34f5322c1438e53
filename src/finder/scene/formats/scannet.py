"""ScanNet frames as exported by ScanNet's SensReader (``export_sampled_data`` / ``reader.py``).

Layout (scene folder)::

    color/0.jpg ...              RGB, typically 1296x968
    depth/0.png ...              uint16 millimetres (depth_scale 1000), typically 640x480
    pose/0.txt ...               4x4 camera-to-world, OpenCV axes; ``-inf`` rows mark lost tracking
    intrinsic/intrinsic_color.txt  4x4 (upper-left 3x3 = K of the colour camera)
    intrinsic/intrinsic_depth.txt  4x4 (K of the depth camera)

Frame numbers come from the file names (``N`` in ``color/N.jpg``); a frame keeps that number
as ``Frame.index``. Image sizes come from the header of the first colour and the first depth
image only. ScanNet's world is the scan's own frame: roughly z-up, but not axis-aligned
(ScanNet's ``axis_align_matrix`` is not applied); ``scene.up_axis`` records a guess.
"""

from __future__ import annotations

from pathlib import Path

from finder.errors import SceneError
from finder.scene.formats._common import (
    check_frame_count,
    guess_up_axis,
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
_COLOR_RX = r"(\d+)\.(?:jpg|jpeg|png)"
_DEPTH_RX = r"(\d+)\.png"


@register_format
class ScanNetFormat(SceneFormat):
    """ScanNet exported frames (see module docstring)."""

    name = "scannet"

    @staticmethod
    def detect(path: Path) -> bool:
        p = Path(path)
        return (p / "color").is_dir() and (p / "pose").is_dir() and (p / "intrinsic").is_dir()

    @staticmethod
    def load(path: Path) -> Scene:
        """Build the frame index: one directory listing per stream, one small text read per pose."""
        root = Path(path).resolve()
        for sub in ("color", "depth", "pose", "intrinsic"):
            if not (root / sub).is_dir():
                raise SceneError(
                    f"ScanNet scene {root} has no {sub}/ folder",
                    "export color, depth, pose and intrinsic with ScanNet's SensReader",
                )
        colors = numbered_files(root / "color", _COLOR_RX)
        check_frame_count(len(colors), f"ScanNet scene {root}")
        if not colors:
            raise SceneError(f"ScanNet scene {root}: color/ holds no N.jpg images", "export the colour frames")
        depths = numbered_files(root / "depth", _DEPTH_RX)
        warnings: list[str] = []
        cw, ch = header_size_or_default(
            (root / "color" / name for _, name in colors), "color", DEFAULT_COLOR_SIZE, warnings
        )
        dw, dh = header_size_or_default(
            (root / "depth" / name for _, name in depths), "depth", DEFAULT_DEPTH_SIZE, warnings
        )

        kc_file, kd_file = root / "intrinsic" / "intrinsic_color.txt", root / "intrinsic" / "intrinsic_depth.txt"
        if kc_file.is_file():
            color_k = make_intrinsics(read_matrix_file(kc_file, "colour intrinsics"), cw, ch, str(kc_file))
        elif kd_file.is_file():
            color_k = make_intrinsics(read_matrix_file(kd_file, "depth intrinsics"), dw, dh, str(kd_file)).scaled(
                cw, ch
            )
            warnings.append(f"{kc_file} missing: colour intrinsics scaled from the depth intrinsics")
        else:
            raise SceneError(
                f"ScanNet scene {root}: missing {kc_file.name} and {kd_file.name} in intrinsic/",
                "export the intrinsics with SensReader",
            )
        if kd_file.is_file():
            depth_k = make_intrinsics(read_matrix_file(kd_file, "depth intrinsics"), dw, dh, str(kd_file))
        else:
            depth_k = color_k.scaled(dw, dh)
            warnings.append(f"{kd_file} missing: depth intrinsics scaled from the colour intrinsics")
        for k, src in ((color_k, kc_file), (depth_k, kd_file)):
            w = principal_point_warning(k, str(src))
            if w:
                warnings.append(w)

        poses, problems = load_poses([(n, root / "pose" / f"{n}.txt") for n, _ in colors])
        frames = [
            Frame(index=n, color_path=root / "color" / name, depth_path=root / "depth" / f"{n}.png", pose=poses[n])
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
            source_format="scannet",
            skipped=[SkippedFrame(n, r, d) for n, r, d in problems],
            warnings=warnings,
        )
        guess_up_axis(scene)
        return scene
