"""Engines: where a benchmark's work runs - in this process, in a process pool, or on Ray.

Every long command that runs many independent pieces of work (``finder bench retrieval /
ablations / noise / budget / sequential / qa``, ``finder world suite``) hands them to one
:class:`Engine`. The driver (the command's own process) keeps everything that must happen once
and in order: it writes the JSONL logs as results arrive, resumes, reports. An engine only runs
``fn(task)`` for each task and yields the results as they finish, in any order::

    with engine_for(workers=2) as engine:          # or ray="local", ray="auto", ray="ray://..."
        for outcome in engine.map(run_query, tasks, group=scene_of):
            append_line(log, outcome.model_dump_json())   # finder.bench.engine

Implementations are chosen by name through the registry (kind ``engine``): ``serial`` (this
process; the default), ``pool`` (``workers`` forked processes; the default when ``--workers``
is above 1) and ``ray`` (:mod:`finder.ray_engine`, imported only when chosen; the ``ray``
extra). ``group`` names each task's scene: an engine may keep a group's tasks together so a
worker loads a scene once (Ray cuts work into per-scene chunks); the process pool needs no
hint, because tasks arrive in scene order and its workers cache the scene they last loaded.

This module sits beside :mod:`finder.progress` at the top of the package, not in
``finder.bench``: ``finder world suite`` builds scenes on the same engines, and
``finder.world`` may not import ``finder.bench`` (which imports the world; tests/test_layering).

Ctrl-C: the workers of a pool ignore SIGINT (a terminal sends it to the whole process group)
and the driver stops them at once (:meth:`Engine.close` with ``finished=False``); a Ray engine
cancels its tasks. Results never depend on the engine: every task is seeded by its own data.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from typing import Any, ClassVar, TypeVar

from typer.core import TyperCommand

from finder.errors import ConfigError
from finder.registry import create, register, register_builtin_modules

T = TypeVar("T")
R = TypeVar("R")

# the Ray engine registers itself when first looked up (it imports ray only when built)
register_builtin_modules("engine", ["finder.ray_engine"])


class Engine(ABC):
    """Runs ``fn`` over tasks and yields the results as they finish (any order).

    ``fn`` must be a module-level function and tasks plain picklable data: a pool or a Ray
    cluster runs them in other processes. Use as a context manager, or call :meth:`close`."""

    name: ClassVar[str] = ""

    @property
    @abstractmethod
    def slots(self) -> int:
        """How many tasks run at once."""

    @abstractmethod
    def map(self, fn: Callable[[T], R], tasks: Sequence[T], group: Callable[[T], str] | None = None) -> Iterator[R]:
        """``fn(task)`` for every task, yielded as each finishes; ``group(task)``: its scene."""

    def check_paths(self, paths: Sequence[str]) -> None:
        """Fail (ConfigError) when a worker cannot read one of ``paths``; workers on this machine can."""

    def close(self, finished: bool = True) -> None:
        """Release the workers: wait for them when ``finished``, else (Ctrl-C, an error) stop them now."""

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self.close(finished=exc_type is None)


@register("engine", "serial")
class SerialEngine(Engine):
    """Every task in this process, one after the other (a Ctrl-C lands in the driver itself)."""

    name = "serial"

    def __init__(self, workers: int = 1) -> None:
        pass

    @property
    def slots(self) -> int:
        return 1

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], group: Callable[[T], str] | None = None) -> Iterator[R]:
        return map(fn, tasks)


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the driver (a SIGINT to the process group reaches them too): the
    driver stops the pool at once instead of waiting on workers that each raise mid-query."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _context() -> Any:
    """A multiprocessing context whose pool workers may start processes of their own (a scene
    built in a worker renders its frames in a pool): pool workers are daemons by default, and
    a daemon may not have children. The driver still stops them all (terminate) on any exit."""
    base = mp.get_context("spawn" if os.name == "nt" else "fork")

    class Worker(base.Process):  # type: ignore[name-defined]
        @property
        def daemon(self) -> bool:
            return False

        @daemon.setter
        def daemon(self, value: bool) -> None:
            pass

    class Context(type(base)):  # type: ignore[misc]
        Process = Worker

    return Context()


@register("engine", "pool")
class PoolEngine(Engine):
    """``workers`` forked processes; each takes the next task as it finishes one (chunks of 1)."""

    name = "pool"

    def __init__(self, workers: int = 2) -> None:
        if workers < 1:
            raise ConfigError(f"workers must be at least 1, got {workers}", "pass --workers 1 or more")
        self.workers = workers
        self._pool: Any = _context().Pool(workers, initializer=_ignore_sigint)

    @property
    def slots(self) -> int:
        return self.workers

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], group: Callable[[T], str] | None = None) -> Iterator[R]:
        return self._pool.imap_unordered(fn, tasks, chunksize=1)

    def close(self, finished: bool = True) -> None:
        if self._pool is None:
            return
        if finished:
            self._pool.close()
        else:  # Ctrl-C or an error: stop the workers now, do not wait for their tasks
            self._pool.terminate()
        self._pool.join()
        self._pool = None


def make_engine(kind: str, **options: Any) -> Engine:
    """The engine registered as ``kind`` (serial, pool, ray, or a plugin's), built with ``options``."""
    engine: Engine = create("engine", kind, **options)
    return engine


def engine_for(workers: int = 1, ray: str | None = None) -> Engine:
    """The engine a command line asks for: Ray when ``ray`` is given ("local" starts a local Ray
    with ``workers`` CPUs when above 1, else the machine's cores; "auto" or "ray://host:port"
    joins a cluster), a process pool for ``workers`` above 1, else this process."""
    if workers < 1:
        raise ConfigError(f"workers must be at least 1, got {workers}", "pass --workers 1 or more")
    if ray is not None:
        return make_engine("ray", address=ray, cpus=workers if workers > 1 else None)
    return make_engine("pool", workers=workers) if workers > 1 else make_engine("serial")


# ---------------------------------------------------------------- command line
RAY_HELP = (
    "Run on Ray (the ray extra): --ray alone starts a local Ray with this machine's cores (or --workers N "
    "CPUs); --ray auto or --ray ray://HEAD:10001 joins a running cluster."
)


def ray_flag_args(args: list[str]) -> list[str]:
    """``--ray`` given no address (last, or before another option) reads as ``--ray local``."""
    return [
        "--ray=local" if a == "--ray" and (i + 1 == len(args) or args[i + 1].startswith("-")) else a
        for i, a in enumerate(args)
    ]


class RayFlagCommand(TyperCommand):
    """A command whose ``--ray`` option may be given with or without an address (``cls=`` of a
    typer command; typer options otherwise always take their value)."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        return super().parse_args(ctx, ray_flag_args(list(args)))
