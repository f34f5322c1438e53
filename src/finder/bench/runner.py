"""Object Retrieval benchmark runner: every query of a suite, every method, resumable.

Each method writes ``<out>/<method>.jsonl``, one Outcome per line, appended and flushed
as each query finishes; a rerun skips the queries already logged (and, unless told not to,
runs the ones that ended in an error again), so an interrupted run loses at most the queries
in flight. A rerun with other settings is refused (finder.bench.runs). Every method string
is checked, its stages built, before any query runs. Static maps are built once per scene
and cached in ``<out>/maps/``. Results do not depend on the worker count or the engine: every
episode is seeded by the config alone and outcomes are sorted by query id before reporting.

The queries run on an engine (:mod:`finder.engine`: this process, a process pool, or Ray);
the driver alone writes the logs, as results arrive. A worker keeps the scene it last loaded
and what it built on it between tasks (:mod:`finder.bench.engine`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from finder.bench.engine import append_line, engine_scope, worker_cached, worker_scene
from finder.bench.measures import S_AT
from finder.bench.methods import MethodSpec, parse_method
from finder.bench.metrics import Outcome, OutcomeExtra, nearest_valid_distance
from finder.bench.runs import claim, method_identity, read_log, suite_identity
from finder.errors import FinderError
from finder.limits import check_limit
from finder.progress import ProgressArg, as_reporter
from finder.state import FinderRequest

if TYPE_CHECKING:
    from finder.engine import Engine


def slug(method: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_.=" else "_" for ch in method)


def read_outcomes(path: Path) -> list[Outcome]:
    """Outcomes logged so far; a torn last line (killed mid-write) is ignored."""
    return read_log(path, Outcome)


def request_for(q) -> FinderRequest:
    """Simple queries carry their room/floor prior; hard queries are text only."""
    simple = q.split == "simple"
    return FinderRequest(query=q.query, room=q.room if simple else None, floor=q.floor if simple else None)


def score(
    scene,
    q,
    method: str,
    status: str,
    label: str | None,
    centroid,
    time_s: float,
    loops: int = 0,
    reason: str = "",
    extra: OutcomeExtra | None = None,
) -> Outcome:
    from finder.language.vocab import canonical

    valid = [scene.object(i).centroid for i in q.valid_ids]
    pred_cat = (canonical(label) or label) if label else None
    # a valid set may hold several categories (the forms set's purpose form: a bed or a sofa);
    # every other set's valid instances are all of the query's category
    cats = {q.category, *(scene.object(i).category for i in q.valid_ids)}
    extra = extra if extra is not None else OutcomeExtra()
    if getattr(q, "perturbation", None) is not None:  # the perturbed set (finder.world.queries.perturb)
        extra.perturbation, extra.clean_id = q.perturbation, q.clean_id
    if not q.valid_ids:  # the forms set's absent queries: right when nothing is found
        extra.absent = True
    return Outcome(
        query_id=q.id,
        scene=q.scene,
        method=method,
        split=q.split,
        form=getattr(q, "form", "basic"),
        object_type=q.object_type,
        category=q.category,
        status=status,
        pred_label=label,
        pred_centroid=centroid,
        distance=nearest_valid_distance(centroid, valid),
        category_correct=pred_cat in {canonical(c) or c for c in cats},  # "kitchen counter" is a counter
        time_s=time_s,
        loops=loops,
        reason=reason[:300],
        extra=extra,
    )


def subset(queries: list, limit: int | None) -> list:
    """At most ``limit`` queries (None: all), split evenly between simple and hard, or, for a set
    of several language forms, taken in turn from each form (deterministic); a perturbed set
    is taken in whole groups (a clean query with all its variants)."""
    check_limit(limit)
    if limit is None or limit >= len(queries):
        return list(queries)
    if all(getattr(q, "clean_id", None) for q in queries):
        return _by_group(queries, limit)
    forms = list(dict.fromkeys(getattr(q, "form", "basic") for q in queries))
    if len(forms) > 1:
        return _by_form(queries, forms, limit)
    by = {sp: [q for q in queries if q.split == sp] for sp in ("simple", "hard")}
    half = -(-limit // 2)
    take = by["hard"][: limit - min(half, len(by["simple"]))]
    take = by["simple"][: limit - len(take)] + take
    return sorted(take, key=lambda q: q.id)


def _by_form(queries: list, forms: list[str], limit: int) -> list:
    """``limit`` queries taken round-robin over ``forms`` (each form's queries in file order)."""
    per = {f: [q for q in queries if getattr(q, "form", "basic") == f] for f in forms}
    take: list = []
    while len(take) < limit:
        for f in forms:
            if per[f] and len(take) < limit:
                take.append(per[f].pop(0))
    return sorted(take, key=lambda q: q.id)


def _by_group(queries: list, limit: int) -> list:
    """Whole groups of a perturbed set (a clean query and its variants, ``clean_id``) taken
    round-robin over the language forms while they fit in ``limit`` queries."""
    groups: dict[str, list] = {}
    for q in queries:
        groups.setdefault(q.clean_id, []).append(q)
    forms = list(dict.fromkeys(g[0].form for g in groups.values()))
    per = {f: [g for g in groups.values() if g[0].form == f] for f in forms}
    take: list = []
    while any(per.values()):
        for f in forms:
            if per[f]:
                if len(take) + len(per[f][0]) > limit:  # (a limit below one group: part of the first)
                    return sorted(take or per[f][0][:limit], key=lambda q: q.id)
                take += per[f].pop(0)
    return sorted(take, key=lambda q: q.id)


# ---------------------------------------------------------------- worker side
def _finder(spec: MethodSpec, perception: dict):
    from finder.api import Finder

    # perception joins the key: a Ray worker outlives one run and may serve the next
    key = ("finder", spec.name, json.dumps(perception, sort_keys=True))
    return worker_cached(key, lambda: Finder(spec.config(perception)))


def _run_query(task: tuple) -> Outcome:
    spec, perception, scene_path, q, map_path = task
    scene = worker_scene(scene_path)
    t0 = time.perf_counter()
    try:
        if spec.kind == "static-map":
            from finder.bench.baselines import load_map, retrieve

            smap = worker_cached(("map", map_path), lambda: load_map(Path(map_path)))
            obj = retrieve(scene, smap, request_for(q))
            dt = time.perf_counter() - t0
            if obj is None:
                return score(scene, q, spec.name, "not_found", None, None, dt, reason="no map object in scope")
            return score(scene, q, spec.name, "found", obj.label, obj.centroid, dt, extra=OutcomeExtra(object=obj.key))
        from finder.models.accounting import track

        with track() as acct:
            res = _finder(spec, perception).find(scene, request_for(q))
        dt = time.perf_counter() - t0
        extra = OutcomeExtra(timings={k: round(v, 4) for k, v in res.timings.items()})
        if acct.stages:  # model-backed stages: calls, tokens, latency, cache hits per stage
            extra.models = acct.to_dict()
        # frames detected per loop (routed and support frames) and the hint kinds that changed a loop
        extra.frames_per_loop = [len(set(s.routed_frames).union(*s.support_frames.values())) for s in res.trace]
        kinds = sorted({k for s in res.trace for k in s.hint_kinds})
        if kinds:
            extra.hint_kinds = kinds
        fallbacks = [f for s in res.trace for f in s.fallbacks]
        if fallbacks:
            extra.fallbacks = fallbacks
        return score(
            scene, q, spec.name, res.status, res.label, res.centroid, dt, res.loops_used, res.reason, extra=extra
        )
    except FinderError as e:  # a bad query or scene is an outcome, not a crashed benchmark
        return score(scene, q, spec.name, "error", None, None, time.perf_counter() - t0, reason=str(e))


def _build_map(task: tuple) -> tuple[str, float]:
    from finder.bench.baselines import build_map, save_map

    spec, perception, scene_path, map_path = task
    smap = build_map(worker_scene(scene_path), spec.config(perception))
    save_map(smap, Path(map_path))
    return map_path, smap.build_time_s


# ---------------------------------------------------------------- driver
def _resume(log: Path, retry_errors: bool) -> tuple[dict[str, Outcome], int]:
    """The logged outcomes to keep, by query id, and how many errors were dropped to run again.
    ``log`` is rewritten to hold exactly the kept ones: no torn last line, no superseded line."""
    logged = {o.query_id: o for o in read_outcomes(log)}
    done = {k: o for k, o in logged.items() if not (retry_errors and o.status == "error")}
    if log.exists():
        tmp = log.with_suffix(".tmp")
        tmp.write_text("".join(o.model_dump_json() + "\n" for o in done.values()))
        tmp.replace(log)
    return done, len(logged) - len(done)


def run_retrieval(
    suite,
    methods: list[str],
    out: Path,
    *,
    workers: int = 1,
    ray: str | None = None,
    engine: Engine | None = None,
    perception: dict | None = None,
    limit: int | None = None,
    retry_errors: bool = True,
    progress: ProgressArg = None,
) -> dict[str, list[Outcome]]:
    """Run ``methods`` on every query of ``suite`` (a finder.world.suites.Suite); returns outcomes by method.
    The queries run on ``engine`` (finder.engine; left open for its owner), else on one built for
    ``workers`` and ``ray`` (``finder.engine.engine_for``) after every check has passed.
    ``progress`` (a finder.progress.Reporter or a line callable) hears of maps built and queries done.

    Raises ConfigError before any query runs for a bad method, option or limit, or when ``out``
    holds outcomes of a method run with other settings."""
    out = Path(out).resolve()  # absolute paths: a worker may run elsewhere (a Ray node)
    perception = perception or {}
    check_limit(limit)
    specs = [parse_method(m) for m in dict.fromkeys(methods)]  # a method given twice runs once
    configs = {spec.name: spec.check(perception) for spec in specs}
    rep = as_reporter(progress)
    queries = [(str(Path(s.path).resolve()), q) for s in suite.scenes for q in subset(s.queries, limit)]
    suite_id = suite_identity(suite)
    claim(
        out,
        {name: method_identity(cfg, perception, suite_id) for name, cfg in configs.items()},
        logged=[spec.name for spec in specs if (out / f"{slug(spec.name)}.jsonl").exists()],
    )
    (out / "maps").mkdir(exist_ok=True)
    results: dict[str, list[Outcome]] = {}
    with engine_scope(engine, workers, ray) as eng:
        eng.check_paths(sorted({sp for sp, _ in queries}) + [str(out / "maps")])
        for spec in specs:
            map_paths = {}
            if spec.kind == "static-map":
                map_tasks = []
                for s in suite.scenes:
                    sp, mp_ = str(Path(s.path).resolve()), out / "maps" / f"{s.name}-{slug(spec.name)}.json"
                    map_paths[sp] = str(mp_)
                    if not mp_.exists():
                        map_tasks.append((spec, perception, sp, str(mp_)))
                maps = rep.task(f"[{spec.name}] static maps", len(map_tasks), "maps") if map_tasks else None
                for path, secs in eng.map(_build_map, map_tasks, group=_scene_of):
                    assert maps is not None  # there are map tasks
                    maps.advance()
                    rep.note(f"[{spec.name}] map {Path(path).name} built in {secs:.1f}s")
            log = out / f"{slug(spec.name)}.jsonl"
            done, retried = _resume(log, retry_errors)
            todo = [(spec, perception, sp, q, map_paths.get(sp)) for sp, q in queries if q.id not in done]
            rep.note(
                f"[{spec.name}] {len(done)} queries already logged, {len(todo)} to run"
                + (f" ({retried} retried after an error)" if retried else "")
            )
            wanted = {q.id for _, q in queries}
            scored = [o for o in done.values() if o.query_id in wanted]
            s1 = S_AT[1.0]  # the running S@1 of the progress line
            hits, n_scored = sum(s1.hit(o) for o in scored), len(scored)
            task = rep.task(f"[{spec.name}]", len(todo), "queries", every=25)
            with open(log, "a") as fh:
                for o in eng.map(_run_query, todo, group=_scene_of):
                    append_line(fh, o.model_dump_json())
                    done[o.query_id] = o
                    hits, n_scored = hits + s1.hit(o), n_scored + 1
                    task.advance(info=f"{s1.label} {100 * hits / n_scored:.1f}")
            results[spec.name] = sorted((o for o in done.values() if o.query_id in wanted), key=lambda o: o.query_id)
    return results


def _scene_of(task: tuple) -> str:
    """A task's scene folder (its third field): the engine keeps a scene's tasks together."""
    return str(task[2])


def map_build_times(out: Path) -> dict[str, float]:
    """Seconds per static map built (reported apart from per-query cost)."""
    from finder.bench.baselines import load_map

    return {p.stem: load_map(p).build_time_s for p in sorted((Path(out) / "maps").glob("*.json"))}
