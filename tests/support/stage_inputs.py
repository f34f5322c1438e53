"""Small stage inputs for the model-stage tests (no tests here): a search plan for "the red mug
on the table", evidence cards, candidates and a loop context around the box of ``tiny_scene``."""

from __future__ import annotations

import numpy as np

from finder import state as S
from support.scenes import BOX_MAX, BOX_MIN


def mug_plan() -> S.SearchPlan:
    return S.SearchPlan(
        primary=S.TargetSpec(
            name="mug", role="primary", phrases=["mug", "coffee cup"], attributes=S.TargetAttributes(color="red")
        ),
        supports=[
            S.TargetSpec(
                name="table",
                role="support",
                phrases=["table", "dining table"],
                relation=S.RelationSpec(type="on", reference="table"),
                support_policy=S.SupportPolicy(semantic_type="anchor", execution_mode="global", expected_value=0.8),
            )
        ],
    )


def card(key: str, label="mug", score=0.8, views=(0, 1, 2), centroid=(0.0, 0.0, 0.8)) -> S.EvidenceCard:
    return S.EvidenceCard(
        candidate_key=key,
        label=label,
        centroid=centroid,
        size=(0.4, 0.4, 0.4),
        height=0.6,
        color_name="red",
        detection_score=score,
        label_similarity=score,
        n_views=len(views),
        views=list(views),
        rank_score=score,
        room_binding=S.RoomBinding(room="kitchen_1", floor=0, in_hard_scope=None),
        support_relations=[
            S.SupportRelationEvidence(support_target="table", relation="on", satisfied=True, distance=0.01)
        ],
    )


def candidate(key: str, views=(0, 1, 2)) -> S.Candidate:
    return S.Candidate(
        key=key,
        target="mug",
        role="primary",
        label="mug",
        centroid=(0.0, 0.0, 0.8),
        bbox_min=BOX_MIN,
        bbox_max=BOX_MAX,
        n_points=100,
        n_views=len(views),
        score=0.8,
        frame_indices=list(views),
        representative_views=list(views),
    )


def context(keys=("mug-0", "mug-1"), loop_index=0) -> S.LoopContext:
    cards = [
        card(k, score=0.9 - 0.2 * i, centroid=(0.0, 0.0, 0.8) if i == 0 else (1.0, 1.0, 0.8))
        for i, k in enumerate(keys)
    ]
    return S.LoopContext(
        loop_index=loop_index,
        query="the red mug on the table",
        primary="mug",
        cards=cards,
        support_detection_summary={"table": 1},
        room_info=["kitchen_1: floor 0"],
    )


def box_candidate(key: str, lo, hi, target: str, role: str = "primary") -> S.Candidate:
    """A candidate of ``target`` filling the axis box ``lo`` - ``hi`` (metres), seen twice."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return S.Candidate(
        key=key,
        target=target,
        role=role,
        label=target,
        centroid=tuple((lo + hi) / 2),
        bbox_min=tuple(lo),
        bbox_max=tuple(hi),
        n_points=100,
        n_views=2,
        score=0.9,
    )
