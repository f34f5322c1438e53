"""``generate_scene``: a synthetic household recording in Finder's native scene format.

Pipeline: layout (rooms, doors, walls) -> furniture -> small objects -> camera tour ->
Embree rendering of every frame (a process pool; each frame draws its own RNG from the
seed, so output does not depend on the number of workers) -> ``scene.json`` +
``frames.jsonl``. Each stage has its own RNG stream derived from the seed, so changing,
say, the frame count leaves the apartment and its objects unchanged. The same seed and
spec give byte-identical files.

Render jobs and index records are made as the workers and the writer consume them, so a
recording of 100,000 frames holds no job or frame object per frame (``finder.world.days.long_day``
records a robot's day instead: the frames spread over several visits). At 80x60 a frame costs about
3-5 ms on one core (4,000 frames took 13-20 s with 2 workers on a shared machine), so 100,000
frames take some 6-10 minutes on 2 cores, and 1.2 GB of disk.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import os
import re
from collections.abc import Iterable, Iterator, Sized
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from finder.progress import ProgressArg, Task, as_reporter
from finder.scene.imageio import write_color, write_depth, write_instance
from finder.scene.model import Frame, GTObject, Intrinsics, Room
from finder.scene.native import write_scene_index

if TYPE_CHECKING:  # the mesh side needs trimesh/embreex (the "world" extra); import it only when used
    from finder.world.scenes.furniture import Placed
    from finder.world.scenes.layout import Apartment
    from finder.world.scenes.render import SceneMesh
    from finder.world.scenes.trajectory import CameraFrame

GENERATOR_VERSION = 1
DEPTH_SCALE = 1000.0
MAX_FRAMES = 200_000  # per recording: a robot's day at low resolution (``long_day``)


class WorldSpec(BaseModel):
    """The knobs of a generated scene (everything that changes its content)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    rooms: int = Field(6, ge=2, le=12, description="rooms in the apartment (over all floors)")
    floors: Literal[1, 2] = 1
    frames: int = Field(300, ge=1, le=MAX_FRAMES)
    width: int = Field(640, ge=16, le=4096)
    height: int = Field(480, ge=16, le=4096)
    hfov_deg: float = Field(80.0, gt=20.0, lt=150.0)
    depth_width: int | None = Field(None, ge=16, le=4096, description="depth resolution (default: colour's)")
    depth_height: int | None = Field(None, ge=16, le=4096)
    color_format: Literal["jpg", "png"] = "jpg"
    jpeg_quality: int = Field(90, ge=30, le=100)
    objects_per_room: float = Field(10.0, ge=0.0, le=40.0, description="mean small objects in a 12 m^2 room")
    camera_height: tuple[float, float] = (1.25, 1.55)
    depth_noise: bool = False
    pose_jitter: bool = False
    motion_blur: bool = False


# ---------------------------------------------------------------- frame rendering in workers
_R = None  # per-process renderer (Embree scenes cannot be pickled)


def _init_worker(mesh) -> None:
    global _R
    from finder.world.scenes.render import Renderer

    _R = Renderer(mesh)


def _render_job(job: dict) -> None:
    from finder.world.scenes.render import sensor_depth

    assert _R is not None, "render worker not initialised"
    K, Kd = job["K"], job["Kd"]
    rgb, depth, inst, cos = _R.render(job["pose"], K, job["subposes"])
    if Kd != K:  # depth in its own resolution: cast its own rays, so it stays exact
        g = _R.geometry(job["pose"], Kd)
        depth, cos = g["depth"].astype(np.float32), g["cos"]
    if job["depth_noise"]:
        depth = sensor_depth(depth, cos, np.random.default_rng(job["seed"]))
    write_color(job["color"], rgb, quality=job["quality"])
    write_depth(job["depth"], depth, DEPTH_SCALE)
    write_instance(job["instance"], inst)


def _run_jobs(mesh, jobs: Iterable[dict], workers: int, task: Task, n_jobs: int | None = None) -> None:
    """Render ``jobs`` (an iterable is consumed as the workers go: ``n_jobs`` says how many)."""
    it = iter(jobs)
    first = next(it, None)
    if first is None:
        return
    n = len(jobs) if isinstance(jobs, Sized) else (n_jobs or 0)
    jobs = itertools.chain([first], it)
    if workers <= 1 or n < 4:
        _init_worker(mesh)
        for j in jobs:
            _render_job(j)
            task.advance()
        return
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    with ctx.Pool(workers, initializer=_init_worker, initargs=(mesh,)) as pool:
        for _ in pool.imap_unordered(_render_job, jobs, chunksize=2):
            task.advance()


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------- ground truth
def _mesh_stats(parts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centroid, bbox_min, bbox_max): area-weighted surface centroid - what a depth camera samples."""
    v = np.concatenate([p.mesh.vertices for p in parts])
    areas = np.concatenate([p.mesh.area_faces for p in parts])
    centers = np.concatenate([p.mesh.triangles_center for p in parts])
    c = (centers * areas[:, None]).sum(0) / max(areas.sum(), 1e-12)
    return c, v.min(0), v.max(0)


def _r(a) -> tuple[float, ...]:
    return tuple(round(float(x), 4) for x in a)


def _clean(out: Path) -> None:
    """Remove frame images a previous run left (ours only: NNNNNN.jpg/png), keep anything else."""
    pat = re.compile(r"^\d{6}\.(jpg|png)$")
    for sub in ("color", "depth", "instance"):
        d = out / sub
        if d.is_dir():
            for f in sorted(d.iterdir()):
                if pat.match(f.name):
                    f.unlink()


def _pose_jitter(pose: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A pose perturbed by ~0.4 degrees and ~1 cm, as a tracker's estimate would be."""
    w = rng.normal(0, np.radians(0.4), 3)
    th = np.linalg.norm(w)
    Kx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / max(th, 1e-12)
    R = np.eye(3) + np.sin(th) * Kx + (1 - np.cos(th)) * Kx @ Kx
    out = pose.copy()
    out[:3, :3] = pose[:3, :3] @ R
    out[:3, 3] = pose[:3, 3] + rng.normal(0, 0.01, 3)
    return out


@dataclass
class World:
    """Everything generated for a seed before images are rendered (see ``build_world``)."""

    seed: int
    spec: WorldSpec
    apartment: Apartment
    furniture: list[Placed]
    objects: list[Placed]
    cameras: list[CameraFrame]
    mesh: SceneMesh
    color_K: Intrinsics
    depth_K: Intrinsics
    camera_height: float


def scene_mesh(apt: Apartment, placed: list[Placed]) -> SceneMesh:
    """The render mesh of the apartment's structure and ``placed`` (furniture, objects), lit per room."""
    from finder.world.scenes.layout import CEILING, structure_parts
    from finder.world.scenes.render import build_scene_mesh

    lights = [((r.rect[0] + r.rect[2]) / 2, (r.rect[1] + r.rect[3]) / 2, r.z0 + CEILING - 0.35) for r in apt.rooms]
    room_index = {r.name: i for i, r in enumerate(apt.rooms)}
    items = [(parts, 0, i) for i, parts in enumerate(structure_parts(apt))]
    items += [(p.parts, p.id, room_index[p.room]) for p in placed]
    return build_scene_mesh(items, lights)


def _prepare_out(out_dir: Path | str) -> Path:
    """``out_dir`` resolved, with its image folders, cleared of a previous run's frames."""
    out = Path(out_dir).resolve()
    for sub in ("color", "depth", "instance"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    _clean(out)
    return out


def frame_job(
    out: Path,
    w: World,
    c: CameraFrame,
    index: int,
    *,
    subposes=None,
    recorded: np.ndarray | None = None,
    timestamp: float | None = None,
) -> tuple[dict, Frame]:
    """The render job of camera ``c`` as frame ``index`` of ``out`` and the Frame recorded for it
    (``recorded``: the pose written, default the camera's; ``timestamp`` default the camera's)."""
    spec = w.spec
    stem = f"{index:06d}"
    paths = {
        "color": out / "color" / f"{stem}.{spec.color_format}",
        "depth": out / "depth" / f"{stem}.png",
        "instance": out / "instance" / f"{stem}.png",
    }
    job = {
        "pose": c.pose,
        "subposes": subposes,
        "K": w.color_K,
        "Kd": w.depth_K,
        "depth_noise": spec.depth_noise,
        "seed": [w.seed, 7, index],
        "quality": spec.jpeg_quality,
        **paths,
    }
    frame = Frame(
        index=index,
        color_path=paths["color"],
        depth_path=paths["depth"],
        pose=c.pose if recorded is None else recorded,
        timestamp=c.t if timestamp is None else timestamp,
        instance_path=paths["instance"],
        room=c.room,
        floor=c.floor,
    )
    return job, frame


def gt_object(p: Placed) -> GTObject:
    """The ground truth of a placed object or piece of furniture."""
    cen, lo, hi = _mesh_stats(p.parts)
    return GTObject(
        id=p.id,
        category=p.category,
        attributes=p.attributes,
        room=p.room,
        support=p.support.id if p.support is not None else None,
        support_relation=p.relation,
        centroid=_r(cen),
        bbox_min=_r(lo),
        bbox_max=_r(hi),
        kind=p.kind,
    )


def write_world_index(
    out: Path, w: World, frames: Iterable[Frame], placed: list[Placed], name: str, metadata: dict
) -> None:
    """``scene.json`` + ``frames.jsonl`` of a rendered world: the apartment's rooms, ``placed`` as
    the ground truth objects (in that order) and instance labels."""
    write_scene_index(
        out,
        name=name,
        frames=frames,
        color_intrinsics=w.color_K,
        depth_intrinsics=w.depth_K,
        depth_scale=DEPTH_SCALE,
        rooms=gt_rooms(w.apartment),
        objects=[gt_object(p) for p in placed],
        instance_labels={p.id: p.category for p in placed},
        metadata=metadata,
    )


def gt_rooms(apt: Apartment) -> list[Room]:
    from finder.world.scenes.layout import CEILING

    return [
        Room(name=r.name, floor=r.floor, category=r.category, polygon=r.polygon(), z_range=(r.z0, r.z0 + CEILING))
        for r in apt.rooms
    ]


def build_world(seed: int, spec: WorldSpec | None = None) -> World:
    """Layout, furniture, objects, camera tour and the render mesh for ``seed`` (no files)."""
    from finder.world.scenes.layout import generate_apartment
    from finder.world.scenes.objects import populate
    from finder.world.scenes.recipes import furnish
    from finder.world.scenes.trajectory import plan_frames

    spec = spec or WorldSpec()
    streams = [np.random.default_rng([int(seed), k]) for k in range(5)]
    apt = generate_apartment(spec.rooms, spec.floors, streams[0])
    furniture = furnish(apt, streams[1])
    objects = populate(apt, furniture, spec.objects_per_room, streams[2])
    for i, p in enumerate(furniture + objects, start=1):
        p.id = i
    height = float(streams[3].uniform(*spec.camera_height))
    exposure = 1.0 / 30.0 if spec.motion_blur else 0.0
    cams = plan_frames(apt, furniture, spec.frames, height, streams[3], exposure=exposure)
    mesh = scene_mesh(apt, furniture + objects)
    K = Intrinsics.from_fov(spec.width, spec.height, spec.hfov_deg)
    Kd = K
    if spec.depth_width is not None:
        dh = spec.depth_height or round(spec.depth_width * spec.height / spec.width)
        Kd = Intrinsics.from_fov(spec.depth_width, dh, spec.hfov_deg)
    return World(int(seed), spec, apt, furniture, objects, cams, mesh, K, Kd, height)


def generate_scene(
    seed: int,
    out_dir: Path | str,
    spec: WorldSpec | None = None,
    *,
    workers: int | None = None,
    name: str | None = None,
    progress: ProgressArg = None,
) -> Path:
    """Generate a scene for ``seed`` into ``out_dir`` (created) and return its path.

    ``workers`` (default: all usable cores) only changes speed, never the files. ``progress``
    (a finder.progress.Reporter) counts the frames rendered.
    """
    from finder.world.scenes.layout import FLOOR_HEIGHT, wall_segments

    spec = spec or WorldSpec()
    w = build_world(seed, spec)
    out = _prepare_out(out_dir)

    def recorded(c: CameraFrame) -> np.ndarray:
        return _pose_jitter(c.pose, np.random.default_rng([int(seed), 8, c.index])) if spec.pose_jitter else c.pose

    def made() -> Iterator[tuple[dict, Frame]]:  # jobs and frames are made as they are used, never all held
        for c in w.cameras:
            yield frame_job(out, w, c, c.index, subposes=c.subposes, recorded=recorded(c))

    task = as_reporter(progress).task("rendering frames", len(w.cameras), "frames")
    _run_jobs(w.mesh, (job for job, _ in made()), workers or default_workers(), task, len(w.cameras))

    apt = w.apartment
    metadata = {
        "generator": {"seed": int(seed), "spec": spec.model_dump(mode="json"), "version": GENERATOR_VERSION},
        "walls": wall_segments(apt),
        "floors": apt.floors(),
        "doors": [
            {
                "rooms": list(d.rooms),
                "floor": d.floor,
                "center": [round(float(v), 3) for v in d.center],
                "width": round(d.hi - d.lo, 3),
            }
            for d in apt.doors
        ],
        "camera_height": round(w.camera_height, 3),
        "floor_height": FLOOR_HEIGHT,
        "pose_jitter": spec.pose_jitter,
    }
    frames = (frame for _, frame in made())
    write_world_index(out, w, frames, w.furniture + w.objects, name or f"world_{int(seed)}", metadata)
    return out
