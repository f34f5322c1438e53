"""How fast ``finder ingest`` turns a bag into a native scene (decode, pair, pose lookup, write).

Target (issue 30): at least 30 frames/s of 640x480 RGB-D on 2 cores. The script writes a synthetic
ROS 2 bag with ``rosbags`` (``--frames`` colour images, raw ``rgb8`` or JPEG ``CompressedImage``, 16UC1
depth 4 ms after each, camera info, ``/tf`` at the image rate and the camera mount on ``/tf_static``),
ingests it with ``finder.ingest.pipeline.ingest_bag`` and prints each stage's time and frames/s:

- scan: the first pass (header stamps, TF, camera info);
- pair+pose: pairing by stamp, the TF chain looked up and interpolated at every colour stamp;
- read, decode: the second pass's reading and the image decoding, in the main thread;
- write: the main thread waiting for the encoding threads, plus the index;
- encode (worker time): what the threads spent encoding, summed over them.

    python benchmarks/bench_ingest.py [--frames 300] [--storage sqlite3|mcap] [--color raw|jpeg] [--workers 2]
"""

from __future__ import annotations

import argparse
import io
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image


def _images(n: int, w: int, h: int, seed: int = 0) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """A few textured colour images and smooth noisy depth images (cycled over the frames)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    colors, depths = [], []
    for k in range(min(n, 8)):
        base = np.stack([(xx + 9 * k) // 3 % 256, (yy + 5 * k) // 2 % 256, (xx + yy) // 5 % 256], axis=-1)
        colors.append(np.clip(base + rng.integers(0, 12, base.shape), 0, 255).astype(np.uint8))
        d = 1500 + 600 * np.sin((xx + 20 * k) / 60.0) + 300 * np.cos(yy / 45.0) + rng.integers(0, 6, xx.shape)
        d[rng.random(d.shape) < 0.02] = 0  # holes, as a real sensor has
        depths.append(d.astype(np.uint16))
    return colors, depths


def write_bag(path: Path, n: int, storage: str, color: str, w: int = 640, h: int = 480) -> float:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    colors, depths = _images(n, w, h)
    jpegs = []
    for c in colors:
        buf = io.BytesIO()
        Image.fromarray(c).save(buf, format="JPEG", quality=90)
        jpegs.append(np.frombuffer(buf.getvalue(), np.uint8))

    def header(t: int, frame: str):
        return T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9), frame_id=frame
        )

    def tf(t: int, parent: str, child: str, x: float, q=(0.0, 0.0, 0.0, 1.0)):
        g = T
        tr = g["geometry_msgs/msg/Transform"](
            translation=g["geometry_msgs/msg/Vector3"](x=x, y=0.1 * x, z=0.0),
            rotation=g["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        )
        ts_ = g["geometry_msgs/msg/TransformStamped"](header=header(t, parent), child_frame_id=child, transform=tr)
        return g["tf2_msgs/msg/TFMessage"](transforms=[ts_])

    K = np.array([525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1])
    roi = T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    start = time.perf_counter()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as wr:
        ckind = "sensor_msgs/msg/CompressedImage" if color == "jpeg" else "sensor_msgs/msg/Image"
        c = {name: wr.add_connection(name, kind, typestore=ts) for name, kind in [
            ("/camera/color/image_raw", ckind), ("/camera/depth/image_raw", "sensor_msgs/msg/Image"),
            ("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo"), ("/tf", "tf2_msgs/msg/TFMessage"),
            ("/tf_static", "tf2_msgs/msg/TFMessage")]}  # fmt: skip
        t0 = 1_700_000_000 * 10**9
        mount = tf(t0, "base_link", "camera_color_optical_frame", 0.2, (-0.5, 0.5, -0.5, 0.5))
        wr.write(c["/tf_static"], t0, ts.serialize_cdr(mount, "tf2_msgs/msg/TFMessage"))
        for i in range(n):
            t = t0 + i * 33_333_333
            k = i % len(colors)
            wr.write(
                c["/tf"],
                t - 1_000_000,
                ts.serialize_cdr(tf(t - 1_000_000, "odom", "base_link", 0.01 * i), "tf2_msgs/msg/TFMessage"),
            )
            if color == "jpeg":
                cm = T["sensor_msgs/msg/CompressedImage"](
                    header=header(t, "camera_color_optical_frame"), format="jpeg", data=jpegs[k]
                )
            else:
                cm = T["sensor_msgs/msg/Image"](header=header(t, "camera_color_optical_frame"), height=h, width=w,
                                                encoding="rgb8", is_bigendian=0, step=3 * w, data=colors[k].reshape(-1))  # fmt: skip
            wr.write(c["/camera/color/image_raw"], t, ts.serialize_cdr(cm, ckind))
            dm = T["sensor_msgs/msg/Image"](header=header(t + 4_000_000, "camera_color_optical_frame"), height=h, width=w,
                                            encoding="16UC1", is_bigendian=0, step=2 * w, data=depths[k].view(np.uint8).reshape(-1))  # fmt: skip
            wr.write(c["/camera/depth/image_raw"], t + 4_000_000, ts.serialize_cdr(dm, "sensor_msgs/msg/Image"))
            info = T["sensor_msgs/msg/CameraInfo"](header=header(t, "camera_color_optical_frame"), height=h, width=w,
                                                   distortion_model="plumb_bob", d=np.zeros(5), k=K, r=np.eye(3).reshape(-1),
                                                   p=np.zeros(12), binning_x=0, binning_y=0, roi=roi)  # fmt: skip
            wr.write(c["/camera/color/camera_info"], t, ts.serialize_cdr(info, "sensor_msgs/msg/CameraInfo"))
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--storage", choices=["sqlite3", "mcap"], default="sqlite3")
    ap.add_argument("--color", choices=["raw", "jpeg"], default="raw")
    ap.add_argument("--color-format", choices=["jpg", "png"], default="jpg", help="how raw colour is written")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from finder.ingest.pipeline import IngestOptions, ingest_bag

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bench"
        wrote = write_bag(bag, args.frames, args.storage, args.color)
        size = sum(f.stat().st_size for f in bag.iterdir()) / 2**20
        print(
            f"bag: {args.frames} frames 640x480, {args.storage}, colour {args.color}, {size:.0f} MiB (written in {wrote:.1f} s)"
        )
        start, cpu = time.perf_counter(), time.process_time()
        report = ingest_bag(
            bag, Path(tmp) / "scene", IngestOptions(workers=args.workers, color_format=args.color_format)
        )
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"ingest on {cores} cores, {args.workers} encoding threads, raw colour as {args.color_format}:")
    for stage, s in report.timings.items():
        print(f"  {stage:<10} {s:7.2f} s  {report.frames / s if s > 0 else float('inf'):9.1f} frames/s")
    print(f"  total      {wall:7.2f} s  {report.frames / wall:9.1f} frames/s  ({report.frames} frames; target >= 30)")
    print(
        f"  cpu        {cpu:7.2f} s  {report.frames / cpu:9.1f} frames per CPU-second (all threads; load {os.getloadavg()[0]:.1f})"
    )
    print(f"  {report.pairing}")


if __name__ == "__main__":
    main()
