"""Frame validation: flag and skip unusable frames with a reason per frame."""

from __future__ import annotations

import numpy as np

from finder.scene.model import Frame, Scene, SkippedFrame


def pose_problem(pose: np.ndarray, tol: float = 1e-3) -> str | None:
    """Why ``pose`` is not a usable camera-to-world rigid transform, or None."""
    pose = np.asarray(pose, dtype=np.float64)
    if pose.shape != (4, 4):
        return "bad pose shape"
    if not np.all(np.isfinite(pose)):
        return "non-finite pose"
    R = pose[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=tol) or abs(np.linalg.det(R) - 1.0) > tol:
        return "non-rigid pose"
    if not np.allclose(pose[3], [0, 0, 0, 1], atol=tol):
        return "non-rigid pose"
    return None


def frame_index_problem(frame: Frame) -> tuple[str, str] | None:
    """Cheap checks that read no image: pose and file existence."""
    p = pose_problem(frame.pose)
    if p:
        return p, ""
    if not frame.color_path.exists():
        return "missing color file", str(frame.color_path)
    if not frame.depth_path.exists():
        return "missing depth file", str(frame.depth_path)
    if frame.instance_path is not None and not frame.instance_path.exists():
        return "missing instance file", str(frame.instance_path)
    return None


def validate_index(scene: Scene) -> Scene:
    """Move frames failing the cheap checks to ``scene.skipped`` (in place)."""
    keep = []
    for f in scene.frames:
        prob = frame_index_problem(f)
        if prob:
            scene.skipped.append(SkippedFrame(f.index, prob[0], prob[1]))
        else:
            keep.append(f)
    scene.frames = keep
    scene.__post_init__()
    return scene
