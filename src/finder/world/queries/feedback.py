"""Feedback-relevant hard cases: the queries the closed loop exists for, picked from a built suite.

A hard query is a feedback case when one loop of the default plan is unlikely to settle it:

- ``few_views``: the target is visible (at the QC pixel threshold) in at most ``few_views`` frames;
- ``edge_of_route``: none of the target's visible frames is in the first loop's routed set (the
  default planner and router, loop 0), so only a later loop's routing can reach it;
- ``partial_views``: the target's best view is small (under ``partial_factor`` times the pixel
  threshold): cut off, far or occluded;
- ``support_outside_route``: a support the wording relies on is visible in no first-loop frame;
- ``confusable_phrase``: the target's category has confusable categories in the scene (a first
  phrase can match the wrong object); a tag on selected queries only, it selects none by itself.

:func:`write_feedback_set` writes, for every scene of a built suite, a scene folder of hard links to
the rendered scene and a ``queries.jsonl`` holding only its feedback cases (and ``cases.json``:
query id -> case names), for ``finder bench ... --scene DIR``. The source suite is read, never
written, so its recorded figures stay comparable. Cases are selected from ground truth only;
perception noise (``miss_rate``) is the benchmark's, not the set's.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

from finder.language import vocab as V


def _link(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:  # another file system: copy
        shutil.copy2(src, dst)


CASES = ("few_views", "edge_of_route", "partial_views", "support_outside_route", "confusable_phrase")


def classify(scene, queries: list, few_views: int = 6, partial_factor: float = 3.0) -> dict[str, list[str]]:
    """Query id -> feedback cases of each hard query of ``scene`` (queries without a case left out)."""
    from finder.config import FinderConfig
    from finder.errors import FinderError
    from finder.plan.router import ScopeRouter
    from finder.plan.rule_planner import RulePlanner
    from finder.state import FinderRequest, LoopState
    from finder.world.queries.qc import QCConfig, instance_pixel_counts

    qc = QCConfig()
    k = scene.color_intrinsics
    thr = qc.pixel_threshold(k.width, k.height)
    counts = instance_pixel_counts(scene)
    cfg = FinderConfig()
    cats_in_scene = {o.category for o in scene.objects}
    out: dict[str, list[str]] = {}
    for q in queries:
        if q.split != "hard":
            continue
        seen = {f for f, px in counts.get(q.target_id, []) if px >= thr}
        best = max((px for _, px in counts.get(q.target_id, [])), default=0)
        req = FinderRequest(query=q.query)  # hard queries are text only (as the benchmark asks them)
        try:
            plan = RulePlanner(unknown_room="note").plan(req, LoopState(request=req), scene, cfg)
            routed = set(ScopeRouter().route(plan, scene, LoopState(request=req), cfg))
        except FinderError:
            continue
        cases = []
        if len(seen) <= few_views:
            cases.append("few_views")
        if seen and not seen & routed:
            cases.append("edge_of_route")
        if best < partial_factor * thr:
            cases.append("partial_views")
        for sid in q.support_ids:
            if not {f for f, px in counts.get(sid, []) if px >= thr} & routed:
                cases.append("support_outside_route")
                break
        cat = V.category(q.category)
        if cat is not None and set(cat.confusable) & cats_in_scene:
            cases.append("confusable_phrase")
        if any(c != "confusable_phrase" for c in cases):  # confusable alone is common: a tag, not a case
            out[q.id] = cases
    return out


def write_feedback_set(suite: str | Path, out: str | Path, **kw: Any) -> dict[str, dict[str, int]]:
    """Write the feedback-case scene folders of built suite ``suite`` under ``out``; returns, per
    scene, the number of queries of each case (a query may have several) and the total."""
    from finder.scene import load_scene
    from finder.world.queries.basic import write_jsonl
    from finder.world.suites import load_suite

    src = load_suite(suite)
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    summary: dict[str, dict[str, int]] = {}
    for sd in src.scenes:
        scene = load_scene(sd.path)
        cases = classify(scene, sd.queries, **kw)
        d = root / sd.name
        d.mkdir(exist_ok=True)
        skip = {"queries.jsonl", "spatial_queries.jsonl", "build.json", "cases.json"}
        for entry in Path(sd.path).iterdir():  # hard links (a scene's files must live inside its folder)
            dst = d / entry.name
            if entry.name in skip or dst.exists():
                continue
            if entry.is_dir():
                shutil.copytree(entry, dst, copy_function=_link)
            else:
                _link(str(entry), str(dst))
        write_jsonl(d / "queries.jsonl", [q for q in sd.queries if q.id in cases])
        (d / "cases.json").write_text(json.dumps(cases, indent=1, sort_keys=True) + "\n")
        n = {c: sum(c in v for v in cases.values()) for c in CASES}
        summary[sd.name] = {**n, "queries": len(cases)}
    (root / "feedback.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    return summary
