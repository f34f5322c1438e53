"""``finder serve`` under load: 200 find jobs from 8 concurrent clients, on loopback only.

Starts the service in this process (uvicorn in a thread, 127.0.0.1, a free port) over a temporary
data root holding a copy of the demo scene, then each client thread submits a job (POST /v1/find,
retrying on 429), polls GET /v1/jobs/{id} every 20 ms until it ends, and submits the next. Prints throughput
(jobs/s over the whole run), p50/p95 latency from submit to done (as the client saw it, and as
the server recorded it), the count of each final status and of 429 retries; fails if any job is
lost (every job must end found / not_found / cancelled / error).

    .venv/bin/python benchmarks/bench_service.py [--requests 200] [--clients 8] [--workers 2]
"""

from __future__ import annotations

import argparse
import collections
import itertools
import json
import shutil
import socket
import statistics
import tempfile
import threading
import time
from pathlib import Path

import httpx
import uvicorn

from finder.find_cli import demo_scene_path
from finder.service.app import create_app
from finder.service.models import ServiceSettings

FINAL = {"found", "not_found", "cancelled", "error"}


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--requests", type=int, default=200)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-queue", type=int, default=16)
    args = ap.parse_args()

    demo = demo_scene_path()
    queries = [json.loads(line)["query"] for line in (demo / "queries.jsonl").read_text().splitlines() if line]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "root"
        shutil.copytree(demo, root / "demo")
        settings = ServiceSettings(data_root=root, workers=args.workers, max_queue=args.max_queue)
        app = create_app(settings)
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
        thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
        thread.start()
        while not server.started:
            time.sleep(0.01)
        url = f"http://127.0.0.1:{sock.getsockname()[1]}"

        work = iter(range(args.requests))
        lock = threading.Lock()
        results: list[dict] = []
        retries = collections.Counter()
        qcycle = itertools.cycle(queries)

        def client() -> None:
            with httpx.Client(base_url=url, timeout=30) as c:
                while True:
                    with lock:
                        i = next(work, None)
                        q = next(qcycle)
                    if i is None:
                        return
                    t0 = time.perf_counter()
                    while True:
                        r = c.post("/v1/find", json={"scene": "demo", "query": q})
                        if r.status_code != 429:
                            break
                        with lock:
                            retries["429"] += 1
                        time.sleep(0.01)
                    assert r.status_code == 202, r.text
                    job = r.json()["id"]
                    deadline = time.monotonic() + 120
                    while True:
                        view = c.get(f"/v1/jobs/{job}").json()
                        if view["status"] in FINAL or time.monotonic() > deadline:
                            break
                        time.sleep(0.02)
                    with lock:
                        results.append(
                            {
                                "status": view["status"],
                                "query": q,
                                "reason": view["error"] or (view["result"] or {}).get("reason"),
                                "client_s": time.perf_counter() - t0,
                                "server_s": (view["finished_at"] or 0) - view["submitted_at"],
                            }
                        )

        t_start = time.perf_counter()
        clients = [threading.Thread(target=client) for _ in range(args.clients)]
        for t in clients:
            t.start()
        for t in clients:
            t.join()
        wall = time.perf_counter() - t_start
        server.should_exit = True
        thread.join(10)
        sock.close()

    counts = collections.Counter(r["status"] for r in results)
    lat = [r["client_s"] * 1000 for r in results]
    srv = [r["server_s"] * 1000 for r in results]
    print(
        f"{len(results)} jobs, {args.clients} clients, {args.workers} workers, max queue {args.max_queue}: "
        f"{wall:.2f} s, {len(results) / wall:.1f} jobs/s"
    )
    print(
        f"latency submit->done (client): p50 {statistics.median(lat):.1f} ms, p95 {pct(lat, 0.95):.1f} ms, "
        f"max {max(lat):.1f} ms"
    )
    print(f"latency submit->done (server): p50 {statistics.median(srv):.1f} ms, p95 {pct(srv, 0.95):.1f} ms")
    print(
        "final status: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f"; 429 retries: {retries['429']}"
    )
    for (q, why), n in collections.Counter(
        (r["query"], r["reason"]) for r in results if r["status"] == "error"
    ).most_common(3):
        print(f"  error x{n}: {q!r}: {why}")
    assert len(results) == args.requests, f"lost jobs: {args.requests - len(results)}"
    assert set(counts) <= FINAL, f"jobs not finished: {counts}"


if __name__ == "__main__":
    main()
