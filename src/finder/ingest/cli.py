"""``finder ingest BAG --out SCENE_DIR``: a ROS bag or a Record3D export as a native scene."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Optional

import typer

from finder.errors import ConfigError


def ingest(
    bag: Path = typer.Argument(..., help="ROS 2 bag folder, .db3 or .mcap file, ROS 1 .bag, or a Record3D export."),
    out: Optional[Path] = typer.Option(None, "--out", help="Scene folder to write (new or empty)."),
    list_topics: bool = typer.Option(False, "--list", help="List the bag's topics, types and message counts."),
    color: Optional[str] = typer.Option(None, "--color", help="Colour image topic (default: found by type)."),
    depth: Optional[str] = typer.Option(None, "--depth", help="Depth image topic (16UC1 mm or 32FC1 m)."),
    info: Optional[str] = typer.Option(None, "--info", help="Colour CameraInfo topic (default: beside --color)."),
    frame_id: Optional[str] = typer.Option(None, "--frame-id", help="Camera frame (default: the header's)."),
    world_frame: Optional[str] = typer.Option(
        None, "--world-frame", help="World frame (default: map, world or odom, the first in the camera's TF tree)."
    ),
    odom: Optional[str] = typer.Option(None, "--odom", help="nav_msgs/Odometry topic for poses instead of /tf."),
    camera_in_base: Optional[str] = typer.Option(
        None, "--camera-in-base", help="'x y z qx qy qz qw': the camera in the odometry child frame (else /tf_static)."
    ),
    camera_axes: str = typer.Option(
        "optical", "--camera-axes", help="optical (REP 103: z forward, y down) or body (x forward, z up)."
    ),
    every: int = typer.Option(1, "--every", help="Keep every N-th colour/depth pair."),
    max_frames: Optional[int] = typer.Option(None, "--max-frames", help="Write at most N frames."),
    tolerance_ms: float = typer.Option(20.0, "--tolerance-ms", help="Colour/depth (and TF) stamp tolerance, ms."),
    instance: Optional[str] = typer.Option(
        None, "--instance", help="Instance-id image topic (synthetic or annotated recordings)."
    ),
    annotations: Optional[Path] = typer.Option(
        None, "--annotations", help="A native scene.json whose rooms, objects and labels the scene gets."
    ),
    color_format: str = typer.Option("jpg", "--color-format", help="jpg or png for raw colour images."),
    workers: int = typer.Option(2, "--workers", help="Image encoding threads."),
    follow: bool = typer.Option(
        False, "--follow", help="Keep adding the frames of a bag still being recorded (ROS 2 sqlite3); Ctrl-C stops."
    ),
    poll: float = typer.Option(1.0, "--poll", help="With --follow: seconds between looks at the bag."),
    as_json: bool = typer.Option(False, "--json", help="Print the report (or the topic list) as JSON."),
) -> None:
    """Ingest a ROS 1 / ROS 2 bag (sqlite3 or MCAP) or a Record3D export into Finder's native scene."""
    from finder.ingest import is_record3d

    if list_topics:
        _list(bag, as_json)
        return
    if out is None:
        raise ConfigError("finder ingest needs --out SCENE_DIR", "e.g. finder ingest run.bag --out scenes/run")
    if tolerance_ms < 0 or workers < 1:
        raise ConfigError("--tolerance-ms must be >= 0 and --workers >= 1", "e.g. --tolerance-ms 20 --workers 2")
    if is_record3d(bag):
        from finder.ingest.record3d import ingest_record3d

        if follow:
            raise ConfigError("--follow reads ROS bags being recorded, not a Record3D export", "drop --follow")
        report = ingest_record3d(bag, out, every=every, max_frames=max_frames)
    else:
        from finder.ingest.pipeline import IngestOptions, ingest_bag

        opts = IngestOptions(
            color, depth, info, instance, odom, frame_id, world_frame, camera_in_base, camera_axes,
            every, max_frames, tolerance_ms, color_format, annotations, workers,
        )  # fmt: skip
        if follow:
            from finder.ingest.follow import follow_bag

            if poll <= 0:
                raise ConfigError("--poll must be > 0 seconds", "e.g. --poll 1")
            follow_bag(bag, out, opts, poll=poll, say=lambda line: typer.echo(line, err=line.startswith("warning:")))
            return
        report = ingest_bag(bag, out, opts)
    if as_json:
        typer.echo(json.dumps({**asdict(report), "fps": round(report.fps, 2), "status": "ok"}, indent=1))
        return
    for line in report.lines():
        typer.echo(line, err=line.startswith("warning:"))


def _list(bag: Path, as_json: bool) -> None:
    from finder.ingest.bag import list_topics

    kind, topics = list_topics(bag)
    if as_json:
        rows = [{"topic": t.name, "type": t.msgtype, "count": t.count} for t in topics]
        typer.echo(json.dumps({"bag": str(bag), "kind": kind, "topics": rows}, indent=1))
        return
    typer.echo(f"{bag} ({kind}): {len(topics)} topics")
    width = max((len(t.name) for t in topics), default=5)
    for t in topics:
        typer.echo(f"  {t.name:<{width}}  {t.msgtype:<34} {t.count:>8}")


def register(app: typer.Typer) -> None:
    app.command("ingest")(ingest)
