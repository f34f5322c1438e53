"""Superlatives, comparatives and ordinals decided by ranking candidates (paper Sec. 3.3).

"the tallest lamp", "the chair closest to the door", "the smaller of the two vases", "the
second chair from the door": a ranking (``SearchPlan.ranking``) is not a property of one
candidate but of the whole set the rest of the query describes. The evidence builder
therefore ranks, after every card is built:

1. the *pool*: cards of the target's category (label similarity at least ``min_label``; when
   some card is labelled exactly the target's category, only those) that no measured fact
   rules out - inside the hard scope, no relation measured as violated and, when the query
   names a colour, not measured as another colour - because "the tallest lamp on the desk"
   ranks the lamps on the desk and "the second blue mug from the left" the blue mugs;
2. each pool card's *value* of the ranking's quantity (``quantity_value``): box volume,
   vertical extent, top / bottom height above the floor, longest horizontal extent, floor
   footprint; the box gap to the nearest candidate of the reference landmark (to the
   nearest wall when the reference is "wall"; an ordinal - "the second chair from the door" -
   counts along one landmark, the reference candidate nearest the pool on average, so that a
   second door elsewhere does not reorder the chairs between first and last); or the
   centroid's position in a common viewer frame (lateral: camera x, to the right; depth:
   camera z, away from the viewer), that frame being the camera that sees most of the cards
   (detected in it); for lateral, of the pool's cards, and among the frames detecting most of
   them the one that faces most of them (centroid in front, within ``VIEW_HALF_ANGLE`` of the
   optical axis);
3. the order (``max`` or ``min``), position 1 being the extreme, and each card's *margin*:
   the card at the wanted position (``ranking.index``) is *decisive* when the gaps to its
   neighbours both clear ``abs_margin`` metres (distances and positions) or ``rel_margin`` of
   the larger value (sizes; or ``height_margin`` metres for heights and lengths), otherwise
   it is too close to call; any other card is decisive (clearly not the answer) when its
   gap to the wanted card's value clears the same threshold. A lateral position is an order a
   viewer sees only among candidates shown together: a card the common view neither detected
   nor faces is placed by extrapolation, so a lateral comparison involving one (the wanted
   card or a neighbour of it) is never decisive - the loop looks for a view showing them
   together instead of trusting a frame that shows one of two candidates. (Depth keeps the
   frame that detects most cards, as before.)

Group quantities (``finder.evidence.groups`` defines them): *isolation*, the box gap to the
nearest other card of the pool (``groups.ALONE``, 10 m, when there is none: a pool of one is
trivially lone) - "the lone stool" is isolation max; *centrality*, the distance to the centroid
of the card's row (the pool chained within ``groups.ROW_GAP``, 1.2 m) along the row's line -
"the middle chair of the row" is centrality min; an even row's two central members tie, so it
has no decisive middle. Both are decided with ``group_margin`` metres, as the pool's other
rankings are (same pool, same margin rule).

A card outside the pool or without a value gets ``RankEvidence(position=None, reason=...)``.
The cards' ``rank_score`` then carries a ranking term, so the selection planner shortlists
the ranked answer; the judge reads ``decisive`` (see ``finder.verify.facts``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from finder import geometry as geo
from finder.evidence import groups
from finder.evidence.relations import others
from finder.language import vocab as V
from finder.state import Candidate, EvidenceCard, RankEvidence, RankingSpec

SIZE_QUANTITIES = ("volume", "height", "top", "bottom", "length", "footprint")
VIEW_QUANTITIES = ("lateral", "depth")
GROUP_QUANTITIES = ("isolation", "centrality")  # over the pool itself (``finder.evidence.groups``)
WALL_WORDS = frozenset({"wall", "walls"})
VIEW_HALF_ANGLE = 40.0  # degrees: a camera "faces" a candidate this close to its optical axis


@dataclass(frozen=True)
class RankMargins:
    rel_margin: float = 0.10  # sizes: the runner-up differs by at least this share of the larger value
    abs_margin: float = 0.10  # metres: distances and viewer-frame positions
    height_margin: float = 0.04  # metres: a size margin is also met by this absolute difference of heights
    min_label: float = 0.55  # label similarity that puts a card in the pool
    group_margin: float = 0.25  # metres: isolation and centrality ("the lone stool", "the middle chair")


def box_quantities(cand: Candidate, floor_z: float) -> dict[str, float]:
    """Size quantities of a candidate's box (metres, m^2, m^3; heights above ``floor_z``)."""
    lo, hi = np.asarray(cand.bbox_min, float), np.asarray(cand.bbox_max, float)
    ext = np.maximum(hi - lo, 0.0)
    return {
        "volume": float(np.prod(ext)),
        "height": float(ext[2]),
        "top": float(hi[2] - floor_z),
        "bottom": float(lo[2] - floor_z),
        "length": float(max(ext[0], ext[1])),
        "footprint": float(ext[0] * ext[1]),
    }


def reference_distance(cand: Candidate, references: list[Candidate]) -> float | None:
    """Box gap from ``cand`` to the nearest reference candidate that is not ``cand`` itself (None
    without references)."""
    gaps = [geo.box_distance(cand.bbox_min, cand.bbox_max, r.bbox_min, r.bbox_max) for r in others(cand, references)]
    return min(gaps) if gaps else None


def _frames(c: Candidate) -> set[int]:
    return set(c.frame_indices or c.representative_views)


def facing(cand: Candidate, pose: np.ndarray, half_angle: float = VIEW_HALF_ANGLE) -> bool:
    """Whether the camera ``pose`` looks towards ``cand``: its centroid in front of the camera,
    within ``half_angle`` degrees of the optical axis across the image (an object the camera
    faces but the detector missed, too small or too far in that frame)."""
    x, _, z = geo.world_to_camera(np.array([cand.centroid]), pose)[0]
    return bool(z > 0.1 and abs(np.degrees(np.arctan2(x, z))) <= half_angle)


def one_reference(pool: list[Candidate], references: list[Candidate]) -> list[Candidate]:
    """The one reference an ordinal counts from: the reference candidate with the smallest mean
    box gap to the ``pool`` (ties: key); all of ``references`` when the pool is empty."""
    if not pool:
        return references

    def mean_gap(r: Candidate) -> float:
        gaps = [geo.box_distance(c.bbox_min, c.bbox_max, r.bbox_min, r.bbox_max) for c in pool if c.key != r.key]
        return float(np.mean(gaps)) if gaps else np.inf

    return [min(references, key=lambda r: (mean_gap(r), r.key))]


def common_view(cands: list[Candidate], poses: Mapping[int, np.ndarray] | None = None) -> int | None:
    """The frame that shows the most of ``cands`` (detected in it), then - given ``poses`` - the
    one that faces most of them (:func:`facing`); ties: the lowest index."""
    counts: dict[int, int] = {}
    for c in cands:
        for f in _frames(c):
            counts[f] = counts.get(f, 0) + 1
    if not counts:
        return None
    faced = {
        f: sum(f in _frames(c) or facing(c, poses[f]) for c in cands) if poses and f in poses else 0 for f in counts
    }
    return min(counts, key=lambda f: (-counts[f], -faced[f], f))


def _exact_category(spec: RankingSpec, cards: list[EvidenceCard], target: str | list[str]) -> set[str] | None:
    """The target's categories (one, or every category of a choice question) when each is the exact
    label of some card: then only those are ranked ("the tallest lamp" ranks the lamps, not a
    floor lamp too; "the wardrobe or the bed" ranks wardrobes and beds, not cabinets); None
    otherwise."""
    names = [target] if isinstance(target, str) else target
    want = {c for c in (V.canonical(n) for n in names if n) if c is not None}
    seen = {V.canonical(c.label) for c in cards}
    if not want or not want <= seen:  # a named category not seen exactly: its kinds may be it
        return None
    return want


def _in_pool(card: EvidenceCard, margins: RankMargins) -> str | None:
    """Why a card is left out of the ranking (None: it is ranked)."""
    if card.label_similarity < margins.min_label:
        return f"label '{card.label}' is not the target's category"
    if card.room_binding.in_hard_scope is False:
        return "outside the requested scope"
    for r in card.support_relations:
        if r.satisfied is False and r.source in ("detected", "geometry", "recalled"):
            return f"fails '{'not ' if r.negated else ''}{r.relation} {r.support_target}'"
    return None


def _gap(spec: RankingSpec, a: float, b: float, margins: RankMargins) -> tuple[float, bool]:
    """The margin between two values of the quantity, and whether it clears the threshold:
    relative to the larger value for sizes (or ``height_margin`` metres for heights and lengths),
    ``group_margin`` metres for isolation and centrality, in metres for distances and viewer-frame
    positions."""
    gap = abs(a - b)
    if spec.quantity in GROUP_QUANTITIES:
        return gap, bool(gap >= margins.group_margin)
    if spec.quantity in SIZE_QUANTITIES:
        big = max(abs(a), abs(b))
        rel = gap / big if big > 1e-9 else 0.0
        absolute = spec.quantity in ("height", "top", "bottom", "length") and gap >= margins.height_margin
        return rel, bool(rel >= margins.rel_margin or absolute)
    return gap, bool(gap >= margins.abs_margin)


def _margin(spec: RankingSpec, values: list[float], pos: int, margins: RankMargins) -> tuple[float | None, bool | None]:
    """At the wanted position: the smallest margin to its neighbours and whether both clear it
    (a clear answer). Elsewhere: the margin to the wanted position's value and whether it
    clears it (clearly not the answer). (None, None) when there is nothing to compare with."""
    want = spec.index - 1
    if pos != want:
        if want >= len(values):
            return None, None
        return _gap(spec, values[pos], values[want], margins)
    found = [_gap(spec, values[pos], values[j], margins) for j in (pos - 1, pos + 1) if 0 <= j < len(values)]
    if not found:
        return None, None
    return min(m for m, _ in found), all(ok for _, ok in found)


def _left_out(
    spec: RankingSpec, cards: list[EvidenceCard], margins: RankMargins, target: str | list[str], colour: str | None
) -> dict[str, str]:
    """Why each card left out of the ranking is (``_in_pool``; another category than the exact
    one named; a colour that mismatches the one named)."""
    exact = _exact_category(spec, cards, target)
    left_out: dict[str, str] = {}
    for card in cards:
        why = _in_pool(card, margins)
        if why is None and exact and V.canonical(card.label) not in exact:
            named = " / ".join(sorted(exact))
            why = f"label '{card.label}' is a kind of '{named}': ranked only when no '{named}' is seen"
        if why is None and colour and V.colour_level(card.color_name, colour) == "mismatch":
            why = f"colour {card.color_name} is not {colour}"
        if why is not None:
            left_out[card.candidate_key] = why
    return left_out


def rank_cards(
    spec: RankingSpec,
    cards: list[EvidenceCard],
    candidates: Mapping[str, Candidate],
    references: list[Candidate],
    poses: Mapping[int, np.ndarray],
    margins: RankMargins = RankMargins(),
    target: str | list[str] = "",
    colour: str | None = None,
) -> list[EvidenceCard]:
    """``cards`` with ``ranking`` filled (module docstring); order and other fields unchanged.
    ``target``: the target's category, or the categories a choice question offers; ``colour``:
    the target's colour, when the query names one ("the second blue mug from the left" ranks the
    mugs not measured as another colour)."""
    left_out = _left_out(spec, cards, margins, target, colour)
    known = [c for c in cards if c.candidate_key in candidates]
    lateral = spec.quantity == "lateral"
    view = (
        common_view([candidates[c.candidate_key] for c in known if c.candidate_key not in left_out], poses)
        if lateral
        else None
    )
    if view is None:
        view = common_view([candidates[c.candidate_key] for c in known], poses if lateral else None)
    pose = poses.get(view) if view is not None else None
    if spec.form == "ordinal" and spec.quantity == "distance" and len(references) > 1:
        pooled = [candidates[c.candidate_key] for c in known if c.candidate_key not in left_out]
        references = one_reference(pooled, references)
    values: dict[str, float | None] = {}
    pooled = [candidates[c.candidate_key] for c in known if c.candidate_key not in left_out]
    for card in cards:
        value = quantity_value(spec, card, candidates.get(card.candidate_key), references, pose, pooled)
        if card.candidate_key not in left_out and value is None:
            left_out[card.candidate_key] = _no_value(spec)
        values[card.candidate_key] = value
    pool = sorted(
        (k for k in values if k not in left_out),
        key=lambda k: (-(values[k] or 0.0) if spec.order == "max" else (values[k] or 0.0), k),
    )
    ordered = [values[k] or 0.0 for k in pool]
    shown = [_shown(candidates.get(k), view, pose) for k in pool] if lateral else []
    out = []
    for card in cards:
        key = card.candidate_key
        if key in left_out:
            ev = RankEvidence(quantity=spec.quantity, value=values[key], n_ranked=len(pool), reason=left_out[key])
        else:
            pos = pool.index(key)
            margin, decisive = _margin(spec, ordered, pos, margins)
            if decisive and shown and not _seen_together(shown, pos, spec.index - 1):
                decisive = False
            ev = RankEvidence(
                quantity=spec.quantity,
                value=values[key],
                position=pos + 1,
                n_ranked=len(pool),
                margin=margin,
                decisive=decisive,
                reason=_describe(spec, pos + 1, len(pool)),
            )
        out.append(card.model_copy(update={"ranking": ev}))
    return out


def _shown(cand: Candidate | None, view: int | None, pose: np.ndarray | None) -> bool:
    """Whether the common view shows ``cand``: one of its detection frames, or facing it."""
    if cand is None or view is None:
        return False
    return view in _frames(cand) or (pose is not None and facing(cand, pose))


def _seen_together(shown: list[bool], pos: int, want: int) -> bool:
    """Whether the comparison of pool position ``pos`` is between candidates the common view
    shows: at the wanted position ``want`` with its neighbours, elsewhere with the wanted one."""
    if pos == want:
        others = [j for j in (pos - 1, pos + 1) if 0 <= j < len(shown)]
    else:
        others = [want] if want < len(shown) else []
    return shown[pos] and all(shown[j] for j in others)


def quantity_value(
    spec: RankingSpec,
    card: EvidenceCard,
    cand: Candidate | None,
    references: list[Candidate],
    pose: np.ndarray | None,
    pool: Sequence[Candidate] = (),
) -> float | None:
    """The card's value of the ranking's quantity (module docstring); ``pool``: the ranked
    candidates, for the group quantities. None: not measurable."""
    if spec.quantity in SIZE_QUANTITIES:
        return card.quantities.get(spec.quantity)
    if cand is None:
        return None
    if spec.quantity == "isolation":
        return groups.isolation(cand, pool)
    if spec.quantity == "centrality":
        return groups.centrality(cand, pool)
    if spec.quantity == "distance":
        if spec.reference in WALL_WORDS:  # "the chair closest to the wall": the room's walls
            return card.wall_distance
        return reference_distance(cand, references)
    if pose is None:
        return None
    cam = geo.world_to_camera(np.array([cand.centroid]), pose)[0]
    return float(cam[0] if spec.quantity == "lateral" else cam[2])


def _no_value(spec: RankingSpec) -> str:
    if spec.quantity == "distance":
        return f"reference '{spec.reference}' not detected: distance unknown"
    if spec.quantity == "centrality":
        return f"in no row: no other candidate within {groups.ROW_GAP:.1f} m (or only a pair, beside a row of three)"
    return f"{spec.quantity} not measurable"


_ORDINAL = {1: "1st", 2: "2nd", 3: "3rd"}


def _describe(spec: RankingSpec, position: int, n: int) -> str:
    word = spec.word or f"{spec.order} {spec.quantity}"
    nth = _ORDINAL.get(position, f"{position}th")
    return f"{nth} of {n} by {spec.quantity} ({spec.order}; '{word}')"


def wanted(spec: RankingSpec, ev: RankEvidence | None) -> bool | None:
    """True at the wanted position, False ranked elsewhere, None when not ranked."""
    if ev is None or ev.position is None:
        return None
    return ev.position == spec.index
