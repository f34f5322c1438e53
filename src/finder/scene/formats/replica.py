"""Replica as NICE-SLAM ships it (also used by SplaTAM, Co-SLAM, ...).

Layout::

    Replica/cam_params.json         optional, shared by all scenes (see below)
    Replica/room0/traj.txt          one line per frame: 16 numbers, row-major 4x4 camera-to-world
    Replica/room0/results/frame000000.jpg   RGB 1200x680
    Replica/room0/results/depth000000.png   uint16, depth_scale 6553.5 (metres = raw / 6553.5)

Poses in ``traj.txt`` are camera-to-world with OpenCV axes (NICE-SLAM flips y and z itself
after reading them). Line ``i`` of ``traj.txt`` is frame ``i``.

Intrinsics are not in the scene folder. Without an override Finder uses NICE-SLAM's Replica
camera: 1200x680, fx = fy = 600, cx = 599.5, cy = 339.5, depth scale 6553.5. Overrides, first
found wins:

- ``finder_intrinsics.json`` in the scene folder: ``{"fx", "fy", "cx", "cy", "width", "height"}``
  and optionally ``"depth_scale"`` (Finder's own names);
- ``cam_params.json`` in the scene folder or its parent, NICE-SLAM's file:
  ``{"camera": {"w", "h", "fx", "fy", "cx", "cy", "scale"}}``.

Colour and depth share these intrinsics; when the images' size (from the first header of each
stream) differs, the intrinsics are scaled to it and a warning says so. Replica's world frame is
the mesh's own frame, not necessarily z-up; ``scene.up_axis`` records a guess.
"""

from __future__ import annotations

from pathlib import Path

from finder.errors import SceneError
from finder.scene.formats._common import (
    check_frame_count,
    finder_intrinsics_override,
    guess_up_axis,
    header_size_or_default,
    numbered_files,
    pose_from_values,
    read_json_object,
)
from finder.scene.model import Frame, Intrinsics, Scene, SkippedFrame
from finder.scene.scene_format import SceneFormat, register_format

DEPTH_SCALE = 6553.5
DEFAULT_CAMERA = {"fx": 600.0, "fy": 600.0, "cx": 599.5, "cy": 339.5, "width": 1200, "height": 680}


def camera_override(root: Path) -> tuple[dict[str, float], float, str]:
    """(camera dict with fx fy cx cy width height, depth scale, source) for a Replica scene folder."""
    own = finder_intrinsics_override(root, DEFAULT_CAMERA, DEPTH_SCALE)
    if own:
        return own
    for cp in (root / "cam_params.json", root.parent / "cam_params.json"):
        if cp.is_file():
            c = read_json_object(cp).get("camera")
            if not isinstance(c, dict):
                raise SceneError(
                    f"{cp}: no 'camera' object", 'expected {"camera": {"w", "h", "fx", "fy", "cx", "cy", "scale"}}'
                )
            names = {"w": "width", "h": "height", "fx": "fx", "fy": "fy", "cx": "cx", "cy": "cy"}
            cam = {**DEFAULT_CAMERA, **{names[k]: c[k] for k in names if k in c}}
            try:
                return cam, float(c.get("scale", DEPTH_SCALE)), str(cp)
            except (TypeError, ValueError) as e:
                raise SceneError(
                    f"{cp}: camera.scale must be a number", "give the raw depth units per metre (6553.5 for Replica)"
                ) from e
    return dict(DEFAULT_CAMERA), DEPTH_SCALE, "NICE-SLAM default Replica camera"


@register_format
class ReplicaFormat(SceneFormat):
    """NICE-SLAM Replica (see module docstring)."""

    name = "replica"

    @staticmethod
    def detect(path: Path) -> bool:
        p = Path(path)
        return (p / "traj.txt").is_file() and (p / "results").is_dir()

    @staticmethod
    def load(path: Path) -> Scene:
        """Build the frame index from ``traj.txt`` and one listing of ``results/``."""
        root = Path(path).resolve()
        traj, results = root / "traj.txt", root / "results"
        if not traj.is_file() or not results.is_dir():
            raise SceneError(
                f"Replica scene {root} needs traj.txt and results/", "pass a NICE-SLAM Replica scene folder"
            )
        cam, depth_scale, source = camera_override(root)
        base = Intrinsics.checked(source, **cam)
        if depth_scale <= 0:
            raise SceneError(
                f"{source}: depth scale {depth_scale} must be positive",
                "give the raw depth units per metre (6553.5 for Replica)",
            )

        colors = dict(numbered_files(results, r"frame(\d+)\.(?:jpg|png)"))
        depths = dict(numbered_files(results, r"depth(\d+)\.png"))
        warnings: list[str] = []
        frames, skipped = [], []
        try:
            with open(traj) as fh:
                rows = [ln for ln in fh if ln.strip()]
        except UnicodeDecodeError as e:
            raise SceneError(f"{traj} is not UTF-8 text: {e}", "traj.txt lines are 16 numbers each") from None
        check_frame_count(len(rows), str(traj))
        for i, line in enumerate(rows):
            try:
                pose = pose_from_values([float(t) for t in line.split()], f"{traj} line {i + 1}")
            except (ValueError, SceneError) as e:
                skipped.append(SkippedFrame(i, "bad pose row", getattr(e, "message", str(e))))
                continue
            color = results / colors.get(i, f"frame{i:06d}.jpg")
            frames.append(Frame(index=i, color_path=color, depth_path=results / f"depth{i:06d}.png", pose=pose))
        extra = sum(1 for n in colors if n >= len(rows))
        if extra:
            warnings.append(f"{extra} colour images in results/ have no pose row in traj.txt and are ignored")

        cw, ch = header_size_or_default(
            (results / colors[f.index] for f in frames if f.index in colors),
            "color",
            (base.width, base.height),
            warnings,
        )
        dw, dh = header_size_or_default(
            (results / depths[f.index] for f in frames if f.index in depths),
            "depth",
            (base.width, base.height),
            warnings,
        )
        color_k = base if (cw, ch) == (base.width, base.height) else base.scaled(cw, ch)
        depth_k = base if (dw, dh) == (base.width, base.height) else base.scaled(dw, dh)
        for what, (w, h) in (("colour", (cw, ch)), ("depth", (dw, dh))):
            if (w, h) != (base.width, base.height):
                warnings.append(
                    f"{what} images are {w}x{h}, not {base.width}x{base.height} as {source} says; "
                    "intrinsics scaled to the image size"
                )
        scene = Scene(
            name=root.name,
            root=root,
            frames=frames,
            color_intrinsics=color_k,
            depth_intrinsics=depth_k,
            depth_scale=depth_scale,
            source_format="replica",
            skipped=skipped,
            warnings=warnings,
            extra={"intrinsics_source": source},
        )
        guess_up_axis(scene)
        return scene
