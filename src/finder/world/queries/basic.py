"""Object-retrieval queries and sequential task chains generated from a scene graph.

*Simple* queries name the room or floor (the explicit prior of the paper's
simulated split); *hard* queries never do, and single out their target by
colour, size and relations ("the blue mug on the desk next to the laptop").
Every wording is a :class:`~finder.world.queries.qc.Predicate`; its grounding over the
whole scene graph is the query's ``valid_ids`` (a prediction near any of them
succeeds), and quality control drops what is invisible, ungroundable or too
ambiguous (see :mod:`finder.world.queries.qc`).
"""

from __future__ import annotations

import os
import random
from collections.abc import Iterable
from collections.abc import Set as AbstractSet
from pathlib import Path
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field

from finder.scene.model import GTObject, Scene
from finder.world.queries.phrasing import Candidate, Lexicon, hard_candidates, object_type, simple_candidates, wrap
from finder.world.queries.qc import Predicate, QCConfig, SceneGraph, Visibility, check_query, visibility_stats

ObjectType = Literal["large_fixed", "small_clutter", "thin_flat", "soft"]


class Query(BaseModel):
    """One single-object retrieval query with its ground truth."""

    model_config = ConfigDict(extra="forbid")

    id: str
    scene: str
    query: str
    split: Literal["simple", "hard"]
    target_id: int
    valid_ids: list[int]  # every instance the wording describes in its scope (target included)
    category: str  # canonical GT category of the target
    relation: str | list[str]  # "room", "attribute", "on", ... or a combination
    support_ids: list[int] = Field(default_factory=list)  # anchors the wording relies on
    room: str | None = None  # explicit room prior (simple queries only)
    floor: int | None = None
    object_type: ObjectType
    n_views: int = 0
    max_pixels: int = 0
    best_frames: list[int] = Field(default_factory=list)
    predicate: Predicate  # the wording in checkable form (target noun and scope for spatial forms)
    # language form: "basic" for the simple/hard set, else a form of finder.world.queries.spatial.FORMS
    form: str = "basic"
    # what a spatial form's valid set was computed from (measure, ranking, landmark ids, margins ...)
    form_detail: dict[str, Any] = Field(default_factory=dict)

    @property
    def relations(self) -> list[str]:
        return [self.relation] if isinstance(self.relation, str) else list(self.relation)


class TaskStep(BaseModel):
    model_config = ConfigDict(extra="forbid")
    step: int
    instruction: str  # "pick up the red mug in the kitchen"
    query: str  # the grounding phrase of the step ("the red mug in the kitchen")
    target_id: int
    valid_ids: list[int]


class TaskChain(BaseModel):
    """An ordered chain of object-grounded steps (for sequential grounding)."""

    model_config = ConfigDict(extra="forbid")
    id: str
    scene: str
    task: str
    steps: list[TaskStep]


class QuerySet(BaseModel):
    """What :func:`generate_query_set` returns: queries, task chains and drop counts."""

    queries: list[Query]
    tasks: list[TaskChain] = Field(default_factory=list)
    # "visibility" (objects failing the view check) and per split the targets whose every
    # wording failed, by reason -> count
    drops: dict[str, dict[str, int]] = Field(default_factory=dict)


# ---------------------------------------------------------------- query sets and JSONL

# query set -> file in a scene folder. "basic" is the simple/hard set of generate_query_set,
# "spatial" the language-form set of finder.world.queries.spatial (written without re-rendering),
# "perturbed" the spatial set with its CheckList-style variants (finder.world.queries.perturb:
# derived from the spatial file whenever it is read), "forms" the issue-26 language forms
# (finder.world.queries.forms: derived from the native scene's ground truth whenever it is read).
QUERY_SET_FILES: dict[str, str] = {
    "basic": "queries.jsonl",
    "spatial": "spatial_queries.jsonl",
    "perturbed": "perturbed_queries.jsonl",
    "forms": "forms_queries.jsonl",
}


def query_file(query_set: str) -> str:
    """File name of ``query_set`` in a scene folder (ConfigError for an unknown set)."""
    from finder.errors import ConfigError

    if query_set not in QUERY_SET_FILES:
        raise ConfigError(f"unknown query set {query_set!r}", f"query sets: {', '.join(QUERY_SET_FILES)}")
    return QUERY_SET_FILES[query_set]


M = TypeVar("M", bound=BaseModel)


def write_derived(dst: Path, items: Iterable[BaseModel]) -> None:
    """Write a query set derived when read (perturbed, forms) beside its scene, when it is missing
    or differs; atomically (a temporary file renamed), and not at all into a read-only cache (the
    derived queries are used as they are)."""
    text = "".join(it.model_dump_json(exclude_none=False) + "\n" for it in items)
    try:
        if not dst.is_file() or dst.read_text(encoding="utf-8") != text:
            tmp = dst.with_name(f"{dst.name}.{os.getpid()}.tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(dst)
    except OSError:
        pass


def write_jsonl(path: Path | str, items: Iterable[BaseModel]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        for it in items:
            fh.write(it.model_dump_json(exclude_none=False) + "\n")
    return path


def read_jsonl(path: Path | str, model: type[M]) -> list[M]:
    from finder.errors import FinderError

    out = []
    try:
        with open(path, encoding="utf-8") as fh:
            for n, line in enumerate(fh, 1):
                if line.strip():
                    try:
                        out.append(model.model_validate_json(line))
                    except ValueError as e:
                        raise FinderError(
                            f"{path} line {n}: not a valid {model.__name__} ({e.__class__.__name__})",
                            "regenerate it with `finder world queries`",
                        ) from e
    except UnicodeDecodeError as e:  # a binary file: bad input, not a crash
        raise FinderError(
            f"{path} is not UTF-8 text ({e.reason} at byte {e.start})", "regenerate it with `finder world queries`"
        ) from None
    return out


def read_queries(path: Path | str) -> list[Query]:
    return read_jsonl(path, Query)


def read_tasks(path: Path | str) -> list[TaskChain]:
    return read_jsonl(path, TaskChain)


# ---------------------------------------------------------------- generation


class _Writer:
    """Holds the scene graph, visibility and lexicon while writing one scene's queries."""

    def __init__(self, scene: Scene, seed: int, qc: QCConfig):
        self.scene, self.qc = scene, qc
        self.rng = random.Random(f"{seed}:{scene.name}")  # str seeds are stable across runs
        self.graph = SceneGraph(scene, qc)
        self.vis = visibility_stats(scene, qc)
        self.avis = visibility_stats(scene, qc, base_pixels=qc.anchor_min_pixels)
        self.lex = Lexicon(scene, self.graph)
        self.usage: dict[str, int] = {}

    def candidates(self, t: int, split: str) -> list[Candidate]:
        fn = simple_candidates if split == "simple" else hard_candidates
        return fn(t, self.graph, self.lex, self.rng)

    def best(self, t: int, split: str, avoid: AbstractSet[str] = frozenset()):
        """The chosen passing wording for ``t``, or the reason every wording failed."""
        passing, reasons = [], []
        for cand in self.candidates(t, split):
            reason, valid, support = check_query(cand.pred, t, split, self.graph, self.vis, self.avis)
            if reason is None and cand.label not in avoid:
                passing.append((cand, valid, support))
            elif reason:
                reasons.append(reason)
        if not passing:
            return None, (max(sorted(set(reasons)), key=reasons.count) if reasons else "no_wording")

        def score(p):  # balance relation kinds, prefer specific and short wordings
            c, valid, _ = p
            return self.usage.get(c.label, 0) + 0.6 * (len(valid) - 1) + 0.25 * c.parts + 0.5 * self.rng.random()

        return min(passing, key=score), None


def _round_robin(ids: list[int], graph: SceneGraph, rng: random.Random) -> list[int]:
    """Targets ordered so categories alternate (the benchmark's long tail, not 30 chairs)."""
    by_cat: dict[str, list[int]] = {}
    for i in ids:
        by_cat.setdefault(graph.objects[i].category, []).append(i)
    cats = sorted(by_cat)
    rng.shuffle(cats)
    for c in cats:
        rng.shuffle(by_cat[c])
    out = []
    while any(by_cat.values()):
        for c in cats:
            if by_cat[c]:
                out.append(by_cat[c].pop())
    return out


def generate_query_set(
    scene: Scene, seed: int = 0, n_simple: int = 85, n_hard: int = 85, n_tasks: int = 12, qc: QCConfig | None = None
) -> QuerySet:
    """Queries (simple first, then hard), task chains and per-split drop counts for ``scene``."""
    w = _Writer(scene, seed, qc or QCConfig())
    g = w.graph
    targets = sorted(i for i, o in g.objects.items() if o.kind in ("furniture", "object"))
    # visibility is checked for every object (the scene's retrievable set); wordings only
    # for the targets examined until the quota is met
    visible = [t for t in targets if t in w.vis and w.vis[t].n_views >= w.qc.min_views]
    queries: list[Query] = []
    unseen = len(targets) - len(visible)
    drops: dict[str, dict[str, int]] = {"visibility": {"target_not_visible": unseen} if unseen else {}}
    for split, n in (("simple", n_simple), ("hard", n_hard)):
        d = drops.setdefault(split, {})
        labels_of: dict[int, set[str]] = {}
        made = 0
        for pass_no in range(2):  # second pass: a second wording for targets already used
            for t in _round_robin(visible, g, w.rng):
                if made >= n:
                    break
                if (pass_no == 0) == (t in labels_of):
                    continue
                chosen, reason = w.best(t, split, avoid=labels_of.get(t, set()))
                if chosen is None:
                    if pass_no == 0:
                        d[reason] = d.get(reason, 0) + 1
                    continue
                cand, valid, support = chosen
                w.usage[cand.label] = w.usage.get(cand.label, 0) + 1
                labels_of.setdefault(t, set()).add(cand.label)
                made += 1
                queries.append(_make_query(scene, len(queries), split, t, cand, valid, support, w.vis[t], g, w.rng))
        drops[split] = dict(sorted(d.items()))
    tasks = generate_tasks(scene, seed, n_tasks, writer=w)
    return QuerySet(queries=queries, tasks=tasks, drops=drops)


def _make_query(
    scene: Scene,
    n: int,
    split: str,
    t: int,
    cand: Candidate,
    valid: list[int],
    support: list[int],
    vis: Visibility,
    g: SceneGraph,
    rng: random.Random,
) -> Query:
    o = g.objects[t]
    pred = cand.pred
    multi_floor = len(set(g.room_floor.values())) > 1
    floor = pred.floor if pred.floor is not None else (g.floor_of(o) if split == "simple" and multi_floor else None)
    return Query(
        id=f"{scene.name}-q{n:04d}",
        scene=scene.name,
        query=wrap(cand.text, rng),
        split=split,
        target_id=t,
        valid_ids=valid,
        category=o.category,
        relation=cand.relation,
        support_ids=support,
        room=pred.room,
        floor=floor,
        object_type=object_type(o),
        n_views=vis.n_views,
        max_pixels=vis.max_pixels,
        best_frames=list(vis.best_frames),
        predicate=pred,
    )


def generate_queries(
    scene: Scene, seed: int = 0, n_simple: int = 85, n_hard: int = 85, qc: QCConfig | None = None
) -> list[Query]:
    """Quality-controlled queries for ``scene`` (see :func:`generate_query_set` for drop counts)."""
    return generate_query_set(scene, seed, n_simple, n_hard, n_tasks=0, qc=qc).queries


# ---------------------------------------------------------------- task chains

# (task, [(verb, categories the step may ground on), ...]); "it" is the object carried so far.
# Categories are matched exactly (a coffee table is not where one sets the table).
SURFACES = {
    "bookshelf",
    "dining table",
    "coffee table",
    "desk",
    "kitchen counter",
    "counter",
    "cabinet",
    "dresser",
    "console table",
    "side table",
    "tv stand",
    "nightstand",
    "shelf",
    "table",
}
THEMES: list[tuple[str, list[tuple[str, set[str]]]]] = [
    (
        "make tea",
        [
            ("pick up the {}", {"mug", "cup", "teacup"}),
            ("fill it at the {}", {"kettle", "sink"}),
            ("put it on the {}", {"dining table", "coffee table", "table"}),
        ],
    ),
    (
        "read a book",
        [
            ("take the {}", {"book", "magazine"}),
            ("sit down on the {}", {"sofa", "armchair", "bed"}),
            ("turn on the {}", {"lamp", "floor lamp", "table lamp", "desk lamp"}),
        ],
    ),
    (
        "watch tv",
        [
            ("grab the {}", {"remote", "remote control"}),
            ("sit on the {}", {"sofa", "armchair"}),
            ("switch on the {}", {"tv", "television"}),
        ],
    ),
    (
        "set the table",
        [
            ("take the {}", {"plate", "bowl"}),
            ("put it on the {}", {"dining table", "table"}),
            ("pull out the {}", {"chair", "dining chair"}),
        ],
    ),
    (
        "tidy the cushions",
        [("pick up the {}", {"pillow", "cushion"}), ("put it back on the {}", {"sofa", "bed", "armchair"})],
    ),
    (
        "freshen up",
        [("take the {}", {"towel"}), ("go to the {}", {"sink", "bathtub", "shower"}), ("look in the {}", {"mirror"})],
    ),
    (
        "water the plants",
        [
            ("pick up the {}", {"bottle", "watering can", "jug", "mug", "cup"}),
            ("fill it at the {}", {"sink"}),
            ("water the {}", {"plant", "potted plant"}),
        ],
    ),
    (
        "work at the desk",
        [
            ("take the {}", {"laptop", "notebook", "book"}),
            ("put it on the {}", {"desk"}),
            ("sit on the {}", {"office chair", "desk chair", "chair"}),
        ],
    ),
    ("put the shoes away", [("pick up the {}", {"shoe"}), ("put it on the {}", {"shoe rack"})]),
    ("tidy up", [("pick up the {}", set()), ("put it on the {}", SURFACES)]),
]


def _fits(o: GTObject, cats: set[str]) -> bool:
    return o.kind == "object" if not cats else o.category in cats  # empty set: any small object


def generate_tasks(
    scene: Scene, seed: int = 0, n_tasks: int = 12, qc: QCConfig | None = None, writer: _Writer | None = None
) -> list[TaskChain]:
    """Up to ``n_tasks`` chains from :data:`THEMES` over the objects ``scene`` has."""
    w = writer or _Writer(scene, seed, qc or QCConfig())
    rng = random.Random(f"tasks:{seed}:{scene.name}")
    g = w.graph
    chains: list[TaskChain] = []
    used_sets: set[tuple[int, ...]] = set()
    visible = [i for i in sorted(g.objects) if w.vis.get(i) and w.vis[i].n_views >= w.qc.min_views]
    for _ in range(3):  # themes may repeat with other objects
        for task, steps in rng.sample(THEMES, len(THEMES)):
            if len(chains) >= n_tasks:
                return chains
            picked: list[TaskStep] = []
            for k, (verb, cats) in enumerate(steps):
                pool = [i for i in visible if _fits(g.objects[i], cats) and i not in {s.target_id for s in picked}]
                rng.shuffle(pool)
                if picked:  # stay in the room of the first step where the room allows it
                    first_room = g.objects[picked[0].target_id].room
                    pool.sort(key=lambda i: g.objects[i].room != first_room)
                step = None
                for t in pool[:8]:
                    # the first step names the room, later ones use relations (as a person would)
                    for split in ("simple", "hard") if k == 0 else ("hard", "simple"):
                        chosen, _ = w.best(t, split)
                        if chosen:
                            cand, valid, _sup = chosen
                            step = TaskStep(
                                step=k + 1,
                                instruction=verb.format(cand.text.removeprefix("the ")),
                                query=cand.text,
                                target_id=t,
                                valid_ids=valid,
                            )
                            break
                    if step:
                        break
                if step is None:
                    break
                picked.append(step)
            key = tuple(s.target_id for s in picked)
            if len(picked) == len(steps) and key not in used_sets:
                used_sets.add(key)
                chains.append(
                    TaskChain(id=f"{scene.name}-t{len(chains):03d}", scene=scene.name, task=task, steps=picked)
                )
    return chains
