"""``finder report`` (the HTML report of a saved trace), and the ``--report`` / ``--rerun`` /
``--rerun-spawn`` outputs of ``finder find``: checked before the run, written after it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from finder.errors import ConfigError, FinderError, OutputError, check_output_path, write_after_work

if TYPE_CHECKING:
    from finder.scene.model import Scene
    from finder.state import FinderResult


def check_outputs(report: Path | None, rerun: Path | None, rerun_spawn: bool) -> None:
    """Fail before a run when an output cannot be written or its package or viewer is missing."""
    if report is not None:
        from finder.report.html import require_jinja2

        check_output_path(report, "--report file")
        require_jinja2()
    if rerun is not None or rerun_spawn:
        from finder.report.rerun_log import require_rerun, require_viewer

        if rerun is not None:
            check_output_path(rerun, "--rerun file")
        require_rerun()
        if rerun_spawn:
            require_viewer()


def resolve_truth(scene: Scene, query: str, truth_id: int | None) -> int | None:
    """``truth_id`` checked against the scene (SceneError if unknown), else the queries.jsonl entry's."""
    from finder.report.truth import truth_from_queries

    if truth_id is not None:
        scene.object(truth_id)
        return truth_id
    return truth_from_queries(scene, query)


def write_outputs(
    result: FinderResult, scene: Scene, report: Path | None, rerun: Path | None, rerun_spawn: bool, truth_id: int | None
) -> tuple[list[str], list[FinderError]]:
    """Write the requested outputs of a finished run, each through a temporary file renamed into
    place: one line per output written, for the user, and the errors of those that failed
    (``OutputError`` naming the path, exit 3), returned, not raised, so that the caller prints the
    result first and nothing computed is lost."""
    done: list[str] = []
    failed: list[FinderError] = []
    if report is not None:
        from finder.report.html import render_report

        out = Path(report).expanduser()
        try:
            write_after_work(out, render_report(result, scene, truth_id), "--report file")
            done.append(f"report: {out} ({out.stat().st_size // 1024} KiB)")
        except OutputError as e:
            failed.append(e)
    if rerun is not None or rerun_spawn:
        from finder.report.rerun_log import log_episode

        try:
            if rerun is None:
                log_episode(result, scene, None, spawn=True, truth_id=truth_id)
            else:
                write_after_work(
                    rerun, lambda tmp: log_episode(result, scene, tmp, rerun_spawn, truth_id), "--rerun file"
                )
                done.append(f"rerun recording: {rerun}")
            done += ["rerun: streamed to the spawned viewer"] if rerun_spawn else []
        except FinderError as e:  # the file, or a viewer that never came up
            failed.append(e)
    return done, failed


def read_trace(path: Path) -> FinderResult:
    from pydantic import ValidationError

    from finder.state import FinderResult

    fix = "pass a file written by `finder find --trace FILE`"
    p = Path(path)
    if p.exists() and not p.is_file() and not p.is_dir():  # a FIFO or a device would block or never end
        raise ConfigError(f"trace file {path} is not a regular file", fix)
    try:
        return FinderResult.from_json(p.read_bytes())
    except FileNotFoundError:
        raise ConfigError(f"trace file {path} not found", fix) from None
    except IsADirectoryError:
        raise ConfigError(f"trace file {path} is a folder", fix) from None
    except OSError as e:
        raise ConfigError(f"trace file {path} cannot be read: {e}", fix) from None
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(map(str, first["loc"])) or "trace"
        raise ConfigError(f"trace file {path} is not a FinderResult: {where}: {first['msg']}", fix) from None


def report(
    trace: Path = typer.Argument(..., help="A FinderResult JSON written by `finder find --trace`."),
    out: Path = typer.Option(..., "--out", "-o", help="The HTML file to write."),
    scene: Optional[Path] = typer.Option(None, "--scene", help="The trace's scene, for thumbnails and the map."),
    truth: Optional[int] = typer.Option(None, "--truth", help="Ground-truth object id to mark (needs --scene)."),
) -> None:
    """Write the self-contained HTML report of a saved trace."""
    from finder.report.html import render_report, require_jinja2

    if truth is not None and scene is None:  # the id is checked against, and marked on, the scene
        raise ConfigError("--truth needs --scene", f"add --scene SCENE (the trace's scene), or drop --truth {truth}")
    check_output_path(out, "report file")
    require_jinja2()
    result = read_trace(trace)
    sc = None
    if scene is not None:
        from finder.scene import load_scene

        sc = load_scene(scene)
        truth = resolve_truth(sc, result.query, truth)
    write_after_work(out, render_report(result, sc, truth), "report file", printed=False)  # the trace is kept
    typer.echo(f"report: {out} ({Path(out).stat().st_size // 1024} KiB)")


def register(app: typer.Typer) -> None:
    app.command("report")(report)
