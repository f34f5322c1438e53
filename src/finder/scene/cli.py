"""``finder scene ...`` commands."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import typer

from finder.errors import SceneError

app = typer.Typer(no_args_is_help=True)

QUICK_SAMPLE = 20  # frames whose images `--quick` reads


def trajectory_length(poses: np.ndarray) -> float:
    """Sum of camera displacements between consecutive frames, metres."""
    if len(poses) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1).sum())


def _intrinsics_dict(k: Any) -> dict[str, Any]:
    return {
        "width": k.width,
        "height": k.height,
        "fx": round(k.fx, 3),
        "fy": round(k.fy, 3),
        "cx": round(k.cx, 3),
        "cy": round(k.cy, 3),
        "hfov_deg": round(k.hfov_deg, 2),
    }


def summarize(scene: Any, report: Any) -> dict[str, Any]:
    """The facts `finder scene check` prints, as a JSON-ready dict."""
    usable = [f for f in scene.frames if f.index not in {s.index for s in report.skipped}]
    poses = np.stack([f.pose for f in sorted(usable, key=lambda f: f.index)]) if usable else np.zeros((0, 4, 4))
    return {
        "name": scene.name,
        "path": str(scene.root),
        "format": scene.source_format,
        "frames": {"total": report.total, "usable": report.usable, "checked": report.checked},
        "color": _intrinsics_dict(scene.color_intrinsics),
        "depth": _intrinsics_dict(scene.depth_intrinsics),
        "depth_scale": scene.depth_scale,
        "depth_m": report.depth_percentiles,
        "trajectory_m": round(trajectory_length(poses), 3),
        "up_axis": scene.up_axis or "unknown",
        "rooms": [{"name": r.name, "floor": r.floor} for r in scene.rooms],
        "objects": len(scene.objects),
        "instance_masks": scene.has_instances,
        "skipped": report.reason_counts,
        "warnings": report.warnings,
        "skipped_frames": report.to_dict()["skipped_frames"],
    }


def _print_table(s: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    def cam(c: dict[str, Any]) -> str:
        return (
            f"{c['width']}x{c['height']}  fx {c['fx']:g} fy {c['fy']:g} cx {c['cx']:g} cy {c['cy']:g}"
            f"  hfov {c['hfov_deg']:.1f} deg"
        )

    t = Table(title=f"scene {s['name']} ({s['format']})", show_header=False)
    t.add_column("field", style="bold")
    t.add_column("value", overflow="fold")
    fr = s["frames"]
    t.add_row("path", s["path"])
    t.add_row("frames", f"{fr['usable']} usable of {fr['total']} (images read for {fr['checked']})")
    t.add_row("colour", cam(s["color"]))
    t.add_row("depth", cam(s["depth"]))
    t.add_row("depth scale", f"{s['depth_scale']:g} units per metre")
    d = s["depth_m"]
    t.add_row("depth range", f"p5 {d['p5']:.2f} m  median {d['p50']:.2f} m  p95 {d['p95']:.2f} m" if d else "n/a")
    t.add_row("trajectory", f"{s['trajectory_m']:.2f} m")
    t.add_row("world up", s["up_axis"])
    t.add_row("rooms", ", ".join(f"{r['name']} (floor {r['floor']})" for r in s["rooms"]) or "none")
    t.add_row("objects", str(s["objects"]))
    t.add_row("instance masks", "yes" if s["instance_masks"] else "no")
    t.add_row("skipped", "; ".join(f"{r}: {n}" for r, n in s["skipped"].items()) or "none")
    console = Console(soft_wrap=False)
    console.print(t)
    for w in s["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {w}", markup=True, highlight=False)


def _fail_with_report(summary: dict[str, Any], err: SceneError) -> None:
    """``--json`` on an unusable scene: one JSON document, the full report plus the error; the
    error line on stderr as ``finder.cli`` writes it; exit 2."""
    typer.echo(
        json.dumps(
            {**summary, "status": "error", "error": {"message": err.message, "fix": err.fix, "exit_code": 2}}, indent=1
        )
    )
    typer.secho(f"error: {err.message}", fg="red", err=True)
    typer.echo(f"  fix: {err.fix}", err=True)
    raise typer.Exit(2)


@app.command("check")
def check(
    path: Path = typer.Argument(..., help="Scene folder."),
    fmt: str = typer.Option(
        "auto", "--format", help="auto, native, scannet, posed_images, replica, tum (or a plugin's name)."
    ),
    quick: bool = typer.Option(
        False,
        "--quick",
        help=f"Read the images of {QUICK_SAMPLE} evenly spaced frames "
        "instead of all (index checks still cover every frame).",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    allow_outside_paths: bool = typer.Option(
        False, "--allow-outside-paths", help="Accept frame files that resolve outside the scene folder."
    ),
) -> None:
    """Load a scene, read its frames and report what is usable, skipped and suspicious."""
    from finder.scene import open_scene
    from finder.scene.validate import check_frames, no_usable_frames

    scene = open_scene(path, fmt, allow_outside_paths=allow_outside_paths)
    report = check_frames(scene, sample=QUICK_SAMPLE if quick else None)
    summary = summarize(scene, report)
    if not report.ok:
        err = no_usable_frames(
            path,
            report.skipped,
            "the report's skipped_frames list each frame's problem"
            if as_json
            else "run with --json to list each frame's problem",
        )
        if as_json:  # JSON consumers get the per-frame reasons even when the scene is unusable
            _fail_with_report(summary, err)
        raise err
    if as_json:
        typer.echo(json.dumps({**summary, "status": "ok"}, indent=1))
    else:
        _print_table(summary)
