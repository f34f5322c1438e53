"""Ray as the engine of every benchmark (``--ray`` on ``finder bench ...`` and ``finder world suite``).

``--ray`` (address ``local``) starts a private local Ray with the machine's cores (or
``--workers N`` CPUs) and shuts it down at the end; ``--ray auto`` joins the cluster this
machine belongs to and ``--ray ray://HOST:10001`` one reached through Ray Client (both left
running). Nothing leaves the machine: usage statistics are off (``RAY_USAGE_STATS_ENABLED=0``
unless set) and no dashboard is started.

How the work is cut. The tasks of one call are grouped by scene and each scene's tasks cut
into chunks of about n / (8 x CPUs) tasks (chunks never mix scenes). Every chunk is one Ray
*streaming generator task* (``num_returns="streaming"``) that runs its tasks in turn and
yields each result as soon as it is done. The driver submits every chunk at once, in scene
order, and waits on all the generators together (``ray.wait``), so it receives results one by
one as queries finish anywhere in the cluster and appends each JSONL line then: the log, the
resume and the report are the driver's, exactly as with the process pool. Generator tasks
rather than actors: Ray's scheduler spreads and balances them over whatever CPUs the cluster
has, a cancelled or failed chunk is one task, and no actor has to be kept alive or sized. What
a worker builds once - the loaded scene with its frame index and image cache, the Finder with
its detection cache, a static map - lives in the worker process's module cache
(``finder.bench.engine.worker_scene``), which Ray keeps between the tasks of a job; chunks of a
scene are submitted together, so a worker loads each scene about once, not once per query.

Scene data reaches the workers by path: on a cluster of several machines the suite folder and
the output folder (static maps are written and read there) must be on storage every node
mounts at the same path. :meth:`RayEngine.check_paths` asks every node before any work starts
and names the first folder a node cannot see.

Through Ray Client (``ray://``), which runs no generator tasks, a chunk is a plain task of at
most 4 tasks whose results reach the driver, and the log, together.

Ctrl-C: the driver cancels every chunk still running (``ray.cancel``), keeps the log whole
(each line is written with SIGINT held back) and, for a local Ray it started, shuts it down.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from finder.engine import Engine
from finder.errors import ConfigError, FinderError
from finder.registry import register

T = TypeVar("T")
R = TypeVar("R")

OBJECT_STORE_BYTES = 200 * 2**20  # results are small; a local Ray on a small machine needs little
CHUNKS_PER_CPU = 8  # a short idle tail at the end of each call; a worker keeps its scene between chunks
CLIENT_CHUNK = 4  # at most this many tasks per chunk through Ray Client (results come a chunk at a time)
INSTALL = "pip install 'finder-grounding[ray]' (the ray extra; `make test` installs it)"


def _import_ray() -> Any:
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # before ray is imported: no usage reports
    try:
        import ray
    except ImportError as e:
        raise ConfigError(f"--ray needs Ray, which is not installed ({e})", INSTALL) from e
    return ray


def finder_env() -> dict[str, str]:
    """The FINDER_* settings of the driver, given to every Ray worker (a joined cluster's workers
    do not inherit the driver's environment), so outcomes do not depend on where a task ran."""
    return {k: v for k, v in os.environ.items() if k.startswith("FINDER_")}


def chunks(tasks: Sequence[T], group: Callable[[T], str] | None, cpus: int, most: int | None = None) -> list[list[T]]:
    """``tasks`` cut into chunks that never mix groups, about ``len(tasks) / (8 * cpus)`` each
    (at most ``most``), a group's chunks of near-equal size, groups in order of first appearance."""
    size = max(1, min(math.ceil(len(tasks) / (CHUNKS_PER_CPU * max(1, cpus))), most or len(tasks)))
    groups: dict[str, list[T]] = {}
    for i, t in enumerate(tasks):
        groups.setdefault(group(t) if group is not None else str(i // size), []).append(t)
    out: list[list[T]] = []
    for g in groups.values():
        n = math.ceil(len(g) / size)  # chunks of this group, their sizes differing by at most one
        bounds = [len(g) * i // n for i in range(n + 1)]
        out += [g[a:b] for a, b in zip(bounds, bounds[1:])]
    return out


def run_chunk(fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[R]:
    """The body of one Ray generator task: each task's result, yielded as soon as it is done."""
    for t in tasks:
        yield fn(t)


def run_chunk_list(fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
    """The body of one plain Ray task (Ray Client runs no generator tasks): every result at once."""
    return [fn(t) for t in tasks]


def _paths_missing(paths: Sequence[str]) -> tuple[str, list[str]]:
    import socket

    return socket.gethostname(), [p for p in paths if not os.path.exists(p)]


@register("engine", "ray")
class RayEngine(Engine):
    """Tasks as Ray streaming generator tasks, one per chunk of a scene's tasks (module docstring).

    ``address``: None or "local" starts a local Ray with ``cpus`` CPUs (default: the machine's
    cores) and shuts it down on :meth:`close`; "auto" or "ray://host:port" joins a running
    cluster. A Ray already initialised in this process is used as it is (and left running)."""

    name = "ray"

    def __init__(self, address: str | None = None, cpus: int | None = None) -> None:
        ray = _import_ray()
        self._ray = ray
        self.address = address if address not in (None, "", "local") else "local"
        if cpus is not None and cpus < 1:
            raise ConfigError(f"a local Ray needs at least 1 CPU, got {cpus}", "pass --workers 1 or more")
        if cpus is not None and self.address != "local":
            raise ConfigError(
                "--workers sets the CPUs of a local Ray only", f"leave --workers out with --ray {self.address}"
            )
        self._connected = False
        if not ray.is_initialized():
            common: dict[str, Any] = {
                "log_to_driver": False,
                "logging_level": logging.WARNING,
                "namespace": "finder",
            }
            try:
                if self.address == "local":
                    ray.init(
                        address="local",
                        num_cpus=cpus or os.cpu_count() or 1,
                        include_dashboard=False,
                        object_store_memory=OBJECT_STORE_BYTES,
                        **common,
                    )
                else:
                    ray.init(address=self.address, runtime_env={"env_vars": finder_env()}, **common)
            except (ConnectionError, ValueError, RuntimeError) as e:
                raise ConfigError(
                    f"cannot start or join Ray at {self.address!r}: {e}",
                    "pass --ray alone for a local Ray, --ray auto on a node of a running cluster, "
                    "or --ray ray://HEAD:10001",
                ) from e
            self._connected = True
        self._cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        # Ray Client (ray://) runs no streaming generators: there a chunk is a plain task, smaller,
        # whose results reach the driver (and the log) together
        from ray.util.client import ray as client_ray

        self.client = bool(client_ray.is_connected())
        if self.client:
            self._remote = ray.remote(run_chunk_list).options(max_retries=0)
        else:
            self._remote = ray.remote(run_chunk).options(num_returns="streaming", max_retries=0)
        self._running: list[Any] = []

    @property
    def slots(self) -> int:
        return self._cpus

    def check_paths(self, paths: Sequence[str]) -> None:
        """Fail before any work when a node of a multi-machine cluster cannot see one of
        ``paths`` (scene folders: they reach the workers by path). A local Ray shares this disk."""
        if self.address == "local" or not paths:
            return
        ray = self._ray
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        probe = ray.remote(_paths_missing)
        nodes = [n["NodeID"] for n in ray.nodes() if n.get("Alive")]
        refs = [
            probe.options(num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(node, soft=False)).remote(
                list(paths)
            )
            for node in nodes
        ]
        for host, missing in ray.get(refs):
            if missing:
                raise ConfigError(
                    f"Ray node {host} cannot see {missing[0]}"
                    + (f" (and {len(missing) - 1} more)" if missing[1:] else ""),
                    "put the suite and the --out folder on storage every node mounts at the same path "
                    "(README: Benchmarks on Ray)",
                )

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], group: Callable[[T], str] | None = None) -> Iterator[R]:
        ray = self._ray
        if not tasks:
            return
        cut = chunks(tasks, group, self._cpus, most=CLIENT_CHUNK if self.client else None)
        pending = [self._remote.remote(fn, c) for c in cut]
        self._running = pending
        try:
            while pending:
                ready, _ = ray.wait(pending, num_returns=1)
                for g in ready:
                    if self.client:  # a plain task: its whole list of results
                        pending.remove(g)
                        yield from self._get(g)
                        continue
                    try:
                        ref = next(g)
                    except StopIteration:
                        pending.remove(g)
                        continue
                    yield self._get(ref)
        finally:
            if pending:  # Ctrl-C, an error, or the caller stopped reading: stop what still runs
                self._cancel(pending)
            self._running = []

    def _get(self, ref: Any) -> Any:
        ray = self._ray
        try:
            return ray.get(ref)
        except ray.exceptions.RayTaskError as e:
            if isinstance(e.cause, KeyboardInterrupt):  # a Ctrl-C that reached the worker too
                raise KeyboardInterrupt from None
            if isinstance(e.cause, Exception):  # the task's own error, as a pool re-raises it
                raise e.cause from e  # (a FinderError keeps its message and fix for the CLI)
            raise
        except ray.exceptions.TaskCancelledError:
            raise KeyboardInterrupt from None
        except ray.exceptions.RayError as e:  # a worker or node died, an object was lost
            raise FinderError(
                f"a Ray task failed: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}",
                "rerun the same command to resume: every finished query is logged",
            ) from e

    def _cancel(self, gens: Sequence[Any]) -> None:
        for g in gens:
            try:
                self._ray.cancel(g, force=True)
            except Exception:  # already finished or its worker gone: nothing left to stop
                pass

    def close(self, finished: bool = True) -> None:
        if self._running:
            self._cancel(self._running)
            self._running = []
        if self._connected and self._ray.is_initialized():
            self._ray.shutdown()
        self._connected = False
