"""``finder bench clarify``: does Finder ask back when, and only when, a query is ambiguous (issue 31)?

Cases per scene of each suite:

- *ambiguous*: generated here from the world's ground truth - a category with two or more
  visible instances (``QCConfig.min_views``) worded with no attribute at all, so nothing in the
  query separates them: "the {noun}" over the scene, "the {noun} {room phrase}" over a room that
  holds two or more (the world's own nouns and room phrases, ``finder.world.queries.phrasing``).
  The person means one instance, drawn at random (seeded); the valid set is every instance the
  wording fits;
- *unambiguous*: the suite's own basic queries whose wording fits one instance (``valid_ids``).

Each case runs the loop with ``ask`` "auto" (``--preset``, default adaptive). Measured:

- asks: the share of ambiguous (target >= 90 %) and of unambiguous (target <= 5 %) cases that
  end "needs_clarification" (and of the ambiguous ones whose last loop saw two or more candidates:
  with one seen there is nothing to ask between);
- resolved: a simulated person answers each question with the number of the option whose
  candidate is the meant instance (the option nearest it, within ``RADIUS``), and, in a second
  answer, with a free phrase - the world's own unique wording of that instance (a hard wording
  whose valid set is that instance alone); right when the chosen object's nearest instance of the
  wording's valid set is the meant one, within ``RADIUS`` (target >= 95 %);
- self-selection: every option's description, read back alone over the options' candidates
  with stages built afresh (no points), selects its own candidate and excludes the others
  (target 100 %); options marked not distinct (nothing measured tells them apart) are counted
  apart as well.
"""

from __future__ import annotations

import json
import math
import random
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from finder.scene.model import Scene

RADIUS = 1.0  # metres: an option / an answer is at the meant instance within this distance
Kind = Literal["ambiguous", "unambiguous"]


class ClarifyCase(BaseModel):
    model_config = ConfigDict(extra="forbid")

    id: str
    scene: str
    kind: Kind
    query: str
    target_id: int
    valid_ids: list[int]
    room: str | None = None  # a simple query's room prior
    floor: int | None = None
    free: str | None = None  # the world's unique wording of the target (the free answer)


class ClarifyOutcome(BaseModel):
    model_config = ConfigDict(extra="forbid")

    case: ClarifyCase
    status: str
    reason: str = ""
    question: str | None = None
    options: list[str] = Field(default_factory=list)  # the options' descriptions, in order
    target_option: int | None = None  # the option at the meant instance (None: not offered)
    by_number: bool | None = None  # the answer by number ended at the meant instance
    by_words: bool | None = None  # the free answer did (None: no free wording or not asked)
    words_error: str = ""
    self_selected: list[bool] = Field(default_factory=list)  # per option: read back alone, selects itself
    distinct: list[bool] = Field(default_factory=list)  # per option: described as told apart
    seen: int = 0  # candidates of the target the last loop had evidence of
    time_s: float = 0.0


# ---------------------------------------------------------------- cases
def _unique_wording(t: int, graph: Any, lex: Any, vis: Any, avis: Any, rng: random.Random) -> str | None:
    """The shortest hard wording of ``t`` the world's quality control grounds to ``t`` alone."""
    from finder.world.queries.phrasing import hard_candidates
    from finder.world.queries.qc import check_query

    best = None
    for cand in hard_candidates(t, graph, lex, rng):
        reason, valid, _ = check_query(cand.pred, t, "hard", graph, vis, avis)
        if reason is None and valid == [t] and (best is None or cand.parts < best.parts):
            best = cand
    return best.text if best is not None else None


def ambiguous_cases(scene: Scene, seed: int = 0, limit: int | None = None) -> list[ClarifyCase]:
    """The scene's ambiguous cases (module docstring), at most ``limit`` (rooms and scene alternating)."""
    from finder.world.queries.phrasing import Lexicon
    from finder.world.queries.qc import QCConfig, SceneGraph, visibility_stats

    qc = QCConfig()
    graph = SceneGraph(scene, qc)
    vis = visibility_stats(scene, qc)
    avis = visibility_stats(scene, qc, base_pixels=qc.anchor_min_pixels)
    lex = Lexicon(scene, graph)
    rng = random.Random(f"clarify:{seed}:{scene.name}")
    seen = [o for o in graph.objects.values() if o.kind in ("furniture", "object") and o.id in vis]
    seen = [o for o in seen if vis[o.id].n_views >= qc.min_views]
    groups: list[tuple[str, list[int], str | None]] = []
    for cat in sorted({o.category for o in seen}):
        noun = lex.noun(cat, rng, hard=False)
        ids = sorted(o.id for o in seen if o.category == cat)
        if noun is None or len(ids) < 2:
            continue
        groups.append((f"the {noun}", ids, None))
        for room in sorted({o.room for o in seen if o.category == cat and o.room in lex.room_phrase}):
            in_room = [i for i in ids if graph.objects[i].room == room]
            if len(in_room) >= 2 and len(in_room) < len(ids):
                groups.append((f"the {noun} {lex.room_phrase[room]}", in_room, room))
    rng.shuffle(groups)
    out: list[ClarifyCase] = []
    for text, ids, _room in groups[: limit if limit is not None else len(groups)]:
        t = rng.choice(ids)
        free = _unique_wording(t, graph, lex, vis, avis, rng)
        out.append(
            ClarifyCase(
                id=f"{scene.name}-a{len(out):03d}",
                scene=scene.name,
                kind="ambiguous",
                query=text,
                target_id=t,
                valid_ids=ids,
                free=free,
            )
        )
    return out


def unambiguous_cases(queries: list, limit: int | None = None) -> list[ClarifyCase]:
    """The suite's own queries whose wording fits one instance (at most ``limit``, evenly split)."""
    from finder.bench.runner import subset

    single = [q for q in queries if len(q.valid_ids) == 1]
    simple = lambda q: q.split == "simple"  # noqa: E731
    return [
        ClarifyCase(
            id=q.id,
            scene=q.scene,
            kind="unambiguous",
            query=q.query,
            target_id=q.target_id,
            valid_ids=q.valid_ids,
            room=q.room if simple(q) else None,
            floor=q.floor if simple(q) else None,
        )
        for q in subset(single, limit)
    ]


# ---------------------------------------------------------------- one case
def _meant(scene: Scene, case: ClarifyCase, centroid: Any) -> bool:
    """``centroid`` is at the meant instance: its nearest valid instance, within ``RADIUS``."""
    if centroid is None:
        return False
    near = min(case.valid_ids, key=lambda i: math.dist(scene.object(i).centroid, centroid))
    return near == case.target_id and math.dist(scene.object(near).centroid, centroid) <= RADIUS


def _answers(finder: Any, scene: Scene, case: ClarifyCase, res: Any, out: ClarifyOutcome) -> None:
    """The simulated person's two answers, and the options' self-selection (module docstring)."""
    from finder.clarify import AnswerError, make_pool, option_candidates

    target = scene.object(case.target_id).centroid
    near = min(res.options, key=lambda o: math.dist(o.position, target))
    if math.dist(near.position, target) <= RADIUS:
        out.target_option = near.number
        out.by_number = _meant(scene, case, finder.answer(scene, res, str(near.number)).centroid)
    else:
        out.by_number = False
    if case.free:
        try:
            out.by_words = _meant(scene, case, finder.answer(scene, res, case.free).centroid)
        except AnswerError as e:
            out.by_words, out.words_error = False, e.message
    cands = option_candidates(res, [o.candidate_key for o in res.options])
    pool = make_pool(scene, finder.config, cands)  # stages built afresh: the descriptions read alone
    out.self_selected = [pool.tells_apart(o.description, o.candidate_key) for o in res.options]
    out.distinct = [o.distinct for o in res.options]


def run_case(finder: Any, scene: Scene, case: ClarifyCase) -> ClarifyOutcome:
    from finder.state import FinderRequest

    t0 = time.perf_counter()
    res = finder.find(scene, FinderRequest(query=case.query, room=case.room, floor=case.floor))
    last = res.trace[-1].context if res.trace else None
    seen = len(last.cards) if last is not None else 0
    out = ClarifyOutcome(case=case, status=res.status, reason=res.reason[:300], seen=seen)
    if res.status == "needs_clarification":
        out.question, out.options = res.question, [o.description for o in res.options]
        if case.kind == "ambiguous":
            _answers(finder, scene, case, res, out)
    out.time_s = time.perf_counter() - t0
    return out


# ---------------------------------------------------------------- a run
def run_clarify(
    suites: list[str],
    out: Path,
    *,
    preset_name: str = "adaptive",
    limit: int | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[ClarifyOutcome]:
    """Every case of every scene of ``suites`` (at most ``limit`` of each kind per scene), logged
    to ``<out>/outcomes.jsonl``."""
    from finder.api import Finder
    from finder.config import preset
    from finder.scene import load_scene
    from finder.world.suite_cli import check_suite
    from finder.world.suites import load_suite

    finder = Finder(preset(preset_name).with_(ask="auto"))
    out.mkdir(parents=True, exist_ok=True)
    results: list[ClarifyOutcome] = []
    with open(out / "outcomes.jsonl", "w", encoding="utf-8") as log:
        for name in suites:
            suite = load_suite(check_suite(name))
            for sd in suite.scenes:
                scene = load_scene(sd.path)
                cases = ambiguous_cases(scene, seed, limit) + unambiguous_cases(sd.queries, limit)
                for case in cases:
                    o = run_case(finder, scene, case)
                    results.append(o)
                    log.write(o.model_dump_json() + "\n")
                    log.flush()
                if progress is not None:
                    progress(f"{suite.name}/{sd.name}: {len(cases)} cases")
    return results


def _share(flags: list[bool]) -> tuple[float | None, int]:
    return (sum(flags) / len(flags) if flags else None, len(flags))


def summary(results: list[ClarifyOutcome]) -> dict[str, Any]:
    """The figures of the module docstring, each with its count."""
    amb = [r for r in results if r.case.kind == "ambiguous"]
    una = [r for r in results if r.case.kind == "unambiguous"]
    asked = [r for r in amb if r.status == "needs_clarification"]
    sel = [s for r in asked for s in r.self_selected]
    sel_d = [s for r in asked for s, d in zip(r.self_selected, r.distinct) if d]
    figures = {
        "asks_on_ambiguous": _share([r.status == "needs_clarification" for r in amb]),
        "asks_on_ambiguous_two_seen": _share([r.status == "needs_clarification" for r in amb if r.seen >= 2]),
        "asks_on_unambiguous": _share([r.status == "needs_clarification" for r in una]),
        "resolved_by_number": _share([bool(r.by_number) for r in asked]),
        "resolved_by_words": _share([bool(r.by_words) for r in asked if r.case.free]),
        "target_offered": _share([r.target_option is not None for r in asked]),
        "resolved_by_number_when_offered": _share([bool(r.by_number) for r in asked if r.target_option]),
        "resolved_by_words_when_offered": _share([bool(r.by_words) for r in asked if r.case.free and r.target_option]),
        "descriptions_select_own": _share(sel),
        "distinct_descriptions_select_own": _share(sel_d),
        "options_distinct": _share([d for r in asked for d in r.distinct]),
    }
    return {k: {"share": v[0], "n": v[1]} for k, v in figures.items()}


def write_report(results: list[ClarifyOutcome], out: Path, command: str = "", examples: int = 6) -> str:
    """``report.md`` and ``summary.json`` in ``out``; the report's text."""
    s = summary(results)
    targets = {
        "asks_on_ambiguous": ">= 90 %",
        "asks_on_unambiguous": "<= 5 %",
        "resolved_by_number": ">= 95 %",
        "resolved_by_words": ">= 95 %",
        "descriptions_select_own": "100 %",
    }
    lines = ["# Ask back: clarification benchmark", ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    lines += ["| measure | share | n | target |", "|---|---|---|---|"]
    for k, v in s.items():
        share = "-" if v["share"] is None else f"{100 * v['share']:.1f} %"
        lines.append(f"| {k} | {share} | {v['n']} | {targets.get(k, '')} |")
    asked = [r for r in results if r.status == "needs_clarification" and r.case.kind == "ambiguous"]
    lines += ["", "## Questions asked (a few)", ""]
    for r in asked[:examples]:
        meant = f"option {r.target_option}" if r.target_option else "not offered"
        lines.append(
            f'- {r.case.scene}: "{r.case.query}" -> {r.question} (meant: {meant}; free answer: {r.case.free!r})'
        )
        lines += [f"  {i}. {d}" for i, d in enumerate(r.options, 1)]
    wrong = [r for r in results if r.case.kind == "unambiguous" and r.status == "needs_clarification"]
    if wrong:
        lines += ["", "## Unambiguous queries that asked", ""]
        lines += [f'- {r.case.id}: "{r.case.query}" -> {r.question}' for r in wrong[:10]]
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text, encoding="utf-8")
    (out / "summary.json").write_text(json.dumps(s, indent=1) + "\n", encoding="utf-8")
    return text
