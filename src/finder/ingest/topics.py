"""Which topics of a bag hold colour, depth, camera info, poses: named, or found by message type.

Message types say a topic holds images (``sensor_msgs/Image`` or ``CompressedImage``), camera info,
TF or odometry; only names tell colour from depth, so among the image topics those whose name says
``depth`` are depth and the others colour, leaving out infrared, instance and confidence streams.
When that leaves more than one candidate, an image transport's copy (``.../compressed``) gives way
to the raw topic and a depth registered to colour (``aligned_depth_to_color``, ``registered``) to the
others; anything still ambiguous is an error naming the candidates and the option that picks one.
Camera info goes with the image topic in the same namespace (``/camera/color/camera_info`` with
``/camera/color/image_raw``). Ground truth of a synthetic or annotated recording, when the bag holds
it: instance ids on the one image topic whose name says ``instance``, and a native ``scene.json``
(rooms, objects, instance labels) as a ``std_msgs/String`` on ``ANNOTATIONS``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from finder.errors import SceneError
from finder.ingest.bag import TopicInfo

IMAGE_KINDS = ("Image", "CompressedImage")
NOT_COLOR = ("depth", "infra", "/ir", "instance", "mask", "confidence", "segment", "disparity")
ANNOTATIONS = "/finder/annotations"
TRANSPORTS = ("/compressed", "/compressedDepth", "/theora", "/zstd")


@dataclass
class Topics:
    """The topics one ingest reads (``None``: not in the bag or not wanted)."""

    color: str
    depth: str
    color_info: str | None
    depth_info: str | None
    instance: str | None = None
    odom: str | None = None
    tf: list[str] = field(default_factory=list)

    def all(self) -> list[str]:
        named = [self.color, self.depth, self.color_info, self.depth_info, self.instance, self.odom]
        return [t for t in named if t] + self.tf


def namespace(topic: str) -> str:
    """``/camera/color/image_raw/compressed`` -> ``/camera/color`` (the camera's own namespace)."""
    for suffix in TRANSPORTS:
        if topic.endswith(suffix):
            topic = topic[: -len(suffix)]
    return topic.rsplit("/", 1)[0]


def _base(topic: str) -> str:
    return next((topic[: -len(s)] for s in TRANSPORTS if topic.endswith(s)), topic)


def _prefer(cands: list[str], marks: tuple[str, ...] = ()) -> list[str]:
    """Raw over its transports' copies, then (for depth) a registered depth over the others."""
    raw = [t for t in cands if _base(t) == t or _base(t) not in cands]
    marked = [t for t in raw if any(m in t for m in marks)]
    return marked if len(marked) == 1 else raw


def _check_named(topics: dict[str, TopicInfo], name: str, option: str, kinds: tuple[str, ...]) -> str:
    if name not in topics:
        known = ", ".join(t for t, i in sorted(topics.items()) if i.kind in kinds) or "none"
        raise SceneError(f"{option} {name}: no such topic in the bag", f"topics of that type: {known}")
    if topics[name].kind not in kinds:
        raise SceneError(
            f"{option} {name} holds {topics[name].msgtype}, not {' or '.join(kinds)}",
            "run `finder ingest BAG --list` for the topics and their types",
        )
    return name


def _one(cands: list[str], what: str, option: str, images: list[str]) -> str:
    if len(cands) == 1:
        return cands[0]
    if not cands:
        listed = ", ".join(images) or "none"
        raise SceneError(
            f"the bag has no {what} image topic (sensor_msgs/Image or CompressedImage; image topics: {listed})",
            f"record the camera's {what} images, or name the topic with {option} TOPIC",
        )
    raise SceneError(
        f"the bag has {len(cands)} {what} image topics: {', '.join(cands)}", f"pick one with {option} TOPIC"
    )


def _info_for(image: str, infos: list[str]) -> str | None:
    same = [t for t in infos if namespace(t) == namespace(image)]
    if len(same) == 1:
        return same[0]
    return infos[0] if len(infos) == 1 else None


def choose(
    topics: dict[str, TopicInfo],
    *,
    color: str | None = None,
    depth: str | None = None,
    info: str | None = None,
    instance: str | None = None,
    odom: str | None = None,
) -> Topics:
    """The topics to ingest: the named ones (checked) and the rest found by type (see module docstring)."""
    images = sorted(t for t, i in topics.items() if i.kind in IMAGE_KINDS and i.count > 0)
    if color is not None:
        color = _check_named(topics, color, "--color", IMAGE_KINDS)
    else:
        cands = [t for t in images if not any(w in t.lower() for w in NOT_COLOR)]
        color = _one(_prefer(cands), "colour", "--color", images)
    if depth is not None:
        depth = _check_named(topics, depth, "--depth", IMAGE_KINDS)
    else:
        cands = [t for t in images if "depth" in t.lower() and t != color]
        depth = _one(_prefer(cands, ("aligned", "registered")), "depth", "--depth", images)
    infos = sorted(t for t, i in topics.items() if i.kind == "CameraInfo" and i.count > 0)
    if info is not None:
        info = _check_named(topics, info, "--info", ("CameraInfo",))
    else:
        info = _info_for(color, infos)
        if info is None and infos:
            raise SceneError(
                f"the bag has {len(infos)} camera info topics and none is beside {color}: {', '.join(infos)}",
                "pick the colour camera's with --info TOPIC",
            )
    depth_info = next((t for t in infos if namespace(t) == namespace(depth) and t != info), None)
    if instance is not None:
        instance = _check_named(topics, instance, "--instance", IMAGE_KINDS)
    elif len(found := [t for t in images if "instance" in t.lower() and t not in (color, depth)]) == 1:
        instance = found[0]  # a simulator's ground-truth instance ids
    if odom is not None:
        odom = _check_named(topics, odom, "--odom", ("Odometry",))
    tf = sorted(t for t, i in topics.items() if i.kind == "TFMessage")
    return Topics(color, depth, info, depth_info, instance, odom, tf)
