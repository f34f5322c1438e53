"""Progress of long commands: a live bar on a terminal, plain lines in logs, nothing when quiet.

Library functions take a :class:`Reporter` (or a plain ``print``-like callable, or None for
silence) and report through it; only the command line decides where it goes::

    with progress_reporter(console, quiet) as rep:
        run_retrieval(..., progress=rep)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Union

from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


class Task:
    """One counted piece of work (frames rendered, queries run); see :meth:`Reporter.task`."""

    def __init__(self, reporter: Reporter, description: str, total: int, unit: str, every: int) -> None:
        self._rep, self._description, self._total, self._unit, self._every = reporter, description, total, unit, every
        self._done, self._t0 = 0, time.perf_counter()
        self._id: TaskID | None = None
        if reporter.bar is not None:
            self._id = reporter.bar.add_task(escape(description), total=total, unit=unit, info="")

    def advance(self, n: int = 1, info: str = "") -> None:
        """``n`` more done; ``info`` is a short text shown after the bar (e.g. ``"S@1 81.2"``)."""
        self._done += n
        if self._id is not None and self._rep.bar is not None:
            self._rep.bar.update(self._id, advance=n, info=escape(info))
        elif self._every and (self._done % self._every == 0 or self._done == self._total):
            line = f"{self._description} {self._done}/{self._total} {self._unit}".rstrip()
            self._rep.note(f"{line}, {time.perf_counter() - self._t0:.0f}s" + (f", {info}" if info else ""))


class Reporter:
    """Where progress goes: ``write`` takes plain lines; with a ``bar``, tasks show as live bars instead
    of counter lines. ``Reporter()`` reports nothing."""

    def __init__(self, write: Callable[[str], None] | None = None, bar: Progress | None = None) -> None:
        self.write, self.bar = write, bar

    def note(self, text: str) -> None:
        """A plain line (above the bars when they are live)."""
        if self.write is not None:
            self.write(text)

    def task(self, description: str, total: int, unit: str = "", every: int = 0) -> Task:
        """A counted task: a bar when live, else a counter line every ``every`` steps and at the end
        (``every=0``: none)."""
        return Task(self, description, total, unit, every)


ProgressArg = Union[Reporter, Callable[[str], None], None]


def as_reporter(progress: ProgressArg) -> Reporter:
    """A Reporter from what a library function was given: a Reporter, a line callable, or None (silent)."""
    if isinstance(progress, Reporter):
        return progress
    return Reporter(progress)


def _bar(console: Console) -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[unit]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        TextColumn("{task.fields[info]}"),
        console=console,
    )


@contextmanager
def progress_reporter(console: Console | None = None, quiet: bool = False) -> Iterator[Reporter]:
    """Live bars when ``console`` is a terminal, plain lines otherwise, nothing with ``quiet``.
    The bars are stopped on leaving, also on Ctrl-C or an error."""
    console = console or Console(highlight=False)
    if quiet:
        yield Reporter()
        return
    write = lambda text: console.print(escape(text))  # noqa: E731
    if not console.is_terminal:
        yield Reporter(write)
        return
    with _bar(console) as bar:
        yield Reporter(write, bar)
