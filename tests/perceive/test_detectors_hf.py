"""The Hugging Face detector backends (SAM3, OWLv2, Grounding DINO, SAM/SAM2 segmenters).

No vision weights can be downloaded here, so each architecture is built tiny and random
from its config class, saved with an offline tokenizer/processor, and loaded back through
the same ``model_path`` code a real download uses. Outputs are meaningless, but shapes,
scores, phrase bookkeeping, masks and caching are real. Tests that need torch or
transformers skip without them; the box -> depth-mask rule is tested with numpy alone.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.perceive.hf.box_to_mask import DepthBoxMasker, clip_box, nms, resample_nearest
from finder.registry import create
from finder.scene import load_scene
from finder.scene.model import Intrinsics
from finder.stages import PhraseQuery
from support.scenes import View, write_native_scene

COLOR_K = Intrinsics(fx=60.0, fy=60.0, cx=39.5, cy=29.5, width=80, height=60)
DEPTH_K = COLOR_K.scaled(40, 30)  # depth at half resolution, as in ScanNet exports
OBJECT = (20, 16, 50, 40)  # x0, y0, x1, y1 in colour pixels of a box standing at 1.5 m before a 3 m wall
QUERIES = [
    PhraseQuery("mug", "primary", "a red mug"),
    PhraseQuery("mug", "primary", "cup"),
    PhraseQuery("table", "support", "wooden table"),
]
# torch models are native code: every test that uses the `hf` or `tiny` fixture runs in a child
# process (tests/support/isolation.py), so a crash in one is one failed test, not a dead suite
CLASSES = {
    "sam3": "Sam3Model",
    "owlv2": "Owlv2ForObjectDetection",
    "grounding_dino": "GroundingDinoForObjectDetection",
    "sam": "SamModel",
    "sam2": "Sam2Model",
}


def scene_depth_color() -> np.ndarray:
    d = np.full((COLOR_K.height, COLOR_K.width), 3.0, np.float32)
    x0, y0, x1, y1 = OBJECT
    d[y0:y1, x0:x1] = 1.5
    return d


# ---------------------------------------------------------------- numpy-only parts
def test_box_helpers():
    assert clip_box([-3.2, 4.5, 10.1, 70.0], 80, 60) == (0, 4, 11, 60)
    assert clip_box([90, 10, 95, 20], 80, 60) is None  # entirely outside
    assert clip_box([np.nan, 0, 5, 5], 80, 60) is None
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30]], float)
    assert nms(boxes, np.array([0.5, 0.9, 0.4]), 0.5).tolist() == [1, 2]
    assert nms(boxes, np.array([0.5, 0.9, 0.4]), 1.0).tolist() == [1, 0, 2]


def test_depth_box_mask_keeps_the_foreground_object():
    depth = scene_depth_color()
    masker = DepthBoxMasker()
    x0, y0, x1, y1 = OBJECT
    mask = masker.mask(depth, (x0 - 6, y0 - 6, x1 + 6, y1 + 6), COLOR_K.fx)  # box with wall margin
    expect = np.zeros_like(mask)
    expect[y0:y1, x0:x1] = True
    assert (mask == expect).all()
    # a box on the bare wall is the wall; a box without depth is the box itself
    wall = masker.mask(depth, (60, 0, 80, 10), COLOR_K.fx)
    assert wall[0:10, 60:80].all() and wall.sum() == 200
    blank = masker.mask(np.zeros_like(depth), (5, 5, 15, 12), COLOR_K.fx)
    assert blank.sum() == 70 and blank[5:12, 5:15].all()


def test_depth_is_resampled_to_colour_resolution():
    small = np.arange(DEPTH_K.height * DEPTH_K.width, dtype=np.float32).reshape(DEPTH_K.height, DEPTH_K.width)
    big = resample_nearest(small, DEPTH_K, COLOR_K)
    assert big.shape == (COLOR_K.height, COLOR_K.width)
    assert big[0, 0] == small[0, 0] and big[-1, -1] == small[-1, -1] and big[31, 41] == small[15, 20]


def test_import_registers_without_torch():
    code = (
        "import sys; sys.modules['torch'] = None; sys.modules['transformers'] = None\n"
        "import finder.perceive.hf\n"
        "from finder.registry import create, lookup\n"
        "from finder.errors import ConfigError\n"
        "assert {lookup('detector', n).name for n in ('sam3', 'owlv2', 'grounding_dino')} == "
        "{'sam3', 'owlv2', 'grounding_dino'}\n"
        "try:\n    create('detector', 'owlv2')\nexcept ConfigError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "torch" in out.stdout and 'pip install -e ".[detectors]"' in out.stdout


# ---------------------------------------------------------------- fixtures with tiny models
@pytest.fixture(scope="module")
def hf():
    pytest.importorskip("torch")
    return pytest.importorskip("transformers")


@pytest.fixture(scope="module")
def tiny(hf, tmp_path_factory):
    """arch -> folder of a tiny random checkpoint (built on first use)."""
    from finder.perceive.hf.tiny import build_tiny

    root, built = tmp_path_factory.mktemp("tiny"), {}

    def get(arch: str) -> Path:
        if not hasattr(hf, CLASSES[arch]):
            pytest.skip(
                f"transformers {hf.__version__} has no {CLASSES[arch]} (extra 'detectors' pins a version that has it)"
            )
        if arch not in built:
            built[arch] = build_tiny(arch, root / arch)
        return built[arch]

    return get


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    rng = np.random.default_rng(0)
    depth = resample_nearest(scene_depth_color(), COLOR_K, DEPTH_K)
    views = [
        View(np.eye(4), color=rng.integers(0, 256, (COLOR_K.height, COLOR_K.width, 3), dtype=np.uint8), depth=depth)
        for _ in range(3)
    ]
    root = write_native_scene(
        tmp_path_factory.mktemp("scene"), views, color_intrinsics=COLOR_K, name="tiny", depth_intrinsics=DEPTH_K
    )
    return load_scene(root)


def check_valid(dets, frames, queries=QUERIES):
    by_phrase = {q.phrase: q for q in queries}
    assert dets, "expected some detections with a zero score threshold"
    for d in dets:
        q = by_phrase[d.phrase]
        assert (d.target, d.role, d.label) == (q.target, q.role, q.target)
        assert d.frame_index in frames and 0.0 <= d.score <= 1.0
        x0, y0, x1, y1 = d.box
        assert 0 <= x0 < x1 <= COLOR_K.width and 0 <= y0 < y1 <= COLOR_K.height
        assert d.mask.size == (COLOR_K.height, COLOR_K.width) and d.mask.area > 0


# ---------------------------------------------------------------- configuration errors
def test_missing_weights_say_what_and_how(hf, tmp_path):
    with pytest.raises(ConfigError) as e:
        create("detector", "owlv2", model_path=str(tmp_path / "nowhere"))
    assert "nowhere" in str(e.value) and "hf download google/owlv2-base-patch16-ensemble" in str(e.value)
    with pytest.raises(ConfigError) as e:
        create("detector", "sam3", model_id="finder-tests/not-a-cached-model")
    msg = str(e.value)
    assert "finder-tests/not-a-cached-model" in msg and "never downloads" in msg and "licence" in msg
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="no config.json"):
        create("detector", "grounding_dino", model_path=str(tmp_path / "empty"))


@pytest.mark.slow
def test_bad_options_and_wrong_architecture(tiny):
    with pytest.raises(ConfigError, match="holds a 'owlv2' model"):
        create("detector", "sam3", model_path=str(tiny("owlv2")))
    with pytest.raises(ConfigError, match="unknown option.*colour"):
        create("detector", "owlv2", model_path=str(tiny("owlv2")), colour="red")
    with pytest.raises(ConfigError, match="score_threshold"):
        create("detector", "owlv2", model_path=str(tiny("owlv2")), score_threshold=1.5)
    with pytest.raises(ConfigError, match="segmenter"):
        create("detector", "owlv2", model_path=str(tiny("owlv2")), segmenter="mobile-sam")


@pytest.mark.slow
def test_cache_key_names_model_and_thresholds(tiny):
    a = create("detector", "owlv2", model_path=str(tiny("owlv2")), score_threshold=0.2)
    b = create("detector", "owlv2", model_path=str(tiny("owlv2")), score_threshold=0.3)
    c = create(
        "detector",
        "owlv2",
        model_path=str(tiny("owlv2")),
        score_threshold=0.2,
        segmenter="sam",
        segmenter_path=str(tiny("sam")),
    )
    assert len({a.cache_key(), b.cache_key(), c.cache_key()}) == 3
    assert str(tiny("owlv2")) in a.cache_key() and "score>=0.2" in a.cache_key() and "seg=sam(" in c.cache_key()


# ---------------------------------------------------------------- SAM3
@pytest.mark.slow
def test_sam3_masks_vision_once_per_frame_and_cache(tiny, scene):
    det = create("detector", "sam3", model_path=str(tiny("sam3")), score_threshold=0.0, max_detections_per_phrase=4)
    det.load()
    seen = []
    vision = det.model.get_vision_features
    det.model.get_vision_features = lambda pixel_values: (seen.append(len(pixel_values)), vision(pixel_values))[1]
    dets = det.detect(scene, [0, 1], QUERIES)
    check_valid(dets, {0, 1})
    assert sum(seen) == 2, "the ViT must run once per frame, not once per (frame, phrase)"
    assert {d.phrase for d in dets} == {q.phrase for q in QUERIES}
    assert all(sum(d.phrase == p and d.frame_index == f for d in dets) <= 4 for p in ["cup"] for f in (0, 1))
    again = det.detect(scene, [0, 1], QUERIES)
    assert again == dets and sum(seen) == 2 and det.stats["frames_inferred"] == 2
    # one phrase at a time through the decoder gives the same detections as all phrases together
    single = create(
        "detector",
        "sam3",
        model_path=str(tiny("sam3")),
        score_threshold=0.0,
        max_detections_per_phrase=4,
        phrase_batch_size=1,
    )
    other = single.detect(scene, [0, 1], QUERIES)
    assert [(d.phrase, d.box) for d in other] == [(d.phrase, d.box) for d in dets]
    assert np.allclose([d.score for d in other], [d.score for d in dets], atol=1e-5)


# ---------------------------------------------------------------- OWLv2
@pytest.mark.slow
def test_owlv2_parts_equal_the_full_forward(tiny, scene):
    import torch

    det = create("detector", "owlv2", model_path=str(tiny("owlv2")))
    det.load()
    images = [scene.color(0), scene.color(1)]
    phrases = [q.phrase for q in QUERIES]
    with torch.inference_mode():
        logits, boxes = det.raw_outputs(images, phrases)
        full = det.model(**det.processor(text=[phrases] * 2, images=images, return_tensors="pt"))
    assert torch.allclose(logits, full.logits, atol=1e-4) and torch.allclose(boxes, full.pred_boxes, atol=1e-5)


@pytest.mark.slow
def test_owlv2_depth_masks_batches_and_cache(tiny, scene):
    det = create(
        "detector",
        "owlv2",
        model_path=str(tiny("owlv2")),
        score_threshold=0.0,
        max_detections_per_phrase=3,
        batch_size=2,
    )
    dets = det.detect(scene, [0, 1, 2], QUERIES)
    check_valid(dets, {0, 1, 2})
    assert det.stats["forward_batches"] == 2 and det.stats["frames_inferred"] == 3
    for d in dets:  # a depth-band mask never leaves its box
        m = d.mask.decode()
        x0, y0, x1, y1 = d.box
        assert m[y0:y1, x0:x1].sum() == m.sum()
    # frame batching does not change results; a repeated call is served from the cache
    one = create(
        "detector",
        "owlv2",
        model_path=str(tiny("owlv2")),
        score_threshold=0.0,
        max_detections_per_phrase=3,
        batch_size=1,
    )
    assert [(d.frame_index, d.phrase, d.box) for d in one.detect(scene, [0, 1, 2], QUERIES)] == [
        (d.frame_index, d.phrase, d.box) for d in dets
    ]
    assert det.detect(scene, [2, 0], QUERIES[:1]) == [
        d for f in (2, 0) for d in dets if d.frame_index == f and d.phrase == "a red mug"
    ]
    assert det.stats["frames_inferred"] == 3


@pytest.mark.slow
def test_box_detections_lift_to_candidates(tiny, scene):
    """A box around the object (margin of wall included) becomes a depth-band mask that the
    candidate builder lifts to the object itself, at 1.5 m, not to the wall at 3 m."""
    from finder.config import FinderConfig
    from finder.perceive.hf.base import Hit

    det = create("detector", "owlv2", model_path=str(tiny("owlv2")))
    x0, y0, x1, y1 = OBJECT
    det._infer = lambda images, phrases: [
        {p: [Hit(0.8, np.array([x0 - 5.5, y0 - 4.2, x1 + 6.1, y1 + 3.7]))] for p in phrases} for _ in images
    ]
    dets = det.detect(scene, [0, 1], QUERIES[:1])
    assert [d.box for d in dets] == [(x0 - 6, y0 - 5, x1 + 7, y1 + 4)] * 2
    # this scene's depth pixels lie 5 cm apart at 1.5 m: widen the density radius to match
    cands = create("candidates", "geometric").build(scene, dets, FinderConfig(cluster_eps=0.15), 0)
    assert len(cands) == 1 and cands[0].target == "mug" and cands[0].n_views == 2
    assert abs(cands[0].centroid[2] - 1.5) < 0.05  # identity pose: world z is camera depth
    assert abs(cands[0].extent[0] - (x1 - x0) * 1.5 / COLOR_K.fx) < 0.1


@pytest.mark.slow
def test_owlv2_with_sam_segmenter(tiny, scene):
    det = create(
        "detector",
        "owlv2",
        model_path=str(tiny("owlv2")),
        score_threshold=0.0,
        max_detections_per_phrase=2,
        segmenter="sam",
        segmenter_path=str(tiny("sam")),
    )
    check_valid(det.detect(scene, [0], QUERIES), {0})


# ---------------------------------------------------------------- Grounding DINO
def test_grounding_dino_caption_spans():
    from finder.perceive.hf.grounding_dino import caption

    text, spans = caption(["A Red  Mug", "cup."])
    assert text == "a red mug. cup."
    assert [text[s:e] for s, e in spans] == ["a red mug", "cup"]


@pytest.mark.slow
def test_grounding_dino_depth_and_sam2_masks(tiny, scene):
    import torch

    det = create(
        "detector",
        "grounding_dino",
        model_path=str(tiny("grounding_dino")),
        score_threshold=0.0,
        max_detections_per_phrase=3,
        batch_size=2,
    )
    dets = det.detect(scene, [0, 1], QUERIES)
    check_valid(dets, {0, 1})
    assert {d.phrase for d in dets} == {q.phrase for q in QUERIES}
    with torch.inference_mode():
        scores, _ = det.raw_outputs([scene.color(0)], [q.phrase for q in QUERIES])
    assert tuple(scores.shape) == (1, 20, 3) and float(scores.min()) >= 0 and float(scores.max()) <= 1
    det._groups = lambda phrases: [[p] for p in phrases]  # one caption per phrase still works
    det.clear_cache()
    check_valid(det.detect(scene, [0], QUERIES), {0})
    seg = create(
        "detector",
        "grounding_dino",
        model_path=str(tiny("grounding_dino")),
        score_threshold=0.0,
        max_detections_per_phrase=2,
        segmenter="sam2",
        segmenter_path=str(tiny("sam2")),
    )
    check_valid(seg.detect(scene, [1], QUERIES), {1})


@pytest.mark.slow
def test_cli_find_with_a_local_weights_folder(tiny, scene, capsys):
    """`finder find --detector sam3 --model-path DIR` loads the user's folder and runs the loop."""
    from finder.cli import main
    from finder.state import FinderResult

    rc = main(
        [
            "find",
            "--scene",
            str(scene.root),
            "--query",
            "the mug",
            "--detector",
            "sam3",
            "--model-path",
            str(tiny("sam3")),
            "--max-loops",
            "1",
            "--json",
        ]
    )
    out = capsys.readouterr().out
    res = FinderResult.model_validate_json(out)
    assert res.status in ("found", "not_found") and res.trace[0].stages["detector"] == "sam3"
    assert rc == {"found": 0, "not_found": 1}[res.status], out  # the CLI's exit-code contract
    assert len(res.trace[0].routed_frames) >= 1


@pytest.mark.slow
def test_an_unreadable_frame_is_skipped_not_fatal(tiny, scene, tmp_path):
    import shutil

    root = tmp_path / "scene"
    shutil.copytree(scene.root, root)
    (root / "color" / "000001.png").write_bytes(b"\x89PNG\r\n\x1a\n truncated")
    bad = load_scene(root)
    det = create("detector", "sam3", model_path=str(tiny("sam3")), score_threshold=0.0)
    dets = det.detect(bad, [0, 1, 2], QUERIES)
    assert 1 in bad.unreadable and {d.frame_index for d in dets} <= {0, 2}
    check_valid(dets, [0, 2])


# ---------------------------------------------------------------- timing parts (finder.timing)
@pytest.mark.slow
def test_detect_parts_are_exact_on_a_fake_clock(tiny, scene, monkeypatch):
    """Only the wrapped calls let (fake) time pass, so each part's figure says exactly which calls
    it holds: processors in pre, every network in forward (the segmenter's too, although it runs
    inside mask making), mask post-processing in post."""
    import types

    from finder import timing

    det = create(
        "detector",
        "owlv2",
        model_path=str(tiny("owlv2")),
        score_threshold=0.0,
        max_detections_per_phrase=2,
        segmenter="sam",
        segmenter_path=str(tiny("sam")),
    )
    det.load()
    seg = det.segmenter
    seg._load(det.device, det.dtype)
    now = [0.0]
    monkeypatch.setattr(timing, "time", types.SimpleNamespace(perf_counter=lambda: now[0]))

    def ticking(obj, name, seconds):
        inner = getattr(obj, name)

        def call(*a, **kw):
            out = inner(*a, **kw)
            now[0] += seconds
            return out

        monkeypatch.setattr(obj, name, call)

    ticking(det.processor, "image_processor", 1000)  # pre: OWLv2's image processor
    ticking(det.model.owlv2, "get_text_features", 100)  # forward: the text encoder (once per phrase set)
    ticking(det.model, "image_embedder", 1)  # forward: the image encoder
    ticking(seg.model, "get_image_embeddings", 10)  # forward: SAM's image encoder, inside detect.post
    ticking(seg.processor, "post_process_masks", 10_000)  # post: SAM's masks to the frame
    t: dict[str, float] = {}
    with timing.collect(t), timing.section("detect"):
        dets = det.detect(scene, [0], QUERIES[:2])
    assert dets and t == {"detect": 11_111, "detect.pre": 1000, "detect.forward": 111, "detect.post": 10_000}
    t2: dict[str, float] = {}
    with timing.collect(t2), timing.section("detect"):
        det.detect(scene, [0], QUERIES[:2])  # served by the detection cache: no part runs
    assert t2 == {"detect": 0}


@pytest.mark.slow
def test_detector_parts_in_the_loop_result(tiny, scene):
    """A real (tiny) SAM3 through Finder.find: the result's timings split detect into load, pre,
    forward and post, all positive and within detect; loading happens in the first loop only."""
    from finder.api import Finder
    from finder.config import FinderConfig
    from test_timings import assert_consistent

    cfg = FinderConfig(
        detector="sam3", detector_options={"model_path": str(tiny("sam3")), "score_threshold": 0.0}, max_loops=2
    )
    res = Finder(cfg).find(scene, "the mug")
    assert len(res.trace) == 2  # a tiny random model finds nothing to accept: both loops run
    t = res.timings
    parts = {p: t.get(f"detect.{p}", 0.0) for p in ("load", "pre", "forward", "post")}
    assert all(v > 0 for v in parts.values()), t
    assert sum(parts.values()) <= t["detect"]
    assert "detect.load" in res.trace[0].timings and all("detect.load" not in s.timings for s in res.trace[1:])
    assert_consistent(res)
