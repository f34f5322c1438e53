"""A robot's own recordings as Finder scenes: ROS 1 / ROS 2 bags and Record3D exports.

``finder ingest BAG --out SCENE_DIR`` reads a bag with the pure-Python ``rosbags`` library (the
``ros`` extra; no ROS install) and writes Finder's native scene (``finder.scene.native``), which
``finder scene check`` passes. The stages, one module each:

- ``bag``: opening a bag (ROS 2 folder with ``metadata.yaml``, a bare ``.db3`` or ``.mcap``, a ROS 1
  ``.bag``), listing its topics, reading messages, with errors naming the file;
- ``topics``: colour, depth, camera-info and odometry topics found by message type when not named;
- ``images``: ``sensor_msgs/Image`` and ``CompressedImage`` decoded to arrays (colour RGB, depth mm);
- ``pairing``: colour and depth paired by header stamp within a tolerance;
- ``tf``: poses from the TF tree (``/tf``, ``/tf_static``) or odometry, interpolated at the image stamp;
- ``writer``: the native scene's images and index;
- ``pipeline``: the whole ingest and its report; ``follow``: a bag still being recorded (``--follow``);
  ``record3d``: Record3D exports; ``cache``: a bag given to ``finder find --scene`` ingested once into
  a cache folder keyed by its content hash; ``png``: the fast PNG encoder the writer uses.

Conventions (REP 103 / REP 105): the camera's pose is the TF transform from the world frame (by
default the root of the camera's TF tree, e.g. ``map`` or ``odom``) to the frame named in the
image header's ``frame_id``. ROS optical frames (``*_optical_frame``) have z forward, x right, y
down, which is exactly Finder's native camera convention (OpenCV axes), so such a pose is used as
it is; a header naming a body frame (x forward, y left, z up) needs ``--camera-axes body``, which
applies the fixed rotation from body to optical axes. ROS world frames are z-up, as Finder's native
scenes promise. Timestamps are the header stamps in the bag's clock, in seconds.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["is_bag", "is_record3d"]


def is_bag(path: Path | str) -> bool:
    """Whether ``path`` is a ROS bag: a ROS 2 folder (``metadata.yaml`` beside ``.db3``/``.mcap``
    files), a bare ``.db3`` or ``.mcap`` file, or a ROS 1 ``.bag`` file (no file is parsed)."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file() and any(p.glob("*.db3")) | any(p.glob("*.mcap"))
    return p.is_file() and p.suffix in (".db3", ".mcap", ".bag")


def is_record3d(path: Path | str) -> bool:
    """Whether ``path`` is a Record3D export that ``finder ingest`` reads (see ``finder.ingest.record3d``)."""
    from finder.ingest.record3d import detect

    return detect(Path(path))
