"""Bags written with ``rosbags``' own writers from a native scene (no tests here).

``write_bag(scene_dir, out, storage)`` records a scene as a RealSense-like robot would: colour on
``/camera/color/image_raw`` (raw ``rgb8``/``bgr8``, or ``CompressedImage`` with the scene's own JPEG
bytes), depth registered to colour on ``/camera/aligned_depth_to_color/image_raw`` (16UC1 mm or 32FC1
m, stamped ``depth_offset_ms`` after colour), camera info for both, instance ids on
``/finder/instance`` (16UC1), with ``annotations=True`` the scene's ``scene.json`` as a ``std_msgs/String``
on ``/finder/annotations``, and poses as TF: ``map -> odom`` and the camera mount
``base_link -> camera_link -> camera_color_optical_frame`` on ``/tf_static``, ``odom -> base_link`` on
``/tf`` 5 ms before and after each image (the same pose, so interpolating at the image stamp gives the
scene's pose exactly), or as ``nav_msgs/Odometry`` on ``/odom`` (``odom=True``).

Keywords that break one part (the bad-bag tests): ``images=False`` (TF only), ``mount=False`` (no
``base_link -> camera_link``: the camera's chain never reaches ``map``), ``color_encoding`` (a label
other than the data's), ``first`` (record only the first frames), ``depth_offset_ms``, ``depth`` (``16UC1``/``32FC1``), ``instance``, ``depth_info``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image
from scipy.spatial.transform import Rotation

from finder.scene import load_scene

T0 = 1_700_000_000  # the bag's clock: seconds since the epoch, as a robot's
COLOR, DEPTH, INSTANCE = "/camera/color/image_raw", "/camera/aligned_depth_to_color/image_raw", "/finder/instance"
ANNOTATIONS = "/finder/annotations"
CINFO, DINFO = "/camera/color/camera_info", "/camera/aligned_depth_to_color/camera_info"
OPTICAL = "camera_color_optical_frame"
# the mount: camera_link in base_link, and the optical frame in camera_link (REP 103's fixed rotation)
MOUNT = (np.array([0.12, -0.03, 0.4]), Rotation.from_euler("xyz", [0.0, 8.0, 2.0], degrees=True).as_quat())
LINK_TO_OPTICAL = (np.zeros(3), np.array([-0.5, 0.5, -0.5, 0.5]))
MAP_TO_ODOM = (np.array([0.5, -0.25, 0.0]), Rotation.from_euler("z", 12.0, degrees=True).as_quat())


def T(trans: Any, quat: Any) -> np.ndarray:
    M = np.eye(4)
    M[:3, :3] = Rotation.from_quat(quat).as_matrix()
    M[:3, 3] = trans
    return M


def split(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return M[:3, 3].copy(), Rotation.from_matrix(M[:3, :3]).as_quat()


class Msgs:
    """Message constructors over one typestore (ROS 1 or ROS 2 field spellings)."""

    def __init__(self, ros1: bool):
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore

        self.ros1 = ros1
        self.ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
        if ros1:  # Noetic's store lacks tf2_msgs
            self.ts.register(
                get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
            )
        self.t = self.ts.types

    def header(self, t_ns: int, frame: str) -> Any:
        stamp = self.t["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        if self.ros1:
            return self.t["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame)
        return self.t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def image(self, t_ns: int, arr: np.ndarray, encoding: str, frame: str = OPTICAL) -> Any:
        h, w = arr.shape[:2]
        data = np.ascontiguousarray(arr).view(np.uint8).reshape(-1)
        return self.t["sensor_msgs/msg/Image"](
            header=self.header(t_ns, frame), height=h, width=w, encoding=encoding, is_bigendian=0,
            step=data.size // h, data=data,
        )  # fmt: skip

    def compressed(self, t_ns: int, data: bytes, fmt: str) -> Any:
        arr = np.frombuffer(data, np.uint8).copy()
        return self.t["sensor_msgs/msg/CompressedImage"](header=self.header(t_ns, OPTICAL), format=fmt, data=arr)

    def info(self, t_ns: int, k: Any) -> Any:
        K = np.array([k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1], dtype=np.float64)
        P = np.array([k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0], dtype=np.float64)
        roi = self.t["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        fields = {"d": np.zeros(5), "k": K, "r": np.eye(3).reshape(-1), "p": P}
        if self.ros1:
            fields = {n.upper(): v for n, v in fields.items()}
        return self.t["sensor_msgs/msg/CameraInfo"](
            header=self.header(t_ns, OPTICAL), height=k.height, width=k.width, distortion_model="plumb_bob",
            binning_x=0, binning_y=0, roi=roi, **fields,
        )  # fmt: skip

    def transform(self, t_ns: int, parent: str, child: str, M: np.ndarray) -> Any:
        tr, q = split(M)
        g = self.t
        return g["geometry_msgs/msg/TransformStamped"](
            header=self.header(t_ns, parent),
            child_frame_id=child,
            transform=g["geometry_msgs/msg/Transform"](
                translation=g["geometry_msgs/msg/Vector3"](x=tr[0], y=tr[1], z=tr[2]),
                rotation=g["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
            ),
        )

    def tf(self, transforms: list[Any]) -> Any:
        return self.t["tf2_msgs/msg/TFMessage"](transforms=transforms)

    def odometry(self, t_ns: int, M: np.ndarray) -> Any:
        g = self.t
        tr, q = split(M)
        pose = g["geometry_msgs/msg/Pose"](
            position=g["geometry_msgs/msg/Point"](x=tr[0], y=tr[1], z=tr[2]),
            orientation=g["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        )
        zero = g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        return g["nav_msgs/msg/Odometry"](
            header=self.header(t_ns, "odom"), child_frame_id="base_link",
            pose=g["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
            twist=g["geometry_msgs/msg/TwistWithCovariance"](
                twist=g["geometry_msgs/msg/Twist"](linear=zero, angular=zero), covariance=np.zeros(36)
            ),
        )  # fmt: skip

    def serialize(self, msg: Any) -> bytes:
        name = msg.__msgtype__
        return bytes(self.ts.serialize_ros1(msg, name) if self.ros1 else self.ts.serialize_cdr(msg, name))


def record(scene_dir: Path, m: Msgs, **kw: Any) -> list[tuple[int, str, Any]]:
    """(log time ns, topic, message) of the scene recorded as the module docstring says."""
    sc = load_scene(scene_dir)
    base_opt = T(*MOUNT) @ T(*LINK_TO_OPTICAL)
    out: list[tuple[int, str, Any]] = []
    t_first = T0 * 10**9 + int(round((sc.frames[0].timestamp or 0.0) * 1e9))
    static = [m.transform(t_first, "base_link", "camera_link", T(*MOUNT))] if kw.get("mount", True) else []
    static.append(m.transform(t_first, "camera_link", OPTICAL, T(*LINK_TO_OPTICAL)))
    if kw.get("map_to_odom", True):
        static.append(m.transform(t_first, "map", "odom", T(*MAP_TO_ODOM)))
    out.append((t_first - 10**8, "/tf_static", m.tf(static)))
    if kw.get("annotations", False):  # a simulator's ground truth: the source's scene.json
        text = (Path(scene_dir) / "scene.json").read_text()
        out.append((t_first - 10**8, ANNOTATIONS, m.t["std_msgs/msg/String"](data=text)))
    for f in sc.frames[: kw.get("first")]:
        t = T0 * 10**9 + int(round((f.timestamp or f.index / 10) * 1e9))
        d = t + int(kw.get("depth_offset_ms", 3) * 1e6)
        out += _frame_images(sc, f, m, t, d, kw) if kw.get("images", True) else []
        odom_base = np.linalg.inv(T(*MAP_TO_ODOM)) @ f.pose @ np.linalg.inv(base_opt)
        for tt in (t - 5_000_000, t + 5_000_000):
            if kw.get("odom"):
                out.append((tt, "/odom", m.odometry(tt, odom_base)))
            else:
                out.append((tt, "/tf", m.tf([m.transform(tt, "odom", "base_link", odom_base)])))
    return sorted(out, key=lambda x: x[0])


def _frame_images(sc: Any, f: Any, m: Msgs, t: int, d: int, kw: dict[str, Any]) -> list[tuple[int, str, Any]]:
    color = kw.get("color", "rgb8")
    if color == "jpeg":
        cmsg = m.compressed(t, Path(f.color_path).read_bytes(), "rgb8; jpeg compressed bgr8")
    else:
        rgb = np.asarray(Image.open(f.color_path).convert("RGB"))
        cmsg = m.image(t, rgb[:, :, ::-1] if color == "bgr8" else rgb, kw.get("color_encoding", color))
    raw = np.asarray(Image.open(f.depth_path)).astype(np.uint16)
    depth_enc = kw.get("depth", "16UC1")
    dmsg = (
        m.image(d, (raw / 1000.0).astype(np.float32), "32FC1") if depth_enc == "32FC1" else m.image(d, raw, depth_enc)
    )
    out = [(t, COLOR, cmsg), (d, DEPTH, dmsg), (t, CINFO, m.info(t, sc.color_intrinsics))]
    if kw.get("depth_info", True):
        out.append((d, DINFO, m.info(d, sc.depth_intrinsics)))
    if kw.get("instance", True) and f.instance_path is not None:
        ids = np.asarray(Image.open(f.instance_path)).astype(np.uint16)
        out.append((t, INSTANCE, m.image(t, ids, "16UC1")))
    return out


TYPES = {
    COLOR: "sensor_msgs/msg/Image",
    DEPTH: "sensor_msgs/msg/Image",
    INSTANCE: "sensor_msgs/msg/Image",
    CINFO: "sensor_msgs/msg/CameraInfo",
    DINFO: "sensor_msgs/msg/CameraInfo",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/odom": "nav_msgs/msg/Odometry",
    ANNOTATIONS: "std_msgs/msg/String",
}


def write_bag(scene_dir: Path, out: Path, storage: str = "sqlite3", **kw: Any) -> Path:
    """Record ``scene_dir`` into a bag at ``out``: ``storage`` sqlite3 or mcap (ROS 2; ``out`` is the
    bag folder) or ros1 (``out`` ends in .bag). Keywords: see ``record`` and ``_frame_images``."""
    m = Msgs(ros1=storage == "ros1")
    msgs = record(scene_dir, m, **kw)
    if storage == "ros1":
        from rosbags.rosbag1 import Writer as Writer1

        writer: Any = Writer1(out)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(out, version=9, storage_plugin=plugin)
    conns: dict[str, Any] = {}
    with writer:
        for t, topic, msg in msgs:
            if topic not in conns:
                kind = (
                    "sensor_msgs/msg/CompressedImage" if topic == COLOR and kw.get("color") == "jpeg" else TYPES[topic]
                )
                conns[topic] = writer.add_connection(topic, kind, typestore=m.ts)
            writer.write(conns[topic], t, m.serialize(msg))
    return out
