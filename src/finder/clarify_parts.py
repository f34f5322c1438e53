"""Parts of one object held as two candidates: joined before asking, not offered apart (issue 31).

Over-segmentation splits one object into candidates that views of different frames lifted apart
(a chair's seat and its back, a floor lamp's pole and its shade): asking "the smaller chair or
the larger one?" between them asks which half of one chair is meant. Two tied candidates are
*parts of one object* (:func:`parts_of_one`) when they are of one category, their boxes touch
(within ``PART_GAP``) and no frame detected both: two objects side by side are in view together
and then detected together (two books on a shelf, two clocks on a wall), while the parts of one
object that the frames lifted apart never are. :func:`join_parts` makes each such pair one
candidate (their union, keyed by both keys) that the question then offers once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from finder import geometry as geo
from finder.language import vocab as V
from finder.state import Candidate

PART_GAP = 0.05  # metres: boxes this close touch


def _category(c: Candidate) -> str:
    return V.canonical(c.label) or c.label


def parts_of_one(a: Candidate, b: Candidate) -> bool:
    """``a`` and ``b`` are parts of one object (module docstring)."""
    if _category(a) != _category(b) or not a.frame_indices or not b.frame_indices:
        return False
    touching = geo.box_distance(a.bbox_min, a.bbox_max, b.bbox_min, b.bbox_max) <= PART_GAP
    return touching and not set(a.frame_indices) & set(b.frame_indices)


def joined(a: Candidate, b: Candidate) -> Candidate:
    """One candidate of ``a`` and ``b``: the union of their boxes, points, views and detections."""
    n = a.n_points + b.n_points
    w = np.array([a.n_points, b.n_points], dtype=float) / max(n, 1)
    centroid = tuple(float(v) for v in w @ np.array([a.centroid, b.centroid], dtype=float))
    frames = sorted({*a.frame_indices, *b.frame_indices})
    votes = dict(a.label_votes)
    for k, v in b.label_votes.items():
        votes[k] = votes.get(k, 0.0) + v
    return a.model_copy(
        update={
            "key": f"{a.key}+{b.key}",
            "centroid": centroid,
            "bbox_min": tuple(min(p, q) for p, q in zip(a.bbox_min, b.bbox_min)),
            "bbox_max": tuple(max(p, q) for p, q in zip(a.bbox_max, b.bbox_max)),
            "n_points": n,
            "n_views": len(frames),
            "score": max(a.score, b.score),
            "frame_indices": frames,
            "representative_views": list(dict.fromkeys([*a.representative_views, *b.representative_views])),
            "phrases": list(dict.fromkeys([*a.phrases, *b.phrases])),
            "provenance": [*a.provenance, *b.provenance],
            "loop_index": min(a.loop_index, b.loop_index),
            "label_votes": votes,
            "n_sightings": max(a.n_sightings, b.n_sightings),
        }
    )


def join_parts(cands: Sequence[Candidate]) -> tuple[list[Candidate], list[Candidate]]:
    """``cands`` with the parts of one object joined (in the place of the first part), and the
    joined candidates made (new keys, for the episode's trace)."""
    out: list[Candidate] = []
    made: list[Candidate] = []
    for c in cands:
        i = next((i for i, o in enumerate(out) if parts_of_one(o, c)), None)
        if i is None:
            out.append(c)
            continue
        made = [m for m in made if m.key != out[i].key]
        out[i] = joined(out[i], c)
        made.append(out[i])
    return out, made
