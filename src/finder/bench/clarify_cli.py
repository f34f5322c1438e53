"""``finder bench clarify``: the ask-back benchmark (``finder.bench.clarify``)."""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape

console = Console(highlight=False)


def clarify(
    suite: list[str] = typer.Option(
        ["household-v1"], "--suite", help="Suite names, folders or spec files (repeatable), e.g. household-v1."
    ),
    out: Optional[Path] = typer.Option(None, help="Output folder (default runs/clarify/<suites>)."),
    limit: Optional[int] = typer.Option(
        None, help="At most N ambiguous and N unambiguous queries per scene (N >= 1; default all)."
    ),
    preset_name: str = typer.Option("adaptive", "--preset", help="Finder preset (run with ask: auto)."),
    seed: int = typer.Option(0, help="Seed of the ambiguous queries (which instance the person means)."),
    workers: int = typer.Option(1, "--workers", min=1, max=1, help="Worker processes (this bench runs in one)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress: print only the final report."),
) -> None:
    """Ask back: asks on ambiguous / unambiguous queries, answers resolved, descriptions read back."""
    from finder.bench.clarify import run_clarify, write_report
    from finder.config import preset
    from finder.errors import check_output_folder
    from finder.limits import check_limit
    from finder.world.suite_cli import check_suite

    check_limit(limit)
    preset(preset_name)  # an unknown preset: a ConfigError naming the presets
    for name in suite:
        check_suite(name)  # a suite not built: refused before any work
    label = "+".join(Path(s).stem for s in suite)
    out = out or Path("runs") / "clarify" / label
    check_output_folder(out, "--out")
    t0 = time.perf_counter()
    say = None if quiet else (lambda text: console.print(escape(text)))
    results = run_clarify(suite, out, preset_name=preset_name, limit=limit, seed=seed, progress=say)
    command = "finder " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else ""
    text = write_report(results, out, command=command)
    typer.echo(text + f"\nwall {time.perf_counter() - t0:.0f} s, {len(results)} queries")
    console.print(f"reports in {escape(str(out))}/ (report.md, summary.json, outcomes.jsonl)")


def register(app: typer.Typer) -> None:
    app.command("clarify")(clarify)
