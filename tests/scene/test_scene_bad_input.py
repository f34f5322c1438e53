"""Bad scene input, round three: every bad input is exit 2 with ``error:`` and ``fix:``, limits
(JSON nesting, frame count) are enforced before work with a message naming the limit, bad depth
arrays are skipped like 8-bit depth, frames dropped at load are counted by ``finder find``, and the
detection cache folder is checked before work starts."""

from __future__ import annotations

import ast
import builtins
import errno
import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import finder.limits
from finder.cli import main
from finder.config import preset
from finder.errors import ConfigError, SceneError
from finder.loop import Stages
from finder.perceive.cache import CachedDetector
from finder.registry import create
from finder.scene import FrameReadError, load_scene, open_scene
from finder.stages import PhraseQuery
from support.scenes import TINY_K, matrix_text, tiny_native_scene

K = TINY_K
SRC = Path(__file__).resolve().parents[2] / "src" / "finder"
DEEP = "[" * 100_000 + "]" * 100_000


native = tiny_native_scene  # a clean native scene of n upright cameras (support.scenes)


def records(root: Path) -> list[dict]:
    return [json.loads(line) for line in (root / "frames.jsonl").read_text().splitlines()]


def write_records(root: Path, recs: list) -> None:
    (root / "frames.jsonl").write_text("".join((r if isinstance(r, str) else json.dumps(r)) + "\n" for r in recs))


def user_error(capsys, args: list[str], *says: str) -> str:
    """Run the CLI: exit 2, an ``error:`` and a ``fix:`` line on stderr, no traceback, ``says`` in it."""
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.splitlines()
    assert any(ln.startswith("error: ") for ln in lines) and any(ln.startswith("  fix: ") for ln in lines), err
    assert "Traceback" not in err and "internal error" not in err, err
    flat = " ".join(err.split())
    for s in says:
        assert s in flat, err
    return err


def both_refuse(capsys, root: Path, *says: str) -> None:
    user_error(capsys, ["scene", "check", str(root)], *says)
    user_error(capsys, ["find", "--scene", str(root), "--query", "the mug"], *says)


# ---------------------------------------------------------------- 1. JSON nesting depth
def _deep_inside(root: Path) -> None:
    text = (root / "scene.json").read_text().rstrip().rstrip("}")
    (root / "scene.json").write_text(text + ', "extra": ' + DEEP + "}")


DEEP_SCENES = [
    ("scene.json an array", lambda r: (r / "scene.json").write_text(DEEP), "scene.json is nested 100,000 levels"),
    ("scene.json a deep field", _deep_inside, "scene.json is nested 100,001 levels"),
    (
        "frames.jsonl a deep line",
        lambda r: write_records(r, [*records(r)[:1], '{"index": ' + DEEP + "}", *records(r)[1:]]),
        "frames.jsonl line 2 is nested 100,001 levels",
    ),
    (
        "frames.jsonl a field of its own nested 100 deep",  # under the parser's recursion limit
        lambda r: write_records(r, [{**rec, "mine": json.loads("[" * 100 + "]" * 100)} for rec in records(r)]),
        "frames.jsonl line 1 is nested 101 levels",
    ),
]


@pytest.mark.parametrize("name, mutate, says", DEEP_SCENES, ids=[d[0] for d in DEEP_SCENES])
def test_deep_json_in_a_scene_is_refused_naming_the_limit(tmp_path, capsys, name, mutate, says):
    root = native(tmp_path / "scene")
    mutate(root)
    with pytest.raises(SceneError, match="MAX_JSON_DEPTH") as e:
        load_scene(root)
    assert e.value.fix
    both_refuse(capsys, root, says, f"the limit is {finder.limits.MAX_JSON_DEPTH} (finder.limits.MAX_JSON_DEPTH)")


def test_lines_left_open_do_not_nest_into_each_other(tmp_path, capsys):
    """Each line is under the limit, but read as one chunk the open brackets would nest 6,000 deep."""
    root = native(tmp_path / "scene")
    write_records(root, ["[" * 60] * 100 + records(root))
    both_refuse(capsys, root, "frames.jsonl line 1 is not valid JSON")


def test_a_line_of_many_brackets_in_strings_is_read(tmp_path):
    root = native(tmp_path / "scene")
    recs = records(root)
    recs[1]["room"] = "[" * 500  # brackets in a string: no nesting
    recs[2]["note"] = "{" * 500  # in a field Finder does not read, too
    write_records(root, recs)
    assert load_scene(root).frame(1).room == "[" * 500


def test_deep_json_in_another_format_is_refused(tmp_path):
    root = tmp_path / "rgbd_dataset_freiburg1_xyz"
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    (root / "rgb.txt").write_text("1 rgb/1.png\n")
    (root / "depth.txt").write_text("1 depth/1.png\n")
    (root / "groundtruth.txt").write_text("1 0 0 0 0 0 0 1\n")
    (root / "finder_intrinsics.json").write_text(DEEP)
    with pytest.raises(SceneError, match=r"finder_intrinsics.json is nested 100,000 levels deep.*MAX_JSON_DEPTH"):
        load_scene(root)


def test_deep_config_file_is_refused_naming_the_limit(tmp_path, capsys):
    root = native(tmp_path / "scene")
    cfg = tmp_path / "deep.json"
    cfg.write_text('{"max_loops": ' + DEEP + "}")
    args = ["find", "--scene", str(root), "--query", "the mug", "--config", str(cfg)]
    user_error(capsys, args, "config file", "is nested 100,001 levels deep", "finder.limits.MAX_JSON_DEPTH")
    assert main([*args, "--json"]) == 2
    assert "MAX_JSON_DEPTH" in json.loads(capsys.readouterr().out)["error"]["message"]


def test_a_fifo_as_config_file_is_refused_without_blocking(tmp_path, capsys):
    root = native(tmp_path / "scene")
    os.mkfifo(tmp_path / "config.json")
    args = ["find", "--scene", str(root), "--query", "the mug", "--config", str(tmp_path / "config.json")]
    user_error(capsys, args, "is not a regular file")


# ---------------------------------------------------------------- 2. depth and instance arrays
def _npz(path: Path) -> None:
    with open(path, "wb") as fh:
        np.savez(fh, depth=np.full((6, 8), 2000, np.uint16))


def _lying_header(path: Path) -> None:
    """A header claiming 80 GB of depth over a file of a few bytes."""
    with open(path, "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (100_000, 100_000)})
        fh.write(b"\0" * 64)


BAD_DEPTH = [
    ("rank 3", lambda p: np.save(p, np.full((6, 8, 3), 2000, np.uint16)), "shape (6, 8, 3); expected one 2-D"),
    ("rank 1", lambda p: np.save(p, np.full(48, 2000, np.uint16)), "shape (48,); expected one 2-D"),
    ("rank 0", lambda p: np.save(p, np.float32(2.0)), "shape (); expected one 2-D"),
    ("no pixels", lambda p: np.save(p, np.zeros((0, 8), np.uint16)), "shape (0, 8); expected one 2-D"),
    ("strings", lambda p: np.save(p, np.full((6, 8), "2")), "holds <U1 values; expected 16-bit integer or float"),
    ("complex", lambda p: np.save(p, np.full((6, 8), 2 + 1j)), "holds complex128 values"),
    ("booleans", lambda p: np.save(p, np.ones((6, 8), bool)), "holds bool values"),
    ("8-bit", lambda p: np.save(p, np.full((6, 8), 2, np.uint8)), "is 8-bit (uint8); expected 16-bit or float depth"),
    ("an npz archive", _npz, "it is an .npz archive, not one array"),
    ("a header larger than the file", _lying_header, "mmap length is greater than file size"),
]


@pytest.mark.parametrize("name, write, says", BAD_DEPTH, ids=[b[0] for b in BAD_DEPTH])
def test_a_bad_depth_array_skips_its_frame_with_a_warning(tmp_path, capsys, name, write, says):
    root = native(tmp_path / "scene")
    recs = records(root)
    for i, rec in enumerate(recs):  # every frame's depth as .npy; frame 1's is bad
        rec["depth"] = f"depth/{i}.npy"
        np.save(root / rec["depth"], np.full((6, 8), 2000.0, np.float32))  # raw, 1000 a metre
    write_records(root, recs)
    write(root / "depth/1.npy")
    s = load_scene(root)
    assert s.depth(0).shape == (6, 8) and float(s.depth(2)[0, 0]) == pytest.approx(2.0)
    with pytest.raises(FrameReadError) as e:
        s.depth(1)
    assert e.value.skip.reason == "unreadable depth file"
    assert str(root / "depth/1.npy") in e.value.skip.detail and says in e.value.skip.detail
    assert main(["scene", "check", str(root), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["skipped"] == {"unreadable depth file": 1} and says in doc["skipped_frames"][0]["detail"]
    code = main(["find", "--scene", str(root), "--query", "the mug"])
    assert code in (0, 1) and "error" not in capsys.readouterr().err


def test_8_bit_depth_reads_the_same_as_before_for_png(tmp_path):
    from PIL import Image

    root = native(tmp_path / "scene")
    Image.new("L", (8, 6), 2).save(root / "depth/2.png")
    Image.new("1", (8, 6), 1).save(root / "depth/1.png")  # one bit a pixel
    s = load_scene(root)
    with pytest.raises(FrameReadError, match="is 8-bit \\(L\\); expected 16-bit or float depth"):
        s.depth(2)
    with pytest.raises(FrameReadError, match="holds bool values"):
        s.depth(1)


@pytest.mark.parametrize(
    "array, says",
    [
        (np.ones(48, np.int32), "shape (48,)"),
        (np.full((6, 8), 1.5), "holds float64 values; expected integer instance ids"),
        (np.full((6, 8), 2**40, np.int64), "ids outside the 32-bit range"),
    ],
    ids=["rank 1", "float ids", "ids over 32 bits"],
)
def test_a_bad_instance_array_skips_its_frame(tmp_path, array, says):
    root = native(tmp_path / "scene")
    recs = records(root)
    recs[1]["instance"] = "instance/1.npy"
    np.save(root / "instance/1.npy", array)
    write_records(root, recs)
    s = load_scene(root)
    with pytest.raises(FrameReadError, match="unreadable instance file") as e:
        s.instance(1)
    assert says in e.value.skip.detail
    assert s.instance(0) is not None


# ---------------------------------------------------------------- 3. permissions
def no_permission_under(monkeypatch, folder: Path) -> None:
    """What a folder without read and search permission does to a user who is not root: listing
    it, and stat or open of anything in it, raise PermissionError (tests run as root)."""
    folder = str(folder)

    def denied(p) -> bool:
        s = os.fsdecode(p) if isinstance(p, str | bytes | os.PathLike) else ""
        return s == folder or s.startswith(folder + os.sep)

    def guard(fn):
        def wrapped(p, *a, **k):
            if denied(p):
                raise PermissionError(errno.EACCES, "Permission denied", os.fsdecode(p))
            return fn(p, *a, **k)

        return wrapped

    monkeypatch.setattr(os, "stat", guard(os.stat))
    monkeypatch.setattr(os, "scandir", guard(os.scandir))
    monkeypatch.setattr(builtins, "open", guard(builtins.open))


def test_a_colour_folder_without_permission_is_exit_2_with_a_fix(tmp_path, capsys, monkeypatch):
    root = native(tmp_path / "scene")
    no_permission_under(monkeypatch, root / "color")
    with pytest.raises(SceneError, match=r"no usable frames \(3 no permission to read color file\)") as e:
        load_scene(root)
    assert "chmod -R a+rX" in (e.value.fix or "")
    both_refuse(capsys, root, "3 no permission to read color file", "chmod -R a+rX")


def test_a_scannet_colour_folder_without_permission_is_exit_2(tmp_path, capsys, monkeypatch):
    root = tmp_path / "scannet"
    for sub in ("color", "depth", "pose", "intrinsic"):
        (root / sub).mkdir(parents=True)
    (root / "intrinsic/intrinsic_color.txt").write_text(matrix_text(np.eye(4), "{}"))
    monkeypatch.setattr(os, "scandir", _deny_listing(os.scandir, root / "color"))
    both_refuse(capsys, root, f"no permission to list folder {root / 'color'}", "chmod a+rX")


def _deny_listing(scandir, folder: Path):
    def wrapped(p, *a, **k):
        if os.fspath(p) == str(folder):
            raise PermissionError(errno.EACCES, "Permission denied", os.fspath(p))
        return scandir(p, *a, **k)

    return wrapped


def test_a_scene_folder_without_permission_is_exit_2(tmp_path, capsys, monkeypatch):
    root = native(tmp_path / "scene")
    no_permission_under(monkeypatch, root)
    both_refuse(capsys, root, f"cannot read scene {root}: Permission denied", "chmod -R a+rX")


# ---------------------------------------------------------------- 4. the detection cache folder
def _cache_config(tmp_path: Path, cache_dir: Path) -> Path:
    cfg = tmp_path / "config.json"
    cfg.write_text(json.dumps({"detection_cache_dir": str(cache_dir)}))
    return cfg


def _a_file(tmp_path: Path) -> Path:
    (tmp_path / "taken").write_text("x")
    return tmp_path / "taken"


BAD_CACHE_DIRS = [
    ("a file", _a_file, "is a file, not a folder"),
    ("under a file", lambda t: _a_file(t) / "cache", "lies under"),
    ("read-only", lambda t: t / "readonly" / "cache", "is not writable"),
    ("empty", lambda t: "", "is empty"),  # Path("") would be the working folder
    ("a NUL in the name", lambda t: f"{t}/ca\x00che", "cannot be used: embedded null byte"),
]


@pytest.mark.parametrize("name, where, says", BAD_CACHE_DIRS, ids=[b[0] for b in BAD_CACHE_DIRS])
def test_a_cache_dir_that_cannot_hold_the_cache_is_refused_before_work(
    tmp_path, capsys, monkeypatch, name, where, says
):
    root = native(tmp_path / "scene")
    cache = where(tmp_path)
    if name == "read-only":
        (tmp_path / "readonly").mkdir()
        real_access = os.access
        monkeypatch.setattr(
            os, "access", lambda p, m, **k: False if Path(p) == tmp_path / "readonly" else real_access(p, m, **k)
        )
    cfg = preset("adaptive").with_(detection_cache_dir=str(cache))
    with pytest.raises(ConfigError, match="detection_cache_dir") as e:
        Stages.from_config(cfg)
    assert says in e.value.message and "null" in (e.value.fix or "")
    args = ["find", "--scene", str(root), "--query", "the mug", "--config", str(_cache_config(tmp_path, cache))]
    user_error(capsys, args, "detection_cache_dir", says)
    assert main(args) == 2
    assert capsys.readouterr().out == ""  # refused before any loop ran
    assert not (tmp_path / "readonly" / "cache").exists()


def test_a_usable_cache_dir_is_created_and_filled(tmp_path, capsys):
    root = native(tmp_path / "scene")
    cache = tmp_path / "new" / "cache"
    args = ["find", "--scene", str(root), "--query", "the mug", "--config", str(_cache_config(tmp_path, cache))]
    assert main(args) in (0, 1)
    assert list(cache.rglob("*.json"))


def test_a_cache_write_that_fails_mid_run_keeps_the_detections(tmp_path, monkeypatch):
    root = native(tmp_path / "scene")
    scene = load_scene(root)
    det = CachedDetector(create("detector", "annotation"), cache_dir=tmp_path / "cache")
    real_write = Path.write_text

    def full_disk(self, *a, **k):
        if self.suffix == ".tmp":
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(self, *a, **k)

    monkeypatch.setattr(Path, "write_text", full_disk)
    q = [PhraseQuery("mug", "primary", "mug")]
    first = det.detect(scene, [0, 1], q)
    events = det.drain_events()
    assert len(events) == 1 and "No space left on device" in events[0] and "kept in memory" in events[0]
    assert det.cache_dir is None and det.drain_events() == []
    assert det.detect(scene, [0, 1], q) == first and det.hits == 2  # from memory
    assert not list((tmp_path / "cache").rglob("*.json"))


@pytest.mark.parametrize("entry", ["[]", '{"key": 5}', DEEP, "\xff"], ids=["a list", "bad key", "deep", "not JSON"])
def test_a_corrupt_cache_entry_is_a_miss(tmp_path, entry):
    root = native(tmp_path / "scene")
    scene = load_scene(root)
    q = [PhraseQuery("mug", "primary", "mug")]
    det = CachedDetector(create("detector", "annotation"), cache_dir=tmp_path / "cache")
    want = det.detect(scene, [0], q)
    (path,) = (tmp_path / "cache").rglob("*.json")
    path.write_text(entry)
    again = CachedDetector(create("detector", "annotation"), cache_dir=tmp_path / "cache")
    assert again.detect(scene, [0], q) == want and again.misses == 1
    assert json.loads(path.read_text())["detections"] is not None  # rewritten


# ---------------------------------------------------------------- 5. frames dropped at load
def test_find_counts_the_frames_dropped_at_load(tmp_path, capsys):
    root = native(tmp_path / "scene", n=8)
    recs = records(root)
    recs[0]["color"] = recs[1]["color"] = "color/missing.png"
    recs[2]["pose"] = recs[3]["pose"] = [math.nan] * 16
    os.mkfifo(root / "color/fifo.png")
    recs[4]["color"] = "color/fifo.png"
    shutil.copy(root / "color/5.png", tmp_path / "outside.png")
    recs[5]["color"] = str(tmp_path / "outside.png")
    write_records(root, recs)
    for args in (["--query", "the mug"], ["--query", "the mug", "--json"]):
        code = main(["find", "--scene", str(root), *args])
        cap = capsys.readouterr()
        assert code in (0, 1), cap.err
        warn = [ln for ln in cap.err.splitlines() if ln.startswith("warning: ") and "dropped at load" in ln]
        assert warn == [
            "warning: 6 of 8 frames dropped at load: 2 missing color file, 2 non-finite pose, 1 not a regular file, "
            f"1 path outside the scene folder; run `finder scene check {root}` for each frame's problem; "
            "pass --allow-outside-paths if the files are meant to live elsewhere"
        ], cap.err
        if "--json" in args:
            assert json.loads(cap.out)["status"] in ("found", "not_found")  # stdout: one JSON document
    assert main(["scene", "check", str(root), "--json"]) == 0  # the same count as scene check
    assert json.loads(capsys.readouterr().out)["frames"]["usable"] == 2


def test_find_says_nothing_when_no_frame_was_dropped(tmp_path, capsys):
    root = native(tmp_path / "scene")
    assert main(["find", "--scene", str(root), "--query", "the mug"]) in (0, 1)
    assert "dropped" not in capsys.readouterr().err


def test_frames_that_fail_the_deep_check_at_load_are_counted_too(tmp_path, capsys):
    root = native(tmp_path / "scene")
    (root / "color/0.png").write_bytes(b"")  # load_scene reads frames until one passes: frame 0 fails
    assert main(["find", "--scene", str(root), "--query", "the mug"]) in (0, 1)
    assert "warning: 1 of 3 frames dropped at load: 1 unreadable color file" in capsys.readouterr().err


# ---------------------------------------------------------------- 6. MAX_FRAMES
def test_a_scene_over_max_frames_is_refused_naming_the_limit(tmp_path, capsys, monkeypatch):
    root = native(tmp_path / "scene")
    monkeypatch.setattr(finder.limits, "MAX_FRAMES", 2)
    with pytest.raises(SceneError, match=r"lists 3 frames; the limit is 2 frames a scene \(finder.limits.MAX_FRAMES\)"):
        load_scene(root)
    both_refuse(capsys, root, "lists 3 frames", "finder.limits.MAX_FRAMES", "keep every k-th frame")


def test_max_frames_is_checked_before_the_lines_are_read(tmp_path, monkeypatch):
    root = native(tmp_path / "scene")
    write_records(root, [*records(root), "{not json"])
    monkeypatch.setattr(finder.limits, "MAX_FRAMES", 3)
    with pytest.raises(SceneError, match="lists 4 frames; the limit is 3"):
        open_scene(root)


def test_blank_lines_are_no_frames(tmp_path, monkeypatch):
    root = native(tmp_path / "scene")
    (root / "frames.jsonl").write_text("\n\n".join(json.dumps(r) for r in records(root)) + "\n\n\n")
    monkeypatch.setattr(finder.limits, "MAX_FRAMES", 3)
    assert len(load_scene(root)) == 3


def test_other_formats_are_held_to_max_frames(tmp_path, monkeypatch):
    root = tmp_path / "rgbd_dataset_freiburg1_xyz"
    root.mkdir()
    (root / "rgb.txt").write_text("1 rgb/1.png\n2 rgb/2.png\n")
    (root / "depth.txt").write_text("1 depth/1.png\n2 depth/2.png\n")
    (root / "groundtruth.txt").write_text("1 0 0 0 0 0 0 1\n")
    monkeypatch.setattr(finder.limits, "MAX_FRAMES", 1)
    with pytest.raises(SceneError, match="rgb.txt lists 2 frames; the limit is 1"):
        load_scene(root)


# ---------------------------------------------------------------- 7. a fix on every error
def _errors_without_a_fix(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    names = {"SceneError", "ConfigError", "StageError", "FinderError", "RequestError"}
    return [
        f"{path.relative_to(SRC)}:{n.lineno}"
        for n in ast.walk(tree)
        if isinstance(n, ast.Call)
        and isinstance(n.func, ast.Name)
        and n.func.id in names
        and len(n.args) + len(n.keywords) < 2
    ]


def test_every_error_of_scene_loading_and_the_cache_has_a_fix():
    files = [*sorted((SRC / "scene").rglob("*.py")), SRC / "perceive" / "cache.py", SRC / "limits.py"]
    assert len(files) > 10
    assert [e for f in files for e in _errors_without_a_fix(f)] == []


def test_a_bad_frames_line_prints_a_fix(tmp_path, capsys):
    root = native(tmp_path / "scene")
    write_records(root, [*records(root)[:2], "{not json", *records(root)[2:]])
    both_refuse(capsys, root, "frames.jsonl line 3 is not valid JSON", "write each line as one JSON object")


# ---------------------------------------------------------------- 8. what the probe found
def _edit_meta(root: Path, change) -> None:
    meta = json.loads((root / "scene.json").read_text())
    change(meta)
    (root / "scene.json").write_text(json.dumps(meta))


def _edit_frame(i: int, **fields):
    def mutate(root: Path) -> None:
        recs = records(root)
        recs[i].update(fields)
        write_records(root, recs)

    return mutate


def _rooms(**room):
    return lambda r: _edit_meta(r, lambda m: m.update(rooms=[{"name": "kitchen", **room}]))


PROBED = [
    ("frame floor a word", _edit_frame(1, floor="ground"), "line 2: floor is 'ground', not a whole number"),
    ("frame floor a fraction", _edit_frame(1, floor=0.5), "line 2: floor is 0.5, not a whole number"),
    ("frame index a fraction", _edit_frame(1, index=1.5), "line 2: bad frame record (index 1.5 is not a whole number)"),
    (
        "frame index infinite",
        lambda r: _infinite_index(r),
        "line 2: bad frame record (index inf is not a whole number)",
    ),
    ("timestamp too large", _edit_frame(1, timestamp=10**400), "line 2: bad frame record (int too large to convert"),
    ("a line holding an array", lambda r: write_records(r, [records(r)[0], [1, 2]]), "line 2: bad frame record"),
    ("room of one corner", _rooms(polygon=[[0, 0]]), "rooms[0] ('kitchen'): polygon needs 3 or more corners"),
    ("room corner NaN", _rooms(polygon=[[0, 0], [1, math.nan], [1, 1]]), "polygon needs 3 or more corners"),
    ("room box inside out", _rooms(box=[4, 0, 0, 4]), "box must be finite [xmin, ymin, xmax, ymax]"),
    ("room ceiling below floor", _rooms(box=[0, 0, 4, 4], z_range=[2.6, 0]), "z_range must be finite"),
    ("rooms an object", lambda r: _edit_meta(r, lambda m: m.update(rooms={"a": 1})), "rooms is a JSON dict"),
    (
        "room names twice",
        lambda r: _edit_meta(r, lambda m: m.update(rooms=[{"name": "a", "box": [0, 0, 1, 1]}] * 2)),
        "rooms[1] repeats the name 'a'",
    ),
    ("object without a category", lambda r: _edit_meta(r, lambda m: m.update(objects=[{"id": 1}])), "objects[0]"),
    ("name a list", lambda r: _edit_meta(r, lambda m: m.update(name=[1])), "name is [1], not a string"),
    (
        "up_axis a number",
        lambda r: _edit_meta(r, lambda m: m.update(metadata={"up_axis": 5})),
        "metadata.up_axis is 5, not a string",
    ),
    (
        "depth_scale too large",
        lambda r: _edit_meta(r, lambda m: m.update(depth_scale=10**400)),
        "invalid metadata (int too large to convert to float)",
    ),
    ("format unknown", lambda r: _edit_meta(r, lambda m: m.update(format="other")), "'format' is 'other'"),
    ("scene.json empty", lambda r: (r / "scene.json").write_text(""), "scene.json is not valid JSON"),
    ("frames.jsonl not UTF-8", lambda r: (r / "frames.jsonl").write_bytes(b"\xff\n"), "is not UTF-8 text"),
]


def _infinite_index(root: Path) -> None:
    text = (root / "frames.jsonl").read_text()
    (root / "frames.jsonl").write_text(text.replace('"index": 1,', '"index": Infinity,', 1))


@pytest.mark.parametrize("name, mutate, says", PROBED, ids=[p[0] for p in PROBED])
def test_bad_input_found_by_the_probe_is_exit_2(tmp_path, capsys, name, mutate, says):
    root = native(tmp_path / "scene")
    mutate(root)
    both_refuse(capsys, root, says)


@pytest.mark.parametrize(
    "color, reason",
    [("color/\x00.png", "unresolvable path"), ("color/" + "a" * 5000 + ".png", "unreadable color file")],
    ids=["a NUL in the name", "a name too long"],
)
def test_a_frame_path_that_cannot_be_a_file_is_skipped(tmp_path, capsys, color, reason):
    root = native(tmp_path / "scene")
    _edit_frame(1, color=color)(root)
    s = load_scene(root)
    assert s.frame_indices == [0, 2] and s.skipped[0].reason == reason
    assert main(["scene", "check", str(root)]) == 0
    capsys.readouterr()


def _tum(root: Path) -> Path:
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    (root / "rgb.txt").write_text("1 rgb/1.png\n")
    (root / "depth.txt").write_text("1 depth/1.png\n")
    (root / "groundtruth.txt").write_text("1 0 0 0 0 0 0 1\n")
    return root


def _replica(root: Path) -> Path:
    (root / "results").mkdir(parents=True)
    (root / "traj.txt").write_text(" ".join(map(str, np.eye(4).ravel())) + "\n")
    return root


@pytest.mark.parametrize(
    "make, text_file",
    [(_tum, "rgb.txt"), (_tum, "groundtruth.txt"), (_replica, "traj.txt")],
    ids=["tum rgb.txt", "tum groundtruth.txt", "replica traj.txt"],
)
def test_a_text_list_that_is_not_utf8_is_exit_2(tmp_path, capsys, make, text_file):
    root = make(tmp_path / "rgbd_dataset_freiburg1_xyz")
    (root / text_file).write_bytes(b"\xff\xfe 1 2\n")
    with pytest.raises(SceneError, match=f"{text_file} is not UTF-8 text") as e:
        load_scene(root)
    assert e.value.fix
    user_error(capsys, ["scene", "check", str(root)], f"{text_file} is not UTF-8 text")
