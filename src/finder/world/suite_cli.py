"""``finder world queries | suite | stats``: query sets, benchmark suites and their statistics."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    """Add the query/suite commands to the ``finder world`` app."""

    @app.command("queries")
    def queries_cmd(
        scene: Path = typer.Option(..., "--scene", help="native scene folder with instance masks"),
        seed: int = typer.Option(0, "--seed", help="query sampling seed"),
        simple: int = typer.Option(85, "--simple", help="simple (room-scoped) queries to write"),
        hard: int = typer.Option(85, "--hard", help="hard (room-free, relational) queries to write"),
        tasks: int = typer.Option(12, "--tasks", help="sequential task chains to write"),
    ) -> None:
        """Write SCENE/queries.jsonl and SCENE/tasks.jsonl from the scene graph."""
        from finder.scene import load_scene
        from finder.world.queries import generate_query_set, write_jsonl

        sc = load_scene(scene)
        if not sc.objects or not sc.has_instances:
            from finder.errors import SceneError

            raise SceneError(
                f"scene {scene} has no ground-truth objects or instance masks",
                "queries are generated for synthetic scenes (finder world generate)",
            )
        qs = generate_query_set(sc, seed, simple, hard, tasks)
        write_jsonl(Path(scene) / "queries.jsonl", qs.queries)
        write_jsonl(Path(scene) / "tasks.jsonl", qs.tasks)
        n_s = sum(q.split == "simple" for q in qs.queries)
        typer.echo(
            f"wrote {n_s} simple + {len(qs.queries) - n_s} hard queries and {len(qs.tasks)} task chains to {scene}"
        )
        for split, reasons in qs.drops.items():
            if reasons:
                typer.echo(f"  dropped ({split}): " + ", ".join(f"{r} {c}" for r, c in reasons.items()))

    @app.command("suite")
    def suite_cmd(
        name: str = typer.Option("household-v1", "--name", help="suite name or a suite spec JSON file"),
        out: Optional[Path] = typer.Option(None, "--out", help="cache folder (default $FINDER_CACHE/suites/...)"),
        workers: int = typer.Option(1, "--workers", min=1, help="scenes built in parallel"),
        markdown: bool = typer.Option(False, "--markdown", help="print the statistics as markdown"),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress, only the statistics"),
    ) -> None:
        """Build a benchmark suite (skipping scenes already built) and print its Table 6 statistics."""
        from finder.progress import progress_reporter
        from finder.world.stats import collect_stats, print_stats
        from finder.world.suites import build_suite

        with progress_reporter(quiet=quiet) as rep:
            root = build_suite(name, out, workers=workers, progress=rep)
        if not quiet:
            typer.echo(f"suite ready at {root}")
        print_stats(collect_stats(root), markdown=markdown)

    @app.command("stats")
    def stats_cmd(
        path: Path = typer.Argument(..., help="a built suite folder, or a scene folder with queries.jsonl"),
        markdown: bool = typer.Option(False, "--markdown", help="print markdown instead of rich tables"),
        as_json: bool = typer.Option(False, "--json", help="print the figures as JSON"),
    ) -> None:
        """Print Table 6 statistics of a suite or a scene's query set."""
        from finder.world.stats import collect_stats, print_stats, stats_json

        st = collect_stats(path)
        if as_json:
            typer.echo(stats_json(st))
        else:
            print_stats(st, markdown=markdown)
