"""Wall time and peak memory of the full Object Retrieval suite with the rule stages.

    .venv/bin/python benchmarks/bench_retrieval.py [--suite household-v1] [--workers 2] [--method adaptive]

Builds nothing: the suite must exist (`finder world suite --name household-v1`). Runs the
method on every query into a fresh temporary folder (no resume, no detection cache on disk)
and prints wall time, queries per second, mean per-query time and the peak resident memory
of the main process and of the largest worker. Target: under 20 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

from finder.bench.metrics import split_table
from finder.bench.runner import run_retrieval
from finder.world.suites import load_suite


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="household-v1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", default="adaptive")
    ap.add_argument("--limit", type=int, default=None, help="queries per scene (default: all)")
    args = ap.parse_args()
    suite = load_suite(args.suite)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_retrieval(suite, [args.method], Path(tmp), workers=args.workers, limit=args.limit)
        wall = time.perf_counter() - t0
    outs = res[args.method]
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    t = split_table(outs)["overall"]
    print(
        f"suite {suite.name}: {len(outs)} queries over {len(suite)} scenes, method {args.method}, "
        f"{args.workers} worker(s)"
    )
    print(
        f"  wall time {wall:.1f} s ({wall / 60:.1f} min; target < 20 min), {len(outs) / wall:.2f} queries/s, "
        f"mean T_q {t.mean_time_s:.3f} s"
    )
    print(f"  peak RSS: main process {own:.0f} MiB, largest worker {kids:.0f} MiB")
    print(f"  S@0.5 {t.s['S@0.5']:.2f}  S@1 {t.s['S@1']:.2f}  LocErr {t.loc_err}")


if __name__ == "__main__":
    main()
