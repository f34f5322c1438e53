"""Camera poses from the TF tree (``/tf``, ``/tf_static``) or odometry, at the images' stamps.

A ``TFTree`` holds each frame's edge to its parent: static (one transform) or dynamic (samples in
time). ``lookup(world, frame, times)`` chains the edges from both frames up to the tree's root and
returns ``T_world_frame`` at every time: translation linear, rotation by ``scipy``'s ``Slerp``
between the two samples that bracket the time. A time outside an edge's samples (beyond
``tolerance`` seconds) has no pose, as tf2 refuses to extrapolate. Odometry
(``nav_msgs/Odometry``) adds a dynamic edge from its header frame to its ``child_frame_id``.

Axes (REP 103): an optical frame (``*_optical_frame``: z forward, x right, y down) is Finder's
camera convention (OpenCV), so ``T_world_optical`` is the native camera-to-world pose as it is; for
a body frame (x forward, y left, z up) ``BODY_TO_OPTICAL`` turns it into the optical frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from finder.errors import SceneError

# columns: the optical frame's x (right), y (down), z (forward) in body axes (x fwd, y left, z up)
BODY_TO_OPTICAL = np.array([[0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def matrix(trans: Any, quat: Any) -> np.ndarray:
    """4x4 from a translation (x, y, z) and a quaternion (x, y, z, w), ROS's order."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(np.asarray(quat, dtype=np.float64)).as_matrix()
    T[:3, 3] = trans
    return T


@dataclass
class _Edge:
    parent: str
    static: np.ndarray | None = None  # 4x4
    times: list[float] = field(default_factory=list)
    samples: list[tuple[tuple[float, float, float], tuple[float, float, float, float]]] = field(default_factory=list)


class TFTree:
    def __init__(self) -> None:
        self.edges: dict[str, _Edge] = {}
        self.warnings: list[str] = []

    def add(self, parent: str, child: str, t: float, trans: Any, quat: Any, static: bool) -> None:
        parent, child = parent.lstrip("/"), child.lstrip("/")
        edge = self.edges.get(child)
        if edge is None:
            edge = self.edges[child] = _Edge(parent)
        elif edge.parent != parent:
            note = f"TF frame {child!r} has two parents ({edge.parent!r} and {parent!r}); kept {edge.parent!r}"
            if note not in self.warnings:
                self.warnings.append(note)
            return
        if static:
            edge.static = matrix(trans, quat)
        else:
            edge.times.append(t)
            edge.samples.append((tuple(trans), tuple(quat)))

    def add_message(self, msg: Any, t0_ns: int, static: bool) -> None:
        """Every transform of a ``tf2_msgs/TFMessage``, stamps in seconds from ``t0_ns``."""
        for ts in msg.transforms:
            s = ts.header.stamp
            tr, q = ts.transform.translation, ts.transform.rotation
            t = (int(s.sec) * 1_000_000_000 + int(s.nanosec) - t0_ns) / 1e9
            self.add(ts.header.frame_id, ts.child_frame_id, t, (tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w), static)

    def add_odometry(self, msg: Any, t0_ns: int) -> None:
        s, p = msg.header.stamp, msg.pose.pose
        t = (int(s.sec) * 1_000_000_000 + int(s.nanosec) - t0_ns) / 1e9
        pos, q = p.position, p.orientation
        self.add(msg.header.frame_id, msg.child_frame_id, t, (pos.x, pos.y, pos.z), (q.x, q.y, q.z, q.w), False)

    @property
    def frames(self) -> set[str]:
        return set(self.edges) | {e.parent for e in self.edges.values()}

    def chain(self, frame: str) -> list[str]:
        """``frame`` and its ancestors up to the root (the last item)."""
        out = [frame]
        while out[-1] in self.edges:
            nxt = self.edges[out[-1]].parent
            if nxt in out:
                raise SceneError(f"the TF tree has a loop through {nxt!r}", "each frame needs one parent")
            out.append(nxt)
        return out

    def root(self, frame: str) -> str:
        return self.chain(frame)[-1]

    def _edge_at(self, child: str, times: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """(N, 4, 4) ``T_parent_child`` at ``times`` and which times lie within the edge's samples."""
        e = self.edges[child]
        n = len(times)
        if not e.times:
            assert e.static is not None
            return np.broadcast_to(e.static, (n, 4, 4)), np.ones(n, bool)
        t = np.asarray(e.times)
        order = np.argsort(t, kind="stable")
        t, keep = np.unique(t[order], return_index=True)  # one sample per stamp
        tr = np.array([e.samples[i][0] for i in order])[keep]
        q = np.array([e.samples[i][1] for i in order])[keep]
        valid = (times >= t[0] - tol) & (times <= t[-1] + tol)
        tc = np.clip(times, t[0], t[-1])
        out = np.tile(np.eye(4), (n, 1, 1))
        if len(t) == 1:
            out[:, :3, :3] = Rotation.from_quat(q[0]).as_matrix()
            out[:, :3, 3] = tr[0]
            return out, valid
        out[:, :3, :3] = Slerp(t, Rotation.from_quat(q))(tc).as_matrix()
        out[:, :3, 3] = np.stack([np.interp(tc, t, tr[:, k]) for k in range(3)], axis=1)
        return out, valid

    def _from_root(self, chain: list[str], times: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        T = np.tile(np.eye(4), (len(times), 1, 1))
        valid = np.ones(len(times), bool)
        for child in reversed(chain[:-1]):  # root first: T_root_child = T_root_parent @ T_parent_child
            E, ok = self._edge_at(child, times, tol)
            T = T @ E
            valid &= ok
        return T, valid

    def lookup(self, world: str, frame: str, times: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """(N, 4, 4) ``T_world_frame`` at ``times`` (s) and a validity mask; SceneError when the two
        frames are not in one tree."""
        known = self.frames
        for f, what in ((frame, "the camera frame"), (world, "the world frame")):
            if f not in known:
                listed = ", ".join(sorted(known)[:12]) or "none"
                raise SceneError(
                    f"{what} {f!r} appears in no TF message (frames: {listed})",
                    "record /tf and /tf_static with the camera's frames, or name frames with --frame-id / "
                    "--world-frame (or give poses with --odom TOPIC and --camera-in-base)",
                )
        cf, cw = self.chain(frame), self.chain(world)
        if cf[-1] != cw[-1]:
            raise SceneError(
                f"the TF chain from {world!r} to the camera frame {frame!r} never connects: {frame!r} hangs "
                f"from {' -> '.join(cf)} and {world!r} from {' -> '.join(cw)}",
                "record /tf_static (the camera's mount) with /tf, pass --world-frame of the camera's tree, "
                "or give the mount with --odom TOPIC --camera-in-base 'x y z qx qy qz qw'",
            )
        Tf, vf = self._from_root(cf, times, tol)
        Tw, vw = self._from_root(cw, times, tol)
        return np.linalg.inv(Tw) @ Tf, vf & vw


def parse_mount(text: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``--camera-in-base 'x y z qx qy qz qw'`` as (translation, quaternion)."""
    try:
        v = [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        v = []
    if len(v) != 7 or not np.isfinite(v).all() or np.linalg.norm(v[3:]) < 1e-9:
        raise SceneError(
            f"--camera-in-base {text!r} is not 7 numbers 'x y z qx qy qz qw' with a non-zero quaternion",
            "give the camera frame's pose in the odometry child frame, e.g. '0.1 0 0.5 0 0 0 1'",
        )
    return tuple(v[:3]), tuple(v[3:])
