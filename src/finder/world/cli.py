"""``finder world ...`` commands."""

import typer

app = typer.Typer(no_args_is_help=True)


def _register_suite_commands() -> None:
    # query sets and suites live in their own module (finder.world.suite_cli)
    try:
        from finder.world.suite_cli import register
    except ImportError:
        return
    register(app)


_register_suite_commands()
