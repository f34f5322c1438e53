"""``finder ingest``: a ROS bag to Finder's native scene, in two passes over the bag.

1. **scan**: header stamps of the colour and depth images, every TF (or odometry) message, the
   first camera info of each camera; then colour and depth are paired by stamp (``pairing``) and
   each pair's pose looked up in the TF tree at the colour stamp (``tf``);
2. **write**: the images of the kept pairs decoded (``images``) and written (``writer``), a pair
   as soon as both its images have been read, so memory stays a few frames.

Each frame's index is its colour image's position in the bag's colour stream (sorted by stamp),
its timestamp the colour stamp in the bag's clock (seconds).
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from finder.errors import SceneError
from finder.ingest.bag import Bag, frame_of, open_bag, stamp_ns
from finder.ingest.images import decode_color, decode_depth, decode_instance
from finder.ingest.pairing import Pairing, pair
from finder.ingest.tf import BODY_TO_OPTICAL, TFTree, parse_mount
from finder.ingest.topics import Topics, choose
from finder.scene.model import GTObject, Intrinsics, Room


@dataclass
class IngestOptions:
    """The options of ``finder ingest`` (see its ``--help``)."""

    color: str | None = None
    depth: str | None = None
    info: str | None = None
    instance: str | None = None
    odom: str | None = None
    frame_id: str | None = None
    world_frame: str | None = None
    camera_in_base: str | None = None
    camera_axes: str = "optical"
    every: int = 1
    max_frames: int | None = None
    tolerance_ms: float = 20.0
    color_format: str = "jpg"
    annotations: Path | None = None
    workers: int = 2


@dataclass
class IngestReport:
    """What an ingest did: the topics, the pairing, the frames written and skipped, the time per stage."""

    source: str
    kind: str
    out: str
    topics: dict[str, Any] = field(default_factory=dict)
    pairing: str = ""
    frames: int = 0
    skipped: dict[str, int] = field(default_factory=dict)
    world_frame: str = ""
    camera_frame: str = ""
    pose_source: str = ""
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    @property
    def fps(self) -> float:
        total = sum(self.timings.values())
        return self.frames / total if total > 0 else 0.0

    def lines(self) -> list[str]:
        out = [f"ingested {self.source} ({self.kind}) into {self.out}: {self.frames} frames"]
        out += [f"  {k}: {v}" for k, v in self.topics.items() if v]
        if self.pairing:
            out.append(f"  pairing: {self.pairing}")
        if self.pose_source:
            out.append(f"  poses: {self.pose_source}, {self.world_frame} -> {self.camera_frame}")
        out += [f"  skipped: {n} ({why})" for why, n in self.skipped.items()]
        stages = ", ".join(f"{k} {v:.2f} s" for k, v in self.timings.items())
        out.append(f"  time: {stages} ({self.fps:.1f} frames/s)")
        return out + [f"warning: {w}" for w in self.warnings]


@dataclass
class _Scan:
    """What the first pass gathers."""

    color_t: list[int] = field(default_factory=list)  # ns, in bag order
    depth_t: list[int] = field(default_factory=list)
    instance_t: list[int] = field(default_factory=list)
    frame_id: str = ""
    infos: dict[str, Any] = field(default_factory=dict)
    tf: TFTree = field(default_factory=TFTree)
    tf_msgs: list[tuple[str, Any]] = field(default_factory=list)
    odom_msgs: list[Any] = field(default_factory=list)


def _scan(bag: Bag, t: Topics) -> _Scan:
    s = _Scan()
    stamps = {t.color: s.color_t, t.depth: s.depth_t}
    if t.instance:
        stamps[t.instance] = s.instance_t
    for topic, _, msg in bag.messages(t.all()):
        if topic in stamps:
            stamps[topic].append(stamp_ns(msg))
            if topic == t.color and not s.frame_id:
                s.frame_id = frame_of(msg)
        elif topic in (t.color_info, t.depth_info):
            s.infos.setdefault(topic, msg)
        elif topic == t.odom:
            s.odom_msgs.append(msg)
        else:
            s.tf_msgs.append((topic, msg))
    return s


def _intrinsics(info: Any, topic: str, size: tuple[int, int]) -> Intrinsics:
    """``CameraInfo``'s K (``k`` in ROS 2, ``K`` in ROS 1), scaled to the images' ``size`` when the
    camera info was calibrated at another resolution."""
    K = np.asarray(getattr(info, "k", None) if hasattr(info, "k") else info.K, dtype=np.float64).reshape(3, 3)
    w, h = int(info.width), int(info.height)
    if K[0, 0] <= 0 or K[1, 1] <= 0 or w <= 0 or h <= 0:
        raise SceneError(
            f"camera info on {topic} has no calibration (K {K.reshape(-1).round(2).tolist()}, {w}x{h})",
            "calibrate the camera (camera_calibration) or name a calibrated topic with --info",
        )
    k = Intrinsics.checked(f"camera info on {topic}", fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2], width=w, height=h)
    return k if (w, h) == size else k.scaled(*size)


def _tree(s: _Scan, t: Topics, opts: IngestOptions, t0: int, camera: str) -> TFTree:
    """The TF tree: an explicit ``--camera-in-base`` first, then odometry, then ``/tf_static`` and (without
    odometry) ``/tf``; a frame keeps the first parent it is given, so the explicit edges win."""
    tree = s.tf
    if opts.camera_in_base:
        if not s.odom_msgs:
            raise SceneError("--camera-in-base needs --odom TOPIC", "name the odometry topic with --odom")
        trans, quat = parse_mount(opts.camera_in_base)
        tree.add(str(s.odom_msgs[0].child_frame_id), camera, 0.0, trans, quat, True)
    for msg in s.odom_msgs:
        tree.add_odometry(msg, t0)
    for topic, msg in s.tf_msgs:  # with odometry, /tf's dynamic transforms give way to it
        static = topic.endswith("tf_static")
        if static or not s.odom_msgs:
            tree.add_message(msg, t0, static)
    if not tree.edges:
        raise SceneError(
            "the bag has no poses: no /tf or /tf_static transforms and no odometry",
            "record /tf and /tf_static, or an odometry topic (then --odom TOPIC)",
        )
    return tree


def _poses(s: _Scan, t: Topics, opts: IngestOptions, times_ns: np.ndarray, report: IngestReport) -> np.ndarray:
    """(N, 4, 4) camera-to-world (NaN where no pose) at the colour stamps of the kept pairs."""
    camera = (opts.frame_id or s.frame_id).lstrip("/")
    if not camera:
        raise SceneError(f"the images on {t.color} name no frame_id", "give the camera frame with --frame-id FRAME")
    t0 = int(times_ns.min())
    tree = _tree(s, t, opts, t0, camera)
    world = (opts.world_frame or "").lstrip("/") or _default_world(tree, camera)
    T, valid = tree.lookup(world, camera, (times_ns - t0) / 1e9, opts.tolerance_ms / 1000.0)
    if opts.camera_axes == "body":
        T = T @ BODY_TO_OPTICAL
    elif opts.camera_axes != "optical":
        raise SceneError(f"--camera-axes {opts.camera_axes!r} is not optical or body", "use optical (REP 103) or body")
    elif "optical" not in camera:
        report.warnings.append(
            f"camera frame {camera!r} is not named as an optical frame; its axes are taken as REP 103 optical "
            "(z forward, x right, y down): pass --camera-axes body if it is a body frame (x forward, z up)"
        )
    report.world_frame, report.camera_frame = world, camera
    report.pose_source = f"odometry {t.odom}" if s.odom_msgs else "tf " + " ".join(t.tf)
    report.warnings += tree.warnings
    T[~valid] = np.nan
    return T


def _default_world(tree: TFTree, camera: str) -> str:
    """REP 105's fixed frames, ``map`` then ``world`` then ``odom``, the first in the camera's tree;
    one in another tree (the chain is broken: ``lookup`` says so) before none; else the camera's root."""
    root = tree.root(camera)
    named: list[str] = [f for f in ("map", "world", "odom") if f in tree.frames]
    return ([f for f in named if tree.root(f) == root] or named or [root])[0]


def _selected(p: Pairing, opts: IngestOptions) -> list[tuple[int, int]]:
    if opts.every < 1 or (opts.max_frames is not None and opts.max_frames < 1):
        raise SceneError("--every and --max-frames must be at least 1", "e.g. --every 3 --max-frames 500")
    return p.pairs[:: opts.every]


@dataclass
class _Wanted:
    """The kept pairs, keyed by colour ordinal, and the partner ordinals that lead back to them."""

    frames: dict[int, tuple[int, float, np.ndarray]]  # colour ordinal -> (frame index, stamp s, pose)
    depth: dict[int, int]  # depth ordinal -> colour ordinal
    instance: dict[int, int]


def _write_pass(bag: Bag, t: Topics, w: _Wanted, writer: Any, report: IngestReport) -> dict[str, float]:
    """Read the kept frames' images, decode them and hand each complete frame to ``writer``."""
    kinds = {name: bag.topics[name].kind for name in (t.color, t.depth, t.instance) if name}
    count = dict.fromkeys(kinds, 0)
    pending: dict[int, dict[str, Any]] = {}
    sizes: dict[str, tuple[int, int]] = {}
    skipped: Counter[str] = Counter()
    left, decode_s, start = len(w.frames), 0.0, time.perf_counter()
    for topic, _, msg in bag.messages(list(kinds)):
        k = count[topic]
        count[topic] += 1
        c = k if topic == t.color else (w.depth if topic == t.depth else w.instance).get(k, -1)
        if c not in w.frames:
            continue
        t1 = time.perf_counter()
        part = pending.setdefault(c, {})
        if topic == t.color:
            part["color"] = decode_color(msg, kinds[topic], topic)
        elif topic == t.depth:
            part["depth"] = decode_depth(msg, kinds[topic], topic)
        else:
            part["instance"] = decode_instance(msg, kinds[topic], topic)
        decode_s += time.perf_counter() - t1
        if len(part) < len(kinds):
            continue
        del pending[c]
        left -= 1
        color, depth = part["color"], part["depth"]
        size = {"color": (color.width, color.height), "depth": (depth.shape[1], depth.shape[0])}
        if (
            sizes.setdefault("color", size["color"]) != size["color"]
            or sizes.setdefault("depth", size["depth"]) != size["depth"]
        ):
            skipped["image size differs from the first frame's"] += 1
        else:
            index, stamp, pose = w.frames[c]
            writer.add(index, stamp, color, depth, pose, part.get("instance"))
        if not left:
            break
    report.skipped.update(skipped)
    report.topics["sizes"] = sizes
    total = time.perf_counter() - start
    return {"read": max(0.0, total - decode_s - writer.wait_s), "decode": decode_s}


def _wanted(p: Pairing, s: _Scan, t: Topics, opts: IngestOptions, report: IngestReport) -> _Wanted:
    color_t = np.asarray(s.color_t, dtype=np.int64)
    rank = np.empty(len(color_t), np.int64)
    rank[np.argsort(color_t, kind="stable")] = np.arange(len(color_t))
    pairs = _selected(p, opts)
    times = color_t[[c for c, _ in pairs]]
    poses = _poses(s, t, opts, times, report)
    ok = np.isfinite(poses).all(axis=(1, 2))
    if not ok.any():
        raise SceneError(
            f"no image has a pose: the transforms {report.world_frame} -> {report.camera_frame} do not cover the "
            f"image stamps (within {opts.tolerance_ms:g} ms)",
            "record /tf for the whole recording, or check that the images and TF share one clock",
        )
    if (~ok).sum():
        report.skipped["no transform at the image stamp"] = int((~ok).sum())
    kept = [(pc, pose) for pc, pose, good in zip(pairs, poses, ok) if good][: opts.max_frames]
    frames = {c: (int(rank[c]), int(color_t[c]) / 1e9, pose) for (c, _), pose in kept}
    inst: dict[int, int] = {}
    if t.instance:
        ip = pair(color_t / 1e9, np.asarray(s.instance_t, np.int64) / 1e9, opts.tolerance_ms, t.color, t.instance)
        inst = {i: c for c, i in ip.pairs if c in frames}
        missing = [c for c in frames if c not in set(inst.values())]
        for c in missing:
            del frames[c]
        if missing:
            report.skipped["no instance image within tolerance"] = len(missing)
    return _Wanted(frames, {d: c for (c, d), _ in kept if c in frames}, inst)


def _annotations(path: Path | None, bag: Bag) -> dict[str, Any]:
    """Rooms, objects, instance labels and metadata of a native ``scene.json``: the ``--annotations``
    file, else the bag's ``/finder/annotations`` message (a ``std_msgs/String``), else none."""
    from finder.ingest.topics import ANNOTATIONS
    from finder.scene.formats._common import loads_scene_json, read_json_object

    if path is not None:
        p = Path(path)
        meta, source = read_json_object(p / "scene.json" if p.is_dir() else p), f"--annotations {p}"
    elif ANNOTATIONS in bag.topics and bag.topics[ANNOTATIONS].kind == "String":
        msg = next((m for _, _, m in bag.messages([ANNOTATIONS])), None)
        if msg is None:
            return {}
        meta, source = loads_scene_json(str(msg.data), ANNOTATIONS, "publish a native scene.json"), ANNOTATIONS
    else:
        return {}
    try:
        return {
            "rooms": [Room(**r) for r in meta.get("rooms", [])],
            "objects": [GTObject(**o) for o in meta.get("objects", [])],
            "instance_labels": {int(k): str(v) for k, v in meta.get("instance_labels", {}).items()},
            "metadata": dict(meta.get("metadata", {})),
        }
    except (TypeError, ValueError, AttributeError) as e:
        raise SceneError(
            f"{source}: not a native scene.json ({e})", "give the rooms, objects and labels of a native scene.json"
        ) from None


@dataclass
class Plan:
    """What the first pass decided: the topics, what it gathered, the frames to write, the ground truth."""

    topics: Topics
    scan: _Scan
    wanted: _Wanted
    sidecar: dict[str, Any]


def plan(bag: Bag, opts: IngestOptions, report: IngestReport) -> Plan:
    """The first pass over ``bag``: topics, stamps, TF; pairs and their poses (``report`` gets the counts)."""
    start = time.perf_counter()
    sidecar = _annotations(opts.annotations, bag)
    t = choose(bag.topics, color=opts.color, depth=opts.depth, info=opts.info, instance=opts.instance, odom=opts.odom)
    if t.color == t.depth:
        raise SceneError(f"--color and --depth name the same topic {t.color}", "name two topics")
    if t.color_info is None:
        raise SceneError(
            "the bag has no sensor_msgs/CameraInfo topic", "record the camera's camera_info with its images"
        )
    report.topics = {k: v for k, v in vars(t).items() if k != "tf"}
    s = _scan(bag, t)
    scanned = time.perf_counter()
    ct, dt = np.asarray(s.color_t, np.int64) / 1e9, np.asarray(s.depth_t, np.int64) / 1e9
    p = pair(ct, dt, opts.tolerance_ms, t.color, t.depth)
    report.pairing = p.summary()
    wanted = _wanted(p, s, t, opts, report)
    report.timings.update({"scan": scanned - start, "pair+pose": time.perf_counter() - scanned})
    return Plan(t, s, wanted, sidecar)


def write_frames(bag: Bag, pl: Plan, writer: Any, report: IngestReport) -> None:
    """The second pass: the planned frames' images read, decoded and handed to ``writer`` (waited for)."""
    try:
        report.timings.update(_write_pass(bag, pl.topics, pl.wanted, writer, report))
        writer.close()
    finally:
        writer.pool.shutdown(wait=True, cancel_futures=True)


def ingest_bag(bag_path: Path | str, out: Path | str, opts: IngestOptions | None = None) -> IngestReport:
    """Ingest the bag at ``bag_path`` into the native scene folder ``out`` (empty or new)."""
    from finder.ingest.writer import SceneWriter, prepare_out

    opts = opts or IngestOptions()
    with open_bag(bag_path) as bag:
        report = IngestReport(str(bag_path), bag.kind, str(out))
        pl = plan(bag, opts, report)
        root = prepare_out(Path(out))
        report.out = str(root)
        writer = SceneWriter(root, opts.color_format, opts.workers)
        write_frames(bag, pl, writer, report)
    if not writer.frames:
        raise SceneError(f"no frame of {bag_path} could be written", "see the skipped reasons above")
    t1 = time.perf_counter()
    t, s, sizes = pl.topics, pl.scan, report.topics.pop("sizes")
    assert t.color_info is not None
    color_k = _intrinsics(s.infos[t.color_info], t.color_info, sizes["color"])
    dinfo = t.depth_info if t.depth_info in s.infos else t.color_info
    depth_k = _intrinsics(s.infos[dinfo], dinfo, sizes["depth"])
    sidecar = dict(pl.sidecar)
    meta = {**sidecar.pop("metadata", {}), "ingest": {"source": str(bag_path), "kind": bag.kind, **report.topics}}
    meta["ingest"].update(world_frame=report.world_frame, camera_frame=report.camera_frame, poses=report.pose_source)
    name = Path(bag_path).stem if Path(bag_path).is_file() else Path(bag_path).name
    writer.finish(name, color_k, depth_k, depth_scale=1000.0, metadata=meta, **sidecar)
    report.frames = len(writer.frames)
    report.timings["write"] = writer.wait_s + (time.perf_counter() - t1)
    return report
