"""Benchmark: per-frame latency of the Hugging Face detector backends, cold and cached.

Run::

    python benchmarks/bench_detectors.py                       # all backends, tiny random models
    python benchmarks/bench_detectors.py --backend sam3 --model-path DIR --device cuda --dtype bfloat16
    python benchmarks/bench_detectors.py --backend owlv2 --model-path DIR --segmenter sam --segmenter-path SAMDIR

Without ``--model-path`` each backend runs a tiny randomly initialised model
(``finder.perceive.hf.tiny``): the figures then measure Finder's plumbing (image
preprocessing, post-processing, box -> mask, RLE, caching), not a real network. The
scene is synthetic: ``--frames`` random frames of ``--size`` with a box at 1.5 m
before a 3 m wall. Prints, per backend: model load seconds, milliseconds per frame with
an empty cache (median of ``--repeats`` passes after one warm-up pass) and its split into
the detect stage's parts (``pre``: frame reading, processors, tokenisation; ``forward``: the
networks, CUDA synchronised; ``post``: scores, NMS, masks resampled to the frame, RLE;
``other``: cache bookkeeping and glue), milliseconds per frame for the same frames again
(served by the detection cache), detections per frame. Needs torch and transformers (``pip install -e ".[detectors]"``).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from finder.perceive.hf.tiny import build_tiny
from finder.registry import create
from finder.scene import load_scene
from finder.scene.imageio import write_color, write_depth
from finder.scene.model import Frame, Intrinsics
from finder.scene.native import write_scene_index
from finder.stages import PhraseQuery
from finder.timing import breakdown, collect, section

BACKENDS = ("sam3", "owlv2", "grounding_dino")
PARTS = ("pre", "forward", "post", "other")  # the detect stage's parts (finder.timing), "other" the rest
PHRASES = ["a red mug", "coffee cup", "wooden table", "chair", "sofa", "lamp", "plant", "book"]


def write_scene(root: Path, frames: int, width: int, height: int):
    k = Intrinsics.from_fov(width, height, 70.0)
    (root / "color").mkdir(parents=True)
    (root / "depth").mkdir()
    rng = np.random.default_rng(0)
    depth = np.full((height, width), 3.0, np.float32)
    depth[height // 3 : 2 * height // 3, width // 3 : 2 * width // 3] = 1.5
    recs = []
    for i in range(frames):
        c, d = root / f"color/{i:06d}.jpg", root / f"depth/{i:06d}.png"
        write_color(c, rng.integers(0, 256, (height, width, 3), dtype=np.uint8))
        write_depth(d, depth, 1000.0)
        recs.append(Frame(index=i, color_path=c, depth_path=d, pose=np.eye(4)))
    write_scene_index(root, name="bench", frames=recs, color_intrinsics=k)
    return load_scene(root)


def part_ms(timings: dict[str, float], part: str, frames: int) -> float:
    """Milliseconds per frame of one part of the detect stage ("other": the time no part claims)."""
    (detect,) = breakdown(timings)
    return 1e3 * (detect.unattributed if part == "other" else detect.parts.get(part, 0.0)) / frames


def bench(name: str, opts: dict, scene, queries, repeats: int) -> dict:
    det = create("detector", name, **opts)
    t0 = time.perf_counter()
    det.load()
    load_s = time.perf_counter() - t0
    frames = scene.frame_indices
    det.detect(scene, frames, queries)  # warm-up: first CUDA kernels, lazy segmenter load
    cold, parts = [], []
    for _ in range(repeats):
        det.clear_cache()
        timings: dict[str, float] = {}
        with collect(timings), section("detect"):  # the loop's detect stage and its parts
            t0 = time.perf_counter()
            dets = det.detect(scene, frames, queries)
            cold.append((time.perf_counter() - t0) * 1e3 / len(frames))
        parts.append(timings)
    t0 = time.perf_counter()
    det.detect(scene, frames, queries)
    cached = (time.perf_counter() - t0) * 1e3 / len(frames)
    return {
        "backend": name,
        "load_s": load_s,
        "cold_ms": statistics.median(cold),
        **{f"{p}_ms": statistics.median(part_ms(t, p, len(frames)) for t in parts) for p in PARTS},
        "cached_ms": cached,
        "dets": len(dets) / len(frames),
        "device": det.device,
        "dtype": str(det.dtype).replace("torch.", ""),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--backend", choices=[*BACKENDS, "all"], default="all")
    ap.add_argument("--model-path", help="real weights folder (requires a single --backend)")
    ap.add_argument("--segmenter", choices=["sam", "sam2"], help="box -> mask segmenter for owlv2/grounding_dino")
    ap.add_argument("--segmenter-path", help="segmenter weights folder (tiny random model when omitted)")
    ap.add_argument("--device", default="auto")
    ap.add_argument("--dtype", default="auto")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--phrases", type=int, default=3)
    ap.add_argument("--size", default="640x480", help="frame WIDTHxHEIGHT")
    ap.add_argument("--batch-size", type=int, default=1)
    ap.add_argument(
        "--score-threshold",
        type=float,
        default=None,
        help="default: the backend's own (0.0 with tiny models, so that post-processing is exercised)",
    )
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    if args.model_path and args.backend == "all":
        ap.error("--model-path needs a single --backend")
    width, height = (int(v) for v in args.size.lower().split("x"))
    names = BACKENDS if args.backend == "all" else (args.backend,)
    queries = [PhraseQuery(p.split()[-1], "primary", p) for p in (PHRASES * 4)[: args.phrases]]
    import torch
    import transformers

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene = write_scene(tmp / "scene", args.frames, width, height)
        rows = []
        for name in names:
            opts = {
                "device": args.device,
                "dtype": args.dtype,
                "batch_size": args.batch_size,
                "model_path": args.model_path or str(build_tiny(name, tmp / name)),
            }
            thr = args.score_threshold if args.score_threshold is not None else (None if args.model_path else 0.0)
            if thr is not None:
                opts["score_threshold"] = thr
            if args.segmenter and name != "sam3":
                opts["segmenter"] = args.segmenter
                opts["segmenter_path"] = args.segmenter_path or str(build_tiny(args.segmenter, tmp / args.segmenter))
            rows.append(bench(name, opts, scene, queries, args.repeats))
    weights = args.model_path or "tiny random models"
    print(
        f"torch {torch.__version__}, transformers {transformers.__version__}; {weights}; "
        f"{args.frames} frames {width}x{height}, {args.phrases} phrases, batch {args.batch_size}, "
        f"segmenter {args.segmenter or 'depth'}"
    )
    print(
        f"{'backend':<16}{'device':<8}{'dtype':<10}{'load s':>8}{'ms/frame':>10}"
        + "".join(f"{p:>9}" for p in PARTS)
        + f"{'cached':>10}{'dets/frame':>12}"
    )
    for r in rows:
        print(
            f"{r['backend']:<16}{r['device']:<8}{r['dtype']:<10}{r['load_s']:>8.2f}{r['cold_ms']:>10.1f}"
            + "".join(f"{r[p + '_ms']:>9.1f}" for p in PARTS)
            + f"{r['cached_ms']:>10.3f}{r['dets']:>12.1f}"
        )


if __name__ == "__main__":
    main()
