"""Ground truth for a report: an object id given by the user, or the scene's queries.jsonl entry
whose query text is the request's."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from finder.scene.model import GTObject, Scene


def truth_from_queries(scene: Scene, query: str) -> int | None:
    """The target id of the scene's queries.jsonl entry with this exact query (case and spaces aside)."""
    from finder.world.queries.basic import read_queries

    qfile = scene.root / "queries.jsonl"
    if not qfile.is_file():
        return None
    want = " ".join(query.split()).casefold()
    for q in read_queries(qfile):
        if " ".join(q.query.split()).casefold() == want:
            return q.target_id
    return None


def truth_object(scene: Scene | None, truth_id: int | None) -> GTObject | None:
    """The ground-truth object ``truth_id`` of ``scene`` (SceneError when the scene has none such)."""
    if scene is None or truth_id is None:
        return None
    return scene.object(truth_id)
