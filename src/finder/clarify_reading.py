"""Reading a free answer against the options, when no one option is alone what it says (issue 31).

``finder.clarify.choose`` reads the answer over the options' candidates (``readback.Pool``);
:func:`pick` takes that reading to the options it means: the one option it is true of, or the
one it is not measured false of; when it is true of several or of none, those not lying on a
landmark it puts them near ("the bag near the bed" is not the one on the bed; one on a counter
is near the counter only when it is near another it does not stand on), of those it puts
beside or next to a landmark the ones at its side (not on the shelf above it), those by a
landmark of the very category it names (not by an armchair for "the chair") and of the colour
it gives it (not by a pink candle for "the purple candle"), then the one
clearly nearest the landmarks it names ("the one by the window" between two options is the one
nearer the window; when it is true of none, nearest by the gap between the boxes first, as the
relation's own distance - the height above a bookshelf's top for "on" - misleads for one
standing inside the bookshelf at its foot), and when it is true of none, else the one whose
measured colour looks clearly nearest a colour it names, else the one it fits clearly best by
the evidence's ``rank_score``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from finder import geometry as geo
from finder.evidence.color import candidate_color, colour_distance
from finder.evidence.readback import Pool, Reading
from finder.evidence.relations import PAIRWISE, others
from finder.language import relations as R
from finder.language import vocab as V
from finder.language.vocab import colour_level
from finder.state import Candidate, EvidenceCard, SupportRelationEvidence

NEAR_LEAD = 0.3  # metres: the option this much nearer the answer's landmarks is the one it means
NEAR_RATIO, NEAR_MIN = 0.5, 0.1  # ... or the one at most half as far, and this many metres nearer
HELD_RAISE = 0.1  # metres: an object this far above a landmark's bottom, over it, lies on or in it
COLOUR_LEAD = 10.0  # CIELAB units: the option this much nearer a colour said is the one it means
FIT_LEAD = 0.05  # rank_score lead that makes one option the answer's best fit when no fact alone decides


def best_fit(cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """The one of ``keys`` whose card fits the answer clearly best (the evidence's ``rank_score``,
    ahead by ``FIT_LEAD``), when no fact alone picks one; [] when none leads."""
    ranked = sorted((c for c in cards if c.candidate_key in keys), key=lambda c: -c.rank_score)
    if len(ranked) == 1 or (len(ranked) > 1 and ranked[0].rank_score - ranked[1].rank_score >= FIT_LEAD):
        return [ranked[0].candidate_key]
    return []


def nearest(cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """Between options, "the one near the bed" is the one nearer the bed: the one of ``keys`` whose
    measured distances to the answer's landmarks sum clearly smallest (by ``NEAR_LEAD`` metres, or
    at most ``NEAR_RATIO`` of the next one's and ``NEAR_MIN`` metres nearer: 0.14 m against
    0.32 m is clearly nearer, 1.1 m against 1.3 m is not); [] when the answer names no landmark,
    one is not measured, or none is clearly nearest."""
    sums = []
    for c in cards:
        if c.candidate_key in keys:
            ds = [r.distance for r in c.support_relations if not r.negated]
            if not ds or any(d is None for d in ds):
                return []
            sums.append((sum(d for d in ds if d is not None), c.candidate_key))
    return _clearly_first(sums)


def nearest_box(pool: Pool, cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """Between options none of which is measured true of the answer's landmark relations, the one
    whose box lies clearly nearest the landmarks it names (box gap to the nearest candidate of
    each, summed; the lead rule of :func:`nearest`): "the plant on the bookshelf" between a plant
    standing inside the bookshelf's box at its foot (not measured "on" it) and plants a metre or
    more away is the first. Only relations measured against a landmark candidate count; [] when
    the answer names none, or none is clearly nearest."""
    by_key = {c.key: c for c in pool.candidates}
    sums = []
    for card in cards:
        if card.candidate_key not in keys:
            continue
        rels = [r for r in card.support_relations if not r.negated and r.support_candidate_key]
        if not rels or len(rels) != len([r for r in card.support_relations if not r.negated]):
            return []
        cand, total = by_key[card.candidate_key], 0.0
        for r in rels:
            lms = others(cand, pool.landmarks(r.support_target))
            if not lms:
                return []
            total += min(geo.box_distance(cand.bbox_min, cand.bbox_max, lm.bbox_min, lm.bbox_max) for lm in lms)
        sums.append((total, card.candidate_key))
    return _clearly_first(sums)


def _clearly_first(sums: list[tuple[float, str]]) -> list[str]:
    """The key of the clearly smallest of (distance, key) pairs (``NEAR_LEAD``, or ``NEAR_RATIO``
    and ``NEAR_MIN``), else []."""
    sums = sorted(sums)
    if len(sums) < 2:
        return []
    (first, key), (second, _) = sums[0], sums[1]
    lead = second - first
    return [key] if lead >= NEAR_LEAD or (lead >= NEAR_MIN and first <= NEAR_RATIO * second) else []


def held_by(cand: Candidate, lm: Candidate) -> bool:
    """``cand`` lies on or in ``lm``: most of its footprint over the landmark's and its bottom
    raised off the landmark's own (a bag on a bed, a book on a shelf), within the landmark's height
    or at most ``HELD_RAISE`` over its top (a mug on a counter whose measured top is a little low)."""
    lo, hi = np.maximum(cand.bbox_min[:2], lm.bbox_min[:2]), np.minimum(cand.bbox_max[:2], lm.bbox_max[:2])
    own = float(np.prod(np.subtract(cand.bbox_max[:2], cand.bbox_min[:2])))
    shared = float(np.prod(np.clip(hi - lo, 0.0, None)))
    raised = lm.bbox_min[2] + HELD_RAISE <= cand.bbox_min[2] <= lm.bbox_max[2] + HELD_RAISE
    return own > 0 and shared >= 0.5 * own and raised


def not_on(pool: Pool, cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """Between options, "the bag near the bed" is not the one lying on the bed (that one would be
    said "on the bed"; a mug on a desk is "on" it, not "next to" it, as the world's scene graph
    reads it, ``finder.world.queries.qc``): an option resting on the landmark its proximity
    relation is measured against is measured again against the landmarks of that kind it does
    not rest on (a mug on one of two counters that meet is still near the other). The ones of
    ``keys`` that fit the answer so, when some do and some do not ([] otherwise)."""
    by_key = {c.key: c for c in pool.candidates}
    on = {
        card.candidate_key
        for card in cards
        if card.candidate_key in keys and any(_only_on(pool, by_key[card.candidate_key], r) for r in _proximity(card))
    }
    left = [k for k in keys if k not in on]
    return left if on and left else []


def _only_on(pool: Pool, cand: Candidate, r: SupportRelationEvidence) -> bool:
    """``cand`` rests on the landmark its proximity relation ``r`` is measured against, and the
    relation holds of no landmark of that kind it does not rest on (:func:`not_on`)."""
    lms = others(cand, pool.landmarks(r.support_target))
    if not any(lm.key == r.support_candidate_key and held_by(cand, lm) for lm in lms):
        return False
    measure = PAIRWISE[r.relation](None)
    return not any(measure(cand, lm, pool.evidence.thresholds)[0] for lm in lms if not held_by(cand, lm))


def nearest_colour(cards: Sequence[EvidenceCard], keys: Sequence[str], colour: str | None) -> list[str]:
    """The one of ``keys`` whose measured colour looks clearly nearest the colour the answer names
    (CIELAB distance to that colour's nearest prototype, ahead by ``COLOUR_LEAD``), when none of
    them is measured as that colour; [] otherwise."""
    if not colour:
        return []
    measured = [(colour_distance(c.color_rgb, colour), c.candidate_key) for c in cards if c.candidate_key in keys]
    dist = sorted((d, k) for d, k in measured if d is not None)
    if len(dist) < 2:
        return []
    return [dist[0][1]] if dist[1][0] - dist[0][0] >= COLOUR_LEAD else []


def _proximity(card: EvidenceCard) -> list[SupportRelationEvidence]:
    """The card's stated proximity relations (near / beside / next_to) measured against a candidate."""
    return [
        r
        for r in card.support_relations
        if R.family(r.relation) == "proximity" and not r.negated and r.support_candidate_key
    ]


def side_by_side(cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """Between options an answer puts beside / next to a landmark, the ones at its side: those
    whose height range meets the landmark's, when others meet it only within the relation's
    vertical tolerance (a clock on the shelf above a book is over it, not "right next to" it);
    [] when all or none do."""
    level = []
    for card in cards:
        sides = [r for r in _proximity(card) if R.relation(r.relation).measure == "beside"]
        if card.candidate_key in keys and sides:
            if all(r.metrics.get("vertical_overlap", 0.0) >= 0.0 for r in sides):
                level.append(card.candidate_key)
        elif card.candidate_key in keys:
            return []
    return level if level and len(level) < len(keys) else []


def named_exactly(pool: Pool, cards: Sequence[EvidenceCard], keys: Sequence[str]) -> list[str]:
    """Between options an answer puts near a landmark, the ones whose landmark is of the very
    category it names, when the others' is only a kind of it: "the cabinet close to the chair"
    is not the one by the armchair (that one would be said "by the armchair"); [] when all or
    none are."""
    exact = []
    for card in cards:
        if card.candidate_key not in keys:
            continue
        rels = _proximity(card)
        if not rels:
            return []
        labels = {lm.key: lm.label for r in rels for lm in pool.landmarks(r.support_target)}
        if all(_same(labels.get(r.support_candidate_key or "", ""), r.support_target) for r in rels):
            exact.append(card.candidate_key)
    return exact if exact and len(exact) < len(keys) else []


def _same(label: str, name: str) -> bool:
    return V.canonical(label) == V.canonical(name)


def landmark_colour(pool: Pool, r: Reading, keys: Sequence[str]) -> list[str]:
    """Between options an answer puts by a landmark it names with a colour ("the book at the side
    of the purple candle"), the ones whose landmark looks that colour (``colour_level`` strong),
    when the others' only looks near it (a pink candle: no mismatch, so the evidence measured
    it too); [] when all or none do, or a landmark is not measured."""
    assert r.plan is not None
    want = {s.name: s.attributes.color for s in r.plan.supports if s.attributes.color}
    lms = {lm.key: lm for name in want for lm in pool.landmarks(name)}
    views = getattr(pool.evidence, "color_views", 3)
    strong = []
    for card in r.cards:
        rels = [x for x in card.support_relations if x.support_target in want and not x.negated]
        if card.candidate_key not in keys:
            continue
        if not rels or any(x.support_candidate_key not in lms for x in rels):
            return []
        seen = [(lms[x.support_candidate_key or ""], want[x.support_target]) for x in rels]
        colours = [
            (candidate_color(pool.scene, lm, list(lm.representative_views)[:views], pool.points)[0], c)
            for lm, c in seen
        ]
        if all(colour_level(have, c) == "strong" for have, c in colours):
            strong.append(card.candidate_key)
    return strong if strong and len(strong) < len(keys) else []


def pick(pool: Pool, r: Reading) -> list[str]:
    """The options' keys a reading of a free answer picks (``finder.clarify.choose``; module docstring)."""
    pick = r.selected if len(r.selected) == 1 else [k for k in pool.keys if k not in r.excluded]
    if r.plan is None or len(pick) == 1:
        return pick
    # true of several or of none: the ones not lying on a landmark said to be near, the one clearly
    # nearest the landmarks named, else (true of none) the one nearest a colour said, the best fit
    keys = r.selected or pick or pool.keys
    keys = not_on(pool, r.cards, keys) or keys
    if r.selected:
        keys = side_by_side(r.cards, keys) or keys
        keys = named_exactly(pool, r.cards, keys) or keys
        keys = landmark_colour(pool, r, keys) or keys
    if len(keys) == 1:
        return keys
    if r.selected:
        return nearest(r.cards, keys)
    colour = r.plan.primary.attributes.color
    near = nearest_box(pool, r.cards, keys) or nearest(r.cards, keys)
    return near or nearest_colour(r.cards, keys, colour) or best_fit(r.cards, keys)
