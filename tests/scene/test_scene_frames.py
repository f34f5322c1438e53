"""The frame index as columns (finder.scene.frames) and its reader (finder.scene.native)."""

import copy
import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from finder.errors import SceneError
from finder.scene import load_scene
from finder.scene.columns import PathColumnBuilder
from finder.scene.frames import Frame, FrameRow, FrameTable
from finder.scene.native import FrameIndexReader, _json_line, _parse_frame
from support.scenes import fake_scene, upright_pose

FIELDS = ("index", "color_path", "depth_path", "timestamp", "instance_path", "room", "floor")


def _same(a: Frame, b: Frame) -> bool:
    return all(getattr(a, k) == getattr(b, k) for k in FIELDS) and np.array_equal(a.pose, b.pose)


def _frames() -> list[Frame]:
    out = []
    for i in (3, 4, 5, 9, 12):
        inst = Path(f"/data/inst/{i:04d}.png") if i != 9 else None
        out.append(
            Frame(
                index=i,
                color_path=Path(f"rgb/frame{i}.jpg"),  # relative, unpadded
                depth_path=Path(f"/data/depth/{i:06d}.png"),
                pose=upright_pose(0.1 * i, (i, 0.0, 1.5)),
                timestamp=None if i == 4 else i / 30,
                instance_path=inst,
                room="kitchen" if i < 9 else None,
                floor=0 if i != 12 else 1,
            )
        )
    return out


def test_table_rows_are_the_frames_it_was_built_from():
    frames = _frames()
    table = FrameTable.from_frames(frames)
    assert len(table) == 5 and all(_same(a, b) for a, b in zip(table, frames))
    assert [f.index for f in table[1:4]] == [4, 5, 9] and _same(table[-1], frames[-1])
    # names that follow the frame index are kept as a template, the others one string a row
    assert table.paths["color"].template == ("rgb/frame", 0, ".jpg") and table.paths["color"].strings is None
    assert table.paths["depth"].template == ("/data/depth/", 6, ".png")
    assert table.paths["instance"].template is None and not table.paths["instance"].complete
    np.testing.assert_array_equal(table.positions[:, 0], [3, 4, 5, 9, 12])
    with pytest.raises(IndexError):
        table[5]


def test_template_breaks_keep_every_name():
    b = PathColumnBuilder(Path("/r"))
    names = ["c/000000.jpg", "c/000001.jpg", "c/odd.jpg", "c/000003.jpg"]
    b.add_many(names[:2], [0, 1])
    b.add_many(names[2:], [2, 3])
    col = b.build()
    assert col.template is None and [col.value(r, i) for r, i in enumerate(range(4))] == names
    b = PathColumnBuilder(None)
    b.add_many([f"/x/{i:03d}.png" for i in range(5, 9)], list(range(5, 9)))
    assert b.build().template == ("/x/", 3, ".png")


def test_lookup_by_frame_index():
    P = upright_pose()
    for order in ([0, 1, 2, 3], [7, 2, 9, 4], [2, 5, 6, 10]):
        s = fake_scene([P] * 4, _K())
        s.frames = [Frame(i, Path(f"c{i}"), Path(f"d{i}"), P) for i in order]
        assert [s.frame(i).index for i in order] == order
        assert [s.has_frame(i) for i in range(12)] == [i in order for i in range(12)]
        assert s.table.rows_of([*order, 99]).tolist() == [0, 1, 2, 3, -1]
    assert not s.has_frame(2.5) and not s.has_frame("2") and not s.has_frame(2**70)
    with pytest.raises(SceneError, match="no usable frame 3"):
        s.frame(3)
    dup = FrameTable.from_frames([Frame(1, Path("a"), Path("b"), P, timestamp=1.0), Frame(1, Path("a"), Path("b"), P)])
    assert dup.row_of(1) == 1  # listed twice: the last one, as a dict of frames would give


def test_writes_go_to_the_table_and_poses_change_only_through_the_frame():
    s = fake_scene([upright_pose(t=(i, 0, 1.5)) for i in range(4)], _K())
    version = s.table.version
    s.frame(2).timestamp = 7.5
    s.frame(1).room = "hall"
    assert s.frame(2).timestamp == 7.5 and s.frame(1).room == "hall" and s.frame(0).room is None
    assert s.table.version > version
    with pytest.raises(ValueError, match="read-only"):
        s.frame(3).pose[0, 3] = 9.0  # in place would go unseen by the cached arrays
    new = upright_pose(t=(9.0, 0, 1.5))
    s.frame(3).pose = new
    assert s.frame(3).position[0] == 9.0 and s.table.positions[3, 0] == 9.0
    s.frame(0).color_path = Path("/elsewhere/c0.png")
    assert s.frame(0).color_path == Path("/elsewhere/c0.png") and s.frame(1).color_path == Path("c1.png")


def test_derived_arrays_rebuild_after_a_write():
    s = fake_scene([upright_pose(t=(i, 0, 1.5)) for i in range(3)], _K())
    first = s.table.derived("x", lambda t: t.positions[:, 0].sum())
    s.frame(0).pose = upright_pose(t=(10, 0, 1.5))
    assert first == 3.0 and s.table.derived("x", lambda t: t.positions[:, 0].sum()) == 13.0


def test_a_pickled_table_still_writes_through():
    t = pickle.loads(pickle.dumps(FrameTable.from_frames(_frames())))
    assert all(_same(a, b) for a, b in zip(t, _frames())) and not t.poses.flags.writeable
    t[0].pose = upright_pose(t=(7.0, 0.0, 1.5))
    assert t.positions[0, 0] == 7.0 and t.row_of(12) == 4


def test_a_frame_row_copies_and_pickles_as_a_plain_frame():
    row = FrameTable.from_frames(_frames())[0]
    assert isinstance(row, FrameRow)
    for other in (copy.copy(row), pickle.loads(pickle.dumps(row))):
        assert type(other) is Frame and _same(other, row)


def _K():
    from finder.scene.model import Intrinsics

    return Intrinsics(fx=100.0, fy=100.0, cx=31.5, cy=23.5, width=64, height=48)


# ---------------------------------------------------------------- reading frames.jsonl
def _record(i: int) -> dict:
    P = upright_pose(0.2 * i, (0.1 * i, 0.0, 1.5))
    rec = {"index": i, "color": f"color/{i:06d}.jpg", "depth": f"depth/{i:06d}.png", "timestamp": i / 10}
    forms = [list(P.reshape(-1)), list(P[:3].reshape(-1)), P.tolist()]  # 16, 12 values, nested 4x4
    rec["pose"] = forms[i % 3] if i % 5 else [*P[:3, 3], 0.0, 0.0, 0.0, 1.0]  # and 7 (TUM order)
    if i % 4 == 0:
        rec.update(instance=f"instance/{i:06d}.png", room="kitchen", floor=i % 2)
    if i == 7:
        rec["timestamp"], rec["color"] = "0.7", "color/special.jpg"
    return rec


def test_reader_takes_what_parse_frame_takes_across_chunks(tmp_path, monkeypatch):
    lines = [json.dumps(_record(i)) for i in range(23)]
    lines.insert(5, "   ")  # blank lines are skipped, line numbers still count them
    (tmp_path / "frames.jsonl").write_text("\n".join(lines) + "\n\n")
    monkeypatch.setattr(FrameIndexReader, "CHUNK", 4)
    table = FrameIndexReader(tmp_path).read()
    want = [_parse_frame(_json_line(line, tmp_path, n), tmp_path, n) for n, line in enumerate(lines, 1) if line.strip()]
    assert len(table) == 23 and all(_same(a, b) for a, b in zip(table, want))


@pytest.mark.parametrize(
    "bad, message",
    [
        ("{not json", "line 3 is not valid JSON"),
        ('{"index": 2, "color": "c.jpg", "pose": [' + ",".join(["0"] * 16) + "]}", "line 3: bad frame record"),
        ('{"index": 2, "color": "c.jpg", "depth": 5, "pose": [' + ",".join(["0"] * 16) + "]}", "line 3: bad frame"),
        ('{"index": 2, "color": "c", "depth": "d", "pose": [1, 2, 3]}', "pose has 3 numbers"),
        ('{"index": 1e30, "color": "c", "depth": "d", "pose": [' + ",".join(["0"] * 16) + "]}", "out of range"),
        ('{"index": 2, "color": "c", "depth": "d", "room": [1], "pose": [' + ",".join(["0"] * 16) + "]}", "room is"),
    ],
)
def test_reader_names_the_bad_line(tmp_path, bad, message):
    lines = [json.dumps(_record(0)), json.dumps(_record(1)), bad, json.dumps(_record(3))]
    (tmp_path / "frames.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(SceneError, match=message):
        FrameIndexReader(tmp_path).read()


def test_a_loaded_native_scene_holds_a_table(tmp_path):
    from support.scenes import View, write_native_scene

    views = [
        View(upright_pose(0.3 * i), np.zeros((48, 64, 3), np.uint8), np.full((48, 64), 2.0), timestamp=float(i))
        for i in range(6)
    ]
    root = write_native_scene(tmp_path / "s", views, color_intrinsics=_K(), name="s")
    s = load_scene(root)
    assert isinstance(s.frames, FrameTable) and s.frame_indices == list(range(6))
    assert s.table.paths["color"].template is not None  # no string per frame is kept
    assert [s.frame(i).timestamp for i in range(6)] == [float(i) for i in range(6)]
    assert s.frame(4).color_path == root.resolve() / "color/000004.png"


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_reader_takes_any_line_ending(tmp_path, monkeypatch, newline):
    lines = [json.dumps(_record(i)) for i in range(9)]
    (tmp_path / "frames.jsonl").write_bytes(newline.join(lines).encode())  # no newline after the last
    monkeypatch.setattr(FrameIndexReader, "CHUNK", 2)
    table = FrameIndexReader(tmp_path).read()
    assert table.indices.tolist() == list(range(9)) and table.poses.shape == (9, 4, 4)


def test_image_cache_bounds_each_kind_apart():
    """Instance maps and colour images (3-4x a depth map at ScanNet resolution) never push the
    depth maps out: each kind has its own LRU of at most max_bytes."""
    import numpy as np

    from finder.scene import ImageCache

    cache = ImageCache(max_bytes=3 * 800)
    loads: list[tuple[str, int]] = []

    def img(kind: str, i: int, nbytes: int):
        return cache.get((kind, i), lambda: loads.append((kind, i)) or np.zeros(nbytes, np.uint8))

    for i in range(3):
        img("depth", i, 800)
    for i in range(20):  # far more instance bytes than the budget
        img("instance", i, 2000)
    for i in range(3):
        img("depth", i, 800)
    assert loads.count(("depth", 0)) == 1 and cache.hits == 3  # every depth map still held
    assert len(cache) == 4 and cache.nbytes == 3 * 800 + 2000  # one instance map: one over the budget
    img("depth", 3, 800)  # a depth map evicts the oldest depth map only
    img("depth", 0, 800)
    assert loads.count(("depth", 0)) == 2 and loads.count(("instance", 19)) == 1
