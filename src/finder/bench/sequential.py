"""Sequential Grounding benchmark (SG3D-style task chains; paper Sec. 4, Table 1's s-acc / t-acc).

Methods: ``harness`` (the outer harness: step label, resolved objects, future steps, references
resolved through the session), ``isolated`` (the same loop, every step an isolated episode with
the same grounding phrase and no context) and ``static-map`` (the map of
:mod:`finder.bench.baselines`, built once over the whole recording, answering each step's phrase
by retrieval). A step is correct (s-acc) when its predicted position lies inside the step's
ground-truth box grown by ``TOLERANCE`` metres on every side (boxes of small objects are a few
centimetres; 0.1 m absorbs the depth-sampled centroid's offset); a chain (t-acc) when every step
is. Outcomes go to ``<out>/<method>.jsonl`` (one line per chain, flushed as it finishes; a rerun
resumes, and a rerun with other settings is refused: ``finder.bench.runs.claim``); the report is
``report.md`` + ``summary.json`` + ``chains.csv``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict

import finder
from finder.bench.measures import S_ACC, SEQUENTIAL, T_ACC, T_ACC_BACKREF, chain_correct, percent, refers_back
from finder.bench.report import write_task_report
from finder.bench.runs import _hash, claim, read_log
from finder.progress import ProgressArg, as_reporter

if TYPE_CHECKING:
    from finder.engine import Engine

TOLERANCE = 0.1  # m, on every side of the ground-truth box
METHODS = ("harness", "isolated", "static-map")


class StepOutcome(BaseModel):
    model_config = ConfigDict(extra="forbid")
    step: int
    kind: str
    correct: bool
    status: str
    query: str = ""
    position: tuple[float, float, float] | None = None


class ChainOutcome(BaseModel):
    model_config = ConfigDict(extra="forbid")
    chain_id: str
    scene: str
    method: str
    task: str
    steps: list[StepOutcome]
    time_s: float = 0.0

    @property
    def all_correct(self) -> bool:
        return chain_correct(self)

    @property
    def has_backref(self) -> bool:
        return refers_back(self)


@dataclass
class BenchScene:
    """One scene of a task benchmark: its folder, name and items (chains or questions)."""

    name: str
    path: Path
    items: list[Any] = field(default_factory=list)


def bench_scenes(
    suite: str | None, scene: Path | None, what: str, limit: int | None = None
) -> tuple[str, list[BenchScene]]:
    """(label, scenes) from a built suite or one scene folder; ``what`` "chains" or "questions"
    (a scene folder without the file gets it generated on the fly, not written)."""
    from finder.errors import ConfigError
    from finder.limits import check_limit
    from finder.scene import load_scene
    from finder.world.days.chains import CHAINS_FILE, generate_chains, read_chains
    from finder.world.days.questions import QUESTIONS_FILE, generate_questions, read_questions

    check_limit(limit)
    fname, read_items = (CHAINS_FILE, read_chains) if what == "chains" else (QUESTIONS_FILE, read_questions)

    def read(path: Path) -> list[Any]:
        try:
            return read_items(path)
        except (OSError, UnicodeDecodeError) as e:  # a binary or unreadable file: bad input, not a crash
            raise ConfigError(
                f"{path} cannot be read ({e})", f"delete it, or rewrite it ({what} of the scene)"
            ) from None

    if scene is not None:
        scene = Path(scene)
        sc = load_scene(scene)
        items = (
            read(scene / fname)
            if (scene / fname).is_file()
            else (generate_chains(sc) if what == "chains" else generate_questions(sc))
        )
        return sc.name, [BenchScene(sc.name, scene, items[:limit])]
    if suite is None:
        raise ConfigError("name a suite (--suite) or a scene (--scene DIR)", "e.g. --suite household-day-v1")
    from finder.world.suite_cli import check_suite

    root = check_suite(suite)
    manifest = json.loads((root / "suite.json").read_text(encoding="utf-8"))
    out = []
    for info in manifest["scenes"]:
        d = root / info["name"] / info.get("scene_dir", ".")
        if not (d / fname).is_file():
            raise ConfigError(
                f"scene {info['name']} of {root} has no {fname}",
                "build a day suite: finder world suite --name household-day-v1",
            )
        items = read(d / fname)
        out.append(BenchScene(info["name"], d, items[:limit]))
    return manifest["name"], out


def identity(method: str, preset: str, label: str, items: Sequence[Any], extra: dict | None = None) -> dict[str, Any]:
    ident = {  # the keys finder.bench.runs.claim compares (config, perception, suite, finder_version)
        "config": {"method": method, "preset": preset, **(extra or {})},
        "perception": {},
        "suite": {"name": label, "hash": _hash([i.model_dump(mode="json") for i in items])},
        "finder_version": finder.__version__,
    }
    return {"hash": _hash(ident), **ident}


def static_map(scene, out: Path, preset: str):
    """The scene's static map, built once and cached in ``<out>/maps/``."""
    from finder.bench.baselines import build_map, load_map, save_map
    from finder.config import preset as get_preset

    p = out / "maps" / f"{scene.name}.json"
    if p.exists():
        return load_map(p)
    p.parent.mkdir(parents=True, exist_ok=True)
    m = build_map(scene, get_preset(preset))
    save_map(m, p)
    return m


def run_chain_method(method: str, finder_obj, scene, chain, smap=None) -> ChainOutcome:
    from finder.harness.context import step_phrase
    from finder.harness.sequential import inside_box, run_chain

    t0 = time.perf_counter()
    steps: list[StepOutcome] = []
    if method == "static-map":
        from finder.bench.baselines import retrieve
        from finder.state import FinderRequest

        for st in chain.steps:
            phrase = step_phrase(st.instruction)
            obj = retrieve(scene, smap, FinderRequest(query=phrase)) if smap is not None else None
            pos = obj.centroid if obj is not None else None
            steps.append(
                StepOutcome(
                    step=st.step,
                    kind=st.kind,
                    correct=inside_box(pos, st.gt_box[0], st.gt_box[1], tol=TOLERANCE),
                    status="found" if obj else "not_found",
                    query=phrase,
                    position=pos,
                )
            )
    else:
        res = run_chain(
            finder_obj, scene, [s.instruction for s in chain.steps], task=chain.task, inject=method == "harness"
        )
        for st, r in zip(chain.steps, res):
            steps.append(
                StepOutcome(
                    step=st.step,
                    kind=st.kind,
                    correct=inside_box(r.position, st.gt_box[0], st.gt_box[1], tol=TOLERANCE),
                    status=r.status,
                    query=r.query,
                    position=r.position,
                )
            )
    return ChainOutcome(
        chain_id=chain.id,
        scene=chain.scene,
        method=method,
        task=chain.task,
        steps=steps,
        time_s=round(time.perf_counter() - t0, 3),
    )


def run_logged(
    label: str,
    scenes: list[BenchScene],
    methods: Sequence[str],
    out: Path,
    run_one: Callable[..., Any],
    outcome: type[Any],
    id_field: str,
    noun: str,
    *,
    preset: str = "adaptive",
    extra: dict | None = None,
    progress: ProgressArg = None,
    workers: int = 1,
    ray: str | None = None,
    engine: Engine | None = None,
) -> dict[str, list[Any]]:
    """Run every item of ``scenes`` (chains or questions, ``noun``) with each method:
    ``run_one(method, finder, scene, item, static_map)`` (a module-level function) gives an
    ``outcome`` whose ``id_field`` is the item's id. Outcomes go to ``<out>/<method>.jsonl``
    (written by this process as they arrive, flushed per item; a rerun resumes, one with other
    settings - ``extra`` joins the identity's config - is refused); returns per method the
    outcomes of ``scenes``' items, sorted by id. The items run on ``engine``, else on one built
    for ``workers`` / ``ray`` (``finder.engine.engine_for``), grouped by scene."""
    from finder.bench.engine import append_line, engine_scope
    from finder.config import preset as get_preset
    from finder.errors import ConfigError

    bad = [m for m in methods if m not in METHODS]
    if bad:
        raise ConfigError(f"unknown method(s) {', '.join(bad)}", f"methods: {', '.join(METHODS)}")
    methods = list(dict.fromkeys(methods))  # a method given twice runs once
    get_preset(preset)  # an unknown preset is refused before any item runs (ConfigError)
    out = Path(out).resolve()  # absolute paths: a worker may run elsewhere (a Ray node)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:  # a file in the way, a read-only parent: before any item ran
        raise ConfigError(
            f"run folder {out} cannot be created ({e.strerror or e})", "choose another --out or fix the permissions"
        ) from None
    items = [it for s in scenes for it in s.items]
    claim(
        out,
        {m: identity(m, preset, label, items, extra) for m in methods},
        logged=[m for m in methods if (out / f"{m}.jsonl").exists()],
    )
    rep = as_reporter(progress)
    paths = {s.name: str(Path(s.path).resolve()) for s in scenes}
    results: dict[str, list[Any]] = {}
    with engine_scope(engine, workers, ray) as eng:
        eng.check_paths(sorted(set(paths.values())) + [str(out)])
        for m in methods:
            log = out / f"{m}.jsonl"
            done = {getattr(o, id_field): o for o in read_log(log, outcome)}
            if log.exists():  # whole lines only: a torn last line (killed mid-write) is dropped
                tmp = log.with_suffix(".tmp")
                tmp.write_text("".join(o.model_dump_json() + "\n" for o in done.values()))
                tmp.replace(log)
            todo: list[tuple] = [
                (run_one, m, preset, paths[s.name], it, None) for s in scenes for it in s.items if it.id not in done
            ]
            rep.note(f"[{m}] {len(done)} {noun} already logged, {len(todo)} to run")
            if m == "static-map" and todo:  # one map per scene, built before its steps use it
                need = sorted({t[3] for t in todo})
                maps = dict(eng.map(_scene_map, [(sp, str(out), preset) for sp in need], group=lambda t: t[0]))
                todo = [t[:5] + (maps[t[3]],) for t in todo]
            task = rep.task(f"[{m}]", len(todo), noun)
            with open(log, "a") as fh:
                for o in eng.map(_run_item, todo, group=lambda t: t[3]):
                    append_line(fh, o.model_dump_json())
                    done[getattr(o, id_field)] = o
                    task.advance()
            wanted = {it.id for it in items}
            results[m] = sorted((o for k, o in done.items() if k in wanted), key=lambda o: getattr(o, id_field))
    return results


def _scene_map(task: tuple) -> tuple[str, str]:
    """Worker side: (scene folder, path of its static map), the map built unless cached."""
    from finder.bench.engine import worker_scene

    scene_path, out, preset = task
    sc = worker_scene(scene_path)
    static_map(sc, Path(out), preset)
    return scene_path, str(Path(out) / "maps" / f"{sc.name}.json")


def _run_item(task: tuple) -> Any:
    """Worker side: one chain or question, on the worker's cached scene, Finder and map."""
    from finder.api import Finder
    from finder.bench.baselines import load_map
    from finder.bench.engine import worker_cached, worker_scene

    run_one, method, preset, scene_path, item, map_path = task
    sc = worker_scene(scene_path)
    fobj = worker_cached(("finder", preset), lambda: Finder(preset))
    smap = worker_cached(("map", map_path), lambda: load_map(Path(map_path))) if map_path else None
    return run_one(method, fobj, sc, item, smap)


def run_sequential(
    label: str,
    scenes: list[BenchScene],
    methods: Sequence[str],
    out: Path,
    *,
    preset: str = "adaptive",
    progress: ProgressArg = None,
    workers: int = 1,
    ray: str | None = None,
    engine: Engine | None = None,
) -> dict[str, list[ChainOutcome]]:
    """Task chains of ``scenes`` with each method, on ``engine`` or one for ``workers`` / ``ray`` (run_logged)."""
    return run_logged(
        label,
        scenes,
        methods,
        out,
        run_chain_method,
        ChainOutcome,
        "chain_id",
        "chains",
        preset=preset,
        extra={"tolerance": TOLERANCE},
        progress=progress,
        workers=workers,
        ray=ray,
        engine=engine,
    )


pct = percent  # the share of true values in %, None for none (finder.bench.measures.percent)


def summarize_chains(outs: Sequence[ChainOutcome]) -> dict[str, Any]:
    """The counts and the measures (finder.bench.measures: s-acc, t-acc, by key) of ``outs``."""
    steps = S_ACC.items(outs)
    by_kind: dict[str, list[StepOutcome]] = {}
    for s in steps:
        by_kind.setdefault(s.kind, []).append(s)
    return {
        "chains": len(outs),
        "steps": len(steps),
        S_ACC.key: S_ACC(outs),
        T_ACC.key: T_ACC(outs),
        T_ACC_BACKREF.key: T_ACC_BACKREF(outs),
        "chains_backref": len(T_ACC_BACKREF.items(outs)),
        "s_acc_by_kind": {k: S_ACC.share(v) for k, v in sorted(by_kind.items())},
    }


def write_sequential_report(results: dict[str, list[ChainOutcome]], out: Path, extra_md: str = "") -> str:
    summ = {m: summarize_chains(o) for m, o in results.items()}
    rows = [["Method", "Chains", "Steps", *(k.label for k in SEQUENTIAL)]]
    for m, s in summ.items():
        rows.append([m, str(s["chains"]), str(s["steps"]), *(k.format(s[k.key]) for k in SEQUENTIAL)])
    crow = [["Chain", "Method", *[f"step {i}" for i in range(1, 7)]]]
    for m, outs in results.items():
        for o in outs:
            crow.append([o.chain_id, m, *("1" if s.correct else "0" for s in o.steps)])
    return write_task_report(
        out,
        "Sequential Grounding",
        f"s-acc: predicted position inside the GT box grown by {TOLERANCE} m; t-acc: every step of a chain (in %).",
        rows,
        summ,
        "s_acc_by_kind",
        "s-acc by step kind",
        extra_md,
        csvs={"chains.csv": crow},
    )


__all__ = ["ChainOutcome", "TOLERANCE", "run_sequential", "summarize_chains", "write_sequential_report"]
