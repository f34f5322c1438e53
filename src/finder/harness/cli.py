"""``finder session ...``: a persistent harness session (JSON file) over one scene."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.console import Console
from rich.markup import escape

if TYPE_CHECKING:
    from finder.errors import OutputError
    from finder.state import FinderResult

app = typer.Typer(no_args_is_help=True, help="Harness sessions: sequential steps and questions with memory.")
console = Console(highlight=False)
SESSION = typer.Argument(..., help="The session file (JSON).")


def _load(path: Path):
    from finder.harness.session import Session

    return Session.load(path)


def _check_text(text: str, what: str, example: str) -> None:
    """Refuse (exit 2) a step or question that is empty, punctuation only, or over the limits of
    ``finder.limits.check_query``, before any work."""
    from finder.errors import ConfigError
    from finder.limits import check_query

    if not any(c.isalnum() for c in text):
        said = "empty" if not text.strip() else f"only punctuation ({text.strip()[:20]!r})"
        raise ConfigError(f"{what} is {said}", f"say it in words, e.g. {example!r}")
    check_query(text, what)


def _session_scene(s, path: Path):
    """The scene of session ``s`` (read from ``path``), loaded; exit 2 when it has none or it is gone."""
    from finder.errors import ConfigError, SceneError
    from finder.scene import load_scene

    if not s.scene:
        raise ConfigError(f"session file {path} names no scene", f"start one: finder session new {path} --scene DIR")
    try:
        return load_scene(s.scene)
    except SceneError as e:
        raise SceneError(
            f"the scene of session {path} cannot be loaded: {e.message}",
            f"restore the scene {s.scene}, or start a new session: finder session new {path} --scene DIR --force",
        ) from None


def _save_after(s, path: Path) -> OutputError | None:
    """Save the session after a step or question ran; the write error (OutputError, exit 3) is
    returned, not raised, so the caller prints the answer first and never loses it."""
    from finder.errors import OutputError

    try:
        s.save(path)
    except OutputError as e:
        return e
    return None


def _exit_with(message: str, fix: str | None, code: int) -> None:
    """An ``error:`` and a ``fix:`` line on stderr, as ``finder.cli`` writes them, then exit
    ``code``; stdout (the answer printed already, one JSON document with --json) is left alone."""
    typer.secho(f"error: {message}", fg="red", err=True)
    if fix:
        typer.echo(f"  fix: {fix}", err=True)
    raise typer.Exit(code)


def _fail_after(e: OutputError) -> None:
    """Report a write that failed after the work (the answer is printed above) and exit 3."""
    _exit_with(e.message, e.fix, 3)


@app.command("new")
def new(
    path: Path = SESSION,
    scene: Path = typer.Option(..., "--scene", help="The scene folder the session is about."),
    task: str = typer.Option("", "--task", help="The task, in words (task_context)."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing session file."),
) -> None:
    """Start a session (writes the file)."""
    from finder.errors import ConfigError, check_output_path
    from finder.harness.session import Session
    from finder.limits import check_query
    from finder.scene import load_scene

    check_output_path(path, "session file")  # a folder, a missing or read-only folder: before any work
    if path.exists() and not force:
        raise ConfigError(f"{path} exists", "pass --force to start over, or use it: finder session step")
    if task:
        check_query(task, "the task")
    load_scene(scene)  # refuse a bad scene now, not at the first step
    s = Session(scene=str(scene.resolve()), task=task)
    s.save(path)
    console.print(f"session {s.id} for {escape(str(scene))} in {escape(str(path))}")


@app.command("step")
def step(
    path: Path = SESSION,
    instruction: str = typer.Argument(..., help='A task step, e.g. "pick it up again".'),
    preset_name: str = typer.Option("adaptive", "--preset"),
    as_json: bool = typer.Option(False, "--json", help="Print the step result as JSON."),
) -> None:
    """Ground one task step with the session's history injected; the result joins the history."""
    from finder.api import Finder
    from finder.errors import check_output_path
    from finder.harness.sequential import run_chain

    _check_text(instruction, "the step", "pick up the red mug")
    s = _load(path)
    check_output_path(path, "session file")  # the step's result is written back: check before it runs
    sc = _session_scene(s, path)
    done = max((e.step for e in s.history if e.step is not None), default=0)
    ran: list[FinderResult | None] = []
    [r] = run_chain(
        Finder(preset_name),
        sc,
        [instruction],
        session=s,
        task=s.task,
        future=False,
        first_step=done + 1,
        on_step=lambda _sr, _ctx, res: ran.append(res),
    )
    failed = _save_after(s, path)
    if as_json:
        typer.echo(r.model_dump_json(indent=1))
    elif r.status != "error":
        pos = ", ".join(f"{v:.2f}" for v in r.position) if r.position else "-"
        for n in r.notes:
            console.print(f"resolved {escape(n)}")
        console.print(f"{r.status}: {escape(str(r.label))} at ({pos}) in {r.room}; {escape(r.reason[:120])}")
    if failed is not None:
        _fail_after(failed)
    if r.status == "error":  # as `finder find`: 2 for a step that does not fit the session or scene, else 3
        res = ran[0] if ran else None
        if res is not None and res.error_kind == "input":
            _exit_with(r.reason, f"name the object, or one the session resolved (finder session show {path})", 2)
        _exit_with(r.reason, "fix what the error names, then rerun the step", 3)
    if as_json:
        return
    raise typer.Exit(0 if r.status in ("found", "memory") else 1)


@app.command("ask")
def ask(
    path: Path = SESSION,
    question: str = typer.Argument(..., help='A question, e.g. "when did I last see the red mug?".'),
    preset_name: str = typer.Option("adaptive", "--preset"),
    as_json: bool = typer.Option(False, "--json", help="Print the typed answer as JSON."),
) -> None:
    """Answer an object question (time windows, rooms and mentioned entities injected)."""
    from finder.api import Finder
    from finder.errors import check_output_path
    from finder.harness.qa import answer_question

    _check_text(question, "the question", "where is the red mug?")
    s = _load(path)
    check_output_path(path, "session file")  # the answer's memory is written back: check before it runs
    sc = _session_scene(s, path)
    a = answer_question(Finder(preset_name), sc, question, session=s)
    failed = _save_after(s, path)
    if as_json:
        typer.echo(a.model_dump_json(indent=1))
    else:
        clock = sc.day.start_clock if sc.day is not None else None
        console.print(f"{a.type}: {escape(a.text(clock))} ({a.requests} grounding request(s))")
        for e in a.evidence:
            console.print(f"  {escape(e)}")
    if failed is not None:
        _fail_after(failed)


@app.command("show")
def show(path: Path = SESSION, as_json: bool = typer.Option(False, "--json")) -> None:
    """Print the session: history, mentioned entities, regions."""
    s = _load(path)
    if as_json:
        typer.echo(json.dumps(s.to_dict(), indent=1))
        return
    console.print(f"session {s.id}: scene {escape(str(s.scene))}, task {escape(s.task or '-')}")
    for i, e in enumerate(s.history):
        pos = ", ".join(f"{v:.2f}" for v in e.position) if e.position else "-"
        held = " (held)" if s.holding == i else ""
        seen = (
            f", seen {e.first_seen:.0f}-{e.last_seen:.0f} s"
            if e.first_seen is not None and e.last_seen is not None
            else ""
        )
        console.print(f"  {i}: {escape(e.name)}{held} at ({pos}) in {e.room}{seen} <- {escape(e.query)!s}")
    console.print(
        f"  mentioned: {', '.join(s.mentioned_entities) or '-'}; regions: {', '.join(s.selected_regions) or '-'}"
    )


@app.command("clear")
def clear(path: Path = SESSION, keep: Optional[int] = typer.Option(None, help="Keep the first N entries.")) -> None:
    """Forget the history (or all but its first N entries)."""
    if keep is not None and keep < 0:  # history[:-1] would drop the last entry
        from finder.errors import ConfigError

        raise ConfigError(f"--keep must be 0 or more (got {keep})", "omit --keep to forget every entry, or give N >= 0")
    s = _load(path)
    s.history = s.history[: keep or 0]
    s.holding = None
    s.save(path)
    console.print(f"{len(s.history)} entries kept")
