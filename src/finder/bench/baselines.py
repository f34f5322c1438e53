"""One-shot static-map baseline in the style of ConceptGraphs / HOV-SG (paper Appendix A.5).

The map is built once per scene: every object class of the lexicon is detected on all
frames (at the same stride as Finder), with the same detector and perception noise;
detections are merged into map objects by the same geometric candidate builder, and
each object gets a colour named from its pixels. A query is answered by top-1 text
retrieval over object descriptions ("blue mug"). As HOV-SG decomposes a query into
object / room / floor before retrieval, the query's target noun phrase with its
attributes ("blue mug") is extracted with Finder's own parser and compared with each
description; support objects and relations are not used and nothing is verified.
Room filtering is applied only for simple queries, as in the paper's HOV-SG protocol.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict

from finder.config import FinderConfig
from finder.scene import Scene
from finder.stages import PhraseQuery
from finder.state import FinderRequest, Scope, ScopePlan


class MapObject(BaseModel):
    model_config = ConfigDict(extra="forbid")

    key: str
    label: str
    color: str | None
    centroid: tuple[float, float, float]
    bbox_min: tuple[float, float, float]
    bbox_max: tuple[float, float, float]
    n_views: int
    score: float
    room: str | None
    room_category: str | None
    floor: int | None


class SceneMap(BaseModel):
    model_config = ConfigDict(extra="forbid")

    scene: str
    objects: list[MapObject]
    build_time_s: float
    frames: int
    detections: int


def map_classes() -> list[str]:
    """The closed class list the map builder detects: every category the lexicon knows."""
    from finder.language.vocab import CATEGORIES

    return sorted(CATEGORIES)


def build_map(scene: Scene, config: FinderConfig) -> SceneMap:
    """Detect every class on every ``frame_stride``-th frame and merge into map objects."""
    from finder.evidence.color import candidate_color
    from finder.evidence.rooms import bind_room

    t0 = time.perf_counter()
    detector = config.detector.setup()
    builder = config.candidates.setup()
    frames = scene.frame_indices[:: config.frame_stride]
    queries = [PhraseQuery(c, "primary", c) for c in map_classes()]
    dets = detector.detect(scene, frames, queries)
    cands, points = builder.build_with_points(scene, dets, config, 0)
    categories = {r.name: r.category for r in scene.rooms}
    objs = []
    for c in cands:
        colour, _ = candidate_color(scene, c, c.representative_views[:3], points)
        rb = bind_room(scene, c, ScopePlan())
        objs.append(
            MapObject(
                key=c.key,
                label=c.label,
                color=colour,
                centroid=c.centroid,
                bbox_min=c.bbox_min,
                bbox_max=c.bbox_max,
                n_views=c.n_views,
                score=c.score,
                room=rb.room,
                room_category=categories.get(rb.room) if rb.room is not None else None,
                floor=rb.floor,
            )
        )
    return SceneMap(
        scene=scene.name, objects=objs, build_time_s=time.perf_counter() - t0, frames=len(frames), detections=len(dets)
    )


def _room_ok(obj: MapObject, request: FinderRequest) -> bool:
    from finder.evidence.rooms import scope_matches  # the same room-name matching as Finder's cards

    for kind, name in (("room", request.room), ("floor", request.floor)):
        if (
            name is not None
            and scope_matches(Scope(kind=kind, name=str(name)), obj.room, obj.room_category, obj.floor) is not True
        ):
            return False
    return True


def target_text(query: str) -> str:
    """The query's target noun phrase with its colour ("blue mug"); the whole query if unparsed."""
    from finder.plan.parse import parse_query

    p = parse_query(query).primary
    if p is None:
        return query
    return f"{p.attributes.color} {p.name}" if p.attributes.color else p.name


def retrieve(scene: Scene, smap: SceneMap, request: FinderRequest, similarity=None) -> MapObject | None:
    """Top-1 text retrieval: the object whose description best matches the whole query."""
    from finder.language.textsim import get_text_similarity

    sim = similarity or get_text_similarity("auto")
    pool = [o for o in smap.objects if _room_ok(o, request)]
    if not pool:
        return None
    descs = [f"{o.color} {o.label}" if o.color else o.label for o in pool]
    scores = np.asarray(sim.matrix([target_text(request.query)], descs))[0]
    # ties (same description) go to the object seen most and most confidently
    order = sorted(
        range(len(pool)), key=lambda i: (-round(float(scores[i]), 6), -pool[i].n_views, -pool[i].score, pool[i].key)
    )
    return pool[order[0]]


def save_map(smap: SceneMap, path: Path) -> None:
    tmp = Path(path).with_suffix(".tmp")
    tmp.write_text(smap.model_dump_json())
    tmp.replace(path)


def load_map(path: Path) -> SceneMap:
    return SceneMap.model_validate_json(Path(path).read_text())
