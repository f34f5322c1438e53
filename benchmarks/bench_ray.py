"""Wall time of the same benchmark work on the process pool and on a local Ray (issue 16).

    .venv/bin/python benchmarks/bench_ray.py [--suite bench-ray-v1] [--cpus 2] [--rounds 2] [--method M ...] [--build]

Runs every query of the suite with each method (default: static-map and the eight rule-based
ablation variants) into a fresh temporary folder, once on a
process pool of ``--cpus`` workers and once on a local Ray with ``--cpus`` CPUs, alternating
which engine goes first in each round (the CPUs are shared, so single runs are noisy). Ray's
wall time includes starting and stopping its local cluster; its start-up and its work alone
are printed as well. The two engines' outcomes are compared query by query (wall times left
out). ``--build`` also times building the suite's scenes (``finder world suite``) on both.
Target: Ray's wall time within 1.3x of the pool's. The suite is built first if missing.

The default suite, ``bench-ray-v1`` (defined here: six smoke-sized scenes of 3-4 rooms with
20 + 20 queries each, 240 queries, 2,160 runs with the nine methods, about a minute of work on
two cores), is sized so the comparison is about the work: a local Ray costs a fixed 5-10 s to
start and stop (printed apart), which on the 40-query smoke-v1 (``--suite smoke-v1``) is about
half of the pool's time; a real suite (household-v1: ~1,500 queries per method) runs minutes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("FINDER_TEXT_SIMILARITY", "lexical")  # as the tests: no MiniLM needed

from finder.bench.cli import ABLATIONS  # noqa: E402
from finder.bench.runner import run_retrieval  # noqa: E402
from finder.engine import engine_for  # noqa: E402
from finder.world.suites import SuiteScene, build_suite, get_suite_spec, load_suite  # noqa: E402

# the static map and the ablation variants that need no model server
RULE_METHODS = ["static-map", *(m for m in ABLATIONS if m != "llm-selection-planner")]


def _bench_spec_file() -> Path:
    """bench-ray-v1 as a spec file (``finder world suite --name FILE`` builds it into the cache)."""
    spec = get_suite_spec("smoke-v1").model_copy(
        update={
            "name": "bench-ray-v1",
            "description": "6 smoke-sized scenes, 20 + 20 queries each (benchmarks/bench_ray.py)",
            "n_simple": 20,
            "n_hard": 20,
            "scenes": [
                SuiteScene(seed=40 + k, world={"rooms": r, "floors": 1}) for k, r in enumerate((3, 4, 3, 4, 3, 4))
            ],
        }
    )
    path = Path(tempfile.gettempdir()) / "finder-bench-ray-v1.json"
    path.write_text(spec.model_dump_json(indent=1))
    return path


def _records(results: dict) -> dict:
    out = {}
    for m, outs in results.items():
        for o in outs:
            d = o.model_dump(exclude={"time_s"})
            d["extra"] = {k: v for k, v in d["extra"].items() if k != "timings"}
            out[(m, o.query_id)] = d
    return out


def _retrieval(kind: str, suite, methods: list[str], cpus: int) -> tuple[dict[str, float], dict]:
    """Seconds of one run on ``kind`` ("pool" or "ray") - wall, start-up, work, shutdown - and its records."""
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        engine = engine_for(cpus, ray="local" if kind == "ray" else None)
        t1 = time.perf_counter()
        try:
            res = run_retrieval(suite, methods, Path(tmp), engine=engine)
        finally:
            t2 = time.perf_counter()
            engine.close()
    t3 = time.perf_counter()
    return {"wall": t3 - t0, "up": t1 - t0, "work": t2 - t1, "down": t3 - t2}, _records(res)


def _build(kind: str, name: str, cpus: int) -> float:
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        build_suite(name, Path(tmp) / "suite", workers=cpus, ray="local" if kind == "ray" else None)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default="bench-ray-v1", help="suite name, spec file or folder (built when missing)")
    ap.add_argument("--cpus", type=int, default=2, help="pool workers and local Ray CPUs")
    ap.add_argument("--rounds", type=int, default=2, help="pool/Ray pairs, alternating which runs first")
    ap.add_argument("--method", action="append", help="methods (repeatable; default: static-map + 8 rule ablations)")
    ap.add_argument("--build", action="store_true", help="also time building the suite's scenes on each engine")
    args = ap.parse_args()
    methods = args.method or RULE_METHODS
    name = str(_bench_spec_file()) if args.suite == "bench-ray-v1" else args.suite
    if (Path(name) / "suite.json").is_file():
        suite = load_suite(name)
    else:  # a name or spec file: built (or found up to date) in the suite cache
        t0 = time.perf_counter()
        suite = load_suite(build_suite(name, workers=args.cpus))
        print(f"suite {suite.name} ready in {time.perf_counter() - t0:.0f} s")
    n = len(suite.queries) * len(methods)
    print(f"suite {suite.name}: {len(suite)} scenes, {len(methods)} methods, {n} queries; {args.cpus} CPUs")
    secs: dict[str, list[dict[str, float]]] = {"pool": [], "ray": []}
    same = True
    for r in range(args.rounds):
        order = ["pool", "ray"] if r % 2 == 0 else ["ray", "pool"]
        recs = {}
        for kind in order:
            t, recs[kind] = _retrieval(kind, suite, methods, args.cpus)
            secs[kind].append(t)
            print(
                f"  round {r + 1} {kind:4s}: {t['wall']:6.1f} s wall "
                f"(start-up {t['up']:.1f} s, work {t['work']:.1f} s, shutdown {t['down']:.1f} s)"
            )
        same = same and recs["pool"] == recs["ray"]

    def med(kind: str, key: str) -> float:
        return statistics.median(t[key] for t in secs[kind])

    pool, ray = med("pool", "wall"), med("ray", "wall")
    fixed = med("ray", "up") + med("ray", "down")
    print(f"retrieval, median of {args.rounds}: pool {pool:.1f} s, Ray {ray:.1f} s wall")
    print(f"  Ray / pool = {ray / pool:.2f} (target <= 1.30); outcomes identical: {'yes' if same else 'NO'}")
    print(
        f"  work alone: pool {med('pool', 'work'):.1f} s, Ray {med('ray', 'work'):.1f} s "
        f"(ratio {med('ray', 'work') / med('pool', 'work'):.2f}); Ray's fixed cost (start + stop) {fixed:.1f} s"
    )
    if args.build:
        if not (Path(name) / "suite.json").is_file():
            b = {kind: _build(kind, name, args.cpus) for kind in ("pool", "ray")}
            print(
                f"world suite {suite.name} built from scratch: pool {b['pool']:.1f} s, Ray {b['ray']:.1f} s, "
                f"ratio {b['ray'] / b['pool']:.2f}"
            )
        else:
            print("--build needs a suite name or spec file (it builds into a temporary folder), not a folder")


if __name__ == "__main__":
    main()
