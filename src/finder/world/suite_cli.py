"""``finder world queries | suite | stats``: query sets, benchmark suites and their statistics."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from finder.engine import RAY_HELP, RayFlagCommand


def register(app: typer.Typer) -> None:
    """Add the query/suite commands to the ``finder world`` app."""
    _register_queries(app)
    _register_suite(app)
    _register_stats(app)


def _register_queries(app: typer.Typer) -> None:
    @app.command("queries")
    def queries_cmd(
        target: Optional[str] = typer.Argument(
            None, help="a built suite (name or folder) or a scene folder; --scene also names a scene"
        ),
        scene: Optional[Path] = typer.Option(None, "--scene", help="native scene folder with instance masks"),
        query_set: str = typer.Option(
            "basic",
            "--set",
            help="basic (queries.jsonl + tasks.jsonl), spatial (spatial_queries.jsonl), perturbed "
            "(perturbed_queries.jsonl, derived from the spatial set) or forms (forms_queries.jsonl, "
            "derived from the scene's ground truth)",
        ),
        seed: Optional[int] = typer.Option(
            None, "--seed", help="sampling seed (default 0; spatial: the scene's build.json seed if it has one)"
        ),
        simple: int = typer.Option(85, "--simple", help="simple (room-scoped) queries to write"),
        hard: int = typer.Option(85, "--hard", help="hard (room-free, relational) queries to write"),
        tasks: int = typer.Option(12, "--tasks", help="sequential task chains to write"),
        per_form: int = typer.Option(
            12, "--per-form", min=1, help="spatial queries per language form (a scene folder; a suite has its own)"
        ),
        force: bool = typer.Option(False, "--force", help="suite: rewrite the spatial set even where up to date"),
    ) -> None:
        """Write a scene's query set from its scene graph, or the spatial set into every scene of a suite."""
        from finder.errors import ConfigError
        from finder.world.queries.basic import query_file

        query_file(query_set)  # an unknown set is refused before anything is read
        for option, n in (("--simple", simple), ("--hard", hard), ("--tasks", tasks)):
            if n < 0:
                raise ConfigError(f"{option} must be 0 or more (got {n})", f"give {option} N with N >= 0")
        if scene is None and target is not None and _is_suite(target):
            _suite_queries(target, query_set, force)
            return
        folder = scene or (Path(target) if target else None)
        if folder is None:
            raise ConfigError("name a scene (--scene SCENE) or a suite", "see `finder world queries --help`")
        if query_set == "perturbed":
            _perturbed_queries(folder)
            return
        if query_set == "forms":
            _forms_queries(folder)
            return
        sc = _load_gt_scene(folder)
        if query_set == "basic":
            _basic_queries(sc, folder, 0 if seed is None else seed, simple, hard, tasks)
        else:
            _spatial_queries(sc, folder, _scene_seed(folder) if seed is None else seed, per_form)


def _register_suite(app: typer.Typer) -> None:
    @app.command("suite", cls=RayFlagCommand)
    def suite_cmd(
        name: str = typer.Option("household-v1", "--name", help="suite name or a suite spec JSON file"),
        out: Optional[Path] = typer.Option(None, "--out", help="cache folder (default $FINDER_CACHE/suites/...)"),
        workers: int = typer.Option(1, "--workers", min=1, help="scenes built in parallel (with --ray: its CPUs)"),
        markdown: bool = typer.Option(False, "--markdown", help="print the statistics as markdown"),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress, only the statistics"),
        ray: Optional[str] = typer.Option(
            None, "--ray", metavar="[ADDRESS]", help=RAY_HELP + " The cache folder must be one every node sees."
        ),
    ) -> None:
        """Build a benchmark suite (skipping scenes already built) and print its Table 6 statistics."""
        from finder.errors import check_output_folder
        from finder.limits import check_workers
        from finder.progress import progress_reporter
        from finder.world.queries.stats import collect_stats, print_stats
        from finder.world.suites import build_suite, default_cache_dir, get_suite_spec

        check_workers(workers, ray)
        spec = get_suite_spec(name)  # an unknown suite is refused before anything is built
        check_output_folder(out or default_cache_dir(spec), "--out" if out is not None else "the suite cache folder")
        with progress_reporter(quiet=quiet) as rep:
            root = build_suite(name, out, workers=workers, progress=rep, ray=ray)
        if not quiet:
            typer.echo(f"suite ready at {root}")
        print_stats(collect_stats(root), markdown=markdown)
        typer.echo(_spatial_summary(root))


def _register_stats(app: typer.Typer) -> None:
    @app.command("stats")
    def stats_cmd(
        path: Path = typer.Argument(..., help="a built suite folder, or a scene folder with queries.jsonl"),
        markdown: bool = typer.Option(False, "--markdown", help="print markdown instead of rich tables"),
        as_json: bool = typer.Option(False, "--json", help="print the figures as JSON"),
    ) -> None:
        """Print Table 6 statistics of a suite or a scene's query set."""
        from finder.world.queries.stats import collect_stats, print_stats, stats_json

        if (Path(path) / "suite.json").is_file():
            check_suite(path, need=("rooms", "views"))
        st = collect_stats(path)
        if as_json:
            typer.echo(stats_json(st))
        else:
            print_stats(st, markdown=markdown)


def check_suite(name_or_path: str | Path, need: tuple[str, ...] = ()) -> Path:
    """The folder of built suite ``name_or_path`` (``finder.world.suites._suite_root``), its
    ``suite.json`` checked before anything reads it: an object with a name, an integer version and
    a list of scenes, each an object with a name (and the number fields ``need``). ConfigError (exit
    2, with a fix) for anything else, where the readers would fail with a TypeError or KeyError."""
    from finder.errors import ConfigError
    from finder.limits import loads_json
    from finder.world.suites import _suite_root

    root = _suite_root(name_or_path)
    path = root / "suite.json"
    fix = f"rebuild the suite (finder world suite --name NAME --out {root}); finder writes suite.json"
    try:
        doc = loads_json(path.read_text(encoding="utf-8"), str(path), fix)
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{path} cannot be read ({e})", fix) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("scenes"), list) or not isinstance(doc.get("name"), str):
        raise ConfigError(f"{path} is not a suite manifest (a name and a list of scenes)", fix)
    version = doc.get("version")
    if isinstance(version, bool) or not isinstance(version, (int, str)) or not str(version).isdigit():
        raise ConfigError(f"{path} has no integer version (got {version!r:.40})", fix)
    for info in doc["scenes"]:
        ok = isinstance(info, dict) and isinstance(info.get("name"), str)
        ok = ok and isinstance(info.get("scene_dir", "."), str)
        ok = ok and all(isinstance(info.get(k), int) and not isinstance(info.get(k), bool) for k in need)
        if not ok:
            wants = ", ".join(("name", *need))
            raise ConfigError(f"{path} lists a scene without its {wants}: {info!r:.80}", fix)
    return root


def _is_suite(target: str) -> bool:
    """``target`` names a suite (a built suite folder, a known suite name or a spec JSON file);
    anything else is read as a scene folder, whose loader says what is wrong with it."""
    from finder.world.suites import SUITES

    p = Path(target).expanduser()
    if (p / "scene.json").is_file():
        return False
    return (p / "suite.json").is_file() or target in SUITES or (p.suffix == ".json" and p.is_file())


def _load_gt_scene(folder: Path):
    from finder.errors import SceneError
    from finder.scene import load_scene

    sc = load_scene(folder)
    if not sc.objects or not sc.has_instances:
        raise SceneError(
            f"scene {folder} has no ground-truth objects or instance masks",
            "queries are generated for synthetic scenes (finder world generate)",
        )
    return sc


def _scene_seed(folder: Path) -> int:
    """The seed a suite built the scene with (its build.json, in the folder or the one above), else 0."""
    import json

    for d in (folder, folder.parent):
        try:
            return int(json.loads((d / "build.json").read_text())["seed"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return 0


def _basic_queries(sc, folder: Path, seed: int, simple: int, hard: int, tasks: int) -> None:
    from finder.world.queries.basic import generate_query_set, write_jsonl

    qs = generate_query_set(sc, seed, simple, hard, tasks)
    write_jsonl(folder / "queries.jsonl", qs.queries)
    write_jsonl(folder / "tasks.jsonl", qs.tasks)
    n_s = sum(q.split == "simple" for q in qs.queries)
    typer.echo(f"wrote {n_s} simple + {len(qs.queries) - n_s} hard queries and {len(qs.tasks)} task chains to {folder}")
    for split, reasons in qs.drops.items():
        if reasons:
            typer.echo(f"  dropped ({split}): " + ", ".join(f"{r} {c}" for r, c in reasons.items()))


def _spatial_queries(sc, folder: Path, seed: int, per_form: int) -> None:
    from finder.world.queries.basic import query_file, write_jsonl
    from finder.world.queries.spatial import SPATIAL_SET, generate_spatial_set

    ss = generate_spatial_set(sc, seed, per_form)
    path = write_jsonl(folder / query_file(SPATIAL_SET), ss.queries)
    forms: dict[str, int] = {}
    for q in ss.queries:
        forms[q.form] = forms.get(q.form, 0) + 1
    typer.echo(f"wrote {len(ss.queries)} spatial queries to {path}: " + ", ".join(f"{f} {n}" for f, n in forms.items()))
    for form, reasons in ss.drops.items():
        typer.echo(f"  dropped ({form}): " + ", ".join(f"{r} {c}" for r, c in reasons.items()))


def _perturbed_queries(folder: Path) -> None:
    from finder.errors import ConfigError
    from finder.world.queries.perturb import PERTURBED_FILE, load_perturbed

    queries = load_perturbed(folder)
    if queries is None:
        raise ConfigError(
            f"scene {folder} has no spatial set to perturb",
            f"write it first: finder world queries {folder} --set spatial",
        )
    kinds: dict[str, int] = {}
    for q in queries:
        kinds[q.perturbation] = kinds.get(q.perturbation, 0) + 1
    typer.echo(
        f"wrote {len(queries)} perturbed queries to {folder / PERTURBED_FILE}: "
        + ", ".join(f"{k} {n}" for k, n in kinds.items())
    )


def _forms_queries(folder: Path) -> None:
    from finder.errors import ConfigError
    from finder.world.queries.forms import FORMS_FILE, load_forms

    queries = load_forms(folder)
    if queries is None:
        raise ConfigError(f"{folder} holds no native scene (scene.json)", "name a scene folder of a built suite")
    forms: dict[str, int] = {}
    for q in queries:
        forms[q.form] = forms.get(q.form, 0) + 1
    typer.echo(
        f"wrote {len(queries)} forms queries to {folder / FORMS_FILE}: "
        + ", ".join(f"{f} {n}" for f, n in forms.items())
    )


def _suite_queries(target: str, query_set: str, force: bool) -> None:
    from finder.progress import progress_reporter
    from finder.world.suites import write_query_set

    if query_set != "basic":  # the basic set is refused by write_query_set, with its fix
        check_suite(target)
    with progress_reporter() as rep:
        root = write_query_set(target, query_set, progress=rep, force=force)
    typer.echo(_spatial_summary(root))


def _spatial_summary(root: Path) -> str:
    """Spatial queries per form and drops per form and reason, summed over the suite's scenes."""
    import json

    from finder.world.queries.spatial import FORMS

    forms: dict[str, int] = {}
    drops: dict[str, dict[str, int]] = {}
    for info in json.loads((Path(root) / "suite.json").read_text()).get("scenes", []):
        sp = info.get("spatial") or {}
        for f, n in sp.get("forms", {}).items():
            forms[f] = forms.get(f, 0) + n
        for f, reasons in sp.get("drops", {}).items():
            d = drops.setdefault(f, {})
            for r, n in reasons.items():
                d[r] = d.get(r, 0) + n
    order = [f for f in FORMS if f in forms or f in drops]
    counts = ", ".join(f"{f} {forms.get(f, 0)}" for f in order)
    lines = [f"spatial queries in {root}: {sum(forms.values())} ({counts})"]
    for f in (f for f in order if f in drops):
        lines.append(f"  dropped ({f}): " + ", ".join(f"{r} {n}" for r, n in sorted(drops[f].items())))
    return "\n".join(lines)
