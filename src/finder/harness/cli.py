"""``finder session ...``: a persistent harness session (JSON file) over one scene."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape

app = typer.Typer(no_args_is_help=True, help="Harness sessions: sequential steps and questions with memory.")
console = Console(highlight=False)
SESSION = typer.Argument(..., help="The session file (JSON).")


def _load(path: Path):
    from finder.harness.session import Session

    return Session.load(path)


@app.command("new")
def new(
    path: Path = SESSION,
    scene: Path = typer.Option(..., "--scene", help="The scene folder the session is about."),
    task: str = typer.Option("", "--task", help="The task, in words (task_context)."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing session file."),
) -> None:
    """Start a session (writes the file)."""
    from finder.errors import ConfigError
    from finder.harness.session import Session
    from finder.scene import load_scene

    if path.exists() and not force:
        raise ConfigError(f"{path} exists", "pass --force to start over, or use it: finder session step")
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
    from finder.harness.sequential import run_chain
    from finder.scene import load_scene

    s = _load(path)
    sc = load_scene(s.scene)
    done = max((e.step for e in s.history if e.step is not None), default=0)
    [r] = run_chain(Finder(preset_name), sc, [instruction], session=s, task=s.task, future=False, first_step=done + 1)
    s.save(path)
    if as_json:
        typer.echo(r.model_dump_json(indent=1))
        return
    pos = ", ".join(f"{v:.2f}" for v in r.position) if r.position else "-"
    for n in r.notes:
        console.print(f"resolved {escape(n)}")
    console.print(f"{r.status}: {escape(str(r.label))} at ({pos}) in {r.room}; {escape(r.reason[:120])}")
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
    from finder.harness.qa import answer_question
    from finder.scene import load_scene

    s = _load(path)
    sc = load_scene(s.scene)
    a = answer_question(Finder(preset_name), sc, question, session=s)
    s.save(path)
    if as_json:
        typer.echo(a.model_dump_json(indent=1))
        return
    clock = (sc.metadata.get("day") or {}).get("start_clock")
    console.print(f"{a.type}: {escape(a.text(clock))} ({a.requests} grounding request(s))")
    for e in a.evidence:
        console.print(f"  {escape(e)}")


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
    s = _load(path)
    s.history = s.history[: keep or 0]
    s.holding = None
    s.save(path)
    console.print(f"{len(s.history)} entries kept")
