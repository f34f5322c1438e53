"""The parts of ``finder ingest`` one by one: TF chains and interpolation, camera axes, image
decoding, pairing, topic discovery, the PNG encoder (no bag is written here)."""

from __future__ import annotations

import io
import struct
from types import SimpleNamespace as NS

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from finder.errors import SceneError
from finder.ingest.bag import TopicInfo
from finder.ingest.images import decode_color, decode_depth, decode_instance
from finder.ingest.pairing import pair
from finder.ingest.png import png_bytes
from finder.ingest.tf import BODY_TO_OPTICAL, TFTree, matrix
from finder.ingest.topics import choose
from support.scenes import upright_pose


# ---------------------------------------------------------------- TF
def test_a_dynamic_edge_is_interpolated_linearly_and_by_slerp():
    tree = TFTree()
    q90 = Rotation.from_euler("z", 90, degrees=True).as_quat()
    tree.add("map", "base", 0.0, (0, 0, 0), (0, 0, 0, 1), False)
    tree.add("map", "base", 1.0, (1, 2, 0), q90, False)
    T, ok = tree.lookup("map", "base", np.array([0.25, 1.0]), tol=0.0)
    assert ok.all()
    assert np.allclose(T[0, :3, 3], [0.25, 0.5, 0])
    assert np.allclose(T[0, :3, :3], Rotation.from_euler("z", 22.5, degrees=True).as_matrix())
    assert np.allclose(T[1], matrix((1, 2, 0), q90))


def test_a_chain_composes_static_and_dynamic_edges_and_needs_a_common_root():
    tree = TFTree()
    mount = matrix((0.1, 0, 0.5), Rotation.from_euler("y", 10, degrees=True).as_quat())
    tree.add("odom", "base", 0.0, (1, 0, 0), (0, 0, 0, 1), False)
    tree.add("odom", "base", 2.0, (3, 0, 0), (0, 0, 0, 1), False)
    tree.add("/base", "cam", 0.0, mount[:3, 3], Rotation.from_matrix(mount[:3, :3]).as_quat(), True)
    tree.add("map", "odom", 0.0, (0, 5, 0), (0, 0, 0, 1), True)
    T, ok = tree.lookup("map", "cam", np.array([1.0, 2.5]), tol=0.1)
    expect = matrix((0, 5, 0), (0, 0, 0, 1)) @ matrix((2, 0, 0), (0, 0, 0, 1)) @ mount
    assert np.allclose(T[0], expect) and ok.tolist() == [True, False]  # 2.5 s: beyond the samples
    tree.add("elsewhere", "lonely", 0.0, (0, 0, 0), (0, 0, 0, 1), True)
    with pytest.raises(SceneError, match="never connects"):
        tree.lookup("elsewhere", "cam", np.array([1.0]), 0.0)
    with pytest.raises(SceneError, match="appears in no TF message"):
        tree.lookup("map", "nowhere", np.array([1.0]), 0.0)


def test_body_axes_become_finders_optical_camera():
    """A body frame (x forward, z up) looking along world +x is the OpenCV camera of
    ``upright_pose`` (defined independently in tests/support) once turned to optical axes."""
    body = np.eye(4)
    body[:3, 3] = (0.0, 0.0, 1.5)
    assert np.allclose(body @ BODY_TO_OPTICAL, upright_pose(0.0))
    yawed = matrix((0, 0, 1.5), Rotation.from_euler("z", 30, degrees=True).as_quat())
    assert np.allclose(yawed @ BODY_TO_OPTICAL, upright_pose(np.radians(30)))


# ---------------------------------------------------------------- images
def image(arr: np.ndarray, encoding: str, pad: int = 0, big: bool = False) -> NS:
    arr = arr.astype(arr.dtype.newbyteorder(">" if big else "<"))
    h = arr.shape[0]
    rows = arr.view(np.uint8).reshape(h, -1)
    rows = np.concatenate([rows, np.zeros((h, pad), np.uint8)], axis=1)
    return NS(
        height=h,
        width=arr.shape[1],
        encoding=encoding,
        is_bigendian=int(big),
        step=rows.shape[1],
        data=rows.reshape(-1),
    )


def test_colour_encodings_honour_step_and_channel_order():
    rgb = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    assert np.array_equal(decode_color(image(rgb, "rgb8", pad=3), "Image", "/c").pixels(), rgb)
    assert np.array_equal(decode_color(image(rgb[:, :, ::-1].copy(), "bgr8"), "Image", "/c").pixels(), rgb)
    rgba = np.concatenate([rgb, np.full((4, 5, 1), 255, np.uint8)], axis=2)
    assert np.array_equal(decode_color(image(rgba[:, :, [2, 1, 0, 3]].copy(), "bgra8"), "Image", "/c").pixels(), rgb)
    mono = decode_color(image(rgb[:, :, 0].copy()[:, :, None], "mono8"), "Image", "/c").pixels()
    assert mono.shape == (4, 5, 3) and np.array_equal(mono[:, :, 2], rgb[:, :, 0])


def test_compressed_colour_keeps_its_bytes():
    buf = io.BytesIO()
    Image.fromarray(np.full((6, 8, 3), 77, np.uint8)).save(buf, format="JPEG")
    c = decode_color(NS(format="jpeg", data=np.frombuffer(buf.getvalue(), np.uint8)), "CompressedImage", "/c")
    assert c.encoded == buf.getvalue() and c.ext == "jpg" and (c.width, c.height) == (8, 6)
    with pytest.raises(SceneError, match="not supported for colour"):
        decode_color(NS(format="webp", data=np.frombuffer(b"RIFF....WEBP", np.uint8)), "CompressedImage", "/c")


def test_depth_in_millimetres_from_16UC1_big_endian_and_32FC1_metres():
    mm = np.array([[0, 1000, 65535], [1234, 2, 3]], np.uint16)
    assert np.array_equal(decode_depth(image(mm, "16UC1", big=True), "Image", "/d"), mm)
    m = np.array([[1.2344, np.nan, -1.0], [np.inf, 70.0, 0.0004]], np.float32)
    assert decode_depth(image(m, "32FC1"), "Image", "/d").tolist() == [[1234, 0, 0], [0, 0, 0]]
    with pytest.raises(SceneError, match="'8UC3' is not supported for depth"):
        decode_depth(image(mm.astype(np.uint8), "8UC3"), "Image", "/d")
    short = image(mm, "16UC1")
    short.data = short.data[:5]
    with pytest.raises(SceneError, match="cut short"):
        decode_depth(short, "Image", "/d")


def test_compressed_depth_16UC1_and_inverse_32FC1():
    mm = np.array([[0, 1500], [2500, 800]], np.uint16)
    png = png_bytes(mm)
    msg = NS(format="16UC1; compressedDepth png", data=np.frombuffer(struct.pack("<iff", 0, 0, 0) + png, np.uint8))
    assert np.array_equal(decode_depth(msg, "CompressedImage", "/d"), mm)
    qa = 100.0 * 101.0  # image_transport's defaults (quantisation 100, max 10 m): v = A / d + B
    qb = 1.0 - qa / 10.0
    d = np.array([[2.0, 0.0], [4.0, 1.0]])
    v = np.where(d > 0, np.rint(qa / np.where(d > 0, d, 1) + qb), 0).astype(np.uint16)
    msg = NS(
        format="32FC1; compressedDepth png", data=np.frombuffer(struct.pack("<iff", 0, qa, qb) + png_bytes(v), np.uint8)
    )
    got = decode_depth(msg, "CompressedImage", "/d")
    assert got[0, 1] == 0 and np.allclose(got[d > 0], 1000 * d[d > 0], atol=2)


def test_instance_ids():
    ids = np.array([[0, 7], [300, 65535]], np.uint16)
    assert np.array_equal(decode_instance(image(ids, "16UC1"), "Image", "/i"), ids)
    with pytest.raises(SceneError, match="not supported for instance ids"):
        decode_instance(image(ids.astype(np.float32), "32FC1"), "Image", "/i")


def test_png_bytes_round_trip_through_pillow():
    rng = np.random.default_rng(0)
    for a in (rng.integers(0, 65535, (7, 9)).astype(np.uint16), rng.integers(0, 255, (5, 4, 3)).astype(np.uint8)):
        assert np.array_equal(np.asarray(Image.open(io.BytesIO(png_bytes(a)))), a)


# ---------------------------------------------------------------- pairing and topics
def test_pairing_is_one_to_one_within_tolerance():
    p = pair(np.array([0.0, 0.001, 1.0]), np.array([0.0005, 1.015]), 20, "/c", "/d")
    assert p.pairs == [(0, 0), (2, 1)] and p.dropped == 1 and p.max_offset_ms == pytest.approx(15.0)
    with pytest.raises(SceneError, match="the nearest are 500.0 ms apart"):
        pair(np.array([0.0, 1.0]), np.array([0.5]), 20, "/c", "/d")


def topics(*specs: tuple[str, str]) -> dict[str, TopicInfo]:
    return {name: TopicInfo(name, f"sensor_msgs/msg/{kind}", 3) for name, kind in specs}


def test_topics_found_by_type_prefer_raw_and_registered_depth():
    t = choose(
        topics(
            ("/camera/color/image_raw", "Image"),
            ("/camera/color/image_raw/compressed", "CompressedImage"),
            ("/camera/depth/image_rect_raw", "Image"),
            ("/camera/aligned_depth_to_color/image_raw", "Image"),
            ("/camera/infra1/image_rect_raw", "Image"),
            ("/camera/color/camera_info", "CameraInfo"),
            ("/camera/aligned_depth_to_color/camera_info", "CameraInfo"),
        )  # fmt: skip
    )
    assert (t.color, t.depth) == ("/camera/color/image_raw", "/camera/aligned_depth_to_color/image_raw")
    assert (t.color_info, t.depth_info) == ("/camera/color/camera_info", "/camera/aligned_depth_to_color/camera_info")


def test_ambiguous_or_missing_topics_name_the_candidates():
    with pytest.raises(SceneError, match="2 colour image topics: /left/image, /right/image") as e:
        choose(topics(("/left/image", "Image"), ("/right/image", "Image"), ("/depth", "Image")))
    assert "--color" in (e.value.fix or "")
    with pytest.raises(SceneError, match="no depth image topic"):
        choose(topics(("/cam/image", "Image")))
    with pytest.raises(SceneError, match="--depth /nope: no such topic"):
        choose(topics(("/cam/image", "Image"), ("/cam/depth", "Image")), depth="/nope")
