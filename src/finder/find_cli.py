"""``finder find`` and ``finder demo``: run the loop and show what each loop did."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Optional

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape

from finder.config import PRESETS, FinderConfig, preset
from finder.errors import ConfigError, FinderError, SceneError, check_output_path
from finder.limits import check_query, loads_json, read_text_file
from finder.state import FinderRequest, FinderResult

console = Console(highlight=False)
err_console = Console(highlight=False, stderr=True)


def demo_scene_path(name: str = "demo") -> Path:
    """A small demo scene shipped inside the package: "demo" (the static flat) or "demo-day" (the
    same flat recorded over three visits of a day, for the outer harness)."""
    return Path(str(resources.files("finder") / "data" / name))


def build_config(preset_name: str, config_file: Optional[Path], overrides: dict) -> FinderConfig:
    base = preset(preset_name).model_dump()
    if config_file is not None:
        fix = 'pass a JSON file holding an object of FinderConfig fields, e.g. {"max_loops": 2}'
        text = read_text_file(config_file, "config file", fix)
        loaded = loads_json(text, f"config file {config_file}", fix)  # the nesting limit, then JSON
        if not isinstance(loaded, dict):
            raise ConfigError(f"config file {config_file} holds a JSON {type(loaded).__name__}, not an object", fix)
        base.update(loaded)
    for key, value in overrides.items():
        if value is None:
            continue
        held = base.get(key)  # a stage named on the command line keeps the options the config gives it
        base[key] = {**held, "name": value} if isinstance(held, dict) and isinstance(value, str) else value
    try:
        return FinderConfig.model_validate(base)
    except ValidationError as e:
        what = "; ".join(
            f"{'.'.join(map(str, x['loc'])) or 'config'}: {x['msg']} (got {x.get('input')!r:.60})" for x in e.errors()
        )
        raise ConfigError(f"invalid configuration: {what}", "see FinderConfig's fields in finder/config.py") from None


def describe_loop(snap) -> list[str]:
    """Human-readable lines for one LoopSnapshot."""
    p = snap.plan
    sup = (
        ", ".join(
            f"{s.name} [{s.relation.type if s.relation else '?'}; {s.support_policy.execution_mode}]"
            for s in p.supports
        )
        or "none"
    )
    scopes = ", ".join(s.key for s in p.scope_plan.hard_scopes) or "none"
    soft = ", ".join(s.key for s in p.scope_plan.soft_scopes) or "none"
    n_prim = sum(1 for c in snap.candidates if c.role == "primary")
    e = escape  # stage output is text, not rich markup
    lines = [
        f"[bold]loop {snap.loop_index + 1}[/bold]: looked for [cyan]{e(p.primary.name)}[/cyan] "
        f"(phrases: {e(', '.join(p.primary.phrases))}), supports: {e(sup)}",
        f"  scope: hard {e(scopes)}; soft {e(soft)}; {len(snap.routed_frames)} frames routed",
        f"  found {n_prim} primary candidate(s); detections {e(str(snap.detection_counts))}",
    ]
    if snap.selection_plan and snap.selection_plan.shortlist:
        lines.append(
            f"  shortlist: {e(', '.join(snap.selection_plan.shortlist))}; selected: {e(str(snap.selection.selected))}"
        )
    d = snap.decision
    colour = {"accept": "green", "continue": "yellow", "abort": "red", "clarify": "cyan"}[d.action]
    lines.append(f"  judge: [{colour}]{d.action}[/{colour}] - {e(d.reason)}")
    lines += [f"  [yellow]fallback[/yellow]: {e(f)}" for f in snap.fallbacks]  # a model stage gave way
    lines += [f"  [yellow]warning[/yellow]: {e(w)}" for w in snap.warnings]  # e.g. an unreadable frame skipped
    return lines


def print_result(res: FinderResult, loops: bool = True) -> None:
    for snap in res.trace if loops else []:
        for line in describe_loop(snap):
            console.print(line)
    if res.status == "found":
        assert res.centroid is not None  # a found result has a position
        c = ", ".join(f"{x:.2f}" for x in res.centroid)
        console.print(
            f"[green]found[/green] {escape(str(res.label))} at ({c}) m, confidence {res.confidence:.2f}, "
            f"views {res.views}, after {res.loops_used} loop(s)"
        )
    elif res.status == "error":  # errors go to stderr, whatever printed the loops
        print_error(res)
    elif res.status == "needs_clarification":
        from finder.clarify_cli import print_question

        print_question(res, console)
    else:
        console.print(f"[red]{res.status}[/red]: {escape(res.reason)}")
        if res.fix:  # "no object named in the query": what to say instead
            console.print(f"  fix: {escape(res.fix)}")


def print_error(res: FinderResult) -> None:
    """The ``error:`` and ``fix:`` lines of an episode that ended in an error, on stderr."""
    err_console.print(f"[red]error[/red]: {escape(res.reason)}")
    fix = res.fix or (
        "check the request against `finder scene check DIR`"
        if res.error_kind == "input"
        else "rerun with FINDER_DEBUG=1 and see the trace (--trace FILE) for the stage that failed"
    )
    err_console.print(f"  fix: {escape(fix)}")


def timings_table(timings: dict[str, float], title: str = "Where the time goes"):
    """A rich table of ``timings`` (finder.timing.lines): stages, their parts indented, shares."""
    from rich.table import Table

    from finder.timing import MODEL_CALLS, OUTSIDE, TOTAL, lines

    table = Table(title=title, title_justify="left", show_edge=False, pad_edge=False)
    table.add_column("stage / part")
    table.add_column("seconds", justify="right")
    table.add_column("share", justify="right")
    for ln in lines(timings):
        name = f"  {ln.part}" if ln.part else ln.stage
        style = "bold" if ln.stage == TOTAL else "dim" if ln.part or ln.stage in (MODEL_CALLS, OUTSIDE) else None
        table.add_row(escape(name), f"{ln.seconds:.3f}", f"{100 * ln.share:.1f}%", style=style)
    return table


def _scene_folder(path: Path) -> Path:
    """``path``, or for a ROS bag or a Record3D export the scene folder it was ingested into, once
    (``finder.ingest.cache``: keyed by the recording's content hash)."""
    from finder.ingest.cache import scene_path

    return scene_path(path)


ASK = typer.Option(
    False,
    "--ask",
    help="When the query fits several objects equally, ask which one is meant (config ask: auto) and "
    "read the answer here: a number or words ('the one by the window'). Without a terminal answer "
    "(or with --json) it exits 4 with the question.",
)


def _ask_on_terminal(finder, sc, res: FinderResult) -> FinderResult:
    from finder.clarify_cli import ask_on_terminal

    return ask_on_terminal(finder, sc, res, console)


def find(
    scene: Path = typer.Option(..., "--scene", help="Scene folder (any supported format)."),
    query: str = typer.Option(..., "--query", "-q", help="What to find, in words."),
    room: Optional[str] = typer.Option(None, help="Explicit room constraint."),
    floor: Optional[int] = typer.Option(None, help="Explicit floor constraint."),
    preset_name: str = typer.Option("adaptive", "--preset", help=f"One of: {', '.join(PRESETS)}."),
    config_file: Optional[Path] = typer.Option(None, "--config", help="JSON file of FinderConfig fields."),
    detector: Optional[str] = typer.Option(None, help="Detector registry name (default: annotation)."),
    model_path: Optional[Path] = typer.Option(None, help="Local folder of detector weights."),
    max_loops: Optional[int] = typer.Option(None, help="Override the loop budget."),
    as_json: bool = typer.Option(False, "--json", help="Print the full FinderResult as JSON."),
    trace: Optional[Path] = typer.Option(None, help="Write the full FinderResult (with trace) to this file."),
    allow_outside_paths: bool = typer.Option(
        False, "--allow-outside-paths", help="Accept frame files that resolve outside the scene folder."
    ),
    report: Optional[Path] = typer.Option(None, "--report", help="Write a self-contained HTML report to this file."),
    rerun: Optional[Path] = typer.Option(None, "--rerun", help="Write a Rerun recording (.rrd) to this file."),
    rerun_spawn: bool = typer.Option(False, "--rerun-spawn", help="Stream the episode to a spawned Rerun viewer."),
    truth: Optional[int] = typer.Option(
        None,
        "--truth",
        help="Ground-truth object id to mark in the report and "
        "recording (default: the scene's queries.jsonl entry for this query).",
    ),
    show_timings: bool = typer.Option(
        False,
        "--timings",
        help="Print where the time went: each stage and its parts (detector pre/forward/post, model "
        "calls, ...), summed over the loops (on stderr with --json).",
    ),
    ask: bool = ASK,
) -> None:
    """Find one object in a scene and show each loop's decision."""
    from finder.api import Finder
    from finder.report.cli import check_outputs, resolve_truth
    from finder.scene import load_scene
    from finder.scene.validate import dropped_at_load

    if not query.strip():
        raise ConfigError("the query is empty", "say what to find, e.g. --query 'the towel in the bathroom'")
    check_query(query, "--query")  # before the scene loads
    if trace is not None:
        check_output_path(trace, "--trace file")  # before the run: a bad path must not lose its result
    check_outputs(report, rerun, rerun_spawn)
    overrides: dict = {"detector": detector, "max_loops": max_loops}
    cfg = build_config(preset_name, config_file, overrides)
    if model_path is not None:
        cfg = cfg.with_(detector=cfg.detector.with_(model_path=str(model_path)))
    cfg = cfg.with_(ask="auto") if ask else cfg
    sc = load_scene(scene := _scene_folder(scene), allow_outside_paths=allow_outside_paths)
    dropped = dropped_at_load(sc, scene)
    if dropped:  # on stderr: stdout stays the result (one JSON document with --json)
        typer.echo(f"warning: {dropped}", err=True)
    wants_outputs = report is not None or rerun is not None or rerun_spawn
    truth = resolve_truth(sc, query, truth) if wants_outputs else None
    finder = Finder(cfg)
    res = finder.find(sc, FinderRequest(query=query, room=room, floor=floor))
    if asked := ask and not as_json and res.status == "needs_clarification":
        res = _ask_on_terminal(finder, sc, res)  # the loops and the question print there
    # writes after the work never lose the result: a failed one is reported after it is printed
    failed, written = _write_after_work(res, sc, trace, (report, rerun, rerun_spawn) if wants_outputs else None, truth)
    if as_json:
        typer.echo(res.model_dump_json(indent=1))
        if res.status == "error":
            print_error(res)
    else:
        print_result(res, loops=not asked)
        for line in written:
            console.print(escape(line))
    if show_timings:  # stdout stays one JSON document with --json
        (err_console if as_json else console).print(timings_table(res.timings))
    if failed:
        _exit_failed_writes(failed)
    raise typer.Exit(exit_code(res))


def _write_after_work(
    res: FinderResult, sc, trace: Path | None, outputs: tuple[Path | None, Path | None, bool] | None, truth: int | None
) -> tuple[list[FinderError], list[str]]:
    """Write the ``--trace`` file and the ``outputs`` (report, rerun, rerun_spawn): the errors of
    the writes that failed, and the lines saying what was written."""
    from finder.errors import OutputError, write_after_work
    from finder.report.cli import write_outputs

    failed: list[FinderError] = []
    if trace is not None:
        try:
            write_after_work(trace, res.model_dump_json(indent=1), "--trace file")
        except OutputError as e:
            failed.append(e)
    written: list[str] = []
    if outputs is not None:
        report, rerun, rerun_spawn = outputs
        written, errors = write_outputs(res, sc, report, rerun, rerun_spawn, truth)
        failed += errors
    return failed, written


def _exit_failed_writes(failed: list[FinderError]) -> None:
    """Report the writes that failed (stderr only: with --json stdout stays the one result document)."""
    from finder.cli import EXIT_INTERNAL, EXIT_USAGE, _error
    from finder.errors import StageError

    code = EXIT_INTERNAL if any(isinstance(f, StageError) for f in failed) else EXIT_USAGE
    for f in failed:
        _error(f.message, f.fix, code, as_json=False)
    raise typer.Exit(code)


def exit_code(res: FinderResult) -> int:
    """0 found, 1 not found, 2 a request that does not fit the scene, 3 a stage error, 4 a question
    to answer (needs_clarification; see finder.cli)."""
    if res.status == "found":
        return 0
    if res.status == "not_found":
        return 1
    if res.status == "needs_clarification":
        return 4
    return 2 if res.error_kind == "input" else 3


def demo(
    scene: Optional[Path] = typer.Option(
        None, "--scene", help="Scene with a queries.jsonl (default: the shipped demo)."
    ),
    preset_name: str = typer.Option("adaptive", "--preset", help=f"One of: {', '.join(PRESETS)}."),
    limit: Optional[int] = typer.Option(None, help="Run only the first N queries (N >= 1; default all)."),
    tasks: bool = typer.Option(
        False, "--tasks", help="Run a task chain and two questions through the harness (default scene: demo-day)."
    ),
) -> None:
    """Run the demo scene's queries: what each loop looked for, what it found, why the judge stopped."""
    from finder.limits import check_limit

    check_limit(limit)
    if tasks:  # the outer harness (finder.task_demo)
        if limit is not None:
            raise ConfigError("--limit applies to the queries, not to --tasks", "drop --limit or --tasks")
        from finder.task_demo import run_task_demo

        run_task_demo(scene or demo_scene_path("demo-day"), preset_name, console)
        return
    from finder.api import Finder
    from finder.scene import load_scene
    from finder.world.queries.basic import read_queries

    path = scene or demo_scene_path()
    qfile = Path(path) / "queries.jsonl"
    if not qfile.exists():
        raise SceneError(f"no queries.jsonl in {path}", "run `finder world queries --scene DIR` first")
    sc = load_scene(path)
    queries = read_queries(qfile)[:limit]
    finder = Finder(preset(preset_name))
    hits = 0
    for q in queries:
        req = FinderRequest(
            query=q.query, room=q.room if q.split == "simple" else None, floor=q.floor if q.split == "simple" else None
        )
        console.rule(escape(f"{q.id} [{q.split}] {q.query!r}"))
        res = finder.find(sc, req)
        print_result(res)
        ok = _correct(sc, q, res)
        hits += ok
        truth = sc.object(q.target_id)
        console.print(
            f"  ground truth: {truth.category} #{truth.id} in {truth.room} -> "
            + ("[green]correct (S@1)[/green]" if ok else "[red]wrong[/red]")
        )
    console.rule()
    console.print(f"demo: {hits}/{len(queries)} queries correct within 1 m (S@1), preset {preset_name}")


def _correct(scene, q, res: FinderResult, radius: float = 1.0) -> bool:
    """Success@radius as the benchmark scores it (category-correct, near any valid instance)."""
    from finder.bench.metrics import success
    from finder.bench.runner import score

    return success(score(scene, q, "demo", res.status, res.label, res.centroid, 0.0), radius)


def register(app: typer.Typer) -> None:
    app.command("find")(find)
    app.command("demo")(demo)
