"""Spatio-temporal QA benchmark (OC-NaVQA-style questions; paper Sec. 4: QA Acc, PosErr, TempErr).

Methods: ``harness`` (:func:`finder.harness.qa.answer_question`: constraints injected, one
restricted request per recording segment, newest first), ``isolated`` (the same loop and answer
step, one request with the question's object phrase, no time window) and ``static-map`` (the
map of :mod:`finder.bench.baselines` built once over the whole recording, time-blind: it answers
"where" with the retrieved object, "when" with the end of the recording - the time its map
stands for -, "how long" with the whole recording when the object is in the room, yes/no and
counts from the map objects in the room, colours and rooms from the retrieved object; the change
questions of :mod:`finder.harness.changes`: no change seen, the one place it has, its counts).
Scoring: :mod:`finder.harness.answers` (position within 1 m, time within 2 min, duration within
max(5 min, 20 %), exact yes/no, counts and attributes). PosErr (m) is the mean over answered
questions with spatial supervision, TempErr (min) over answered questions with temporal
supervision (``when_last_seen``). Logs, resume and refusal as ``finder bench sequential``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict

from finder.bench.measures import (
    POS_ERR,
    QA_ACC,
    QA_ACC_NON_TEMPORAL,
    QA_ACC_TEMPORAL,
    QA_TABLE,
    TEMP_ERR,
    TEMP_ERR_MEDIAN,
    TEMP_ERR_WHEN,
)
from finder.bench.report import write_task_report
from finder.bench.sequential import BenchScene, run_logged
from finder.progress import ProgressArg

if TYPE_CHECKING:
    from finder.engine import Engine


class QAOutcome(BaseModel):
    model_config = ConfigDict(extra="forbid")
    question_id: str
    scene: str
    method: str
    kind: str
    temporal: bool
    correct: bool
    answer: str | int | float | None = None
    truth: str | int | float | None = None
    pos_err: float | None = None
    temp_err_min: float | None = None
    requests: int = 0
    time_s: float = 0.0


def static_answer(scene, smap, q):
    """The time-blind static map's answer (module docstring)."""
    from finder.bench.baselines import retrieve
    from finder.harness.answers import Answer
    from finder.harness.changes import read_change
    from finder.harness.qa import _room_name, parse_question
    from finder.language import vocab as V
    from finder.state import FinderRequest

    cq = read_change(q.question, scene)
    if cq is not None:
        return _static_change(scene, smap, q, cq)
    pq = parse_question(q.question)
    room = _room_name(scene, pq.room)
    end = max((f.timestamp or 0.0) for f in scene.frames)
    start = min((f.timestamp or 0.0) for f in scene.frames)
    a = Answer(type=q.answer_type, requests=1)
    key = V.canonical(pq.object.removeprefix("the ")) or pq.object
    if pq.kind in ("is_there", "count"):
        objs = [o for o in smap.objects if (V.canonical(o.label) or o.label) == key and o.room == room]
        a.value = ("yes" if objs else "no") if pq.kind == "is_there" else len(objs)
        return a
    obj = retrieve(scene, smap, FinderRequest(query=pq.object))
    if obj is None:
        return a
    a.position, a.room = obj.centroid, obj.room
    if pq.kind == "when_last_seen":
        a.time = a.value = end
    elif pq.kind == "how_long":
        a.value = round((end - start) / 60.0, 1) if obj.room == room else 0.0
    elif pq.kind == "color":
        a.value = obj.color
    elif pq.kind == "what_on":
        a.value = _static_on(smap, obj)
    else:
        a.value = obj.room
    return a


def _static_change(scene, smap, q, cq):
    """The static map on a change question: one map of the whole recording sees no change ("what
    moved" / "what is new": no answer), places an object once ("before it moved": that place; "did
    it leave R": yes only when the map has it elsewhere) and counts its objects per room."""
    from finder.bench.baselines import retrieve
    from finder.harness.answers import Answer
    from finder.language import vocab as V
    from finder.state import FinderRequest

    a = Answer(type=q.answer_type, requests=1)
    if cq.kind == "room_more":
        key = V.canonical(cq.object) or cq.object
        n = {
            r: sum((V.canonical(o.label) or o.label) == key and o.room == r for o in smap.objects) for r in cq.rooms[:2]
        }
        a.value = max(cq.rooms[:2], key=lambda r: n[r])
        return a
    if cq.kind not in ("before_move", "ever_left") or not cq.object:
        return a
    obj = retrieve(scene, smap, FinderRequest(query=cq.object))
    if obj is None:
        return a
    a.position, a.room = obj.centroid, obj.room
    if cq.kind == "ever_left":
        a.value = "yes" if (obj.room != cq.rooms[0]) != cq.inverse else "no"
    else:
        a.value = obj.room
    return a


def _static_on(smap, support) -> str | None:
    """The map's best-scored small object resting on ``support`` (the evidence stage's "on")."""
    from finder.evidence.relations import RelationThresholds, on
    from finder.language import vocab as V
    from finder.state import Candidate

    def cand(o) -> Candidate:
        return Candidate(
            key=o.key, target=o.label, role="primary", label=o.label, centroid=o.centroid,
            bbox_min=o.bbox_min, bbox_max=o.bbox_max, n_points=0, n_views=o.n_views, score=o.score,
        )  # fmt: skip

    y, t = cand(support), RelationThresholds()
    small = [o for o in smap.objects if o.key != support.key and getattr(V.category(o.label), "size", "") == "small"]
    on_it = sorted((o for o in small if on(cand(o), y, t)[0] is True), key=lambda o: -o.score)
    return (V.canonical(on_it[0].label) or on_it[0].label) if on_it else None


def run_question(method: str, finder_obj, scene, q, smap=None) -> QAOutcome:
    from finder.harness.answers import correct, pos_error, temp_error_min
    from finder.harness.qa import answer_question
    from finder.harness.session import Session

    t0 = time.perf_counter()
    if method == "static-map":
        a = static_answer(scene, smap, q)
    else:
        a = answer_question(
            finder_obj, scene, q.question, session=Session(scene=scene.name), inject=method == "harness"
        )
    ok = correct(a, q)
    return QAOutcome(
        question_id=q.id,
        scene=q.scene,
        method=method,
        kind=q.kind,
        temporal=q.temporal,
        correct=ok,
        answer=a.value if q.answer_type != "position" else (a.room or None),
        truth=q.answer,
        pos_err=None if q.answer_type != "position" else pos_error(a, q),
        temp_err_min=temp_error_min(a, q) if q.answer_type == "time" else None,
        requests=a.requests,
        time_s=round(time.perf_counter() - t0, 3),
    )


def run_qa(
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
) -> dict[str, list[QAOutcome]]:
    """Questions of ``scenes`` with each method, on ``engine`` or one for ``workers`` / ``ray`` (run_logged)."""
    return run_logged(
        label,
        scenes,
        methods,
        out,
        run_question,
        QAOutcome,
        "question_id",
        "questions",
        preset=preset,
        progress=progress,
        workers=workers,
        ray=ray,
        engine=engine,
    )


def summarize_qa(outs: Sequence[QAOutcome]) -> dict[str, Any]:
    """The counts and the measures (finder.bench.measures: QA Acc, PosErr, TempErr, by key) of ``outs``."""
    kinds: dict[str, list[QAOutcome]] = {}
    for o in outs:
        kinds.setdefault(o.kind, []).append(o)
    return {
        "questions": len(outs),
        QA_ACC.key: QA_ACC(outs),
        QA_ACC_TEMPORAL.key: QA_ACC_TEMPORAL(outs),
        QA_ACC_NON_TEMPORAL.key: QA_ACC_NON_TEMPORAL(outs),
        "n_temporal": sum(o.temporal for o in outs),
        POS_ERR.key: POS_ERR(outs),
        "pos_answered": sum(o.pos_err is not None for o in outs),
        TEMP_ERR.key: TEMP_ERR(outs),
        TEMP_ERR_WHEN.key: TEMP_ERR_WHEN(outs),
        TEMP_ERR_MEDIAN.key: TEMP_ERR_MEDIAN(outs),
        "temp_answered": sum(o.temp_err_min is not None for o in outs),
        "acc_by_kind": {k: QA_ACC(v) for k, v in sorted(kinds.items())},
    }


def write_qa_report(results: dict[str, list[QAOutcome]], out: Path, extra_md: str = "") -> str:
    summ = {m: summarize_qa(o) for m, o in results.items()}
    rows = [["Method", "Questions", *(k.label for k in QA_TABLE)]]
    for m, s in summ.items():
        rows.append([m, str(s["questions"]), *(k.format(s[k.key]) for k in QA_TABLE)])
    return write_task_report(
        out,
        "Spatio-Temporal QA",
        "QA Acc in %, PosErr in m, TempErr in minutes.",
        rows,
        summ,
        "acc_by_kind",
        "QA Acc by kind",
        extra_md,
        kinds_csv="kinds.csv",
    )
