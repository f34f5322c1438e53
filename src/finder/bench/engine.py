"""The benchmarks' side of the engines (:mod:`finder.engine`): what a worker keeps between its
tasks, how the driver writes a log line, and the engine a benchmark run uses.

A benchmark (``finder.bench.runner``, ``finder.bench.sequential`` / ``qa``) hands module-level
task functions to an engine; each task names its scene folder, and the task function takes the
scene from :func:`worker_scene` and whatever it builds on it (a Finder with its detection
cache, a static map) from :func:`worker_cached`. These caches live in the worker process - a
pool's, a Ray worker's, or the driver's own for the serial engine - and outlive one task, so a
worker loads each scene about once per run, not once per query. The engines themselves are in
:mod:`finder.engine` and :mod:`finder.ray_engine` (top-level: ``finder world suite`` builds its
scenes on them too, and ``finder.world`` may not import ``finder.bench``).
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from finder.engine import Engine

# ---------------------------------------------------------------- worker side
# What a worker process builds once and keeps between tasks (a pool's or a Ray worker's, or the
# driver's own when it runs the tasks): the scene it last loaded and what was built on it.
_WORKER: dict[Any, Any] = {}


def worker_scene(path: str):
    """The scene at ``path``, loaded once per worker; loading another scene drops everything
    built on the previous one (its image cache is the big memory cost)."""
    from finder.scene import load_scene

    if _WORKER.get("scene_path") != path:
        _WORKER.clear()
        _WORKER["scene_path"], _WORKER["scene"] = path, load_scene(path)
    return _WORKER["scene"]


def worker_cached(key: Any, make: Callable[[], Any]) -> Any:
    """``make()``, built once per worker and scene (call :func:`worker_scene` first)."""
    if key not in _WORKER:
        _WORKER[key] = make()
    return _WORKER[key]


# ---------------------------------------------------------------- driver
def append_line(fh, line: str) -> None:
    """One whole JSONL line, written and flushed with Ctrl-C held back (a resume never sees it torn)."""
    block = hasattr(signal, "pthread_sigmask")
    if block:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        fh.write(line + "\n")
        fh.flush()
    finally:
        if block:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextmanager
def engine_scope(engine: Engine | None, workers: int, ray: str | None) -> Iterator[Engine]:
    """``engine`` as it is (its owner closes it), else one built for ``workers`` / ``ray`` and
    closed on the way out: waited for when the block finished, stopped at once on Ctrl-C or an error."""
    if engine is not None:
        yield engine
        return
    from finder.engine import engine_for

    with engine_for(workers, ray) as own:
        yield own
