"""``finder bench ...``: Object Retrieval benchmark, ablations, perception-noise sweep."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape

app = typer.Typer(no_args_is_help=True)
console = Console(highlight=False)

ABLATIONS = ["single-shot", "no-feedback", "no-support", "rule-selector", "rule-judge", "global", "adaptive", "local"]


def _perception(miss_rate: float, fp_rate: float, score_noise: float) -> dict:
    return {
        k: v for k, v in (("miss_rate", miss_rate), ("false_positive_rate", fp_rate), ("score_noise", score_noise)) if v
    }


QUERY_SET = typer.Option(
    "basic",
    "--query-set",
    help="Query set of the suite: basic (queries.jsonl) or spatial (spatial_queries.jsonl; "
    "write it with `finder world queries SUITE --set spatial`).",
)
RETRY_ERRORS = typer.Option(True, help="On a rerun, run again the queries that ended in an error.")
QUIET = typer.Option(False, "--quiet", "-q", help="No progress: print only the final report.")


def _run(
    suite_name: str,
    methods: list[str],
    out: Optional[Path],
    workers: int,
    limit: Optional[int],
    perception: dict,
    title: str,
    tag: str,
    retry_errors: bool,
    quiet: bool,
    query_set: str = "basic",
) -> Path:
    from finder.bench.report import write_reports
    from finder.bench.runner import map_build_times, run_retrieval
    from finder.progress import progress_reporter
    from finder.world.suites import load_suite

    suite = load_suite(suite_name, query_set)
    # the default folder of a non-basic set is its own, so the two sets never share one
    out = out or Path("runs") / tag / (suite.name if query_set == "basic" else f"{suite.name}-{query_set}")
    t0 = time.perf_counter()
    try:
        with progress_reporter(console, quiet) as rep:
            results = run_retrieval(
                suite,
                methods,
                out,
                workers=workers,
                perception=perception,
                limit=limit,
                retry_errors=retry_errors,
                progress=rep,
            )
    except KeyboardInterrupt:
        typer.echo("interrupted: every finished query is logged; rerun the same command to resume", err=True)
        raise
    wall = time.perf_counter() - t0
    maps = map_build_times(out)
    extra = ""
    if maps:
        extra = "## Static map build (seconds per scene, not in per-query T_q)\n\n" + "\n".join(
            f"- {k}: {v:.1f}" for k, v in maps.items()
        )
    extra += f"\n\nWall time of this run: {wall:.0f} s with {workers} worker(s); perception: {perception or 'exact'}"
    extra += f"; query set: {query_set}\n"
    text = write_reports(results, out, title=title, extra_md=extra)
    typer.echo(text)
    console.print(
        f"reports in {escape(str(out))}/ (report.md, main.csv, scenes.csv, types.csv, forms.csv, summary.json, plot.svg)"
    )
    return out


@app.command("retrieval")
def retrieval(
    suite: str = typer.Option("household-v1", help="Suite name or folder (built by `finder world suite`)."),
    method: list[str] = typer.Option(
        ["static-map", "single-shot", "adaptive"],
        "--method",
        "--preset",
        help="Methods: presets, static-map, with optional +key=value detector options.",
    ),
    workers: int = typer.Option(1, help="Worker processes (results do not depend on it)."),
    out: Optional[Path] = typer.Option(
        None,
        help="Output folder (default runs/retrieval/<suite>); reruns with "
        "the same settings resume, others are refused.",
    ),
    limit: Optional[int] = typer.Option(None, help="At most N queries per scene (N >= 1; default all)."),
    miss_rate: float = typer.Option(0.0, help="Perception noise for every method: missed detections."),
    fp_rate: float = typer.Option(0.0, help="Perception noise: false positives from confusable categories."),
    score_noise: float = typer.Option(0.0, help="Perception noise: std of detection-score noise."),
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
) -> None:
    """Run every query of a suite with each method; report Table 2/8/9-style tables."""
    _run(
        suite,
        method,
        out,
        workers,
        limit,
        _perception(miss_rate, fp_rate, score_noise),
        "Object Retrieval",
        "retrieval",
        retry_errors,
        quiet,
        query_set,
    )


@app.command("ablations")
def ablations(
    suite: str = typer.Option("household-v1"),
    workers: int = typer.Option(1),
    out: Optional[Path] = None,
    limit: Optional[int] = typer.Option(None),
    miss_rate: float = 0.0,
    fp_rate: float = 0.0,
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
) -> None:
    """The paper's ablation variants (Table 4 layout)."""
    _run(
        suite,
        ABLATIONS,
        out,
        workers,
        limit,
        _perception(miss_rate, fp_rate, 0.0),
        "Ablations",
        "ablations",
        retry_errors,
        quiet,
        query_set,
    )


@app.command("noise")
def noise(
    suite: str = typer.Option("household-v1"),
    workers: int = typer.Option(1),
    out: Optional[Path] = None,
    limit: Optional[int] = typer.Option(None),
    levels: str = typer.Option("0,0.2,0.4", help="Comma-separated miss rates; false positives at half of each."),
    method: list[str] = typer.Option(["static-map", "single-shot", "adaptive"], "--method"),
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
) -> None:
    """The same comparison at several perception-noise levels of the annotation detector."""
    methods = []
    for lv in [float(x) for x in levels.split(",")]:
        for m in method:
            methods.append(m if lv == 0 else f"{m}+miss_rate={lv:g},false_positive_rate={lv / 2:g}")
    _run(suite, methods, out, workers, limit, {}, "Perception-noise sweep", "noise", retry_errors, quiet, query_set)
