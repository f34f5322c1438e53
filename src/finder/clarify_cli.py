"""``finder find --ask``: the question on the terminal and the answer read from it (``finder.clarify``)."""

from __future__ import annotations

from typing import Any

import typer
from rich.console import Console
from rich.markup import escape

from finder.state import FinderResult

MAX_TRIES = 3  # answers that pick no option before the question is left open (exit 4)


def print_question(res: FinderResult, console: Console) -> None:
    """The question and its numbered options (position, views; "not told apart" when nothing does)."""
    console.print(f"[cyan]question[/cyan]: {escape(res.question or '')}")
    for o in res.options:
        x, y, z = o.position
        flag = "" if o.distinct else "  [yellow](nothing measured tells it apart)[/yellow]"
        console.print(
            f"  {o.number}. {escape(o.description)} - {escape(o.label)} at ({x:.2f}, {y:.2f}, {z:.2f}), "
            f"views {o.views}{flag}"
        )


def ask_on_terminal(finder: Any, scene: Any, res: FinderResult, console: Console) -> FinderResult:
    """Print the loops and the question, read answers until one picks an option (``MAX_TRIES``);
    the answered result, or ``res`` unchanged when the input ends or no answer picks one."""
    from finder.clarify import AnswerError, answer, make_pool, option_candidates
    from finder.find_cli import describe_loop

    for snap in res.trace:
        for line in describe_loop(snap):
            console.print(line)
    print_question(res, console)
    pool = None
    for _ in range(MAX_TRIES):
        try:
            reply = input(f"answer (1-{len(res.options)} or words): ")
        except EOFError:
            break
        if pool is None and not reply.strip().isdigit():
            cands = option_candidates(res, [o.candidate_key for o in res.options])
            pool = make_pool(scene, finder.config, cands, finder.stages)
        try:
            return answer(scene, res, reply, finder.config, finder.stages, pool=pool)
        except AnswerError as e:
            typer.secho(f"error: {e.message}", fg="red", err=True)
            if e.fix:
                typer.echo(f"  fix: {e.fix}", err=True)
    console.print("[yellow]no answer[/yellow]: the question stays open")
    return res
