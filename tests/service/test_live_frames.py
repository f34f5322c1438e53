"""``finder serve``'s live scenes (finder.service.live): create one, POST frames, query what arrived."""

from __future__ import annotations

import base64
import io
import shutil
import time

import numpy as np
import pytest

fastapi = pytest.importorskip("fastapi")
httpx = pytest.importorskip("httpx")

from fastapi.testclient import TestClient  # noqa: E402

from finder.find_cli import demo_scene_path  # noqa: E402
from finder.scene import load_scene  # noqa: E402
from finder.service.app import create_app  # noqa: E402
from finder.service.models import ServiceSettings  # noqa: E402

DEMO = demo_scene_path()
TOWEL = "the towel in the bathroom"


def npy(a: np.ndarray) -> str:
    buf = io.BytesIO()
    np.save(buf, a)
    return base64.b64encode(buf.getvalue()).decode()


def png(a: np.ndarray) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    root = tmp_path_factory.mktemp("live-root")
    shutil.copytree(DEMO, root / "demo")
    app = create_app(ServiceSettings(data_root=root, max_live_scenes=3, max_live_frames=200))
    with TestClient(app) as c:
        yield c


def frame_body(demo, i: int, **over) -> dict:
    f = demo.frame(i)
    body = {
        "color": png(demo.color(i)),
        "depth": png(np.round(demo.depth(i) * 1000).astype(np.uint16)),  # 16-bit millimetres, as the demo's PNGs
        "instance": npy(demo.instance(i).astype(np.uint16)),
        "pose": np.asarray(f.pose).ravel().tolist(),
        "timestamp": f.timestamp,
        "room": f.room,
        "floor": f.floor,
    }
    body.update(over)
    return body


def intrinsics(demo) -> dict:
    return demo.color_intrinsics.model_dump()


def find(client, scene: str, query: str) -> dict:
    r = client.post("/v1/find", json={"scene": scene, "query": query})
    assert r.status_code == 202, r.text
    end = time.monotonic() + 60
    while time.monotonic() < end:
        view = client.get(f"/v1/jobs/{r.json()['id']}").json()
        if view["status"] not in ("queued", "running"):
            return view
        time.sleep(0.02)
    raise AssertionError("the job did not finish")


def err(r, status: int, field: str | None, words: str) -> dict:
    assert r.status_code == status, (r.status_code, r.text)
    e = r.json()["error"]
    assert e["field"] == field and words in e["message"] and e["fix"], e
    return e


def test_a_live_scene_fed_over_http_answers_as_the_scene_on_disk(client, demo):
    body = {
        "name": "robot",
        "intrinsics": intrinsics(demo),
        "rooms": [r.model_dump(exclude_none=True) for r in demo.rooms],
        "instance_labels": {str(k): v for k, v in demo.instance_labels.items()},  # the masks' labels
    }
    r = client.post("/v1/scenes", json=body)
    assert r.status_code == 201, r.text
    assert r.json() == {"name": "robot", "frames": 0, "rooms": [r.name for r in demo.rooms], "format": "live"}
    assert "robot" in client.get("/v1/scenes").json()["scenes"]
    empty = find(client, "robot", TOWEL)
    assert empty["status"] == "not_found" and "no frames yet" in empty["result"]["reason"]
    for i in range(60):
        r = client.post("/v1/scenes/robot/frames", json=frame_body(demo, i))
        assert r.status_code == 201, r.text
        assert r.json()["index"] == i and r.json()["seen_until"]["frames"] == i + 1
    part = find(client, "robot", TOWEL)
    assert part["result"]["seen_until"] == {"frame": 59, "timestamp": demo.frame(59).timestamp, "frames": 60}
    assert set(part["result"]["views"]) <= set(range(60))
    for i in range(60, len(demo)):
        assert client.post("/v1/scenes/robot/frames", json=frame_body(demo, i)).status_code == 201
    live_view, disk_view = find(client, "robot", TOWEL), find(client, "demo", TOWEL)
    assert live_view["status"] == disk_view["status"] == "found"
    for k in ("centroid", "label", "views", "candidate_key"):
        assert live_view["result"][k] == disk_view["result"][k], k
    assert live_view["result"]["seen_until"]["frames"] == len(demo)
    assert disk_view["result"]["seen_until"] is None
    assert client.get("/v1/scenes/robot").json()["frames"] == len(demo)


def test_bad_frames_get_422_naming_the_field_and_the_fix(client, demo):
    k = intrinsics(demo)
    assert client.post("/v1/scenes/checks/frames", json=frame_body(demo, 0, intrinsics=k)).status_code == 201
    nan_pose = [float("nan")] + [0.0] * 15
    bad = client.post("/v1/scenes/checks/frames", content=_json(frame_body(demo, 1, pose=nan_pose)))
    assert bad.status_code == 422  # NaN is no JSON number: the schema refuses it
    skew = np.diag([1.0, 2.0, 1.0, 1.0]).ravel().tolist()
    err(client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, pose=skew)), 422, "pose", "non-rigid pose")
    small = np.full((120, 160), 1500, np.uint16)
    e = err(
        client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, depth=png(small))),
        422,
        "depth",
        "wrong depth size",
    )
    assert "160x120" in e["message"] and "320x240" in e["message"]
    err(client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, color="@@@")), 422, "color", "not base64")
    err(
        client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, color=base64.b64encode(b"junk").decode())),
        422,
        "color",
        "no readable image",
    )
    zero = npy(np.zeros((240, 320), np.uint16))
    err(client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, depth=zero)), 422, "depth", "empty depth")
    err(client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, index=0)), 422, "index", "not after")
    other = dict(k, fx=k["fx"] * 2)
    err(
        client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, intrinsics=other)),
        422,
        "intrinsics",
        "differ from the scene's",
    )
    assert client.get("/v1/scenes/checks").json()["frames"] == 1  # no rejected frame was kept
    ok = client.post("/v1/scenes/checks/frames", json=frame_body(demo, 1, depth=npy(demo.depth(1)), depth_scale=1.0))
    assert ok.status_code == 201 and ok.json()["index"] == 1  # float metres, depth_scale 1


def test_scene_names_and_limits(demo, tmp_path):
    shutil.copytree(DEMO, tmp_path / "demo")
    with TestClient(create_app(ServiceSettings(data_root=tmp_path, max_live_scenes=1))) as client:
        _names_and_limits(client, demo)


def _names_and_limits(client, demo) -> None:
    k = intrinsics(demo)
    err(client.post("/v1/scenes/nowhere/frames", json=frame_body(demo, 0)), 404, "scene", "no live scene")
    err(client.post("/v1/scenes/demo/frames", json=frame_body(demo, 0)), 409, "scene", "not a live scene")
    err(client.post("/v1/scenes", json={"name": "demo", "intrinsics": k}), 409, "name", "exists already")
    err(client.post("/v1/scenes", json={"name": "../up", "intrinsics": k}), 400, "scene", "invalid scene name")
    assert client.post("/v1/scenes", json={"name": "gone", "intrinsics": k}).status_code == 201
    err(client.post("/v1/scenes", json={"name": "gone", "intrinsics": k}), 409, "name", "exists already")
    err(client.post("/v1/scenes", json={"name": "more", "intrinsics": k}), 409, "name", "its limit")
    err(client.post("/v1/scenes/more/frames", json=frame_body(demo, 0, intrinsics=k)), 409, "name", "its limit")
    assert client.delete("/v1/scenes/gone").json()["name"] == "gone"
    err(client.get("/v1/scenes/gone"), 404, "scene", "unknown scene")
    err(client.delete("/v1/scenes/demo"), 409, "scene", "scene folder")
    big = {"name": "big", "intrinsics": k}
    assert client.post("/v1/scenes", json=big).status_code == 201
    over = "x" * (17 * 2**20)
    assert client.post("/v1/scenes/big/frames", content=over).status_code == 413
    assert client.post("/v1/find", content="x" * (65 * 1024)).status_code == 413  # other routes keep their limit
    assert client.delete("/v1/scenes/big").status_code == 200


def _json(body: dict) -> bytes:
    import json

    return json.dumps(body).encode()  # json.dumps writes NaN, which JSON has not
