"""The ``finder`` command line. Sub-commands live beside the code they drive."""

from __future__ import annotations

import sys

import typer

from finder.errors import FinderError

app = typer.Typer(help="Finder: find the object a person means in posed RGB-D recordings.",
                  no_args_is_help=True, pretty_exceptions_enable=False, add_completion=False)


def _register_subcommands() -> None:
    from finder.scene.cli import app as scene_app
    from finder.world.cli import app as world_app

    app.add_typer(scene_app, name="scene", help="Inspect and validate RGB-D scenes.")
    app.add_typer(world_app, name="world", help="Generate synthetic household scenes with ground truth.")
    from finder.bench.cli import app as bench_app
    from finder.find_cli import register as register_find

    app.add_typer(bench_app, name="bench", help="Object Retrieval benchmark, ablations, noise sweep.")

    register_find(app)


def main(argv: list[str] | None = None) -> int:
    _register_subcommands()
    try:
        app(args=argv, standalone_mode=False)
    except FinderError as e:
        typer.secho(f"error: {e.message}", fg="red", err=True)
        if e.fix:
            typer.echo(f"  fix: {e.fix}", err=True)
        return 2
    except typer.Exit as e:
        return e.exit_code
    except typer.Abort:
        return 130
    except Exception as e:  # click usage errors
        import click

        if isinstance(e, click.ClickException):
            e.show()
            return e.exit_code
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main())
