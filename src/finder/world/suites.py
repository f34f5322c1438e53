"""Named, versioned benchmark suites of synthetic scenes and their queries.

A suite is pure data (:class:`SuiteSpec`): scene seeds, per-scene world
overrides, query counts and QC thresholds. :func:`build_suite` regenerates it
identically on any machine into a cache folder outside git, one folder per
scene (the native scene + ``queries.jsonl`` + ``tasks.jsonl`` +
``spatial_queries.jsonl`` + ``build.json``) plus a ``suite.json`` manifest. A scene
whose ``build.json`` carries the same spec hash is kept, so an interrupted build
resumes where it stopped.

Query sets: ``basic`` (``queries.jsonl``, the simple/hard set), ``spatial``
(``spatial_queries.jsonl``, the language forms of :mod:`finder.world.queries.spatial`) and
``perturbed`` (``perturbed_queries.jsonl``: the spatial set with its CheckList-style variants,
:mod:`finder.world.queries.perturb`, derived from the spatial file whenever it is loaded) and
``forms`` (``forms_queries.jsonl``: the language forms of issue 26, :mod:`finder.world.queries.forms`,
derived from the native scene's ground truth whenever it is loaded). The spatial set has its own hash (:meth:`SuiteSpec.spatial_hash`), so it is written into an
already built suite without re-rendering or touching the basic queries
(:func:`write_query_set`, ``finder world queries SUITE --set spatial``).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field

from finder.errors import ConfigError, FinderError
from finder.progress import ProgressArg, as_reporter
from finder.world.queries.basic import QUERY_SET_FILES, Query, TaskChain, query_file, read_queries, read_tasks
from finder.world.queries.forms import FORMS_SET
from finder.world.queries.perturb import PERTURBED_SET
from finder.world.queries.qc import QCConfig
from finder.world.queries.spatial import SPATIAL_SET, SPATIAL_SET_VERSION, SpatialConfig

if TYPE_CHECKING:
    from finder.engine import Engine

# Bump when query generation changes what it writes for the same scene and seed.
QUERY_GENERATOR_VERSION = 1


class SuiteScene(BaseModel):
    """One scene of a suite: its seed and what differs from the suite's defaults."""

    model_config = ConfigDict(extra="forbid")
    seed: int
    world: dict[str, Any] = Field(default_factory=dict)  # WorldSpec field overrides
    n_simple: int | None = None
    n_hard: int | None = None
    n_tasks: int | None = None
    n_spatial: int | None = None
    day: dict[str, Any] | None = None  # a day suite: DaySpec fields of this scene over the suite's day


class SuiteSpec(BaseModel):
    """A benchmark suite, reproducible from this spec alone."""

    model_config = ConfigDict(extra="forbid")
    name: str
    version: int
    description: str = ""
    world: dict[str, Any] = Field(default_factory=dict)  # WorldSpec defaults for every scene
    n_simple: int = 85
    n_hard: int = 85
    n_tasks: int = 12
    qc: QCConfig = Field(default_factory=QCConfig)
    n_spatial: int = 12  # spatial queries per language form and scene
    spatial: SpatialConfig = Field(default_factory=SpatialConfig)
    scenes: list[SuiteScene]
    # a recorded day (finder.world.days.visits.DaySpec fields): scenes change between visits, and
    # chains.jsonl + questions.jsonl are written beside the queries; None: static scenes
    day: dict[str, Any] | None = None
    n_chains: int = 8
    n_questions_per_kind: int = 3
    # 1: the chains and questions of finder.world.days.chains / questions; 2: also the errands of
    # finder.world.days.errands (3-8 steps) and the change questions of finder.world.days.change_questions
    tasks_version: int = Field(1, ge=1, le=2)

    def day_of(self, entry: SuiteScene) -> dict[str, Any] | None:
        """The DaySpec fields of one scene: the suite's day with the scene's own over it."""
        if self.day is None or entry.day is None:
            return self.day
        return {**self.day, **entry.day}

    @property
    def folder_name(self) -> str:
        return f"{self.name}-v{self.version}"

    def scene_name(self, entry: SuiteScene) -> str:
        return f"{self.name}-s{entry.seed:03d}"

    def resolved(self, entry: SuiteScene) -> dict[str, Any]:
        """Everything that determines one scene's files (the input of its hashes)."""
        return {
            "seed": entry.seed,
            "world": {**self.world, **entry.world},
            "n_simple": self.n_simple if entry.n_simple is None else entry.n_simple,
            "n_hard": self.n_hard if entry.n_hard is None else entry.n_hard,
            "n_tasks": self.n_tasks if entry.n_tasks is None else entry.n_tasks,
            "qc": self.qc.model_dump(mode="json"),
            "query_generator": QUERY_GENERATOR_VERSION,
            "world_generator": _world_generator_version(),
            # only day suites record these, so the hashes of static suites stay what they were
            **(
                {
                    "day": self.day_of(entry),
                    "n_chains": self.n_chains,
                    "n_questions": self.n_questions_per_kind,
                    "tasks_v": _task_versions(),
                    # only suites of the errands and change questions record this (the others keep their hash)
                    **({"tasks": _tasks_v2()} if self.tasks_version != 1 else {}),
                }
                if self.day is not None
                else {}
            ),
        }

    def world_hash(self, entry: SuiteScene) -> str:
        """Hash of what the rendered scene depends on (a change re-renders it)."""
        r = self.resolved(entry)
        keys = ("seed", "world", "world_generator") + (("day",) if self.day is not None else ())
        return _hash({"name": self.scene_name(entry), **{k: r[k] for k in keys}})

    def scene_hash(self, entry: SuiteScene) -> str:
        """Hash of the scene and its queries (a change of queries alone keeps the rendering)."""
        return _hash({**self.resolved(entry), "world_hash": self.world_hash(entry)})

    def spatial_resolved(self, entry: SuiteScene) -> dict[str, Any]:
        """Everything that determines one scene's spatial queries (besides its rendering)."""
        return {
            "seed": entry.seed,
            "n_spatial": self.n_spatial if entry.n_spatial is None else entry.n_spatial,
            "qc": self.qc.model_dump(mode="json"),
            "spatial": self.spatial.model_dump(mode="json"),
            "spatial_generator": SPATIAL_SET_VERSION,
            "world_hash": self.world_hash(entry),
        }

    def spatial_hash(self, entry: SuiteScene) -> str:
        """Hash of a scene's spatial query set (a change rewrites only ``spatial_queries.jsonl``)."""
        return _hash(self.spatial_resolved(entry))

    def spec_hash(self) -> str:
        return _hash({"name": self.name, "version": self.version, "scenes": [self.scene_hash(e) for e in self.scenes]})


def _hash(obj: Any) -> str:
    # canonical JSON: sorted keys, no whitespace, so the hash is the same on every machine
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def _task_versions() -> int | str:
    """The chain and question generators' versions (1 while both were 1: those suites keep their hash)."""
    from finder.world.days.chains import CHAIN_VERSION
    from finder.world.days.questions import QUESTION_VERSION

    return 1 if (CHAIN_VERSION, QUESTION_VERSION) == (1, 1) else f"chains {CHAIN_VERSION}, questions {QUESTION_VERSION}"


def _tasks_v2() -> str:
    """The versions of the errand and change-question generators (suites of ``tasks_version`` 2)."""
    from finder.world.days.change_questions import CHANGE_QUESTION_VERSION
    from finder.world.days.errands import ERRAND_VERSION
    from finder.world.days.questions import WHAT_ON_VERSION

    v = f"errands {ERRAND_VERSION}, change questions {CHANGE_QUESTION_VERSION}"
    return v if WHAT_ON_VERSION == 1 else f"{v}, what_on {WHAT_ON_VERSION}"


def _world_generator_version() -> Any:
    try:
        from finder.world.scenes import generate
    except ImportError:
        return None
    return getattr(generate, "GENERATOR_VERSION", getattr(generate, "VERSION", None))


# ---------------------------------------------------------------- the named suites


def _household_v1() -> SuiteSpec:
    # Nine apartments of 5 to 12 rooms, three on two floors; views and queries scale with the
    # rooms (36 views and 10 + 10 queries per room), ~2,800 views and ~1,520 queries in all.
    # Sized so the whole suite builds in well under an hour on 2 cores (benchmarks/bench_suite.py).
    layouts = [(6, 1), (8, 1), (10, 2), (7, 1), (12, 2), (9, 1), (5, 1), (11, 2), (8, 1)]
    return SuiteSpec(
        name="household-v1",
        version=1,
        description="9 synthetic apartments, ~1,500 single-object queries (half simple, half hard), task chains",
        world={"width": 640, "height": 480},
        n_tasks=12,
        scenes=[
            SuiteScene(
                seed=100 + k,
                world={"rooms": r, "floors": f, "frames": max(220, 36 * r)},
                n_simple=10 * r,
                n_hard=10 * r,
            )
            for k, (r, f) in enumerate(layouts)
        ],
    )


def _smoke_v1() -> SuiteSpec:
    # Two tiny scenes for tests and CI: seconds to build, still exercising every code path.
    return SuiteSpec(
        name="smoke-v1",
        version=1,
        description="2 tiny scenes for tests and CI",
        world={"width": 160, "height": 120, "frames": 40},
        n_simple=10,
        n_hard=10,
        n_tasks=2,
        n_spatial=6,
        scenes=[
            SuiteScene(seed=1, world={"rooms": 2, "floors": 1}),
            SuiteScene(seed=2, world={"rooms": 3, "floors": 1}),
        ],
    )


def _household_day_v1() -> SuiteSpec:
    # Three apartments recorded over a day (three visits; objects moved, added and removed between
    # them), with SG3D-style task chains and OC-NaVQA-style questions (finder bench sequential / qa).
    return SuiteSpec(
        name="household-day-v1",
        version=1,
        description="3 apartments recorded over a day of 3 visits; task chains and object questions",
        world={"width": 320, "height": 240},
        n_simple=10,
        n_hard=10,
        n_tasks=2,
        n_spatial=1,
        day={"visits": ["08:00", "12:30", "19:00"], "moves": 3, "removals": 1, "additions": 1},
        n_chains=8,
        n_questions_per_kind=3,
        scenes=[SuiteScene(seed=300 + k, world={"rooms": r, "frames": 30 * r}) for k, r in enumerate((4, 5, 6))],
    )


def _day_smoke_v1() -> SuiteSpec:
    # One tiny day scene for tests: two visits, seconds to build.
    return SuiteSpec(
        name="day-smoke-v1",
        version=1,
        description="1 tiny day scene (2 visits) for tests",
        world={"width": 160, "height": 120, "frames": 30},
        n_simple=4,
        n_hard=4,
        n_tasks=1,
        n_spatial=1,
        day={"visits": ["08:00", "12:30"], "moves": 2, "removals": 1, "additions": 1},
        n_chains=3,
        n_questions_per_kind=1,
        scenes=[SuiteScene(seed=5, world={"rooms": 3, "floors": 1})],
    )


# a day of 2 to 6 visits (clock times of the visits, by how many)
DAY_CLOCKS = {
    2: ["09:00", "18:30"],
    3: ["08:00", "13:00", "19:30"],
    4: ["07:30", "11:00", "15:30", "20:00"],
    5: ["07:30", "10:00", "13:00", "16:30", "20:30"],
    6: ["07:30", "09:30", "12:00", "14:30", "17:30", "20:30"],
}


def _household_day_v2() -> SuiteSpec:
    # Eight apartments of 3 to 6 rooms, each a day of 2 to 6 visits with range: moves within and
    # across rooms, removals, additions, objects that come back, clutter for one visit, dark rooms;
    # errands of 3-8 steps and the change questions besides version 1's kinds.
    layouts = [(4, 3, 3), (5, 4, 3), (3, 2, 2), (6, 5, 4), (4, 6, 2), (5, 3, 4), (6, 4, 3), (3, 5, 2)]
    return SuiteSpec(
        name="household-day-v2",
        version=1,
        description="8 apartments recorded over days of 2-6 visits with range; errands and change questions",
        world={"width": 320, "height": 240},
        n_simple=10,
        n_hard=10,
        n_tasks=2,
        n_spatial=1,
        day={
            "moves": 3,
            "removals": 1,
            "additions": 1,
            "within_room": 0.4,
            "returns": 1,
            "clutter": 1,
            "lights_off": 1,
        },
        n_chains=10,
        n_questions_per_kind=3,
        tasks_version=2,
        scenes=[
            SuiteScene(
                seed=400 + k,
                world={"rooms": r, "frames": 30 * r},
                day={"visits": DAY_CLOCKS[v], "moves": m, "returns": 1 if v >= 3 else 0},
            )
            for k, (r, v, m) in enumerate(layouts)
        ],
    )


SUITES: dict[str, Callable[[], SuiteSpec]] = {
    "household-v1": _household_v1,
    "smoke-v1": _smoke_v1,
    "household-day-v1": _household_day_v1,
    "day-smoke-v1": _day_smoke_v1,
    "household-day-v2": _household_day_v2,
}


def get_suite_spec(name: str) -> SuiteSpec:
    """The named suite spec, or one read from a JSON file path."""
    if name in SUITES:
        return SUITES[name]()
    p = Path(name)
    if p.is_file():
        try:
            return SuiteSpec.model_validate_json(p.read_text())
        except ValueError as e:
            raise ConfigError(
                f"{p}: not a valid suite spec ({e})", "see benchmarks/suites/heldout-v1.json for the fields"
            ) from e
    raise ConfigError(f"unknown suite {name!r}", f"known suites: {', '.join(SUITES)}; or pass a spec JSON file")


def default_cache_dir(spec: SuiteSpec) -> Path:
    base = os.environ.get("FINDER_CACHE")
    root = Path(base).expanduser() if base else Path.home() / ".cache" / "finder"
    return root / "suites" / spec.folder_name


# ---------------------------------------------------------------- building


def _load_generator() -> tuple[Callable[..., Path], Callable[[dict[str, Any]], Any]]:
    """``(generate_scene, make_world_spec)``; one seam, so tests can stand in a tiny generator."""
    try:
        from finder.world.scenes.generate import WorldSpec, generate_scene
    except ImportError as e:
        raise FinderError(
            f"the scene generator is not available ({e})",
            "install the world extra: pip install 'finder-grounding[world]'",
        ) from e

    def make_spec(overrides: dict[str, Any]):
        try:
            return WorldSpec(**overrides)
        except (TypeError, ValueError) as e:
            raise ConfigError(
                f"suite world overrides {overrides} do not fit WorldSpec ({e})",
                "give only WorldSpec fields (finder/world/scenes/generate.py) in the suite's world overrides",
            ) from e

    return generate_scene, make_spec


def build_scene(
    spec: SuiteSpec,
    entry: SuiteScene,
    out: Path,
    render_workers: int | None = None,
    reuse_world: bool = False,
    spatial_only: bool = False,
) -> dict[str, Any]:
    """Generate one scene and its query sets into ``out`` (atomically, via a .partial folder).

    With ``reuse_world`` the rendered scene already in ``out`` is kept and only the queries are
    rewritten; with ``spatial_only`` the basic queries are kept too and only the spatial set is
    written. ``render_workers`` only changes speed (the generator's output does not depend on it).
    """
    res = spec.resolved(entry)
    t0 = time.perf_counter()
    if reuse_world or spatial_only:
        old = json.loads((out / "build.json").read_text())
        work, scene_dir, t_world = out, out / old.get("scene_dir", "."), old["seconds"]["world"]
    else:
        work = out.with_name(out.name + ".partial")
        shutil.rmtree(work, ignore_errors=True)
        generate_scene, make_spec = _load_generator()
        if spec.day is not None:  # a recorded day (finder.world.days.visits)
            from finder.world.days.visits import DaySpec, generate_day_scene

            scene_dir = Path(
                generate_day_scene(
                    entry.seed,
                    work,
                    make_spec(res["world"]),
                    DaySpec(**(spec.day_of(entry) or {})),
                    workers=render_workers,
                    name=spec.scene_name(entry),
                )
            )
        else:
            scene_dir = Path(
                generate_scene(
                    entry.seed, work, make_spec(res["world"]), workers=render_workers, name=spec.scene_name(entry)
                )
            )
        t_world = time.perf_counter() - t0
    t1 = time.perf_counter()
    if spatial_only:
        info = old
    else:
        info = _write_queries(spec, entry, scene_dir, res)
        info.update(
            scene_dir=str(scene_dir.relative_to(work)) if scene_dir != work else ".",
            seconds={"world": round(t_world, 2), "queries": round(time.perf_counter() - t1, 2)},
        )
    t2 = time.perf_counter()
    info["spatial"] = _write_spatial(spec, entry, scene_dir)
    info["seconds"] = {**info.get("seconds", {}), "spatial": round(time.perf_counter() - t2, 2)}
    (work / "build.json").write_text(json.dumps(info, indent=1, sort_keys=True) + "\n")
    if work != out:
        shutil.rmtree(out, ignore_errors=True)
        work.rename(out)
    return info


def _write_queries(spec: SuiteSpec, entry: SuiteScene, scene_dir: Path, res: dict[str, Any]) -> dict[str, Any]:
    from finder.scene import load_scene
    from finder.world.queries.basic import generate_query_set, write_jsonl
    from finder.world.queries.qc import visibility_stats

    scene = load_scene(scene_dir)
    qs = generate_query_set(scene, entry.seed, res["n_simple"], res["n_hard"], res["n_tasks"], spec.qc)
    write_jsonl(scene_dir / "queries.jsonl", qs.queries)
    write_jsonl(scene_dir / "tasks.jsonl", qs.tasks)
    extra: dict[str, Any] = {}
    if spec.day is not None:  # task chains and object questions of a recorded day
        from finder.world.days.chains import CHAINS_FILE, generate_chains
        from finder.world.days.questions import QUESTIONS_FILE, WHAT_ON_VERSION, generate_questions

        on_all = spec.tasks_version >= 2 and WHAT_ON_VERSION >= 2
        questions = generate_questions(scene, entry.seed, spec.n_questions_per_kind, spec.qc, on_accepts_all=on_all)
        if spec.tasks_version >= 2:  # errands of 3-8 steps and the change questions
            from finder.world.days.change_questions import generate_change_questions
            from finder.world.days.errands import generate_errands

            chains = generate_errands(scene, entry.seed, spec.n_chains, spec.qc)
            n = spec.n_questions_per_kind
            questions += generate_change_questions(scene, entry.seed, n, spec.qc, first_id=len(questions))
        else:
            chains = generate_chains(scene, entry.seed, spec.n_chains, spec.qc)
        write_jsonl(scene_dir / CHAINS_FILE, chains)
        write_jsonl(scene_dir / QUESTIONS_FILE, questions)
        extra = {"chains": len(chains), "questions": len(questions)}
    vis = visibility_stats(scene, spec.qc)
    return {
        "name": spec.scene_name(entry),
        "seed": entry.seed,
        "hash": spec.scene_hash(entry),
        "world_hash": spec.world_hash(entry),
        "rooms": len(scene.rooms),
        "floors": len({r.floor for r in scene.rooms}),
        "views": len(scene.frames),
        "objects": len(scene.objects),
        "retrievable": sum(
            1 for o in scene.objects if o.kind != "structure" and o.id in vis and vis[o.id].n_views >= spec.qc.min_views
        ),
        "simple": sum(q.split == "simple" for q in qs.queries),
        "hard": sum(q.split == "hard" for q in qs.queries),
        "tasks": len(qs.tasks),
        "drops": qs.drops,
        **extra,
    }


def _write_spatial(spec: SuiteSpec, entry: SuiteScene, scene_dir: Path) -> dict[str, Any]:
    """Write ``spatial_queries.jsonl``; returns what build.json records of it (hash, counts, drops)."""
    from finder.scene import load_scene
    from finder.world.queries.basic import write_jsonl
    from finder.world.queries.spatial import generate_spatial_set

    scene = load_scene(scene_dir)
    n = spec.spatial_resolved(entry)["n_spatial"]
    ss = generate_spatial_set(scene, entry.seed, n, spec.qc, spec.spatial)
    write_jsonl(scene_dir / query_file(SPATIAL_SET), ss.queries)
    forms: dict[str, int] = {}
    for q in ss.queries:
        forms[q.form] = forms.get(q.form, 0) + 1
    return {
        "hash": spec.spatial_hash(entry),
        "version": SPATIAL_SET_VERSION,
        "queries": len(ss.queries),
        "forms": forms,
        "available": ss.available,
        "drops": ss.drops,
    }


def _built(out: Path, spec: SuiteSpec, entry: SuiteScene) -> tuple[str, dict[str, Any] | None]:
    """``("ok", info)`` when up to date, ``("spatial", info)`` when only the spatial set is stale,
    ``("queries", info)`` when the basic queries are stale, else ``("world", None)``."""
    try:
        info = json.loads((out / "build.json").read_text())
    except (OSError, ValueError):
        return "world", None
    scene_dir = out / info.get("scene_dir", ".")
    if info.get("world_hash") != spec.world_hash(entry) or not (scene_dir / "scene.json").is_file():
        return "world", None
    if info.get("hash") != spec.scene_hash(entry) or not (scene_dir / "queries.jsonl").is_file():
        return "queries", info
    sp = info.get("spatial") or {}
    if sp.get("hash") != spec.spatial_hash(entry) or not (scene_dir / query_file(SPATIAL_SET)).is_file():
        return "spatial", info
    return "ok", info


def _build_one(args: tuple[dict, dict, str, int | None, str]) -> dict[str, Any]:
    spec, entry, out, render_workers, state = args  # plain dicts: cheap to send to a worker process
    return build_scene(
        SuiteSpec.model_validate(spec),
        SuiteScene.model_validate(entry),
        Path(out),
        render_workers,
        reuse_world=state == "queries",
        spatial_only=state == "spatial",
    )


def build_suite(
    name: str,
    cache_dir: Path | str | None = None,
    workers: int = 1,
    progress: ProgressArg = None,
    ray: str | None = None,
    engine: Engine | None = None,
) -> Path:
    """Build (or finish building) suite ``name``; returns the folder holding ``suite.json``.
    Scenes are built on ``engine`` (finder.engine), else on one for ``workers`` / ``ray``
    (``engine_for``; on Ray the cache folder must be on storage every node sees).
    ``progress`` (a finder.progress.Reporter or a line callable such as ``print``) hears of each scene."""
    from finder.engine import engine_for

    spec = get_suite_spec(name)
    root = Path(cache_dir).expanduser() if cache_dir else default_cache_dir(spec)
    root.mkdir(parents=True, exist_ok=True)
    rep = as_reporter(progress)
    infos: dict[str, dict] = {}
    pending = []
    for e in spec.scenes:
        out = root / spec.scene_name(e)
        state, got = _built(out, spec, e)
        if state == "ok":
            assert got is not None  # an up-to-date scene has its info
            infos[got["name"]] = got
            rep.note(f"{got['name']}: up to date")
        else:
            pending.append((e, out, state))
    t0 = time.perf_counter()
    task = rep.task("building scenes", len(pending), "scenes")
    with contextlib.ExitStack() as stack:
        eng = engine if engine is not None else stack.enter_context(engine_for(workers if len(pending) > 1 else 1, ray))
        eng.check_paths([str(root.resolve())] if pending else [])
        # one scene at a time renders its frames on all cores; parallel scenes share them out
        parallel = eng.slots > 1 and len(pending) > 1
        render_workers = max(1, (os.cpu_count() or 1) // eng.slots) if parallel else None
        todo = [
            (spec.model_dump(mode="json"), e.model_dump(mode="json"), str(o.resolve()), render_workers, st)
            for e, o, st in pending
        ]
        for info in eng.map(_build_one, todo, group=lambda job: job[2]):
            infos[info["name"]] = info
            task.advance()
            rep.note(_progress_line(info, len(infos), len(spec.scenes), t0))
    _write_manifest(root, spec, [infos[spec.scene_name(e)] for e in spec.scenes])
    return root


def _write_manifest(root: Path, spec: SuiteSpec, scenes: list[dict[str, Any]]) -> None:
    manifest = {
        "format": "finder-suite",
        "name": spec.name,
        "version": spec.version,
        "hash": spec.spec_hash(),
        "spec": spec.model_dump(mode="json"),
        "query_sets": {
            "basic": {"file": QUERY_SET_FILES["basic"], "version": QUERY_GENERATOR_VERSION},
            SPATIAL_SET: {
                "file": QUERY_SET_FILES[SPATIAL_SET],
                "version": SPATIAL_SET_VERSION,
                "hash": _hash([(s.get("spatial") or {}).get("hash") for s in scenes]),
            },
        },
        "scenes": scenes,
    }
    (root / "suite.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def _progress_line(info: dict, done: int, total: int, t0: float) -> str:
    s = info["seconds"]
    sp = (info.get("spatial") or {}).get("queries", 0)
    return (
        f"[{done}/{total}] {info['name']}: {info['rooms']} rooms, {info['views']} views, "
        f"{info['simple']}+{info['hard']} queries, {sp} spatial, {info['tasks']} tasks "
        f"(world {s['world']:.0f}s, queries {s.get('queries', 0):.0f}s; {time.perf_counter() - t0:.0f}s so far)"
    )


def _manifest_spec(manifest: dict[str, Any]) -> SuiteSpec:
    """The spec a built suite was made from: the named suite's when its hash matches, else the manifest's."""
    name = str(manifest.get("name"))
    if name in SUITES and SUITES[name]().spec_hash() == manifest.get("hash"):
        return SUITES[name]()
    try:
        return SuiteSpec.model_validate(manifest["spec"])
    except (KeyError, ValueError) as e:
        raise FinderError(f"the manifest of suite {name!r} holds no valid spec ({e})", "rebuild the suite") from e


def write_query_set(
    name_or_path: str | Path, query_set: str = SPATIAL_SET, progress: ProgressArg = None, force: bool = False
) -> Path:
    """Write ``query_set`` (only "spatial" is written apart from a build, "perturbed", derived
    from it, and "forms", derived from the scene's ground truth) into every scene of a built suite, without re-rendering or touching the basic
    queries; scenes whose set is up to date are kept unless ``force``. Updates each
    ``build.json`` and ``suite.json``; returns the suite folder."""
    if query_set not in (SPATIAL_SET, PERTURBED_SET, FORMS_SET):
        raise ConfigError(
            f"query set {query_set!r} is written by `finder world suite`", f"use --set {SPATIAL_SET} here"
        )
    root = _suite_root(name_or_path)
    manifest = json.loads((root / "suite.json").read_text())
    spec = _manifest_spec(manifest)
    rep = as_reporter(progress)
    infos = []
    for e in spec.scenes:
        out = root / spec.scene_name(e)
        state, info = _built(out, spec, e)
        if info is None:
            raise FinderError(
                f"scene {out.name} of {root} is not built", f"build it: finder world suite --name {spec.name}"
            )
        if state != "ok" or force:
            info = build_scene(spec, e, out, spatial_only=True)
        if query_set == PERTURBED_SET:
            from finder.world.queries.perturb import load_perturbed

            load_perturbed(out / info.get("scene_dir", "."))
        if query_set == FORMS_SET:  # derived from the scene's ground truth (finder.world.queries.forms)
            from finder.world.queries.forms import load_forms

            load_forms(out / info.get("scene_dir", "."))
        sp = info["spatial"]
        rep.note(
            f"{info['name']}: {sp['queries']} spatial queries " + ", ".join(f"{f} {n}" for f, n in sp["forms"].items())
        )
        infos.append(info)
    _write_manifest(root, spec, infos)
    return root


# ---------------------------------------------------------------- loading


@dataclass
class SuiteSceneData:
    name: str
    path: Path  # the native scene folder (pass to finder.scene.load_scene)
    queries: list[Query]
    tasks: list[TaskChain]
    info: dict[str, Any] = field(default_factory=dict)


@dataclass
class Suite:
    """A built suite: per scene, its folder, queries and task chains."""

    name: str
    version: int
    root: Path
    scenes: list[SuiteSceneData]
    manifest: dict[str, Any] = field(default_factory=dict)
    query_set: str = "basic"  # which queries were loaded (finder.world.queries.basic.QUERY_SET_FILES)

    def __iter__(self) -> Iterator[tuple[Path, list[Query]]]:
        return ((s.path, s.queries) for s in self.scenes)

    def __len__(self) -> int:
        return len(self.scenes)

    @property
    def queries(self) -> list[Query]:
        return [q for s in self.scenes for q in s.queries]


def _suite_root(name_or_path: str | Path) -> Path:
    """The folder of a built suite (holding ``suite.json``) from its folder, its name or the
    spec file it was built from (``finder world suite --name spec.json``)."""
    p = Path(name_or_path).expanduser()
    if not (p / "suite.json").is_file():
        if str(name_or_path) in SUITES or (p.suffix == ".json" and p.is_file()):
            p = default_cache_dir(get_suite_spec(str(name_or_path)))
        if not (p / "suite.json").is_file():
            raise FinderError(f"no built suite at {p}", f"build it first: finder world suite --name {name_or_path}")
    return p


def load_suite(name_or_path: str | Path, query_set: str = "basic") -> Suite:
    """A built suite from its folder (with ``suite.json``) or its name (default cache folder),
    with the queries of ``query_set`` ("basic": queries.jsonl, "spatial": spatial_queries.jsonl,
    "perturbed": derived from spatial_queries.jsonl, "forms": derived from the scene's ground truth)."""
    fname = query_file(query_set)
    p = _suite_root(name_or_path)
    try:
        manifest = json.loads((p / "suite.json").read_text())
    except ValueError as e:
        raise FinderError(f"{p / 'suite.json'} is not valid JSON ({e})", "rebuild the suite") from e
    scenes = []
    for info in manifest["scenes"]:
        d = p / info["name"] / info.get("scene_dir", ".")
        derived = derived_queries(d, query_set)
        if derived is None and not (d / fname).is_file():
            raise FinderError(
                f"scene {info['name']} of {p} has no {query_set} queries ({fname})",
                f"write them: finder world queries {p} --set {query_set}",
            )
        tasks = read_tasks(d / "tasks.jsonl") if (d / "tasks.jsonl").is_file() else []
        queries = read_queries(d / fname) if derived is None else derived
        scenes.append(SuiteSceneData(info["name"], d, queries, tasks, info))
    return Suite(manifest["name"], int(manifest["version"]), p, scenes, manifest, query_set)


def derived_queries(scene_dir: Path, query_set: str) -> list[Query] | None:
    """The queries of a set derived from another when read ("perturbed": from the spatial set,
    finder.world.queries.perturb; "forms": from the native scene's ground truth,
    finder.world.queries.forms), None for a set read from its own file or a scene without
    the set it derives from."""
    if query_set == FORMS_SET:
        from finder.world.queries.forms import load_forms

        return load_forms(scene_dir)
    if query_set != PERTURBED_SET:
        return None
    from finder.world.queries.perturb import load_perturbed

    derived = load_perturbed(scene_dir)
    return None if derived is None else list(derived)
