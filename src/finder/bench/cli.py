"""``finder bench ...``: Object Retrieval benchmark, ablations, perception-noise sweep."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape

from finder.engine import RAY_HELP, RayFlagCommand
from finder.errors import ConfigError, check_output_folder
from finder.limits import check_limit, check_workers

app = typer.Typer(no_args_is_help=True)
console = Console(highlight=False)

ABLATIONS = [
    "single-shot",
    "no-feedback",
    "llm-selection-planner",
    "no-support",
    "rule-selector",
    "rule-judge",
    "global",
    "adaptive",
    "local",
]


def ablation_methods() -> list[str]:
    """The paper's nine Table-4 variants. "LLM Sel. Planner" runs on the server named by
    FINDER_LLM_BASE_URL when it is set, else on the local SmolLM2 llama.cpp model
    (``llm-selection-planner-local``; a failed call falls back to the typed planner, logged)."""
    import os

    local = not os.environ.get("FINDER_LLM_BASE_URL")
    return [m + "-local" if m == "llm-selection-planner" and local else m for m in ABLATIONS]


def _perception(miss_rate: float, fp_rate: float, score_noise: float) -> dict:
    return {
        k: v for k, v in (("miss_rate", miss_rate), ("false_positive_rate", fp_rate), ("score_noise", score_noise)) if v
    }


def _numbers(text: str, option: str, kind: type[int] | type[float], example: str) -> list:
    """The comma-separated ``kind`` values of ``text`` (each once, in order); ConfigError (exit 2,
    with a fix) for an empty list, an empty item or an item that is not a finite number."""
    import math

    items = [x.strip() for x in text.split(",")]
    if not text.strip() or not all(items):
        raise ConfigError(f"{option} {text!r} is not a comma-separated list of values", f"e.g. {option} {example}")
    noun = "an integer" if kind is int else "a number"
    vals = []
    for x in items:
        try:
            v = kind(x)
        except ValueError:
            raise ConfigError(f"{option}: {x!r} is not {noun}", f"e.g. {option} {example}") from None
        if not math.isfinite(v):
            raise ConfigError(f"{option}: {x!r} is not a finite number", f"e.g. {option} {example}")
        vals.append(v)
    return list(dict.fromkeys(vals))


def _check_queries(suite, what: str) -> None:
    """Refuse (exit 2) a benchmark with no query to run: it would report an empty table as a result."""
    if not any(s.queries for s in suite.scenes):
        raise ConfigError(
            f"{what} of {suite.name} holds no queries", "write queries first: finder world queries --scene DIR"
        )


def _check_out(out: Path) -> Path:
    """``out``, refused (exit 2) before any work when it cannot be a writable folder."""
    check_output_folder(out, "--out")
    return out


QUERY_SET = typer.Option(
    "basic",
    "--query-set",
    help="Query set of the suite: basic (queries.jsonl), spatial (spatial_queries.jsonl; "
    "write it with `finder world queries SUITE --set spatial`), perturbed (the spatial set with "
    "typo, opener, question, synonym, reorder, contraction and chatter variants, derived from it) or "
    "forms (purpose, choice, group, two_hop, room_relative, long_description and absent queries, "
    "derived from the scene's ground truth; an absent query succeeds when nothing is found).",
)
RETRY_ERRORS = typer.Option(True, help="On a rerun, run again the queries that ended in an error.")
QUIET = typer.Option(False, "--quiet", "-q", help="No progress: print only the final report.")
RAY = typer.Option(None, "--ray", metavar="[ADDRESS]", help=RAY_HELP)
WORKERS = typer.Option(
    1, "--workers", min=1, help="Worker processes (results do not depend on it); with --ray: its CPUs."
)
SCENES = typer.Option(
    None,
    "--scene",
    help="A scene folder holding queries.jsonl (repeatable); used instead of --suite when given.",
)


def _where(workers: int, ray: Optional[str]) -> str:
    if ray is not None:
        return f"Ray ({ray}" + (f", {workers} CPUs)" if workers > 1 else ")")
    return f"{workers} worker(s)"


def _run(
    suite_name: str,
    methods: list[str],
    out: Optional[Path],
    workers: int,
    limit: Optional[int],
    perception: dict,
    title: str,
    tag: str,
    retry_errors: bool,
    quiet: bool,
    query_set: str = "basic",
    scenes: Optional[list[Path]] = None,
    ray: Optional[str] = None,
) -> Path:
    from finder.bench.budget import feedback_rows, scenes_suite
    from finder.bench.methods import parse_method
    from finder.bench.report import write_reports
    from finder.bench.runner import map_build_times, run_retrieval
    from finder.progress import progress_reporter
    from finder.world.queries.basic import query_file
    from finder.world.suite_cli import check_suite
    from finder.world.suites import load_suite

    check_limit(limit)
    check_workers(workers, ray)
    query_file(query_set)  # an unknown set is refused before a suite is read
    if out is not None:
        _check_out(out)
    for m in methods:  # a bad method string is refused before the suite is read
        parse_method(m)
    suite = scenes_suite(scenes, query_set) if scenes else load_suite(check_suite(suite_name), query_set)
    _check_queries(suite, f"the {query_set} query set")
    # the default folder of a non-basic set is its own, so the two sets never share one
    out = out or _check_out(Path("runs") / tag / (suite.name if query_set == "basic" else f"{suite.name}-{query_set}"))
    t0 = time.perf_counter()
    try:
        with progress_reporter(console, quiet) as rep:
            results = run_retrieval(  # the engine starts after every check has passed
                suite,
                methods,
                out,
                workers=workers,
                ray=ray,
                perception=perception,
                limit=limit,
                retry_errors=retry_errors,
                progress=rep,
            )
    except KeyboardInterrupt:
        typer.echo("interrupted: every finished query is logged; rerun the same command to resume", err=True)
        raise
    wall = time.perf_counter() - t0
    maps = map_build_times(out)
    extra = ""
    if maps:
        extra = "## Static map build (seconds per scene, not in per-query T_q)\n\n" + "\n".join(
            f"- {k}: {v:.1f}" for k, v in maps.items()
        )
    extra += f"\n\nWall time of this run: {wall:.0f} s on {_where(workers, ray)}; perception: {perception or 'exact'}"
    extra += f"; query set: {query_set}\n"
    caps = {m: parse_method(m).config(perception).frame_cap for m in results if parse_method(m).kind == "finder"}
    extra += "\n## Frames per loop and hint effects (multi-loop episodes)\n\n" + feedback_rows(
        {m: o for m, o in results.items() if m in caps}, caps
    )
    text = write_reports(results, out, title=title, extra_md=extra)
    typer.echo(text)
    console.print(
        f"reports in {escape(str(out))}/ (report.md, main.csv, scenes.csv, types.csv, forms.csv, timings.csv, "
        + ("perturbations.csv, " if (out / "perturbations.csv").is_file() else "")
        + "summary.json, plot.svg)"
    )
    return out


@app.command("retrieval", cls=RayFlagCommand)
def retrieval(
    suite: str = typer.Option("household-v1", help="Suite name or folder (built by `finder world suite`)."),
    method: list[str] = typer.Option(
        ["static-map", "single-shot", "adaptive"],
        "--method",
        "--preset",
        help="Methods: presets, static-map, with optional +key=value detector options.",
    ),
    workers: int = WORKERS,
    out: Optional[Path] = typer.Option(
        None,
        help="Output folder (default runs/retrieval/<suite>); reruns with "
        "the same settings resume, others are refused.",
    ),
    limit: Optional[int] = typer.Option(None, help="At most N queries per scene (N >= 1; default all)."),
    miss_rate: float = typer.Option(0.0, help="Perception noise for every method: missed detections."),
    fp_rate: float = typer.Option(0.0, help="Perception noise: false positives from confusable categories."),
    score_noise: float = typer.Option(0.0, help="Perception noise: std of detection-score noise."),
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
    scene: Optional[list[Path]] = SCENES,
    ray: Optional[str] = RAY,
) -> None:
    """Run every query of a suite with each method; report Table 2/8/9-style tables."""
    _run(
        suite,
        method,
        out,
        workers,
        limit,
        _perception(miss_rate, fp_rate, score_noise),
        "Object Retrieval",
        "retrieval",
        retry_errors,
        quiet,
        query_set,
        scene,
        ray,
    )


@app.command("ablations", cls=RayFlagCommand)
def ablations(
    suite: str = typer.Option("household-v1"),
    workers: int = WORKERS,
    out: Optional[Path] = None,
    limit: Optional[int] = typer.Option(None, help="At most N queries per scene (N >= 1; default all)."),
    miss_rate: float = 0.0,
    fp_rate: float = 0.0,
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
    scene: Optional[list[Path]] = SCENES,
    method: Optional[list[str]] = typer.Option(
        None, "--method", help="Only these variants (default: all nine of Table 4)."
    ),
    ray: Optional[str] = RAY,
) -> None:
    """The paper's nine ablation variants (Table 4 layout; see ``ablation_methods``)."""
    _run(
        suite,
        method or ablation_methods(),
        out,
        workers,
        limit,
        _perception(miss_rate, fp_rate, 0.0),
        "Ablations",
        "ablations",
        retry_errors,
        quiet,
        query_set,
        scene,
        ray,
    )


def _with_options(method: str, options: dict) -> str:
    """``method`` with detector options added ("adaptive" -> "adaptive+noise=realistic")."""
    sep = "," if "+" in method else "+"
    return method + sep + ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in options.items())


def _per_fault(methods: list[str], preset: str) -> list[str]:
    """Each method with one kind of ``preset``'s faults at a time (``faults.FAULT_KINDS``)."""
    from finder.perceive.faults import FAULT_KINDS, fault_options

    return [_with_options(m, fault_options(preset, kind)) for kind in FAULT_KINDS for m in methods]


@app.command("noise", cls=RayFlagCommand)
def noise(
    suite: str = typer.Option("household-v1"),
    workers: int = WORKERS,
    out: Optional[Path] = None,
    limit: Optional[int] = typer.Option(None, help="At most N queries per scene (N >= 1; default all)."),
    levels: str = typer.Option("0,0.2,0.4", help="Comma-separated miss rates; false positives at half of each."),
    method: list[str] = typer.Option(["static-map", "single-shot", "adaptive"], "--method"),
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    query_set: str = QUERY_SET,
    scene: Optional[list[Path]] = SCENES,
    ray: Optional[str] = RAY,
    preset_noise: Optional[str] = typer.Option(
        None,
        "--preset-noise",
        help="A noise preset of the annotation detector (realistic: misses, phrase-dependent recall, "
        "confusions, split and merged masks, depth holes, pose jitter; finder.perceive.faults): each "
        "method runs with exact perception and with the preset (method+noise=NAME), instead of --levels.",
    ),
    per_fault: bool = typer.Option(
        False,
        "--per-fault",
        help="With --preset-noise: also run each method with one kind of the preset's faults at a time "
        "(misses, confusion, false_positives, split, merge, mask_border, depth_holes, pose_jitter).",
    ),
) -> None:
    """The same comparison at several perception-noise levels of the annotation detector."""
    from finder.bench.methods import parse_method

    for m in method:  # a bad method string is refused as itself, before any level is applied to it
        parse_method(m)
    methods = []
    if preset_noise is not None:
        from finder.perceive.faults import NOISE_PRESETS

        if preset_noise not in NOISE_PRESETS:
            raise ConfigError(
                f"--preset-noise {preset_noise!r} is not a noise preset", f"one of: {', '.join(NOISE_PRESETS)}"
            )
        methods = [*method, *(_with_options(m, {"noise": preset_noise}) for m in method)]
        methods += _per_fault(method, preset_noise) if per_fault else []
    elif per_fault:
        raise ConfigError("--per-fault needs --preset-noise", "e.g. --preset-noise realistic --per-fault")
    for lv in [] if preset_noise is not None else _numbers(levels, "--levels", float, "0,0.2,0.4"):
        for m in method:
            methods.append(m if lv == 0 else f"{m}+miss_rate={lv:g},false_positive_rate={lv / 2:g}")
        try:  # the detector's own check of the rates, named by the option that set them
            parse_method(methods[-1]).config()
        except ConfigError as e:
            raise ConfigError(
                f"--levels {lv:g}: {e.message}", "give miss rates the detector accepts, e.g. 0,0.2"
            ) from None
    _run(
        suite,
        methods,
        out,
        workers,
        limit,
        {},
        "Perception-noise sweep",
        "noise",
        retry_errors,
        quiet,
        query_set,
        scene,
        ray,
    )


@app.command("budget", cls=RayFlagCommand)
def budget(
    suite: str = typer.Option("household-v1", help="Suite name or folder."),
    scene: Optional[list[Path]] = SCENES,
    method: str = typer.Option("adaptive", help="The preset swept."),
    caps: str = typer.Option("25,50,100,200,400", help="Frame caps (phrase budget at 2)."),
    phrases: str = typer.Option("1,2,3", help="Phrase budgets, primary and support alike (frame cap at 200)."),
    grid: bool = typer.Option(False, help="Every cap x phrase pair instead of the two one-axis sweeps."),
    split: Optional[str] = typer.Option(None, help="Only the simple or the hard queries."),
    workers: int = WORKERS,
    out: Optional[Path] = None,
    limit: Optional[int] = typer.Option(None, help="At most N queries per scene (N >= 1; default all)."),
    miss_rate: float = 0.0,
    fp_rate: float = 0.0,
    retry_errors: bool = RETRY_ERRORS,
    quiet: bool = QUIET,
    ray: Optional[str] = RAY,
) -> None:
    """Design-space sweep (paper Fig. 4): S@1 and T_q per frame cap and per phrase budget."""
    from finder.bench.budget import check_budgets, scenes_suite, sweep_methods, write_budget_report
    from finder.bench.runner import run_retrieval
    from finder.progress import progress_reporter
    from finder.world.suite_cli import check_suite
    from finder.world.suites import load_suite

    check_limit(limit)
    check_workers(workers, ray)
    if split is not None and split not in ("simple", "hard"):
        raise ConfigError(f"--split must be simple or hard (got {split!r})", "--split simple, --split hard, or omit it")
    cap_list = _numbers(caps, "--caps", int, "25,50,100")
    phrase_list = _numbers(phrases, "--phrases", int, "1,2,3")
    check_budgets(method, cap_list, phrase_list)
    if out is not None:
        _check_out(out)
    det = ",".join(f"{k}={v:g}" for k, v in (("miss_rate", miss_rate), ("false_positive_rate", fp_rate)) if v)
    settings = sweep_methods(method, cap_list, phrase_list, det, grid=grid)
    su = scenes_suite(scene) if scene else load_suite(check_suite(suite))
    if split is not None:
        for sd in su.scenes:
            sd.queries = [q for q in sd.queries if q.split == split]
    _check_queries(su, f"the {split} queries" if split else "the query set")
    out = out or _check_out(Path("runs") / "budget" / (su.name + (f"-{split}" if split else "")))
    with progress_reporter(console, quiet) as rep:
        results = run_retrieval(
            su,
            [m for _, _, m in settings],
            out,
            workers=workers,
            ray=ray,
            limit=limit,
            retry_errors=retry_errors,
            progress=rep,
        )
    typer.echo(write_budget_report(settings, results, out, f"Budget sweep ({method}, {su.name})"))
    console.print(f"reports in {escape(str(out))}/ (budget.md, budget.json, budget.svg)")


# ---------------------------------------------------------------- task benchmarks (issue 14)
TASK_METHODS = typer.Option(
    ["harness", "isolated", "static-map"], "--method", help="harness, isolated (no context), static-map"
)


def _task_bench(
    kind: str,
    suite: Optional[str],
    scene: Optional[Path],
    methods: list[str],
    out: Optional[Path],
    limit: Optional[int],
    preset: str,
    quiet: bool,
    workers: int = 1,
    ray: Optional[str] = None,
) -> None:
    from finder.bench.sequential import METHODS, bench_scenes
    from finder.config import preset as get_preset
    from finder.progress import progress_reporter

    check_limit(limit)
    check_workers(workers, ray)
    bad = [m for m in methods if m not in METHODS]
    if bad:
        raise ConfigError(f"unknown method(s) {', '.join(bad)}", f"methods: {', '.join(METHODS)}")
    get_preset(preset)  # an unknown preset: a ConfigError naming the presets
    if out is not None:
        _check_out(out)
    label, scenes = bench_scenes(
        suite if scene is None else None, scene, "chains" if kind == "sequential" else "questions", limit
    )
    if not any(s.items for s in scenes):
        noun = "chains" if kind == "sequential" else "questions"
        raise ConfigError(
            f"{label} holds no {noun} to run",
            f"--scene: delete the empty {noun} file (they are then generated); a suite: rebuild it",
        )
    out = out or _check_out(Path("runs") / kind / label)
    t0 = time.perf_counter()
    with progress_reporter(console, quiet) as rep:
        if kind == "sequential":
            from finder.bench.sequential import run_sequential, write_sequential_report

            res = run_sequential(label, scenes, methods, out, preset=preset, progress=rep, workers=workers, ray=ray)
            extra = (
                f"Scenes: {', '.join(s.name for s in scenes)}; preset {preset}; "
                f"wall {time.perf_counter() - t0:.0f} s on {_where(workers, ray)}\n"
            )
            text = write_sequential_report(res, out, extra)
        else:
            from finder.bench.qa import run_qa, write_qa_report

            res2 = run_qa(label, scenes, methods, out, preset=preset, progress=rep, workers=workers, ray=ray)
            extra = (
                f"Scenes: {', '.join(s.name for s in scenes)}; preset {preset}; "
                f"wall {time.perf_counter() - t0:.0f} s on {_where(workers, ray)}\n"
            )
            text = write_qa_report(res2, out, extra)
    typer.echo(text)
    console.print(f"reports in {escape(str(out))}/ (report.md, main.csv, summary.json)")


@app.command("sequential", cls=RayFlagCommand)
def sequential_cmd(
    suite: Optional[str] = typer.Option("household-day-v1", help="Suite name or folder with chains.jsonl per scene."),
    scene: Optional[Path] = typer.Option(None, "--scene", help="One scene folder (chains generated if it has none)."),
    method: list[str] = TASK_METHODS,
    out: Optional[Path] = typer.Option(None, help="Output folder (default runs/sequential/<suite>); reruns resume."),
    limit: Optional[int] = typer.Option(None, help="At most N chains per scene (N >= 1; default all)."),
    preset: str = typer.Option("adaptive", help="Finder preset of the loop."),
    quiet: bool = QUIET,
    workers: int = WORKERS,
    ray: Optional[str] = RAY,
) -> None:
    """Sequential grounding over task chains: s-acc and t-acc per method."""
    _task_bench("sequential", suite, scene, method, out, limit, preset, quiet, workers, ray)


@app.command("qa", cls=RayFlagCommand)
def qa_cmd(
    suite: Optional[str] = typer.Option(
        "household-day-v1", help="Suite name or folder with questions.jsonl per scene."
    ),
    scene: Optional[Path] = typer.Option(
        None, "--scene", help="One scene folder (questions generated if it has none)."
    ),
    method: list[str] = TASK_METHODS,
    out: Optional[Path] = typer.Option(None, help="Output folder (default runs/qa/<suite>); reruns resume."),
    limit: Optional[int] = typer.Option(None, help="At most N questions per scene (N >= 1; default all)."),
    preset: str = typer.Option("adaptive", help="Finder preset of the loop."),
    quiet: bool = QUIET,
    workers: int = WORKERS,
    ray: Optional[str] = RAY,
) -> None:
    """Spatio-temporal object QA: QA Acc (by kind, temporal vs not), PosErr, TempErr per method."""
    _task_bench("qa", suite, scene, method, out, limit, preset, quiet, workers, ray)


from finder.bench.clarify_cli import register as _register_clarify  # noqa: E402 (the command lives beside its bench)

_register_clarify(app)  # finder bench clarify (finder.bench.clarify)
