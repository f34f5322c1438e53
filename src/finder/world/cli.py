"""``finder world ...`` commands."""

from __future__ import annotations

from pathlib import Path

import typer

app = typer.Typer(no_args_is_help=True)


@app.command("generate")
def generate(
    seed: int = typer.Option(..., help="random seed; the same seed and options give byte-identical files"),
    out: Path = typer.Option(..., help="scene folder to write (native format)"),
    rooms: int = typer.Option(6, help="rooms in the apartment (over all floors)"),
    frames: int = typer.Option(300, help="camera frames along the tour (with --long: over the whole day)"),
    width: int = typer.Option(640, help="colour image width"),
    height: int = typer.Option(480, help="colour image height"),
    floors: int = typer.Option(1, help="1 or 2 floors (the second 3 m above the first)"),
    color_format: str = typer.Option("jpg", help="jpg or png"),
    objects_per_room: float = typer.Option(10.0, help="mean small objects in a 12 m^2 room"),
    depth_noise: bool = typer.Option(False, "--depth-noise", help="consumer-sensor depth noise and holes"),
    pose_jitter: bool = typer.Option(False, "--pose-jitter", help="recorded poses differ slightly from the true ones"),
    motion_blur: bool = typer.Option(False, "--motion-blur", help="colour averaged over the exposure"),
    long: bool = typer.Option(
        False, "--long", help="a robot's day: several visits of the apartment (objects move between them)"
    ),
    visits: int = typer.Option(0, help="visits of a --long day (0 = one per 4000 frames or fewer)"),
    workers: int = typer.Option(0, help="render processes (0 = all cores); never changes the output"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar: print only the final line"),
) -> None:
    """Generate a synthetic household RGB-D recording with full ground truth."""
    import time

    from finder.errors import ConfigError

    if seed < 0:
        raise ConfigError(f"--seed must be 0 or more (got {seed})", "give a seed >= 0, e.g. --seed 0")
    if visits < 0:
        raise ConfigError(f"--visits must be 0 or more (got {visits})", "omit --visits for one visit per 4000 frames")
    from finder.errors import check_output_folder
    from finder.limits import check_workers

    check_workers(workers, has_ray=False)
    check_output_folder(out)
    spec = _world_spec(
        rooms=rooms,
        frames=frames,
        width=width,
        height=height,
        floors=floors,
        color_format=color_format,
        objects_per_room=objects_per_room,
        depth_noise=depth_noise,
        pose_jitter=pose_jitter,
        motion_blur=motion_blur,
    )
    _check_world_extra()
    from finder.progress import progress_reporter
    from finder.world.days.long_day import generate_long_day, long_day
    from finder.world.scenes.generate import generate_scene

    if visits and not long:
        raise ConfigError("--visits needs --long", "add --long to record a day of visits")
    n = frames
    if long:
        per_visit, clocks = long_day(frames, visits or None)
        n = per_visit * len(clocks)
    t0 = time.perf_counter()
    with progress_reporter(quiet=quiet) as rep:
        if long:
            path = generate_long_day(seed, out, spec, visits=visits or None, workers=workers or None, progress=rep)
        else:
            path = generate_scene(seed, out, spec, workers=workers or None, progress=rep)
    dt = time.perf_counter() - t0
    day = f" over {len(clocks)} visits ({', '.join(clocks[:3])}{', ...' if len(clocks) > 3 else ''})" if long else ""
    typer.echo(f"wrote {n} frames{day} to {path} in {dt:.1f} s ({n / dt:.1f} frames/s)")


def _world_spec(**fields):
    """The ``WorldSpec`` of the options; a bad one is a ConfigError naming the option."""
    from pydantic import ValidationError

    from finder.errors import ConfigError
    from finder.world.scenes.generate import WorldSpec

    try:
        return WorldSpec(**fields)
    except ValidationError as e:
        err = e.errors()[0]
        raise ConfigError(
            f"bad option --{str(err['loc'][0]).replace('_', '-')}: {err['msg']}", "see `finder world generate --help`"
        ) from None


def _check_world_extra() -> None:
    """A ConfigError with the install line when the world generator's renderer is missing."""
    from finder.errors import ConfigError

    try:
        import embreex  # noqa: F401
        import trimesh  # noqa: F401
    except ImportError:
        raise ConfigError(
            "the world generator needs trimesh and embreex", "pip install 'finder-grounding[world]'"
        ) from None


def _register_suite_commands() -> None:
    # query sets and suites live in their own module (finder.world.suite_cli)
    try:
        from finder.world.suite_cli import register
    except ImportError:
        return
    register(app)


_register_suite_commands()
