"""Live scenes over HTTP (issue 30): create one, append frames while it records, query it as any scene.

- ``POST /v1/scenes`` ``{"name": "kitchen", "intrinsics": {"fx", "fy", "cx", "cy", "width",
  "height"}, "depth_intrinsics": {...}, "depth_scale": 1000, "rooms": [...], "instance_labels":
  {"17": "mug"}}`` (201): an empty live scene (depth intrinsics default to the colour ones; rooms
  as in scene.json and instance labels, for frames with instance masks, optional);
- ``POST /v1/scenes/{name}/frames`` (201): one frame, JSON: ``color`` and ``depth`` are base64 of
  an image file (PNG or JPEG colour; 16-bit PNG or TIFF depth) or of a ``.npy`` (``np.save``:
  (H, W, 3) uint8 colour; (H, W) uint16 or float depth), ``pose`` 16 numbers (row-major 4x4
  camera-to-world, OpenCV camera axes), ``timestamp`` seconds, and optional ``index`` (default:
  the next), ``intrinsics`` / ``depth_intrinsics`` (must be the scene's), ``depth_scale`` (raw
  units per metre of this depth image: 1000 for millimetres, 1 for float metres; default the
  scene's), ``instance`` (base64 of a 16-bit PNG or ``.npy`` of instance ids), ``room``,
  ``floor``. The frame is checked as ``finder scene check`` checks one (``finder.scene.live``);
  a bad one gets 422 naming the field at fault and the fix. The first frame of a name no scene
  has creates the live scene when it carries ``intrinsics``. Bodies may hold
  ``ServiceSettings.max_frame_bytes`` (16 MiB by default);
- ``DELETE /v1/scenes/{name}``: forget a live scene (a scene folder is never deleted).

Queries (``POST /v1/find`` naming the scene) answer from the frames arrived when the job starts,
and the result's ``seen_until`` says which (``Finder.find`` takes the scene's snapshot). Live
scenes are held in memory, at most ``max_live_scenes`` of ``max_live_frames`` frames each.

From Python::

    import base64, io, numpy as np, requests

    def b64(a):  # any array as a .npy, base64
        buf = io.BytesIO(); np.save(buf, a); return base64.b64encode(buf.getvalue()).decode()

    requests.post(url + "/v1/scenes", json={"name": "kitchen", "intrinsics": K})
    requests.post(url + "/v1/scenes/kitchen/frames",
                  json={"color": b64(rgb), "depth": b64(depth_mm), "pose": T.ravel().tolist(), "timestamp": t})
"""

from __future__ import annotations

import base64
import binascii
import io
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Path
from pydantic import Field

from finder.errors import SceneError
from finder.scene import Intrinsics, Room, Scene
from finder.service.models import SceneInfo, ServiceError, ServiceSettings, Strict
from finder.service.scenes import SceneRegistry
from finder.state import SeenUntil

Name = Annotated[str, Field(min_length=1, max_length=128, description="the live scene's name")]
B64 = Annotated[str, Field(min_length=1, description="base64 of an image file (PNG, JPEG, TIFF) or a .npy")]


class LiveSceneBody(Strict):
    """POST /v1/scenes: an empty live scene."""

    name: Name
    intrinsics: Intrinsics
    depth_intrinsics: Intrinsics | None = None
    depth_scale: float = Field(1000.0, gt=0, allow_inf_nan=False)
    rooms: list[Room] = Field(default_factory=list)
    instance_labels: dict[int, str] = Field(default_factory=dict, description="instance id -> label, for masks")


class FrameBody(Strict):
    """POST /v1/scenes/{name}/frames: one posed RGB-D frame (module docstring)."""

    color: B64
    depth: B64
    pose: list[float] = Field(..., description="16 numbers, row-major 4x4 camera-to-world")
    timestamp: float | None = Field(None, allow_inf_nan=False)
    index: int | None = Field(None, ge=0)
    intrinsics: Intrinsics | None = None
    depth_intrinsics: Intrinsics | None = None
    depth_scale: float | None = Field(None, gt=0, allow_inf_nan=False)
    instance: B64 | None = None
    room: str | None = Field(None, max_length=128)
    floor: int | None = None


class FrameAccepted(Strict):
    scene: str
    index: int
    frames: int
    seen_until: SeenUntil


def _info(name: str, scene: Scene) -> SceneInfo:
    return SceneInfo(name=name, frames=len(scene.frames), rooms=[r.name for r in scene.rooms], format="live")


def decode_image(text: str, field: str) -> np.ndarray:
    """The array a base64 field holds: a ``.npy`` as saved, an image file as PIL reads it (colour
    as RGB); 422 naming ``field`` otherwise."""
    fix = f"send {field} as base64 of a PNG/JPEG/TIFF file or of a .npy (np.save)"
    try:
        raw = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise ServiceError(422, f"{field} is not base64", field, fix=fix) from None
    try:
        if raw.startswith(b"\x93NUMPY"):
            arr = np.load(io.BytesIO(raw), allow_pickle=False)
            if not isinstance(arr, np.ndarray):
                raise ValueError("not one array")
            return arr
        from PIL import Image

        img = Image.open(io.BytesIO(raw))
        img.load()
        return np.asarray(img.convert("RGB") if field == "color" and img.mode != "RGB" else img)
    except Exception as e:  # PIL and numpy raise many kinds for a file that is not one
        why = f"{type(e).__name__}: {e}"
        raise ServiceError(422, f"{field} holds no readable image or .npy ({why})", field, fix=fix) from None


def _append(scene: Scene, body: FrameBody, settings: ServiceSettings) -> int:
    if len(scene) >= settings.max_live_frames:
        raise ServiceError(
            409,
            f"live scene {scene.name!r} holds {len(scene)} frames, the server's max_live_frames",
            "scene",
            fix="start another live scene (POST /v1/scenes), or ask the operator for a larger max_live_frames",
        )
    images = {k: decode_image(getattr(body, k), k) for k in ("color", "depth", "instance") if getattr(body, k)}
    try:
        return scene.append_frame(
            images["color"],
            images["depth"],
            body.pose,
            timestamp=body.timestamp,
            index=body.index,
            instance=images.get("instance"),
            room=body.room,
            floor=body.floor,
            intrinsics=body.intrinsics,
            depth_intrinsics=body.depth_intrinsics,
            depth_scale=body.depth_scale,
        )
    except SceneError as e:
        raise ServiceError(422, e.message, getattr(e, "field", "frame"), fix=e.fix or "send a valid frame") from None


def live_scene_routes(v1: APIRouter, settings: ServiceSettings, scenes: SceneRegistry) -> None:
    """``POST /v1/scenes``, ``POST /v1/scenes/{name}/frames``, ``DELETE /v1/scenes/{name}``."""

    def create(body: LiveSceneBody) -> Scene:
        def make() -> Scene:
            fields = body.model_dump(include={"depth_scale", "instance_labels"})
            return Scene.new_live(
                body.name, body.intrinsics, depth_intrinsics=body.depth_intrinsics, rooms=list(body.rooms), **fields
            )

        return scenes.create_live(body.name, make, settings.max_live_scenes)

    @v1.post("/scenes", status_code=201, response_model=SceneInfo)
    def create_live_scene(body: LiveSceneBody):
        return _info(body.name, create(body))

    @v1.post("/scenes/{name}/frames", status_code=201, response_model=FrameAccepted)
    def append_frame(body: FrameBody, name: str = Path(..., min_length=1, max_length=128)):
        scene = scenes.live(name)
        if scene is None:
            if body.intrinsics is None:
                try:
                    scenes.path(name)
                except ServiceError as e:
                    if e.status != 404:
                        raise
                    raise ServiceError(
                        404,
                        f"no live scene {name!r}",
                        "scene",
                        fix="create it (POST /v1/scenes with name and intrinsics), or send intrinsics with this frame",
                    ) from None
                raise ServiceError(
                    409,
                    f"scene {name!r} is a scene folder, not a live scene: frames are appended to live scenes only",
                    "scene",
                    fix="create a live scene of another name (POST /v1/scenes) and send the frames there",
                )
            try:
                scene = create(
                    LiveSceneBody(name=name, intrinsics=body.intrinsics, depth_intrinsics=body.depth_intrinsics)
                )
            except ServiceError:
                scene = scenes.live(name)  # another first frame created it meanwhile
                if scene is None:
                    raise
        index = _append(scene, body, settings)
        seen = scene.seen_until()
        assert seen is not None
        return FrameAccepted(scene=name, index=index, frames=seen["frames"], seen_until=SeenUntil(**seen))

    @v1.delete("/scenes/{name}", response_model=SceneInfo)
    def delete_live_scene(name: str = Path(..., min_length=1, max_length=128)):
        scene = scenes.drop_live(name)
        if scene is None:
            scenes.get(name)  # 400/403/404 for a name that is no scene
            raise ServiceError(
                409,
                f"scene {name!r} is a scene folder; only live scenes are deleted here",
                "scene",
                fix="ask the operator to remove the folder from the data root",
            )
        return _info(name, scene)
